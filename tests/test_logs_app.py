"""The app's own log: the result line goes through logging into the run's mazebot_lab.log,
the job is called mazebot_lab, and --help says what the app is and how to use it."""

from __future__ import annotations

from pathlib import Path

from subprocesses import ROOT, python_m


def test_the_result_line_is_logged_into_the_run_directory(tmp_path: Path) -> None:
    run = tmp_path / "run"
    proc = python_m("mazebot_lab", "dry_run=true", f"hydra.run.dir={run}")
    assert proc.returncode == 0, proc.stderr
    line = next(x for x in proc.stdout.splitlines() if x.startswith("lab3: planned"))
    logged = (run / "mazebot_lab.log").read_text()
    assert "[mazebot_lab.runner][INFO] - " + line in logged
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
