"""The config files read through libyaml load as OmegaConf's own loader loads them."""

from __future__ import annotations

import io
import math
from pathlib import Path
from typing import Any

import pytest
import yaml
from omegaconf import OmegaConf

from mazebot_lab.config import yaml_load

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = sorted((ROOT / "conf").rglob("*.yaml"))

pytestmark = pytest.mark.skipif(
    yaml_load.libyaml_loader() is None, reason="PyYAML here is built without libyaml"
)


def _load(text: str, loader: Any) -> Any:
    return yaml.load(io.StringIO(text), Loader=loader)


def _typed(value: Any) -> Any:
    """The value with each scalar's type beside it (1 and 1.0 and True are not the same)."""
    if isinstance(value, dict):
        return {_typed(k): _typed(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_typed(v) for v in value]
    if isinstance(value, float) and math.isnan(value):
        return ("nan", float)
    return (value, type(value))


@pytest.mark.parametrize("path", CONFIGS, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_shipped_config_loads_as_omegaconfs_loader_loads_it(path: Path) -> None:
    text = path.read_text(encoding="utf-8")
    want = _load(text, yaml_load._OMEGACONFS())
    assert _typed(_load(text, yaml_load.libyaml_loader())) == _typed(want)


SCALARS = """\
a: 1.5e3
b: 1e3
c: .5
d: 2026-01-01
e: 1_000
f: .inf
g: -.inf
h: .nan
i: yes
j: 0x1F
k: 010
l: ~
m: ${x.y}
n: "quoted: text"
o: 12:30:00
p: !!python/object/apply:pathlib.Path [a, b]
q: [1, 2.0, three, null]
r: {s: 1}
"""


def test_omegaconfs_own_rules_hold_through_libyaml() -> None:
    """OmegaConf's float rule (1e3 a float), no timestamps (a date stays a string), its
    pathlib tag and YAML 1.1's other implicit types, as OmegaConf's loader has them."""
    got = _load(SCALARS, yaml_load.libyaml_loader())
    assert _typed(got) == _typed(_load(SCALARS, yaml_load._OMEGACONFS()))
    assert got["b"] == 1000.0 and isinstance(got["b"], float) and got["d"] == "2026-01-01"
    assert got["p"] == Path("a", "b")


@pytest.mark.parametrize(
    "text",
    [
        "a: 1\na: 2\n",  # OmegaConf refuses a duplicate key
        "a: [1, 2\nb: 3\n",
        "a:\n  b: 1\n c: 2\n",
        "a: 'open\n",
        "- 1\nb: 2\n",
        "a: *nowhere\n",
        "a: !!python/object:os.system x\n",
    ],
)
def test_a_malformed_file_is_refused_with_omegaconfs_error(text: str) -> None:
    """The same error class, with the same context, and the problem at the same place of
    the same file (the problem in libyaml's words: "did not find expected key" where
    PyYAML's parser says "expected <block end>, but found ...")."""
    errors = []
    for loader in (yaml_load._OMEGACONFS(), yaml_load.libyaml_loader()):
        stream = io.StringIO(text)
        stream.name = "conf/custom.yaml"
        with pytest.raises(yaml.YAMLError) as refused:
            yaml.load(stream, Loader=loader)
        errors.append(refused.value)
    want, got = errors
    assert type(got) is type(want)
    assert isinstance(got, yaml.MarkedYAMLError) and isinstance(want, yaml.MarkedYAMLError)
    assert got.context == want.context and got.problem
    for mark, want_mark in ((got.context_mark, want.context_mark),
                            (got.problem_mark, want.problem_mark)):  # fmt: skip
        assert (mark is None) == (want_mark is None)
        if mark is not None and want_mark is not None:
            assert (mark.name, mark.line, mark.column) == (
                want_mark.name, want_mark.line, want_mark.column
            )  # fmt: skip


def test_installed_omegaconf_loads_through_libyaml() -> None:
    assert yaml_load.install()
    from omegaconf import _utils, basecontainer

    assert _utils.get_yaml_loader() is yaml_load.libyaml_loader()
    assert basecontainer.get_yaml_loader() is yaml_load.libyaml_loader()
    assert OmegaConf.create("a: 1e3\nb: [x]\n") == {"a": 1000.0, "b": ["x"]}
    cfg = OmegaConf.create({"a": 1})
    cfg.merge_with_dotlist(["b=1e3"])
    assert cfg.b == 1000.0
