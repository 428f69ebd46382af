"""The config files read through libyaml.

Hydra reads every config file of a composition with ``OmegaConf.load``, whose YAML loader
(``omegaconf._utils.get_yaml_loader``: PyYAML's SafeLoader with OmegaConf's float and
timestamp rules, its duplicate-key check and its ``pathlib`` tags) parses in pure Python and
is built anew on every call: about a fifth of a composition's half second. ``install``
has OmegaConf use one class, built once, that parses through libyaml (PyYAML's
``CParser``) and resolves, constructs and checks with OmegaConf's own loader: the same
rules, the same objects. PyYAML without libyaml, or an OmegaConf whose loader is not the
one this was written against, keeps OmegaConf's own. ``tests/test_yaml_load.py`` holds
every shipped config file, and malformed ones, to OmegaConf's loader.
"""

from __future__ import annotations

import functools
from typing import Any

import omegaconf._utils as omegaconf_utils
import omegaconf.basecontainer as omegaconf_basecontainer
import yaml

__all__ = ["install", "libyaml_loader"]

_OMEGACONFS = omegaconf_utils.get_yaml_loader


@functools.cache
def libyaml_loader() -> Any:
    """OmegaConf's loader class parsing through libyaml, or None without libyaml."""
    try:
        from yaml.cyaml import CParser  # type: ignore[attr-defined]
    except ImportError:
        return None
    base = _OMEGACONFS()
    if not issubclass(base, yaml.SafeLoader):
        return None

    class OmegaConfLibyamlLoader(CParser, base):  # type: ignore[misc, valid-type]
        """libyaml's parser and composer, then OmegaConf's loader for the rest."""

        def __init__(self, stream: Any) -> None:
            CParser.__init__(self, stream)
            yaml.constructor.SafeConstructor.__init__(self)
            yaml.resolver.Resolver.__init__(self)

    return OmegaConfLibyamlLoader


def install() -> bool:
    """Have OmegaConf (``OmegaConf.load``, ``OmegaConf.create`` of a string, a container's
    YAML values) load through ``libyaml_loader``; False (OmegaConf's own left) without it."""
    loader = libyaml_loader()
    if loader is None:
        return False
    omegaconf_utils.get_yaml_loader = libyaml_loader
    omegaconf_basecontainer.get_yaml_loader = libyaml_loader  # type: ignore[attr-defined]  # by name
    return True
