"""Hydra's command-line flags checked before Hydra runs: a combination Hydra would refuse
with an internal error becomes bad input (exit 2) with a line that says what to do."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from hydra._internal.utils import get_args_parser

from mazebot_lab.errors import BadInputError

COMPLETION_COMMANDS = ("install", "uninstall", "query")
SHELLS = "bash, zsh or fish"


def check_flags(argv: Sequence[str]) -> None:
    """Raise BadInputError for flags that cannot go together or lack their argument."""
    args, _ = get_args_parser().parse_known_args(list(argv))
    modes = {
        "--run": args.run,
        "-m/--multirun": args.multirun,
        f"--cfg {args.cfg}": args.cfg is not None,
        "--info": args.info is not None,
        "--shell-completion": args.shell_completion,
    }
    chosen = [name for name, on in modes.items() if on]
    if "-m/--multirun" in chosen and args.cfg is not None:
        raise BadInputError(
            f"--cfg {args.cfg} shows the config of one job and cannot go with -m: drop -m "
            "(and give one value per key) to see it"
        )
    if len(chosen) > 1:
        raise BadInputError(f"{' and '.join(chosen)} cannot go together: give one of them")
    shows = args.cfg is not None or args.help
    if args.resolve and not shows:
        raise BadInputError("--resolve resolves what --cfg or --help shows: give it with one")
    if args.package is not None and args.cfg is None:
        raise BadInputError(
            f"--package {args.package} picks the part of the config --cfg shows: give it with --cfg"
        )
    if args.experimental_rerun is not None and not Path(args.experimental_rerun).is_file():
        raise BadInputError(f"--experimental-rerun: no such file '{args.experimental_rerun}'")
    if args.shell_completion:
        given = [o.partition("=")[0] for o in args.overrides]
        if len(given) != 1 or given[0] not in COMPLETION_COMMANDS:
            raise BadInputError(
                "--shell-completion needs one of install=SHELL, uninstall=SHELL or query=SHELL "
                f"(SHELL: {SHELLS}); for `python -m mazebot_lab` in bash: "
                'eval "$(python -m mazebot_lab.completion)" (see the README)'
            )
