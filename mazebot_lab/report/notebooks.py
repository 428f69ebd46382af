"""The notebook-driven report: pick the notebooks that fit an input directory, execute them
with their input injected (papermill style), export each to HTML with its figures embedded.

Notebooks are jupytext percent ``.py`` files in ``notebooks/`` (``MAZEBOT_NOTEBOOKS_DIR``
overrides where). Each reads its input from a ``parameters``-tagged cell that takes
``MAZEBOT_REPORT_INPUT`` when opened by hand; the report injects a cell after it instead.
"""

from __future__ import annotations

import importlib.resources
import os
from dataclasses import dataclass
from pathlib import Path

import nbformat

from mazebot_lab import errors
from mazebot_lab.errors import BadInputError, MazebotError
from mazebot_lab.logs.errors import LogError
from mazebot_lab.logs.loader import require_mazebot_log
from mazebot_lab.report.run_data import LOG_FILE, SUMMARY_FILE, read_summary
from mazebot_lab.report.sweep_data import load_results
from mazebot_lab.sweep.aggregate import RESULTS_CSV, RESULTS_PARQUET, SWEEP_CONFIG

INPUT_ENV = "MAZEBOT_REPORT_INPUT"
NOTEBOOKS_ENV = "MAZEBOT_NOTEBOOKS_DIR"
PARAMETERS_TAG = "parameters"
RUN_NOTEBOOKS = ("run_report",)
SWEEP_REPORT = "sweep_report"  # fits every sweep
# A sweep notebook fits when one of its columns is in the results table (a swept key), or
# when the sweep's experiment is one it is written for.
SWEEP_NOTEBOOKS: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "lighting_study": (("lighting", "sensors.reflectance.mode"), ("lighting_study",)),
    "localization_study": (
        ("localization", "landmarks.clutter.sources_per_cell", "landmarks.clutter.moment_Am2"),
        ("localization_study",),
    ),
    # not "planner": every results table has it (a summary field)
    "planner_grading": (("planner.entry",), ("planner_grading",)),
    "sensor_calibration": ((), ("calibration", "paper_results")),
    "sensitivity": ((), ("sensitivity",)),
}
ALL_NOTEBOOKS = (*RUN_NOTEBOOKS, SWEEP_REPORT, *SWEEP_NOTEBOOKS)
# The exception names a notebook's kernel reports for bad input (errors.BadInputError's kind).
BAD_INPUT_NAMES = frozenset(
    {LogError.__name__}
    | {
        name
        for name, value in vars(errors).items()
        if isinstance(value, type) and issubclass(value, BadInputError)
    }
)


def notebooks_dir() -> Path:
    """The notebooks: $MAZEBOT_NOTEBOOKS_DIR, else the copy installed with the package."""
    configured = os.environ.get(NOTEBOOKS_ENV)
    if configured:
        return Path(configured)
    return Path(str(importlib.resources.files("mazebot_lab.notebooks")))


def is_run_dir(path: Path) -> bool:
    """A run directory: a summary, or only a log (a run killed before it wrote its summary)."""
    return (path / SUMMARY_FILE).is_file() or (path / LOG_FILE).is_file()


def check_run_input(run_dir: Path) -> None:
    """Refuse, before any notebook runs, a run with no log of its own to report on."""
    if (run_dir / LOG_FILE).is_file():
        require_mazebot_log(run_dir / LOG_FILE)  # a LogError (bad input) for any other file
        return
    summary = read_summary(run_dir)
    outcome = summary.get("outcome")
    what = {
        "planned": "a dry run",
        "invalid_plan": "a run whose plan was invalid",
        "error": "a run that could not be carried out",
    }.get(str(outcome), f"a {summary.get('backend') or 'run'} run with outcome {outcome!r}")
    raise BadInputError(
        f"'{run_dir}' is {what}: it has no {LOG_FILE} to report on "
        "(only driven, recorded runs have one)"
    )


def notebooks_for(input_dir: Path) -> list[str]:
    """The notebooks that fit a run directory or a sweep directory: the sweep report, and
    the studies whose columns (or experiment) the results table has."""
    if is_run_dir(input_dir):
        return list(RUN_NOTEBOOKS)
    if not any((input_dir / f).is_file() for f in (SWEEP_CONFIG, RESULTS_PARQUET, RESULTS_CSV)):
        raise BadInputError(
            f"'{input_dir}' is neither a run directory ({SUMMARY_FILE} or {LOG_FILE}) nor a "
            f"sweep directory ({SWEEP_CONFIG} or a results table)"
        )
    table = load_results(input_dir)
    experiments = set(table["experiment"].dropna().astype(str)) if "experiment" in table else set()
    return [SWEEP_REPORT] + [
        name
        for name, (columns, for_experiments) in SWEEP_NOTEBOOKS.items()
        if any(c in table for c in columns) or experiments & set(for_experiments)
    ]


