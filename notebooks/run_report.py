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
# # Run report
# One run: its trajectory over the maze, the sensor traces over Table 4's bins, the
# supervising level's operations on a timeline, and the detected borders against the true
# crossings (from /truth/pose and the maze's borders).

# %%
import os
from pathlib import Path

import pandas as pd

from mazebot_lab.report import figures
from mazebot_lab.report.crossings import run_detections
from mazebot_lab.report.run_data import load_run

# %% tags=["parameters"]
input_dir = os.environ.get("MAZEBOT_REPORT_INPUT", "")  # a run directory

# %%
run = load_run(Path(input_dir))
summary = run.summary
pd.Series(
    {k: summary.get(k) for k in ("maze", "seed", "outcome", "reason", "sim_time_s", "replans")},
    dtype=object,  # counts stay integers
).to_frame("run")

# %%
crossings, match = run_detections(run.topics, run.sensor_x_m())
figures.show(figures.trajectory_figure(run, crossings))

# %% [markdown]
# ## Sensor traces
# The side sensors over Table 4's bins (as logged in this run's controller config), the front
# sensors against the stop threshold, the magnetometer against the border threshold.
# Purple lines: detected borders.

# %%
figures.show(figures.sensor_traces_figure(run))

# %% [markdown]
# ## Operations and borders

# %%
figures.show(figures.operations_figure(run, match))
lags_s = pd.Series(match.lags_s, dtype=float)
pd.Series(
    {
        "true crossings": len(crossings),
        "detected": len(match.pairs) + len(match.false_s),
        "false detections": len(match.false_s),
        "missed crossings": len(match.missed_s),
        "mean lag (s)": round(float(lags_s.mean()), 3) if len(lags_s) else None,
    },
    dtype=object,  # counts stay integers
).to_frame("borders")

# %% [markdown]
# The lag is the detection's time minus the true crossing's: positive when the border was
# detected after the point between the side sensors crossed it, negative when before.
