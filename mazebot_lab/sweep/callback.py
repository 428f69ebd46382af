"""Hydra callback: write the sweep's results table when the sweep ends."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from hydra.experimental.callback import Callback
from omegaconf import DictConfig

from mazebot_lab.sweep.aggregate import aggregate


class AggregateResults(Callback):
    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        sweep_dir = Path(config.hydra.sweep.dir)
        table = aggregate(sweep_dir)
        done = table["outcome"].value_counts().to_dict() if "outcome" in table else {}
        print(f"sweep: {len(table)} jobs {done} -> {sweep_dir / 'results.csv'}")
