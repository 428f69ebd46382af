"""Imports a package that is not installed."""

import mazebot_no_such_package  # noqa: F401


def plan(adjacency, start, target):
    return [start]
