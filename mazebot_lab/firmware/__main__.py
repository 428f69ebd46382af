"""The firmware's host commands.

``python -m mazebot_lab.firmware header [-o PATH] [--check] [OVERRIDE ...]`` writes
``firmware/generated/tables.h`` for the config composed with the overrides (the default run
config without any), as the command line composes a run. ``--check`` writes nothing and
exits 1 when the file differs from what would be written. Exit 2 for a bad override (one
``error: ...`` line).

``python -m mazebot_lab.firmware conformance [--seeds N] [--out DIR]`` records a set of
runs and replays each through both controllers (``mazebot_lab.firmware.conformance``);
exit 0 when every tick agrees, 1 otherwise.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from mazebot_lab.config.build import build_run_config, config_errors, one_line
from mazebot_lab.config.schema import RunConfig
from mazebot_lab.config.store import register
from mazebot_lab.errors import BadInputError
from mazebot_lab.firmware.header import render_header
from mazebot_lab.firmware.params import params_from_config

DEFAULT_OUTPUT = Path("firmware/generated/tables.h")
EXIT_OK, EXIT_STALE, EXIT_BAD_INPUT = 0, 1, 2  # stale header or a divergence: 1
BAD_INPUT: tuple[type[BaseException], ...] = (BadInputError, *config_errors())


def compose(overrides: Sequence[str]) -> RunConfig:
    """The run config for these overrides, as ``python -m mazebot_lab`` composes it."""
    from hydra import compose as hydra_compose
    from hydra import initialize_config_module

    register()
    with initialize_config_module("mazebot_lab.conf", version_base="1.3"):
        return build_run_config(hydra_compose("config", overrides=list(overrides)))


def header_text(overrides: Sequence[str]) -> str:
    """The generated header for the config composed with ``overrides``."""
    cfg = compose(overrides)
    return render_header(params_from_config(cfg), cfg, overrides)


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m mazebot_lab.firmware", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)
    header = commands.add_parser("header", help="write firmware/generated/tables.h")
    header.add_argument("-o", "--output", type=Path, default=DEFAULT_OUTPUT, metavar="PATH")
    header.add_argument("--check", action="store_true", help="exit 1 if PATH is stale")
    header.add_argument("overrides", nargs="*", metavar="OVERRIDE", help="e.g. controller=paper")
    conformance = commands.add_parser("conformance", help="both controllers on recorded runs")
    conformance.add_argument("--seeds", type=int, default=2, help="seeds per lab maze")
    conformance.add_argument("--out", type=Path, default=Path("outputs/conformance"))
    return parser


def conformance_main(seeds: int, out_dir: Path) -> int:
    from mazebot_lab.firmware.conformance import check, record, run_set, table

    if seeds < 1:
        print(f"error: --seeds {seeds} must be at least 1", file=sys.stderr)
        return EXIT_BAD_INPUT
    results = []
    for name, overrides in run_set(seeds).items():
        log = record(name, overrides, out_dir)
        results.append(check(name, log))
        print(
            f"  {name}: {results[-1].ticks} ticks, diverged {results[-1].diverged}", file=sys.stderr
        )
    print(table(results))
    return EXIT_OK if all(r.agreed for r in results) else EXIT_STALE


def main(argv: Sequence[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    if args.command == "conformance":
        return conformance_main(args.seeds, args.out)
    try:
        text = header_text(args.overrides)
    except BAD_INPUT as e:
        print(f"error: {one_line(e)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    path: Path = args.output
    try:
        current = path.read_text() if path.exists() else None
        if args.check:
            if current != text:
                print(f"{path} is stale: python -m mazebot_lab.firmware header", file=sys.stderr)
                return EXIT_STALE
            return EXIT_OK
        if current != text:  # unchanged files keep their time, so make rebuilds nothing
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text)
    except OSError as e:
        print(f"error: {path}: {e.strerror or e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    print(path)
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
