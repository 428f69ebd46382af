"""``python -m mazebot_lab.logs recover IN.mcap OUT.mcap`` and ``... info RUN.mcap``.

Exit status 0 on success, 2 for a bad file or argument (one ``error: ...`` line on stderr).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from mazebot_lab.errors import BadInputError
from mazebot_lab.logs.loader import describe, read_info
from mazebot_lab.logs.recover import recover


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m mazebot_lab.logs", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)
    rec = commands.add_parser("recover", help="write a valid, indexed log from a truncated one")
    rec.add_argument("input", type=Path, metavar="IN.mcap")
    rec.add_argument("output", type=Path, metavar="OUT.mcap")
    info = commands.add_parser("info", help="topics, message counts, time span and options")
    info.add_argument("log", type=Path, metavar="RUN.mcap")
    info.add_argument("--config", action="store_true", help="print the whole composed config")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.command == "recover":
            print(recover(args.input, args.output).summary_line())
        else:
            print(describe(read_info(args.log), whole_config=args.config))
    except BadInputError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # the reader went away (``... info RUN.mcap | head``): not an error
        sys.stderr.close()
        return 0
    except OSError as e:  # e.g. the disk filled up while writing the recovered file
        where = f"{e.filename}: " if e.filename else ""
        print(f"error: {where}{e.strerror or e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
