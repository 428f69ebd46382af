"""The sensitivity study's analysis (+experiment=sensitivity): per design point and controller
the success rate and the share of each failure mode over its runs; OAT effects (each
assumption at its low and high end against the nominal); Morris's mu* and sigma (SALib) per
assumption; the design points where a controller is as reliable as the paper reports; and
the logged evidence of the failures (summary.json fields)."""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from mazebot_lab.errors import BadInputError
from mazebot_lab.sweep.design import DESIGN_FILE, Assumption, morris_factors, morris_problem

CONTROLLER = "controller"
SUCCESS = "success"
FAILURE_MODES = ("front_stop", "collision", "timeout", "lost", "invalid_plan", "error")
RELIABLE = 0.95  # the paper's "reliable": at least this share of lab runs reach the target


@dataclass(frozen=True)
class StudyDesign:
    """design.json: the assumptions (in design order), the points and each job's point."""

    assumptions: list[Assumption]
    points: pd.DataFrame  # point, method, trajectory, varied, level, x (list)
    job_point: dict[int, int]
    levels: int
    groups: bool = False  # Morris moved groups of assumptions

    @property
    def keys(self) -> list[str]:
        return [a.key for a in self.assumptions]


def load_design(sweep_dir: Path) -> StudyDesign:
    path = sweep_dir / DESIGN_FILE
    if not path.is_file():
        raise BadInputError(f"'{sweep_dir}' has no {DESIGN_FILE}: not a sensitivity sweep")
    body: dict[str, Any] = json.loads(path.read_text())
    points = pd.DataFrame(body["points"]).drop(columns=["values"])
    assumptions = [
        Assumption(**{**a, "tied": tuple(a["tied"]), "tied_negated": tuple(a["tied_negated"])})
        for a in body["assumptions"]
    ]
    return StudyDesign(
        assumptions=assumptions,
        points=points,
        job_point={int(j["job"]): int(j["point"]) for j in body["jobs"]},
        levels=int(body["levels"]),
        groups=bool(body.get("groups", False)),
    )


def job_number(job: str) -> int:
    """A job directory's number: the part of its name before the first '_'."""
    return int(str(job).split("_", 1)[0])


def per_point(table: pd.DataFrame, design: StudyDesign) -> pd.DataFrame:
    """Per controller and design point: runs, success and failure-mode shares, and the mean
    missed and false borders and collisions per run."""
    runs = table.copy()
    runs["point"] = runs["job"].map(lambda j: design.job_point[job_number(j)])
    if CONTROLLER not in runs:
        runs[CONTROLLER] = "default"
    runs[SUCCESS] = runs["outcome"] == "reached_target"
    for mode in FAILURE_MODES:
        runs[mode] = runs["outcome"] == mode
    for count in ("missed_borders", "false_borders", "collisions"):
        runs[count] = pd.to_numeric(runs[count], errors="coerce") if count in runs else np.nan
    grouped = runs.groupby([CONTROLLER, "point"], sort=True)
    out = grouped[[SUCCESS, *FAILURE_MODES, "missed_borders", "false_borders", "collisions"]]
    metrics = out.mean()
    metrics.insert(0, "runs", grouped.size())
    metrics = metrics.reset_index().merge(design.points, on="point", how="left")
    return metrics


def metrics_of(points: pd.DataFrame) -> list[str]:
    """The metrics analysed: success, every failure mode that occurred, and the border
    counts when the runs had them."""
    modes = [m for m in FAILURE_MODES if points[m].any()]
    counts = [c for c in ("missed_borders", "false_borders") if points[c].notna().any()]
    return [SUCCESS, *modes, *counts]


