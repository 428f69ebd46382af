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
# # Planner grading
# Each student's routine on each maze: is the plan valid (not `invalid_plan`), is it optimal
# (`len(planned_cells) - 1` against the shortest path), did the robot execute it to the
# target. The sheet is written beside this page as grades.csv and grades.html.

# %%
import os
from pathlib import Path

from IPython.display import display

from mazebot_lab.report.grading import grade_jobs, grade_sheet, write_grades
from mazebot_lab.report.sweep_data import load_results

# %% tags=["parameters"]
input_dir = os.environ.get("MAZEBOT_REPORT_INPUT", "")  # a sweep directory

# %%
jobs = grade_jobs(load_results(Path(input_dir)))
sheet = grade_sheet(jobs)
for path in write_grades(jobs, sheet, Path.cwd()):
    print(path.name)
display(sheet)

# %% [markdown]
# ## By maze

# %%
display(jobs)
