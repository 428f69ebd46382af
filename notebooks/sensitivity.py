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
# # Sensitivity of the lab results to the model's assumptions
# Every assumed model value (conf/assumptions/paper.yaml) varied one at a time to each end of
# its plausible range (OAT) and along Morris trajectories (SALib), for each controller, on
# the lab mazes. Per design point: the share of its runs that reached the target, and of
# each failure mode. Below: what the success rate and each failure mode depend on, where the
# paper's controller read literally is as reliable as the paper reports (at least 95 % of
# lab runs), and the logged evidence of its failures.

# %%
import os
from pathlib import Path

import pandas as pd
from IPython.display import display

from mazebot_lab.report.figures import show
from mazebot_lab.report.sensitivity import (
    CONTROLLER,
    RELIABLE,
    SUCCESS,
    failure_evidence,
    load_design,
    metrics_of,
    morris_indices,
    oat_effects,
    per_point,
    point_values,
    region,
    reliable_points,
    sensitivity_figure,
)
from mazebot_lab.report.sweep_data import load_results

# %% tags=["parameters"]
input_dir = os.environ.get("MAZEBOT_REPORT_INPUT", "")  # a sensitivity sweep directory

# %%
sweep_dir = Path(input_dir)
table = load_results(sweep_dir)
design = load_design(sweep_dir)
points = per_point(table, design)
metrics = metrics_of(points)
counts = points.groupby(["method", CONTROLLER]).size().unstack(CONTROLLER)
print(
    f"{len(table)} runs, {len(design.points)} design points over {len(design.keys)} "
    f"assumptions, {int(points['runs'].iloc[0])} runs per point and controller"
)
display(counts)

# %% [markdown]
# ## At the nominal values

# %%
nominal = points[points["method"] == "nominal"].set_index(CONTROLLER)
display(nominal[["runs", *metrics]])

# %% [markdown]
# ## One at a time: each assumption at the ends of its range
# The success rate at each end (the others nominal) and the larger change, largest first.

# %%
oat = oat_effects(points, design, SUCCESS)
if not oat.empty:
    display(oat[oat["abs_effect"] > 0].drop(columns="abs_effect"))
    for mode in metrics[1:]:
        effects = oat_effects(points, design, mode)
        changed = effects[effects["abs_effect"] > 0]
        print(f"{mode}: {len(changed)} (controller, assumption) pairs change it")
        display(changed.head(12).drop(columns="abs_effect"))

# %% [markdown]
# ## Morris: mu* (mean absolute elementary effect over a whole range) and sigma
# (interactions and non-linearity), for the success rate and each failure mode.

# %%
morris = pd.concat([morris_indices(points, design, m) for m in metrics], ignore_index=True)
for metric, indices in morris.groupby("metric", sort=False) if not morris.empty else []:
    print(metric)
    display(indices.groupby(CONTROLLER).head(8))
success_at_morris = points[points["method"] == "morris"].groupby(CONTROLLER)[SUCCESS]
print("success over the Morris points:", success_at_morris.describe().round(2).to_dict())

# %%
figure = sensitivity_figure(oat, morris)
figure.savefig("sensitivity.png", dpi=110)
show(figure)

# %% [markdown]
# ## Where the paper's controller is as reliable as the paper reports
# The design points at which `controller=paper` reached the target in at least 95 % of its
# lab runs, and the range each assumption took over them.

# %%
values = point_values(table, design)
for controller in sorted(points[CONTROLLER].unique()):
    good = reliable_points(points, controller)
    mine = points[points[CONTROLLER] == controller]
    print(
        f"controller={controller}: {len(good)} of {len(mine)} design points reach the target "
        f"in at least {RELIABLE:.0%} of their runs (best {mine[SUCCESS].max():.0%})"
    )
if "paper" in set(points[CONTROLLER]):
    display(region(points, design, values, "paper"))

# %% [markdown]
# ## The failures, from the runs' summaries
# Per controller and outcome over every run of the study: how many runs missed a border
# (a true crossing with no detection), saw a false one, or touched a wall.

# %%
display(failure_evidence(table))
