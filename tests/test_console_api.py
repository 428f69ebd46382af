"""The lab console's server, through its HTTP and WebSocket API (Starlette's TestClient):
every request checked, every run an ordinary run, the stream at the control rate."""

from __future__ import annotations

import dataclasses
import functools
import itertools
import json
import socket
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from starlette.testclient import TestClient

from mazebot_lab.config.schema import RunConfig
from mazebot_lab.console.__main__ import compose_config, main
from mazebot_lab.console.hub import Hub
from mazebot_lab.console.server import build_app
from mazebot_lab.console.session import LabSession
from mazebot_lab.logs.loader import load_log

ROOT = Path(__file__).resolve().parents[1]
LOCAL = "http://127.0.0.1"

# 2 x 2: cell (1, 1) is closed off on all four sides; the other three are connected.
WALLED_IN = """\
o---o---o
|   |   |
o   o---o
| S     |
o---o---o
"""


@functools.cache
def lab1() -> RunConfig:
    return compose_config(["maze=lab1"])


def make_client(tmp_path: Path, *overrides: str) -> TestClient:
    """A console on lab1 (composed once: a session never changes its config) or on overrides."""
    base = compose_config(["maze=lab1", *overrides]) if overrides else lab1()
    cfg = dataclasses.replace(
        base, console=dataclasses.replace(base.console, runs_dir=str(tmp_path))
    )
    hub = Hub()
    return TestClient(build_app(LabSession(cfg, ROOT, hub), hub), base_url=LOCAL)


@pytest.fixture
def client(tmp_path: Path) -> Iterator[TestClient]:
    with make_client(tmp_path) as c:
        yield c


@pytest.fixture(scope="module")
def idle(tmp_path_factory: pytest.TempPathFactory) -> Iterator[TestClient]:
    """A console shared by the tests whose requests it refuses (they change nothing)."""
    with make_client(tmp_path_factory.mktemp("idle")) as c:
        yield c


def wait_until_idle(client: TestClient, timeout_s: float = 30) -> dict[str, Any]:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        state: dict[str, Any] = client.get("/api/state").json()
        if not state["running"]:
            return state
        time.sleep(0.05)
    raise AssertionError("the run did not end")


def test_the_page_and_its_state(idle: TestClient) -> None:
    page = idle.get("/")
    assert page.status_code == 200 and 'id="start"' in page.text and 'id="speed"' in page.text
    assert idle.get("/static/console.js").status_code == 200
    state = idle.get("/api/state").json()
    assert (state["maze"]["width"], state["maze"]["height"]) == (4, 4)
    assert len(state["maze"]["h_walls"]) == 5 and len(state["maze"]["v_walls"]) == 4
    assert state["task"] == {"start": [0, 0], "heading": "N", "target": [3, 3]}
    assert [p["name"] for p in state["planners"]] == ["bfs", "dijkstra", "astar"]
    assert state["sensors"]["td_left_bins_us"][0] == [0, 38]  # Table 4's first row bin
    assert state["running"] is False


@pytest.mark.parametrize(
    "body,status,message",
    [
        ('{"cell": [4, 0]}', 422, "outside the 4x4 maze"),
        ('{"cell": [-1, 2]}', 422, "outside the 4x4 maze"),
        ('{"cell": [1, "a"]}', 400, "two integers"),
        ('{"cell": [true, 1]}', 400, "two integers"),
        ('{"cel": [1, 1]}', 400, "missing 'cell'"),
        ("[1, 1]", 400, "expected a JSON object"),
        ('{"cell": [1, 1]', 400, "malformed JSON"),
        (b"\xff\xfe", 400, "malformed JSON"),
    ],
)
def test_a_bad_target_is_refused_with_its_reason(
    idle: TestClient, body: str | bytes, status: int, message: str
) -> None:
    response = idle.post("/api/target", content=body)
    assert response.status_code == status
    assert message in response.json()["error"]
    assert idle.get("/api/state").json()["task"]["target"] == [3, 3]  # unchanged


def test_an_unreachable_target_is_refused(tmp_path: Path) -> None:
    maze = tmp_path / "walled_in.txt"
    maze.write_text(WALLED_IN)
    with make_client(tmp_path, "maze=file", f"maze.path={maze}", "task.target=[1,0]") as c:
        response = c.post("/api/target", json={"cell": [1, 1]})
        assert response.status_code == 422
        assert response.json()["error"] == (
            "cell [1, 1] cannot be reached from the start [0, 0]: partitions close it off"
        )
        assert c.post("/api/target", json={"cell": [0, 1]}).status_code == 200


@pytest.mark.parametrize(
    "body,status,message",
    [
        ({"planner": "dfs"}, 422, "planner 'dfs' is not offered here (offered: bfs, dijkstra"),
        ({"planner": 3}, 400, "planner must be a name"),
        ({"speed": "max"}, 400, "missing 'planner'"),
        ({"planner": "bfs", "speed": 0}, 400, "speed must be a positive number or 'max'"),
        ({"planner": "bfs", "speed": "fast"}, 400, "speed must be a positive number"),
    ],
)
def test_a_bad_start_is_refused(
    idle: TestClient, body: dict[str, Any], status: int, message: str
) -> None:
    response = idle.post("/api/start", json=body)
    assert response.status_code == status
    assert message in response.json()["error"]
    assert idle.get("/api/state").json()["runs"] == []


