"""``python -m mazebot_lab.aggregate SWEEP_DIR``: rebuild a sweep's results table."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from mazebot_lab.errors import BadInputError
from mazebot_lab.sweep.aggregate import write_results


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m mazebot_lab.aggregate", description=__doc__)
    parser.add_argument("sweep_dir", type=Path)
    args = parser.parse_args(argv)
    try:
        results = write_results(args.sweep_dir)
    except BadInputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"{results.jobs} jobs -> {args.sweep_dir / 'results.csv'}, results.parquet")
    for outcome, count in sorted(results.outcomes.items(), key=lambda kv: -kv[1]):
        print(f"{outcome:<16} {count}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
