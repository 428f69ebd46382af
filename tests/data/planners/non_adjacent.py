"""Jumps straight from the start to the target."""


def plan(adjacency, start, target):
    return [start, target]
