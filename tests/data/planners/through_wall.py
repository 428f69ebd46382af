"""Walks east along the row, vertex by vertex, ignoring the partitions."""


def plan(adjacency, start, target):
    return list(range(start, target + 1))
