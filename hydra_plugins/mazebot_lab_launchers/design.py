"""The design sweeper: it launches a sensitivity design (mazebot_lab/sweep/design.py) over
the assumed model values of ``assumptions`` instead of a cartesian product. A config picks
it by setting ``hydra.sweeper._target_`` to ``MazebotDesignSweeper`` (conf/experiment/
sensitivity.yaml: the sweeper's node keeps the basic sweeper's fields, max_batch_size and
params), and sizes the design in ``assumptions.study``. Each design point runs under every
combination of the sweep's ordinary lists (``params`` and the command line's ``key=a,b``),
and each job's overrides carry every assumption's value, so they are columns of results.csv.
The design, with each job's point, is written to the sweep directory (design.json). Jobs go
through the recording launcher, so a job that fails is recorded and the sweep goes on."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.core.plugins import Plugins
from hydra.plugins.sweeper import Sweeper
from hydra.types import HydraContext, TaskFunction
from omegaconf import DictConfig, OmegaConf

from hydra_plugins.mazebot_lab_launchers import RecordingLauncher
from mazebot_lab.config.schema import AssumptionsConfig
from mazebot_lab.sweep.compose_cache import cached_context
from mazebot_lab.sweep.design import Design, build_design, resolve
from mazebot_lab.sweep.progress import write_total


class MazebotDesignSweeper(Sweeper):
    def __init__(self, max_batch_size: int | None = None, params: Any = None) -> None:
        self.max_batch_size = max_batch_size
        self.params = dict(params or {})
        self.config: DictConfig | None = None
        self.hydra_context: HydraContext | None = None
        self.launcher: RecordingLauncher | None = None

    def setup(
        self, *, hydra_context: HydraContext, task_function: TaskFunction, config: DictConfig
    ) -> None:
        self.config = config
        hydra_context = cached_context(hydra_context)  # every job composed through the cache
        self.hydra_context = hydra_context
        inner = Plugins.instance().instantiate_launcher(
            hydra_context=hydra_context, task_function=task_function, config=config
        )
        self.launcher = RecordingLauncher(inner, hydra_context, config)

    def design(self, arguments: list[str]) -> Design:
        """The design for the composed config and these command-line overrides."""
        assert self.config is not None and self.hydra_context is not None
        from hydra._internal.core_plugins.basic_sweeper import BasicSweeper

        lines = [f"{k}={v}" for k, v in self.params.items()] + list(arguments)
        parser = OverridesParser.create(config_loader=self.hydra_context.config_loader)
        cartesian = BasicSweeper.split_arguments(parser.parse_overrides(lines), None)[0]
        listed = OmegaConf.to_object(self.config.assumptions)
        assert isinstance(listed, AssumptionsConfig)
        config = self.config
        assumptions = resolve(listed.entries, lambda key: OmegaConf.select(config, key))
        study = listed.study
        return build_design(
            assumptions,
            study.methods,
            cartesian,
            study.trajectories,
            study.levels,
            study.design_seed,
            study.morris_groups,
            study.oat_groups,
        )

    def sweep(self, arguments: list[str]) -> Any:
        assert self.config is not None and self.launcher is not None
        design = self.design(arguments)
        jobs = design.job_overrides()
        sweep_dir = Path(str(self.config.hydra.sweep.dir))
        design.write(sweep_dir)
        OmegaConf.save(self.config, sweep_dir / "multirun.yaml")
        write_total(sweep_dir, len(jobs))
        print(
            f"design: {len(design.points)} points x {len(design.cartesian)} = {len(jobs)} jobs "
            f"over {len(design.assumptions)} assumptions -> {sweep_dir}",
            flush=True,
        )
        size = self.max_batch_size or len(jobs)
        returns = []
        for start in range(0, len(jobs), size):
            returns.append(self.launcher.launch(jobs[start : start + size], start))
        return returns
