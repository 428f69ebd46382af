"""The lab console in a real browser: Debian's headless Chromium driven by Selenium against
``python -m mazebot_lab.console`` as a user starts it.

``python tests/test_console_browser.py OUT.png`` takes the README's screenshot the same way.
"""

from __future__ import annotations

import json
import os
import select
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = Path("/usr/bin/chromium")
CHROMEDRIVER = Path("/usr/bin/chromedriver")
CHROMIUM_FLAGS = (
    "--headless=new",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--window-size=1400,900",
)
RUN_TIMEOUT_S = 30

pytestmark = pytest.mark.skipif(
    not (CHROMIUM.is_file() and CHROMEDRIVER.is_file()),
    reason=f"needs Debian's chromium and chromium-driver ({CHROMIUM}, {CHROMEDRIVER}); "
    ".ci/run installs them",
)


class Console:
    """``python -m mazebot_lab.console OVERRIDES`` in a subprocess, at the address it prints."""

    def __init__(self, runs_dir: Path, *overrides: str) -> None:
        env = {
            k: v for k, v in os.environ.items() if k not in ("HYDRA_FULL_ERROR", "MAZEBOT_DEBUG")
        }
        self.runs_dir = runs_dir
        self.process = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "mazebot_lab.console",
                "console.port=0",
                f"console.runs_dir={runs_dir}",
                *overrides,
            ],
            cwd=ROOT,
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        self.url = self._address()

    def _address(self, timeout_s: float = 30) -> str:
        assert self.process.stdout is not None
        ready, _, _ = select.select([self.process.stdout], [], [], timeout_s)
        line = self.process.stdout.readline().strip() if ready else ""
        if not (line.startswith("http://127.0.0.1:") and line.endswith("/")):
            self.close()
            raise AssertionError(f"no address printed: {line!r}")
        return line

    def close(self) -> None:
        self.process.terminate()
        self.process.wait(10)


def chromium(user_data_dir: Path) -> Any:
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = str(CHROMIUM)
    for flag in (*CHROMIUM_FLAGS, f"--user-data-dir={user_data_dir}"):
        options.add_argument(flag)
    # The driver's path is given, so Selenium Manager (which could download one) is not run.
    return webdriver.Chrome(options=options, service=Service(executable_path=str(CHROMEDRIVER)))


@pytest.fixture(scope="module")
def console(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Console]:
    server = Console(tmp_path_factory.mktemp("runs"), "maze=lab1")
    yield server
    server.close()


@pytest.fixture(scope="module")
def browser(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Any]:
    pytest.importorskip("selenium")
    driver = chromium(tmp_path_factory.mktemp("chromium-profile"))
    yield driver
    driver.quit()


def wait_for(browser: Any, condition: Any, timeout_s: float = RUN_TIMEOUT_S) -> Any:
    from selenium.webdriver.support.ui import WebDriverWait

    return WebDriverWait(browser, timeout_s, poll_frequency=0.05).until(condition)


def text_of(browser: Any, element_id: str) -> str:
    return str(browser.find_element("id", element_id).text)


def robot_cell(browser: Any) -> str:
    return str(browser.find_element("id", "robot").get_attribute("data-cell"))


def click_cell(browser: Any, cell: str) -> None:
    browser.find_element("css selector", f'rect[data-cell="{cell}"]').click()


def open_page(browser: Any, console: Console) -> None:
    browser.get(console.url)
    wait_for(browser, lambda b: len(b.find_elements("css selector", "rect[data-cell]")) == 16)


def choose_speed(browser: Any, value: str) -> None:
    from selenium.webdriver.support.ui import Select

    Select(browser.find_element("id", "speed")).select_by_value(value)


def wait_for_outcome(browser: Any) -> str:
    wait_for(browser, lambda b: text_of(b, "status") not in ("idle", "running"))
    return text_of(browser, "status")


def last_summary(console: Console) -> dict[str, Any]:
    newest = max(console.runs_dir.glob("*/*/summary.json"), key=lambda p: p.stat().st_mtime)
    summary: dict[str, Any] = json.loads(newest.read_text())
    summary["run_dir"] = newest.parent
    return summary


