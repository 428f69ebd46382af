"""Takes the adjacency only."""


def plan(adjacency):
    return [0]
