"""Any sweep at a glance: what was swept, success and failure modes against each swept key
and each pair of keys, the distributions of simulated and wall time, and the runs.

The swept keys are the jobs' overrides that take more than one value; overrides that all
jobs share are the sweep's fixed settings. Rates carry 95 % Wilson intervals (``stats``).
"""

from __future__ import annotations

import html
import os
from dataclasses import dataclass
from itertools import combinations
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from mazebot_lab.report.stats import outcome_shares, rate_table
from mazebot_lab.report.sweep_data import load_results
from mazebot_lab.sweep.aggregate import job_dirs, read_overrides

RUN_REPORT = Path("report") / "run_report.html"  # where `report JOB_DIR` writes a job's page
TIME_COLUMNS = ("sim_time_s", "wall_time_s")
REPLICATE_KEY = "seed"


@dataclass(frozen=True)
class SweepOverview:
    sweep_dir: Path
    table: pd.DataFrame  # the results table, one row per job
    swept: list[str]  # override keys with more than one value, in command-line order
    fixed: dict[str, Any]  # override keys all jobs share, and their value

    @property
    def pairs(self) -> list[tuple[str, str]]:
        """Pairs of swept keys for the grids; seeds are replicates, not a factor to grid."""
        return list(combinations([k for k in self.swept if k != REPLICATE_KEY], 2))


def load_overview(sweep_dir: Path) -> SweepOverview:
    table = load_results(sweep_dir)
    keys: dict[str, None] = {}  # ordered set: the order the overrides were given in
    for job in job_dirs(sweep_dir):
        keys.update(dict.fromkeys(read_overrides(job)))
    present = [k for k in keys if k in table]
    swept = [k for k in present if table[k].astype(str).nunique(dropna=False) > 1]
    fixed = {k: table[k].iloc[0] for k in present if k not in swept}
    return SweepOverview(sweep_dir, table, swept, fixed)


def headline(overview: SweepOverview) -> pd.Series:
    """Jobs, how many reached the target (with the 95 % interval), and the times."""
    rates = rate_table(overview.table.assign(all="all"), ["all"]).iloc[0]
    times = {
        f"total {c.removesuffix('_s').replace('_', ' ')} (s)": round(
            float(overview.table[c].sum()), 1
        )
        for c in TIME_COLUMNS
        if c in overview.table
    }
    return pd.Series(
        {
            "jobs": int(rates["runs"]),
            "reached the target": int(rates["successes"]),
            "success rate": f"{rates['rate']:.0%} "
            f"(95 % interval {rates['ci_low']:.0%} to {rates['ci_high']:.0%})",
            **times,
            **{f"fixed: {k}": v for k, v in overview.fixed.items()},
        },
        name="sweep",
    )


def by_key(overview: SweepOverview, key: str) -> pd.DataFrame:
    """Per value of ``key``: runs, successes, rate and interval, and the share of each outcome."""
    rates = rate_table(overview.table, [key]).set_index(key)
    shares = outcome_shares(overview.table, [key]).add_prefix("share ")
    return rates.join(shares)


def rate_grid(overview: SweepOverview, rows: str, columns: str) -> pd.DataFrame:
    """The success rate for each pair of values of two swept keys, as "k/n (rate)" cells."""
    rates = rate_table(overview.table, [rows, columns])
    cell = rates.apply(
        lambda r: (
            f"{int(r['successes'])}/{int(r['runs'])} ({r['rate']:.0%}, "
            f"{r['ci_low']:.0%} to {r['ci_high']:.0%})"
        ),
        axis=1,
    )
    return rates.assign(cell=cell).pivot(index=rows, columns=columns, values="cell")


