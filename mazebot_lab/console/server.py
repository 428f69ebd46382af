"""The console's HTTP and WebSocket server (Starlette): the page, its API, the live stream.

Every request is checked here before the session acts on it; a bad one is answered with a
4xx and ``{"error": MESSAGE}``, never by a crashed server. Files are served only from the
package's ``static`` folder and, by run number, the fixed files of runs this console started.
"""

from __future__ import annotations

import asyncio
import json
import math
import threading
from collections.abc import AsyncIterator, Callable, Coroutine
from contextlib import asynccontextmanager, suppress
from pathlib import Path
from typing import Any

import anyio
from starlette.applications import Starlette
from starlette.concurrency import run_in_threadpool
from starlette.middleware import Middleware
from starlette.middleware.trustedhost import TrustedHostMiddleware
from starlette.requests import Request
from starlette.responses import FileResponse, JSONResponse, Response
from starlette.routing import Mount, Route, WebSocketRoute
from starlette.staticfiles import StaticFiles
from starlette.websockets import WebSocket, WebSocketDisconnect

from mazebot_lab.config.build import one_line
from mazebot_lab.console.hub import Hub
from mazebot_lab.console.session import LabSession, RequestError
from mazebot_lab.errors import BadInputError
from mazebot_lab.geometry import Cell
from mazebot_lab.report.notebooks import build_report

STATIC_DIR = Path(__file__).resolve().parent / "static"
MAX_BODY_BYTES = 4096  # every request the page sends is a few dozen bytes
RUN_FILES = {"summary.json": "application/json", "trajectory.png": "image/png"}
LOOPBACK = ("127.0.0.1", "localhost", "::1")

Handler = Callable[[Request], Coroutine[Any, Any, Response]]


def _checked(handler: Callable[[Request], Coroutine[Any, Any, Any]]) -> Handler:
    """A handler whose refusals (RequestError, bad input) become 4xx JSON answers."""

    async def wrapped(request: Request) -> Response:
        try:
            result = await handler(request)
        except RequestError as exc:
            return JSONResponse({"error": str(exc)}, status_code=exc.status)
        except BadInputError as exc:
            return JSONResponse({"error": one_line(exc)}, status_code=422)
        return result if isinstance(result, Response) else JSONResponse(result)

    return wrapped


async def _json_object(request: Request) -> dict[str, Any]:
    body = await request.body()
    if len(body) > MAX_BODY_BYTES:
        raise RequestError(f"request body of {len(body)} bytes (at most {MAX_BODY_BYTES})", 413)
    try:
        data = json.loads(body)
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise RequestError(f"malformed JSON: {exc}", 400) from None
    if not isinstance(data, dict):
        raise RequestError(f"expected a JSON object, got {type(data).__name__}", 400)
    return data


def parse_cell(value: object) -> Cell:
    if (
        not isinstance(value, list)
        or len(value) != 2
        or not all(isinstance(v, int) and not isinstance(v, bool) for v in value)
    ):
        raise RequestError(f"cell must be [x, y] with two integers, got {json.dumps(value)}", 400)
    return (value[0], value[1])


def parse_speed(value: object) -> float | None:
    """``"max"`` (None: as fast as it computes) or a positive multiple of real time."""
    if value == "max":
        return None
    if isinstance(value, str):
        with suppress(ValueError):
            value = float(value)
    if (
        isinstance(value, (int, float))
        and not isinstance(value, bool)
        and math.isfinite(value)
        and value > 0
    ):
        return float(value)
    raise RequestError(f"speed must be a positive number or 'max', got {json.dumps(value)}", 400)


def _field(data: dict[str, Any], key: str) -> object:
    if key not in data:
        raise RequestError(f"missing {key!r} in the request (got {sorted(data)})", 400)
    return data[key]


