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
# # Lighting study
# Success rate (reached the target) and failure modes by lighting profile and reflectance
# mode, with 95 % Wilson intervals.

# %%
import os
from pathlib import Path

from mazebot_lab.report.figures import rate_figure, show
from mazebot_lab.report.stats import outcome_shares, rate_table
from mazebot_lab.report.sweep_data import load_results

# %% tags=["parameters"]
input_dir = os.environ.get("MAZEBOT_REPORT_INPUT", "")  # a sweep directory

# %%
table = load_results(Path(input_dir))
table["lighting"] = table.get("lighting", "standard")
table["sensors.reflectance.mode"] = table.get("sensors.reflectance.mode", "on")
by = ["lighting", "sensors.reflectance.mode"]
rates = rate_table(table, by)
rates.style.format({"rate": "{:.0%}", "ci_low": "{:.0%}", "ci_high": "{:.0%}"})

# %%
show(rate_figure(rates, x="lighting", hue="sensors.reflectance.mode"))

# %% [markdown]
# ## Failure modes
# The share of runs ending in each outcome.

# %%
outcome_shares(table, by).style.format("{:.0%}")