def rate_grid_figure(overview: SweepOverview, rows: str, columns: str) -> Figure:
    """A heat map of the success rate over two swept keys, each cell labelled k/n."""
    rates = rate_table(overview.table, [rows, columns])
    grid = rates.pivot(index=rows, columns=columns, values="rate")
    counts = rates.pivot(index=rows, columns=columns, values="runs")
    wins = rates.pivot(index=rows, columns=columns, values="successes")
    fig = Figure(figsize=(1.6 + 1.1 * grid.shape[1], 1.2 + 0.6 * grid.shape[0]))
    ax = fig.add_subplot()
    image = ax.imshow(grid.to_numpy(dtype=float), vmin=0, vmax=1, cmap="RdYlGn", aspect="auto")
    for i in range(grid.shape[0]):
        for j in range(grid.shape[1]):
            n = counts.iat[i, j]
            text = "no runs" if np.isnan(n) else f"{int(wins.iat[i, j])}/{int(n)}"
            ax.text(j, i, text, ha="center", va="center", fontsize=9)
    ax.set_xticks(range(grid.shape[1]), [str(c) for c in grid.columns])
    ax.set_yticks(range(grid.shape[0]), [str(r) for r in grid.index])
    ax.set_xlabel(columns)
    ax.set_ylabel(rows)
    ax.set_title(f"reached the target, by {rows} and {columns}")
    fig.colorbar(image, ax=ax, label="success rate")
    fig.tight_layout()
    return fig


def times_figure(overview: SweepOverview) -> Figure:
    """Histograms of the simulated and the wall time per run, stacked by outcome."""
    table = overview.table
    columns = [c for c in TIME_COLUMNS if c in table]
    fig = Figure(figsize=(5 * max(1, len(columns)), 3.2))
    for i, column in enumerate(columns):
        ax = fig.add_subplot(1, len(columns), i + 1)
        groups = {str(o): g[column].dropna() for o, g in table.groupby("outcome")}
        values = pd.concat(groups.values()) if groups else pd.Series(dtype=float)
        if values.empty:
            ax.text(0.5, 0.5, "no times recorded", ha="center", transform=ax.transAxes)
        else:
            bins = np.histogram_bin_edges(values, bins=min(20, max(5, len(values) // 2)))
            ax.hist(list(groups.values()), bins=bins.tolist(), stacked=True, label=list(groups))
            ax.legend(title="outcome", fontsize=8)
        label = "simulated time" if column == "sim_time_s" else "wall time"
        ax.set_xlabel(f"{label} per run (s)")
        ax.set_ylabel("runs")
        ax.set_title(f"{label}: median {values.median():.1f} s" if len(values) else label)
    fig.tight_layout()
    return fig


def runs_table_html(overview: SweepOverview, report_dir: Path) -> str:
    """An HTML table of the jobs: swept values, outcome, times, and links (relative to
    ``report_dir``) to each job's run report where one was made, else to its trajectory
    picture and summary."""
    wanted = (*overview.swept, "outcome", "reason", *TIME_COLUMNS)
    columns = [c for c in wanted if c in overview.table]
    head = "".join(f"<th>{html.escape(c)}</th>" for c in ("job", *columns, "pages"))
    lines = []
    for _, row in overview.table.iterrows():
        job = overview.sweep_dir / str(row["job"])
        pages = {"run report": job / RUN_REPORT}
        if not pages["run report"].exists():
            pages = {"trajectory": job / "trajectory.png", "summary": job / "summary.json"}
        links = " ".join(
            f'<a href="{_relative(path, report_dir)}">{label}</a>'
            for label, path in pages.items()
            if path.exists()
        )
        cells = "".join(f"<td>{html.escape(_cell(row[c]))}</td>" for c in columns)
        lines.append(f"<tr><td>{html.escape(str(row['job']))}</td>{cells}<td>{links}</td></tr>")
    return f"<table><thead><tr>{head}</tr></thead><tbody>{''.join(lines)}</tbody></table>"


def _cell(value: Any) -> str:
    if value is None or (isinstance(value, float) and np.isnan(value)):
        return ""
    if isinstance(value, float):
        return f"{value:.1f}"
    return str(value)


def _relative(target: Path, start: Path) -> str:
    return Path(os.path.relpath(target.resolve(), start.resolve())).as_posix()