def test_a_run_is_an_ordinary_run_and_a_second_start_waits(
    client: TestClient, tmp_path: Path
) -> None:
    assert client.post("/api/target", json={"cell": [1, 0]}).json() == {
        "target": [1, 0],
        "live": False,
    }
    started = client.post("/api/start", json={"planner": "astar", "speed": "max"})
    assert started.status_code == 200
    second = client.post("/api/start", json={"planner": "bfs", "speed": "max"})
    assert second.status_code == 409 and "still going" in second.json()["error"]
    state = wait_until_idle(client)
    (run,) = state["runs"]
    run_dir = Path(run["run_dir"])
    assert run_dir.parent.parent == tmp_path
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["outcome"] == run["outcome"] == "reached_target"
    assert summary["planner"] == "astar"
    assert summary["target"] == summary["final_cell"] == [1, 0]
    assert (run_dir / "run.mcap").stat().st_size > 0
    assert client.get("/runs/1/trajectory.png").headers["content-type"] == "image/png"
    assert client.get("/runs/1/summary.json").json()["outcome"] == "reached_target"
    assert client.get("/runs/2/summary.json").status_code == 404
    assert client.get("/runs/1/run.mcap").status_code == 404  # only the page's files
    report = client.get("/runs/1/report")
    assert report.status_code == 200 and "text/html" in report.headers["content-type"]
    assert (run_dir / "report" / "run_report.html").is_file()


def test_the_stream_carries_every_control_tick(client: TestClient) -> None:
    client.post("/api/target", json={"cell": [1, 0]})
    messages: list[dict[str, Any]] = []
    with client.websocket_connect("ws://127.0.0.1/ws") as ws:
        client.post("/api/start", json={"planner": "bfs", "speed": "max"})
        while not messages or messages[-1]["type"] != "done":
            messages.extend(ws.receive_json())
    ticks = [m for m in messages if m["type"] == "tick"]
    assert messages[0]["type"] == "target" and messages[1]["type"] == "start"
    summary = client.get("/runs/1/summary.json").json()
    assert len(ticks) == summary["frames"]
    steps_s = {round(b["t_s"] - a["t_s"], 3) for a, b in itertools.pairwise(ticks)}
    assert steps_s == {0.05}  # 20 Hz, no tick left out
    assert ticks[0]["plan"] == summary["planned_cells"]
    assert ticks[-1]["cell"] == [1, 0]
    assert set(ticks[0]) >= {"pose", "td_us", "mag_uT", "operation", "decision", "events"}
    events = [e["type"] for t in ticks for e in t["events"]]
    assert events[0] == "plan" and "border_detected" in events and "plan_request" in events


def test_a_target_changed_mid_run_is_replanned_and_logged(client: TestClient) -> None:
    with client.websocket_connect("ws://127.0.0.1/ws") as ws:
        client.post("/api/start", json={"planner": "bfs", "speed": 4})
        cell = [0, 0]
        while cell == [0, 0]:  # on its way to [3, 3]
            ticks = [m for m in ws.receive_json() if m["type"] == "tick"]
            cell = ticks[-1]["cell"] if ticks else cell
        live = client.post("/api/target", json={"cell": [1, 0]}).json()
        assert live == {"target": [1, 0], "live": True}
        client.post("/api/speed", json={"speed": "max"})
    state = wait_until_idle(client)
    run_dir = Path(state["runs"][0]["run_dir"])
    summary = json.loads((run_dir / "summary.json").read_text())
    assert (summary["outcome"], summary["final_cell"]) == ("reached_target", [1, 0])
    assert summary["replans"] >= 1
    events = load_log(run_dir / "run.mcap")["/events"]
    changed = events[events["type"] == "target_changed"]
    assert list(changed["detail"]) == ["[1, 0]"]


def test_files_outside_the_static_folder_and_foreign_hosts_are_refused(
    idle: TestClient,
) -> None:
    for path in ("/static/../session.py", "/static/%2e%2e/session.py", "/static/..%2fserver.py"):
        assert idle.get(path).status_code == 404, path
    assert idle.get("/api/state", headers={"host": "attacker.example"}).status_code == 400


@pytest.mark.parametrize(
    "overrides,message",
    [
        (["maze=lab9"], "lab9"),
        (["console.port=70000"], "console.port=70000 is not a port"),
        (["console.planners=[dfs]"], "console.planners: 'dfs' is not a built-in planner"),
        (["-m"], "unknown option '-m'"),
        (["planner=student"], "planner.entry"),
        (["backend=replay"], "backend=replay replays a recorded log"),
    ],
)
def test_bad_overrides_exit_2_with_one_error_line(
    overrides: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(overrides) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and message in err and err.count("\n") == 1


def test_a_port_in_use_exits_2(capsys: pytest.CaptureFixture[str]) -> None:
    with socket.create_server(("127.0.0.1", 0)) as taken:
        port = taken.getsockname()[1]
        assert main(["maze=lab1", f"console.port={port}"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: cannot listen on 127.0.0.1:{port}: ") and err.count("\n") == 1


@pytest.fixture(scope="module")
def fuzzed(tmp_path_factory: pytest.TempPathFactory) -> Iterator[TestClient]:
    with make_client(tmp_path_factory.mktemp("fuzzed")) as c:
        yield c


JSON_VALUES = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=8),
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=6), inner),
    max_leaves=8,
)


@settings(max_examples=40, deadline=None)
@given(
    path=st.sampled_from(["/api/target", "/api/speed"]),
    body=st.binary(max_size=64)
    | JSON_VALUES.map(lambda v: json.dumps(v).encode())
    | JSON_VALUES.map(lambda v: json.dumps({"cell": v, "speed": v}).encode()),
)
def test_any_body_is_answered_with_ok_or_a_4xx(fuzzed: TestClient, path: str, body: bytes) -> None:
    response = fuzzed.post(path, content=body)
    assert response.status_code == 200 or (
        400 <= response.status_code < 500 and response.json()["error"]
    )
