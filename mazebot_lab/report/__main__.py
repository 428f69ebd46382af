"""``python -m mazebot_lab.report RUN_OR_SWEEP_DIR [--out DIR] [--notebook NAME ...]``:
an HTML report with its figures, from the notebooks that fit the input."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from mazebot_lab.errors import BadInputError
from mazebot_lab.report.notebooks import ALL_NOTEBOOKS, NotebookFailed, build_report


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m mazebot_lab.report", description=__doc__)
    parser.add_argument("input_dir", type=Path, help="a run directory or a sweep directory")
    parser.add_argument("--out", type=Path, default=None, help="default: INPUT_DIR/report")
    parser.add_argument(
        "--notebook",
        action="append",
        choices=ALL_NOTEBOOKS,
        help="run this notebook instead of those picked for the input (repeatable)",
    )
    args = parser.parse_args(argv)
    try:
        pages = build_report(args.input_dir, args.out, args.notebook)
    except BadInputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except NotebookFailed as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    for page in pages:
        print(f"{page.name}: {page.html}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
