"""The app's own log: the result line goes through logging into the run's mazebot_lab.log,
the job is called mazebot_lab, and --help says what the app is and how to use it."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from subprocesses import ROOT, clean_env, python_m

from mazebot_lab.cli_flags import check_flags
from mazebot_lab.errors import BadInputError


def test_the_result_line_is_logged_into_the_run_directory(tmp_path: Path) -> None:
    run = tmp_path / "run"
    proc = python_m("mazebot_lab", "dry_run=true", f"hydra.run.dir={run}", "hydra.verbose=true")
    assert proc.returncode == 0, proc.stderr
    line = next(x for x in proc.stdout.splitlines() if x.startswith("lab3: planned"))
    logged = (run / "mazebot_lab.log").read_text()
    assert "[mazebot_lab.runner][INFO] - " + line in logged
    # hydra.verbose=true lets the debug messages through
    assert "[mazebot_lab.runner][DEBUG] - lab3: start [0, 0] facing N" in logged
    hydra_cfg = (run / ".hydra" / "hydra.yaml").read_text()
    assert "    name: mazebot_lab\n" in hydra_cfg


def test_help_names_the_groups_users_choose_and_gives_examples() -> None:
    proc = python_m("mazebot_lab", "--help")
    assert proc.returncode == 0, proc.stderr
    text = proc.stdout
    assert text.startswith("mazebot_lab: plan, drive and record")
    groups = sorted(
        p.name for p in (ROOT / "conf").iterdir() if p.is_dir() and p.name not in ("hydra",)
    )
    for group in groups:
        name = "+experiment" if group == "experiment" else group
        assert f"\n  {name} " in text, group
        for option in (ROOT / "conf" / group).glob("*.yaml"):
            assert option.stem in text, option
    assert "schema" not in text
    assert "Examples:" in text and "python -m mazebot_lab -m " in text


@pytest.mark.parametrize(
    ("flags", "needle"),
    [
        (("--shell-completion",), "--shell-completion needs one of install=SHELL"),
        (("-sc", "foo=bash"), "--shell-completion needs one of install=SHELL"),
        (("-m", "--cfg", "job"), "--cfg job shows the config of one job and cannot go with -m"),
        (("-m", "--info"), "-m/--multirun and --info cannot go together"),
        (("--run", "-m"), "--run and -m/--multirun cannot go together"),
        (("--resolve",), "--resolve resolves what --cfg or --help shows"),
        (("-p", "maze"), "--package maze picks the part of the config --cfg shows"),
        (("--experimental-rerun", "nothing.pickle"), "no such file 'nothing.pickle'"),
    ],
)
def test_hydra_flags_that_do_not_go_together_are_bad_input(
    flags: tuple[str, ...], needle: str
) -> None:
    with pytest.raises(BadInputError, match=re.escape(needle)):
        check_flags(flags)


def test_flags_that_go_together_pass() -> None:
    for flags in (
        ("--cfg", "job", "-p", "maze"),
        ("-sc", "install=bash"),
        ("-m", "seed=1,2"),
        ("--help", "--resolve"),
        ("--info", "defaults"),
        ("maze=lab1",),
    ):
        check_flags(flags)


def test_a_bad_flag_combination_exits_2_and_a_good_one_works() -> None:
    proc = python_m("mazebot_lab", "-m", "--cfg", "job")
    assert proc.returncode == 2
    assert proc.stderr.startswith("error: --cfg job shows the config of one job")
    assert "Traceback" not in proc.stderr
    proc = python_m("mazebot_lab", "--cfg", "job", "-p", "maze")
    assert proc.returncode == 0 and "name: lab3" in proc.stdout, proc.stderr


BASH_COMPLETE = """
eval "$({python} -m mazebot_lab.completion)"
COMP_WORDS=({words}); COMP_CWORD=$(( ${{#COMP_WORDS[@]}} - 1 )); COMP_LINE="${{COMP_WORDS[*]}}"
COMP_POINT=${{#COMP_LINE}}
_mazebot_lab_complete
echo "${{COMPREPLY[*]}}"
"""


@pytest.mark.skipif(shutil.which("bash") is None, reason="bash is not installed")
def test_tab_completion_works_for_both_forms_of_the_command(tmp_path: Path) -> None:
    env = {**clean_env(), "PATH": f"{Path(sys.executable).parent}:{os.environ['PATH']}"}
    for words, expected in (
        (f"{sys.executable} -m mazebot_lab maze=la", "maze=lab1 maze=lab2 maze=lab3"),
        ("mazebot-lab lighting=s", "lighting=standard lighting=sunlight"),
    ):
        if (
            words.startswith("mazebot-lab")
            and shutil.which("mazebot-lab", path=env["PATH"]) is None
        ):
            continue  # the script is only there once the package is installed
        script = BASH_COMPLETE.format(python=sys.executable, words=words)
        proc = subprocess.run(
            ["bash", "-c", script], capture_output=True, text=True, cwd=ROOT, env=env, timeout=60
        )
        assert expected in proc.stdout, (words, proc.stdout, proc.stderr)
