"""A run directory: what a run leaves in it, and the refusal to mix two runs in one."""

from __future__ import annotations

from pathlib import Path

from mazebot_lab.errors import BadInputError

# Every file a run writes; a directory holding one of them holds a run.
RUN_FILES = ("summary.json", "run.mcap", "trajectory.png", "planner_output.txt", "error.txt")


def held_run_files(run_dir: Path) -> list[str]:
    return [name for name in RUN_FILES if (run_dir / name).exists()]


def claim_run_dir(run_dir: Path, overwrite: bool) -> None:
    """Refuse a directory that holds a run, unless ``overwrite``: then remove that run's files
    (only those, never anything else in the directory), so no old log sits beside a new
    summary."""
    held = held_run_files(run_dir)
    if held and not overwrite:
        raise BadInputError(
            f"run directory '{run_dir}' already holds a run ({', '.join(held)}): "
            "pass overwrite=true to replace it, or choose another hydra.run.dir"
        )
    for name in held:
        (run_dir / name).unlink()


def cannot_make(path: str, exc: OSError) -> BadInputError:
    return BadInputError(f"cannot make the run directory '{path}': {exc.strerror or exc}")