def oat_effects(points: pd.DataFrame, design: StudyDesign, metric: str = SUCCESS) -> pd.DataFrame:
    """Per controller and assumption: the metric at the nominal, at the low end and at the
    high end (the others nominal), and the larger of the two changes."""
    rows = []
    for controller, group in points.groupby(CONTROLLER, sort=True):
        nominal = group.loc[group["method"] == "nominal", metric]
        if nominal.empty:
            continue
        y0 = float(nominal.iloc[0])
        oat = group[group["method"] == "oat"]
        for a in design.assumptions:
            ends = oat[oat["varied"] == a.key].set_index("level")[metric]
            if not {"low", "high"} <= set(ends.index):
                continue
            y_low, y_high = float(ends["low"]), float(ends["high"])
            rows.append(
                {
                    CONTROLLER: controller,
                    "assumption": a.key,
                    "low": a.low,
                    "nominal": a.nominal,
                    "high": a.high,
                    f"{metric}_at_low": y_low,
                    f"{metric}_nominal": y0,
                    f"{metric}_at_high": y_high,
                    "effect": max(y_low - y0, y_high - y0, key=abs),
                }
            )
    table = pd.DataFrame(rows)
    if table.empty:
        return table
    table["abs_effect"] = table["effect"].abs()
    return table.sort_values([CONTROLLER, "abs_effect"], ascending=[True, False])


def morris_indices(
    points: pd.DataFrame, design: StudyDesign, metric: str = SUCCESS, seed: int = 0
) -> pd.DataFrame:
    """Per controller and assumption (or group, when the design moved groups): Morris's mu,
    mu* (with its 95 % bootstrap half-width) and sigma of the metric (NaN for a group of
    several), over the complete trajectories (SALib)."""
    from SALib.analyze import morris  # type: ignore[import-untyped]  # no stubs

    problem = morris_problem(design.assumptions, design.groups)
    factors = morris_factors(design.assumptions, design.groups)
    steps = len(factors) + 1
    rows = []
    for controller, group in points.groupby(CONTROLLER, sort=True):
        m = group[group["method"] == "morris"].sort_values("point")
        complete = m.groupby("trajectory").filter(lambda t: len(t) == steps)
        trajectories = complete["trajectory"].nunique()
        if trajectories < 2:
            continue
        x = np.array(complete["x"].tolist(), dtype=float)
        y = complete[metric].to_numpy(dtype=float)
        if np.isnan(y).any():
            continue
        result = morris.analyze(
            problem, x, y, num_levels=design.levels, print_to_console=False, seed=seed
        )
        for i, key in enumerate(result["names"]):
            rows.append(
                {
                    CONTROLLER: controller,
                    "factor": str(key),  # an assumption, or a group of them
                    "metric": metric,
                    "mu": float(result["mu"][i]),
                    "mu_star": float(result["mu_star"][i]),
                    "mu_star_conf": float(result["mu_star_conf"][i]),
                    "sigma": float(result["sigma"][i]),
                    "trajectories": trajectories,
                }
            )
    table = pd.DataFrame(rows)
    if table.empty:
        return table
    return table.sort_values([CONTROLLER, "mu_star"], ascending=[True, False])


def reliable_points(
    points: pd.DataFrame, controller: str, threshold: float = RELIABLE
) -> pd.DataFrame:
    """The design points at which ``controller`` reached the target in at least
    ``threshold`` of its runs."""
    mine = points[points[CONTROLLER] == controller]
    return mine[mine[SUCCESS] >= threshold]


def region(
    points: pd.DataFrame, design: StudyDesign, values: pd.DataFrame, controller: str
) -> pd.DataFrame:
    """Per assumption: its range, and the range of its values over the design points where
    ``controller`` is reliable (``values``: a row per point with the assumption columns)."""
    good = reliable_points(points, controller)["point"]
    inside = values[values["point"].isin(good)]
    rows = []
    for a in design.assumptions:
        column = inside[a.key] if a.key in inside else pd.Series(dtype=float)
        rows.append(
            {
                "assumption": a.key,
                "low": a.low,
                "nominal": a.nominal,
                "high": a.high,
                "reliable_min": float(column.min()) if len(column) else np.nan,
                "reliable_max": float(column.max()) if len(column) else np.nan,
            }
        )
    return pd.DataFrame(rows)


def point_values(table: pd.DataFrame, design: StudyDesign) -> pd.DataFrame:
    """Each design point's assumption values, as its jobs ran them (the results' columns)."""
    keys = [k for k in design.keys if k in table]
    values = table[["job", *keys]].copy()
    values["point"] = values["job"].map(lambda j: design.job_point[job_number(j)])
    return values.drop(columns="job").drop_duplicates("point").sort_values("point")


