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
# # Localization study: y_and_posts against y_and_z under clutter
# Per run, the border detections (/events) are matched to the true crossings (the side
# sensors passing a cell border, from /truth/pose): a detection with no crossing near it is
# false, a crossing with no detection near it is missed.

# %%
import os
from pathlib import Path

from IPython.display import display

from mazebot_lab.report.figures import rate_figure, show
from mazebot_lab.report.localization import (
    CLUTTER,
    STRATEGY,
    detection_summary,
    detections_per_job,
)
from mazebot_lab.report.sweep_data import load_results

# %% tags=["parameters"]
input_dir = os.environ.get("MAZEBOT_REPORT_INPUT", "")  # a sweep directory

# %%
sweep_dir = Path(input_dir)
table = load_results(sweep_dir)
by = [c for c in (STRATEGY, *CLUTTER) if c in table]
per_job = detections_per_job(sweep_dir, table)
print(f"{len(per_job)} runs with logs of {len(table)} jobs")
summary = detection_summary(per_job, by) if len(per_job) else None
display(summary)

# %%
if summary is not None and STRATEGY in by:
    missed = summary.rename(
        columns={"missed_share": "rate", "missed_ci_low": "ci_low", "missed_ci_high": "ci_high"}
    )
    missed["clutter"] = (
        missed[[c for c in CLUTTER if c in missed]].astype(str).agg(" x ".join, axis=1)
    )
    show(rate_figure(missed, x="clutter", hue=STRATEGY, what="missed share"))
