"""``python -m mazebot_lab.console [overrides]``: the lab console on http://127.0.0.1:PORT/.

Takes a run's Hydra overrides (``maze=lab3 lighting=sunlight planner=student
planner.entry=my_plan.py:plan``) and the console's own (``console.port=0`` picks a free port).
Exit status 2 with one ``error: ...`` line for bad overrides or an address it cannot listen on.
"""

from __future__ import annotations

import socket
import sys
from pathlib import Path

import uvicorn
from hydra import compose, initialize_config_module

from mazebot_lab.config.build import build_run_config, one_line
from mazebot_lab.config.schema import RunConfig
from mazebot_lab.config.store import register
from mazebot_lab.console.hub import Hub
from mazebot_lab.console.server import build_app
from mazebot_lab.console.session import LabSession
from mazebot_lab.errors import ConfigError
from mazebot_lab.runner import BAD_INPUT

EXIT_OK, EXIT_BAD_INPUT = 0, 2


def compose_config(overrides: list[str]) -> RunConfig:
    for item in overrides:
        if item.startswith("-"):
            raise ConfigError(
                f"unknown option {item!r}: the console takes overrides KEY=VALUE (no sweeps)"
            )
    register()
    with initialize_config_module("mazebot_lab.conf", version_base="1.3"):
        return build_run_config(compose("config", overrides=overrides))


def listen(host: str, port: int) -> socket.socket:
    if not 0 <= port <= 65535:
        raise ConfigError(f"console.port={port} is not a port (0..65535; 0 picks a free one)")
    family = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)[0][0]
    return socket.create_server((host, port), family=family)


def main(argv: list[str] | None = None) -> int:
    overrides = sys.argv[1:] if argv is None else argv
    if overrides in (["-h"], ["--help"]):
        print(__doc__)
        return EXIT_OK
    try:
        cfg = compose_config(overrides)
        hub = Hub()
        session = LabSession(cfg, Path.cwd(), hub)
    except BAD_INPUT as exc:
        print(f"error: {one_line(exc)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    host, port = cfg.console.host, cfg.console.port
    try:
        sock = listen(host, port)
    except (OSError, ConfigError) as exc:
        print(f"error: cannot listen on {host}:{port}: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    bound_port = sock.getsockname()[1]
    shown = f"[{host}]" if ":" in host else host
    print(f"http://{shown}:{bound_port}/", flush=True)
    config = uvicorn.Config(build_app(session, hub), log_level="warning", access_log=False)
    uvicorn.Server(config).run(sockets=[sock])
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
