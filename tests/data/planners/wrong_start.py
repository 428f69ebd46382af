"""Forgets the start: the plan begins at the target."""


def plan(adjacency, start, target):
    return [target]