def test_click_a_target_start_and_reach_it(browser: Any, console: Console) -> None:
    open_page(browser, console)
    assert text_of(browser, "status") == "idle" and robot_cell(browser) == "0,0"
    click_cell(browser, "1,0")
    wait_for(browser, lambda b: "target [1,0]" in text_of(b, "message"))
    target = browser.find_element("css selector", 'rect[data-cell="1,0"]')
    assert "target" in str(target.get_attribute("class"))
    choose_speed(browser, "max")
    browser.find_element("id", "start").click()
    assert wait_for_outcome(browser) == "reached_target"
    robot = browser.find_element("id", "robot")
    assert robot.get_attribute("data-cell") == "1,0"
    x_m, y_m = (float(robot.get_attribute(a)) for a in ("data-x-m", "data-y-m"))
    assert abs(x_m - 1.5 * 0.184) < 0.05 and abs(y_m - 0.5 * 0.184) < 0.05
    events = [
        e.get_attribute("data-type") for e in browser.find_elements("css selector", "#events li")
    ]
    assert "border_detected" in events and "plan_request" in events
    summary = last_summary(console)
    assert (summary["outcome"], summary["final_cell"]) == ("reached_target", [1, 0])
    assert (summary["run_dir"] / "run.mcap").is_file()
    assert (summary["run_dir"] / "trajectory.png").is_file()
    report = browser.find_element("css selector", "#runs li a")
    assert report.text == "report" and report.get_attribute("href").endswith("/runs/1/report")
    # the last tick's readings, and the Table 4 cell the side readings fall in
    side_left_us = int(text_of(browser, "td-sl").removesuffix(" us"))
    assert 0 <= side_left_us <= 2000
    assert len(browser.find_elements("css selector", "#table4 td.active")) == 1
    # everything the page loaded came from the console itself
    loaded = browser.execute_script(
        "return performance.getEntriesByType('resource').map((e) => e.name)"
    )
    assert loaded and all(url.startswith(console.url) for url in loaded), loaded


def test_a_target_changed_during_the_run_is_where_the_robot_ends(
    browser: Any, console: Console
) -> None:
    open_page(browser, console)
    click_cell(browser, "3,3")
    choose_speed(browser, "1")  # real time, so the run is still going when the user clicks
    browser.find_element("id", "start").click()
    wait_for(browser, lambda b: text_of(b, "status") == "running")
    wait_for(browser, lambda b: robot_cell(b) == "0,1")  # on its way north to [3, 3]
    click_cell(browser, "1,0")
    wait_for(browser, lambda b: "new target [1,0]" in text_of(b, "message"))
    choose_speed(browser, "max")
    assert wait_for_outcome(browser) == "reached_target"
    assert robot_cell(browser) == "1,0"
    events = [
        e.get_attribute("data-type") for e in browser.find_elements("css selector", "#events li")
    ]
    assert "target_changed" in events and "replan" in events
    summary = last_summary(console)
    assert (summary["outcome"], summary["final_cell"]) == ("reached_target", [1, 0])
    assert summary["replans"] >= 1


def test_a_refused_request_shows_its_message(browser: Any, console: Console) -> None:
    open_page(browser, console)
    choose_speed(browser, "1")
    browser.find_element("id", "start").click()
    wait_for(browser, lambda b: text_of(b, "status") == "running")
    browser.find_element("id", "start").click()  # a second start while the run is going
    wait_for(browser, lambda b: "is still going: wait for it to end" in text_of(b, "message"))
    answer = browser.execute_async_script(
        """const done = arguments[arguments.length - 1];
        fetch("/api/target", {method: "POST", body: "{not json"})
          .then(async (r) => done([r.status, (await r.json()).error]));"""
    )
    assert answer[0] == 400 and answer[1].startswith("malformed JSON")
    choose_speed(browser, "max")
    assert wait_for_outcome(browser) == "reached_target"


def screenshot(out: Path) -> None:
    """The console on lab3 in the middle of a run, as the README shows it."""
    with tempfile.TemporaryDirectory() as tmp:
        server = Console(Path(tmp) / "runs", "maze=lab3")
        driver = chromium(Path(tmp) / "profile")
        try:
            driver.get(server.url)
            wait_for(driver, lambda b: b.find_elements("css selector", "rect[data-cell]"))
            choose_speed(driver, "5")
            driver.find_element("id", "start").click()
            time.sleep(3)  # about 15 s of the 27 s run
            driver.save_screenshot(str(out))
        finally:
            driver.quit()
            server.close()


if __name__ == "__main__":
    screenshot(Path(sys.argv[1]))
