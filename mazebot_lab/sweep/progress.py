"""A sweep's progress: jobs done of the total and the running success rate.

The count is read from the sweep directory itself (a job is done once its summary.json is
there), so it is right whichever launcher ran the jobs and in whichever process it is asked:
``python -m mazebot_lab.sweep.progress SWEEP_DIR`` shows a cluster sweep's progress too.
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass
from pathlib import Path

from mazebot_lab.errors import BadInputError
from mazebot_lab.sweep.aggregate import check_sweep_dir

# Written by the sweep's first callback: how many jobs the sweep launches.
TOTAL_FILE = "sweep_total.json"


@dataclass(frozen=True)
class Progress:
    """Jobs done so far (a summary.json written), of which reached the target, were only
    planned (a dry run drives nothing) or could not run."""

    done: int
    reached: int
    errors: int
    total: int | None  # None: the sweeper's job count is not known in advance
    planned: int = 0

    @property
    def driven(self) -> int:
        """The jobs done that were to drive a robot (all but the dry runs)."""
        return self.done - self.planned

    @property
    def success_rate(self) -> float | None:
        """reached / driven, or None before the first such job is done."""
        return self.reached / self.driven if self.driven else None

    def line(self) -> str:
        """``[7/40] 6 reached (86 %)``; a dry sweep's ``[3/3] 3 planned (dry run)``; plus the
        planned jobs of a mixed sweep and the errors when there are any."""
        total = "?" if self.total is None else str(self.total)
        rate = self.success_rate
        if self.planned and not self.driven:
            text = f"[{self.done}/{total}] {self.planned} planned (dry run)"
        else:
            text = f"[{self.done}/{total}] {self.reached} reached"
            if rate is not None:
                text += f" ({100 * rate:.0f} %)"
            if self.planned:
                text += f", {self.planned} planned (dry run)"
        if self.errors:
            text += f", {self.errors} error{'s' if self.errors > 1 else ''}"
        return text


def write_total(sweep_dir: Path, total: int | None) -> None:
    sweep_dir.mkdir(parents=True, exist_ok=True)
    (sweep_dir / TOTAL_FILE).write_text(json.dumps({"total": total}) + "\n")


def read_total(sweep_dir: Path) -> int | None:
    try:
        total = json.loads((sweep_dir / TOTAL_FILE).read_text()).get("total")
    except (OSError, ValueError, AttributeError):
        return None
    return total if isinstance(total, int) else None


def sweep_progress(sweep_dir: Path) -> Progress:
    """Count the finished jobs of the sweep in ``sweep_dir`` (its ``*/summary.json``)."""
    done = reached = errors = planned = 0
    for path in sweep_dir.glob("*/summary.json"):
        try:
            summary = json.loads(path.read_text())
        except (OSError, ValueError):
            continue  # being written right now: counted at the next job's end
        if not isinstance(summary, dict):
            continue
        done += 1
        reached += summary.get("reached_target") is True
        errors += summary.get("outcome") == "error"
        planned += summary.get("outcome") == "planned"
    return Progress(done, reached, errors, read_total(sweep_dir), planned)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m mazebot_lab.sweep.progress", description=__doc__
    )
    parser.add_argument("sweep_dir", type=Path)
    args = parser.parse_args(argv)
    try:
        check_sweep_dir(args.sweep_dir)
    except BadInputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(sweep_progress(args.sweep_dir).line())
    return 0


if __name__ == "__main__":
    sys.exit(main())
