"""From a composed DictConfig to a validated, typed RunConfig (the only OmegaConf user here)."""

from __future__ import annotations

import dataclasses
import difflib
import enum
import io
import re
from collections.abc import Iterable
from typing import Any

import yaml
from hydra.errors import HydraException
from omegaconf import DictConfig, ListConfig, OmegaConf
from omegaconf._utils import OmegaConfDumper
from omegaconf.errors import OmegaConfBaseException

from mazebot_lab.config import schema
from mazebot_lab.config.ranges import check_ranges
from mazebot_lab.config.schema import RunConfig
from mazebot_lab.errors import ConfigError


def build_run_config(cfg: DictConfig) -> RunConfig:
    """Convert and validate; raises ConfigError (or OmegaConf's errors) naming the bad value."""
    check_known_keys(cfg)
    obj = OmegaConf.to_object(cfg)
    if not isinstance(obj, RunConfig):  # composed without the run schema
        raise ConfigError(f"config is a {type(obj).__name__}, expected RunConfig")
    check_ranges(obj)
    return obj


def check_known_keys(cfg: DictConfig, prefix: str = "") -> None:
    """Refuse keys the schema does not have. ``+key=value`` adds one to a structured config
    without complaint, so ``+lightning=sunlight`` would otherwise run in standard lighting."""
    schema_type = OmegaConf.get_type(cfg)
    fields = None
    if isinstance(schema_type, type) and dataclasses.is_dataclass(schema_type):
        fields = [f.name for f in dataclasses.fields(schema_type)]
    for key in cfg:
        name = f"{prefix}{key!s}"
        if fields is not None and key not in fields:
            raise ConfigError(
                f"unknown key {name!r}: {getattr(schema_type, '__name__', '')} has no such "
                f"field{suggest(str(key), fields)}"
            )
        node = cfg._get_node(key)
        if node is None or node._is_none() or node._is_missing() or node._is_interpolation():
            continue
        if isinstance(node, DictConfig):
            check_known_keys(node, f"{name}.")
        elif isinstance(node, ListConfig):
            for i, item in enumerate(node):
                if isinstance(item, DictConfig):
                    check_known_keys(item, f"{name}[{i}].")


class _YamlDumper(yaml.CDumper):
    """libyaml's emitter with OmegaConf's rule for strings (quoted when they would read back
    as a bool or a number), so the text is ``OmegaConf.to_yaml``'s."""


def _represent_str(dumper: _YamlDumper, data: str) -> yaml.Node:
    # OmegaConf's rule takes any representer; its stub names the pure-Python Dumper
    node: yaml.Node = OmegaConfDumper.str_representer(dumper, data)  # type: ignore[arg-type]
    return node


_YamlDumper.add_representer(str, _represent_str)


