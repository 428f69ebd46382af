"""``python -m mazebot_lab.logs recover IN.mcap OUT.mcap``, ``... info RUN.mcap`` and
``... layout OUT.json [--log RUN.mcap]`` (a Foxglove layout for the logs).

Exit status 0 on success, 2 for a bad file or argument (one ``error: ...`` line on stderr).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path

import yaml

from mazebot_lab.errors import BadInputError
from mazebot_lab.logs.errors import LogError
from mazebot_lab.logs.layout import layout, paper_controller
from mazebot_lab.logs.loader import describe, read_info, require_mazebot_log
from mazebot_lab.logs.recover import recover
from mazebot_lab.logs.topics import META_CONFIG


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m mazebot_lab.logs", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)
    rec = commands.add_parser("recover", help="write a valid, indexed log from a truncated one")
    rec.add_argument("input", type=Path, metavar="IN.mcap")
    rec.add_argument("output", type=Path, metavar="OUT.mcap")
    info = commands.add_parser("info", help="topics, message counts, time span and options")
    info.add_argument("log", type=Path, metavar="RUN.mcap")
    info.add_argument("--config", action="store_true", help="print the whole composed config")
    lay = commands.add_parser(
        "layout",
        help="write a Foxglove layout (Foxglove: Layouts, Import from file) for mazebot_lab logs",
    )
    lay.add_argument("output", type=Path, metavar="OUT.json")
    lay.add_argument(
        "--log",
        type=Path,
        metavar="RUN.mcap",
        help="take Table 4's bins and the thresholds from this log's controller "
        "(default: the paper controller's)",
    )
    return parser


def write_layout(output: Path, log: Path | None) -> str:
    controller = paper_controller()
    if log is not None:
        config = yaml.safe_load(require_mazebot_log(log).get(META_CONFIG, "")) or {}
        if not isinstance(config, dict) or not isinstance(config.get("controller"), dict):
            raise LogError(f"{str(log)!r} holds no controller config to take thresholds from")
        controller = config["controller"]
    try:
        output.write_text(json.dumps(layout(controller), indent=2) + "\n")
    except KeyError as e:
        raise LogError(f"the controller config has no {e} to draw in the layout") from None
    return f"wrote {output}: in Foxglove, Layouts > Import from file, then open a run.mcap"


def main(argv: Sequence[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.command == "recover":
            print(recover(args.input, args.output).summary_line())
        elif args.command == "layout":
            print(write_layout(args.output, args.log))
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
