"""The run config as the command line composes it (the YAML under conf/ gives its values:
the schema's MISSING fields have none of their own)."""

from __future__ import annotations

from mazebot_lab.config.compose import compose_run

__all__ = ["compose_run"]