def _plain(value: Any) -> Any:
    """A config as OmegaConf lays it out: dataclasses as dicts in field order, Enums by
    name, tuples as lists."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: _plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, enum.Enum):
        return value.name
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    return value


def yaml_text(container: Any) -> str:
    """Plain data (dicts, lists, scalars) as ``OmegaConf.to_yaml`` writes it, through
    libyaml's emitter (a sixth of the pure-Python emitter's time)."""
    text: str = yaml.dump(
        container, Dumper=_YamlDumper, default_flow_style=False, allow_unicode=True,
        sort_keys=False,
    )  # fmt: skip
    return text


# Each top-level key's YAML by its value (its repr: exact for the plain data _plain makes),
# the last few values a key had: a process's later runs (a sweep's jobs, on any launcher)
# mostly differ in a value or two, and the rest of their config is written once.
_KEY_TEXTS: dict[str, dict[str, str]] = {}
_KEY_TEXTS_KEPT = 8  # values kept per key


def to_yaml(cfg: RunConfig) -> str:
    """The whole config as YAML (for the log's metadata): ``OmegaConf.to_yaml`` of the
    structured config, written directly (a run pays a few ms for it, not a few tenths of a
    second of building OmegaConf nodes), each top-level key's text written once per value
    in a process (a block mapping's text is its keys' texts one after another)."""
    plain = _plain(cfg)
    if not isinstance(plain, dict) or not plain:
        return yaml_text(plain)
    parts = []
    for key, value in plain.items():
        texts = _KEY_TEXTS.setdefault(key, {})
        seen = repr(value)
        text = texts.get(seen)
        if text is None:
            text = yaml_text({key: value})
            if len(texts) >= _KEY_TEXTS_KEPT:
                del texts[next(iter(texts))]  # the oldest
            texts[seen] = text
        parts.append(text)
    return "".join(parts)


# Decides how PyYAML's own emitter would quote a string (it reads only its argument).
_ANALYSER = yaml.emitter.Emitter(io.StringIO(), allow_unicode=True)


def _folds_differently(value: Any) -> bool:
    """Whether ``value`` holds a string that PyYAML's emitter would write double-quoted
    across lines: libyaml folds such a string at other points (the same string read back,
    other text). Only a long string or one with a line break can be folded."""
    if isinstance(value, str):
        if len(value) < 30 and "\n" not in value:
            return False
        analysis = _ANALYSER.analyze_scalar(value)
        return not analysis.allow_single_quoted and (analysis.multiline or len(value) > 40)
    if isinstance(value, dict):
        return any(_folds_differently(v) or _folds_differently(k) for k, v in value.items())
    if isinstance(value, list):
        return any(_folds_differently(v) for v in value)
    return False


def omegaconf_yaml(cfg: Any) -> str:
    """``OmegaConf.to_yaml(cfg)`` (interpolations kept, Enums by name): the same text, in
    about a third of the time through libyaml, or through OmegaConf itself when ``cfg``
    holds a string libyaml would fold differently (Hydra's help texts)."""
    container = OmegaConf.to_container(cfg, resolve=False, enum_to_str=True)
    if _folds_differently(container):
        return OmegaConf.to_yaml(cfg)
    return yaml_text(container)


def suggest(value: str, candidates: Iterable[str]) -> str:
    close = difflib.get_close_matches(value, list(candidates), n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def config_errors() -> tuple[type[BaseException], ...]:
    """Exceptions that mean the config or the overrides are bad (exit status 2)."""
    return (HydraException, OmegaConfBaseException, yaml.YAMLError)


_NOISE = ("reference_type=", "object_type=", "Set the environment variable HYDRA_FULL_ERROR")
_KEY_NOT_IN = re.compile(r"Key '(?P<key>[^']+)' not in '(?P<schema>\w+)'")
_NOT_A_CHOICE = re.compile(
    r"Invalid value '(?P<value>[^']*)', expected one of \[(?P<choices>[^]]*)\]"
)


def one_line(exc: BaseException) -> str:
    """A multi-line library message as one line, with a 'did you mean' for unknown keys."""
    parts = [str(exc)]
    cause = exc.__cause__
    if cause is not None and str(cause) not in parts[0]:
        parts.append(str(cause))
    # A worker process's traceback (joblib sends it as the cause) is not the message.
    parts = [
        part.split("Traceback (most recent call last)")[0].strip().strip('"') for part in parts
    ]
    lines = [
        line.strip()
        for part in parts
        for line in part.splitlines()
        if line.strip() and not line.strip().startswith(_NOISE)
    ]
    text = "; ".join(lines)
    match = _KEY_NOT_IN.search(text)
    if match:
        fields = _schema_fields(match["schema"])
        text += suggest(match["key"], fields)
    choice = _NOT_A_CHOICE.search(text)
    if choice:
        text += suggest(choice["value"], choice["choices"].split(", "))
    return text


def _schema_fields(class_name: str) -> list[str]:
    cls = getattr(schema, class_name, None)
    if cls is None or not dataclasses.is_dataclass(cls):
        return []
    return [f.name for f in dataclasses.fields(cls)]
