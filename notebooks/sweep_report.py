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
# # Sweep report
# Any sweep: how many runs reached the target, success rate and failure modes against each
# swept key and each pair of keys (95 % Wilson intervals), the simulated and wall time per
# run, and every run with a link to its pages.

# %%
import os
from pathlib import Path

from IPython.display import HTML, Markdown, display

from mazebot_lab.report import sweep_summary
from mazebot_lab.report.figures import show

# %% tags=["parameters"]
input_dir = os.environ.get("MAZEBOT_REPORT_INPUT", "")  # a sweep directory

# %%
overview = sweep_summary.load_overview(Path(input_dir))
sweep_summary.headline(overview).to_frame()

# %% [markdown]
# ## Against each swept key
# Runs, successes, the success rate with its 95 % interval, and the share of runs ending in
# each outcome.

# %%
percent = {"rate": "{:.0%}", "ci_low": "{:.0%}", "ci_high": "{:.0%}"}
if not overview.swept:
    display(Markdown("Every job of this sweep has the same overrides: nothing to compare."))
for key in overview.swept:
    table = sweep_summary.by_key(overview, key)
    shares = {c: "{:.0%}" for c in table.columns if c.startswith("share ")}
    display(Markdown(f"### {key}"))
    display(table.style.format({**percent, **shares}))

# %% [markdown]
# ## Pairs of swept keys
# The success rate for each combination of two keys; each cell gives reached/runs.

# %%
for rows, columns in overview.pairs:
    show(sweep_summary.rate_grid_figure(overview, rows, columns))
    display(sweep_summary.rate_grid(overview, rows, columns))

# %% [markdown]
# ## Time per run
# Simulated time (how long the robot drove) and wall time (how long the job took), stacked
# by outcome.

# %%
show(sweep_summary.times_figure(overview))

# %% [markdown]
# ## The runs
# `python -m mazebot_lab.report SWEEP_DIR/JOB` makes a job's run report; once made, the
# table links to it.

# %%
HTML(sweep_summary.runs_table_html(overview, Path.cwd()))