def failure_evidence(table: pd.DataFrame, controllers: Sequence[str] | None = None) -> pd.DataFrame:
    """Per controller and outcome: runs, and how many of them missed a border, saw a false
    one, or touched a wall (summary.json's missed_borders, false_borders, collisions)."""
    runs = table.copy()
    if CONTROLLER not in runs:
        runs[CONTROLLER] = "default"
    if controllers is not None:
        runs = runs[runs[CONTROLLER].isin(controllers)]
    for count in ("missed_borders", "false_borders", "collisions"):
        runs[count] = pd.to_numeric(runs[count], errors="coerce").fillna(0) if count in runs else 0
    rows = []
    for (controller, outcome), group in runs.groupby([CONTROLLER, "outcome"], sort=True):
        rows.append(
            {
                CONTROLLER: controller,
                "outcome": outcome,
                "runs": len(group),
                "share": len(group) / int((runs[CONTROLLER] == controller).sum()),
                "with_missed_border": int((group["missed_borders"] > 0).sum()),
                "with_false_border": int((group["false_borders"] > 0).sum()),
                "with_collision": int((group["collisions"] > 0).sum()),
            }
        )
    return pd.DataFrame(rows)


def sensitivity_figure(
    oat: pd.DataFrame, morris: pd.DataFrame, top: int = 12, metric: str = SUCCESS
) -> Figure:
    """Per controller (a row each): the OAT change of ``metric`` at each end of the largest
    effects (left), and Morris's mu* per factor (an assumption or a group) for every metric
    in ``morris`` (its ``metric`` column: rates, and border counts per run) (right)."""
    names = set(oat[CONTROLLER]) if not oat.empty else set()
    controllers = sorted(names | (set(morris[CONTROLLER]) if not morris.empty else set()))
    fig = Figure(figsize=(13, 4.8 * max(1, len(controllers))), layout="constrained")
    axes = fig.subplots(max(1, len(controllers)), 2, squeeze=False)
    for row, controller in enumerate(controllers):
        ax_oat, ax_morris = axes[row]
        mine = oat[oat[CONTROLLER] == controller].head(top) if not oat.empty else oat
        if not mine.empty:
            y = np.arange(len(mine))[::-1]
            base = mine[f"{metric}_nominal"].to_numpy()
            ax_oat.barh(
                y + 0.2, mine[f"{metric}_at_low"] - base, 0.4, color="tab:blue", label="at low"
            )
            ax_oat.barh(
                y - 0.2, mine[f"{metric}_at_high"] - base, 0.4, color="tab:red", label="at high"
            )
            ax_oat.set_yticks(y, [str(k) for k in mine["assumption"]], fontsize=8)
            ax_oat.axvline(0, color="black", lw=0.8)
            ax_oat.set_xlim(-1.05, 1.05)
            ax_oat.legend(loc="lower right", fontsize=8)
            ax_oat.set_title(
                f"controller={controller}: OAT change of the {metric} rate "
                f"(nominal {float(base[0]):.0%})",
                fontsize=10,
            )
        mm = morris[morris[CONTROLLER] == controller] if not morris.empty else morris
        if not mm.empty:
            table = mm.pivot_table(index="factor", columns="metric", values="mu_star")
            table = table.loc[table.max(axis=1).sort_values().index]
            y = np.arange(len(table))
            width = 0.8 / max(1, len(table.columns))
            for k, name in enumerate(table.columns):
                ax_morris.barh(y + k * width - 0.4 + width / 2, table[name], width, label=name)
            ax_morris.set_yticks(y, [str(f) for f in table.index], fontsize=8)
            ax_morris.set_xlabel("Morris mu* (rate, or borders per run, over a whole range)")
            ax_morris.legend(loc="lower right", fontsize=8)
            ax_morris.set_title(
                f"controller={controller}: Morris, {int(mm['trajectories'].iloc[0])} trajectories",
                fontsize=10,
            )
    return fig
