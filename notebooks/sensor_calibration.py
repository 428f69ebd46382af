# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Sensor calibration: Table 3 from the logs
# Side-sensor readings while driving straight, binned by the partitions beside the robot
# (pL, pR) and its place across the corridor (RL: left gap under 2.5 cm, RR: right gap under
# 2.5 cm, RC: both at least 2.5 cm; from the true pose), beside the paper's intervals.

# %%
import os
from pathlib import Path

import pandas as pd

from mazebot_lab.errors import BadInputError
from mazebot_lab.logs.errors import LogError
from mazebot_lab.report.notebooks import is_run_dir
from mazebot_lab.report.run_data import load_run
from mazebot_lab.report.table3 import logged_table3, rebuild_table3, side_samples

# %% tags=["parameters"]
input_dir = os.environ.get("MAZEBOT_REPORT_INPUT", "")  # a sweep directory (or one run)

# %%
root = Path(input_dir)
run_dirs = [root] if is_run_dir(root) else sorted(p.parent for p in root.glob("*/run.mcap"))
samples = []
paper_table = None  # Table 3 as the runs' logged config gives it (sensors.table3)
for run_dir in run_dirs:
    try:
        run = load_run(run_dir)
        samples.append(side_samples(run))
        paper_table = paper_table or logged_table3(run)
    except (BadInputError, LogError) as exc:
        print(f"skipped {run_dir.name}: {exc}")
samples = pd.concat(samples) if samples else pd.DataFrame(columns=["pL", "pR", "position"])
print(f"{len(samples)} readings from {len(run_dirs)} runs")

# %%
table3 = rebuild_table3(samples, paper_table) if paper_table and len(samples) else pd.DataFrame()
table3.style.format(precision=2, na_rep="-") if len(table3) else "no usable readings"

# %% [markdown]
# `observed`: 5-95 % of the readings; `inside`: the share inside the paper's interval.
# Positions the runs never reached stay empty: a controller that keeps to the middle gives
# few RL and RR readings.
