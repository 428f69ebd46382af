"""Forgets to return its path."""


def plan(adjacency, start, target):
    path = [start, target]
    path.reverse()
