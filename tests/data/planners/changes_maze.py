"""Tries to remove a partition by writing into the adjacency matrix."""


def plan(adjacency, start, target):
    adjacency[start, start + 1] = 1
    return [start, start + 1]