def read_notebook(name: str, input_dir: Path) -> nbformat.NotebookNode:
    """The notebook ``name`` with a cell setting ``input_dir`` after its parameters cell."""
    import jupytext  # type: ignore[import-untyped]  # no stubs

    path = notebooks_dir() / f"{name}.py"
    if not path.is_file():
        raise BadInputError(f"notebook '{path}' not found (known: {', '.join(ALL_NOTEBOOKS)})")
    nb: nbformat.NotebookNode = jupytext.read(path)
    at = next(
        (i for i, c in enumerate(nb.cells) if PARAMETERS_TAG in c.metadata.get("tags", [])), None
    )
    if at is None:
        raise BadInputError(f"notebook '{path}' has no cell tagged {PARAMETERS_TAG!r}")
    injected = nbformat.v4.new_code_cell(  # type: ignore[no-untyped-call]
        f"input_dir = {str(input_dir.resolve())!r}", metadata={"tags": ["injected-parameters"]}
    )
    nb.cells.insert(at + 1, injected)
    return nb


def execute(nb: nbformat.NotebookNode, cwd: Path, timeout_s: float = 600) -> None:
    """Run every cell in a fresh kernel (in place); nbclient raises on a failing cell."""
    from nbclient import NotebookClient

    NotebookClient(
        nb,
        timeout=timeout_s,
        kernel_name="python3",
        resources={"metadata": {"path": str(cwd)}},
        # The kernel talks to this process only, over localhost: its warning that the
        # channel is unencrypted would be printed on every page.
        extra_arguments=["--IPKernelApp.log_level=ERROR"],
    ).execute()


def to_html(nb: nbformat.NotebookNode) -> str:
    """The executed notebook as one HTML page: its text, tables and figures (embedded),
    without the code that made them."""
    from nbconvert import HTMLExporter

    exporter = HTMLExporter(template_name="lab")  # type: ignore[no-untyped-call]
    exporter.exclude_input = True
    exporter.exclude_input_prompt = True
    exporter.exclude_output_prompt = True
    body, _ = exporter.from_notebook_node(nb)
    return str(body)


def _execute_reporting(name: str, nb: nbformat.NotebookNode, cwd: Path) -> None:
    """Execute; a notebook that stops on bad input says so in one line, not a traceback."""
    from nbclient.exceptions import CellExecutionError

    try:
        execute(nb, cwd)
    except CellExecutionError as exc:
        message = " ".join(str(exc.evalue).split())
        if exc.ename in BAD_INPUT_NAMES:
            raise BadInputError(message) from None
        raise NotebookFailed(f"notebook {name} failed: {exc.ename}: {message}") from None


class NotebookFailed(MazebotError):
    """A notebook's cell raised something other than bad input (an internal fault)."""


@dataclass(frozen=True)
class ReportPage:
    name: str
    html: Path


def build_report(
    input_dir: Path, out_dir: Path | None = None, names: list[str] | None = None
) -> list[ReportPage]:
    """Execute the fitting notebooks (or ``names``) on ``input_dir``; write NAME.html pages
    into ``out_dir`` (default: ``input_dir/report``). The analyses run with ``out_dir`` as
    their working directory, so files they write (grades.csv) land beside the pages."""
    if not input_dir.is_dir():
        raise BadInputError(f"input directory not found: '{input_dir}'")
    chosen = names if names is not None else notebooks_for(input_dir)
    unknown = [n for n in chosen if n not in ALL_NOTEBOOKS]
    if unknown:
        raise BadInputError(f"unknown notebook {unknown[0]!r} (known: {', '.join(ALL_NOTEBOOKS)})")
    if not chosen:
        raise BadInputError(
            f"no notebook fits '{input_dir}': its results table has none of the columns "
            f"{sorted({c for cols, _ in SWEEP_NOTEBOOKS.values() for c in cols})}"
        )
    if is_run_dir(input_dir) and any(n in RUN_NOTEBOOKS for n in chosen):
        check_run_input(input_dir)
    out = out_dir if out_dir is not None else input_dir / "report"
    out.mkdir(parents=True, exist_ok=True)
    pages = []
    for name in chosen:
        nb = read_notebook(name, input_dir)
        _execute_reporting(name, nb, out)
        page = out / f"{name}.html"
        page.write_text(to_html(nb))
        pages.append(ReportPage(name, page))
    return pages
