"""``python -m mazebot_lab.aggregate SWEEP_DIR``: rebuild a sweep's results table."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from mazebot_lab.errors import BadInputError
from mazebot_lab.sweep.aggregate import aggregate


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m mazebot_lab.aggregate", description=__doc__)
    parser.add_argument("sweep_dir", type=Path)
    args = parser.parse_args(argv)
    try:
        table = aggregate(args.sweep_dir)
    except BadInputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"{len(table)} jobs -> {args.sweep_dir / 'results.csv'}, results.parquet")
    if "outcome" in table:
        print(table["outcome"].value_counts().to_string())
    return 0


if __name__ == "__main__":
    sys.exit(main())