def build_app(session: LabSession, hub: Hub) -> Starlette:
    report_lock = threading.Lock()  # one report build at a time

    async def page(request: Request) -> Response:
        return FileResponse(STATIC_DIR / "index.html")

    @_checked
    async def state(request: Request) -> dict[str, Any]:
        return session.state()

    @_checked
    async def target(request: Request) -> dict[str, Any]:
        cell = parse_cell(_field(await _json_object(request), "cell"))
        session.set_target(cell)
        return {"target": list(cell), "live": session.running}

    @_checked
    async def start(request: Request) -> dict[str, Any]:
        data = await _json_object(request)
        planner = _field(data, "planner")
        if not isinstance(planner, str):
            raise RequestError(f"planner must be a name, got {json.dumps(planner)}", 400)
        record = session.start(planner, parse_speed(data.get("speed", "max")))
        return {"run": record.to_dict()}

    @_checked
    async def speed(request: Request) -> dict[str, Any]:
        value = parse_speed(_field(await _json_object(request), "speed"))
        session.set_speed(value)
        return {"speed": "max" if value is None else value}

    @_checked
    async def run_file(request: Request) -> Response:
        run_dir = session.run_dir(_run_number(request))
        name = request.path_params["name"]
        if name not in RUN_FILES:
            raise RequestError(f"no file {name!r} here (files: {', '.join(RUN_FILES)})", 404)
        if not (run_dir / name).is_file():
            raise RequestError(f"run {_run_number(request)} has no {name}", 404)
        return FileResponse(run_dir / name, media_type=RUN_FILES[name])

    @_checked
    async def report(request: Request) -> Response:
        run_dir = session.run_dir(_run_number(request))

        def build() -> Path:
            with report_lock:
                pages = build_report(run_dir)
            return pages[0].html

        try:
            html = await run_in_threadpool(build)
        except BadInputError:
            raise
        except Exception as exc:  # a notebook that fails on this run: say so, keep serving
            message = f"the report failed: {type(exc).__name__}: {one_line(exc)}"
            return JSONResponse({"error": message}, status_code=500)
        return FileResponse(html, media_type="text/html")

    async def stream(websocket: WebSocket) -> None:
        await websocket.accept()
        queue = hub.subscribe()
        try:
            async with anyio.create_task_group() as tasks:
                tasks.start_soon(_send_batches, websocket, queue, tasks.cancel_scope)
                await _wait_for_close(websocket)
                tasks.cancel_scope.cancel()
        finally:
            hub.unsubscribe(queue)

    @asynccontextmanager
    async def lifespan(app: Starlette) -> AsyncIterator[None]:
        hub.bind(asyncio.get_running_loop())
        try:
            yield
        finally:
            await run_in_threadpool(session.shutdown)

    host = session.cfg.console.host
    allowed = [*LOOPBACK, host] if host in LOOPBACK else ["*"]  # no DNS rebinding on loopback
    return Starlette(
        routes=[
            Route("/", page),
            Route("/api/state", state),
            Route("/api/target", target, methods=["POST"]),
            Route("/api/start", start, methods=["POST"]),
            Route("/api/speed", speed, methods=["POST"]),
            Route("/runs/{number:int}/report", report),
            Route("/runs/{number:int}/{name}", run_file),
            WebSocketRoute("/ws", stream),
            Mount("/static", StaticFiles(directory=STATIC_DIR), name="static"),
        ],
        middleware=[Middleware(TrustedHostMiddleware, allowed_hosts=allowed)],
        lifespan=lifespan,
    )


def _run_number(request: Request) -> int:
    return int(request.path_params["number"])


async def _send_batches(
    websocket: WebSocket, queue: asyncio.Queue[dict[str, Any]], scope: anyio.CancelScope
) -> None:
    """Everything queued since the last send goes out as one JSON array."""
    try:
        while True:
            batch = [await queue.get()]
            while not queue.empty():
                batch.append(queue.get_nowait())
            await websocket.send_text(json.dumps(batch))
    except (WebSocketDisconnect, RuntimeError, OSError):
        scope.cancel()


async def _wait_for_close(websocket: WebSocket) -> None:
    """The page sends nothing; wait until it goes away."""
    while True:
        message = await websocket.receive()
        if message["type"] == "websocket.disconnect":
            return
