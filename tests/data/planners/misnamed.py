"""The routine is there, under another name."""


def plan_path(adjacency, start, target):
    return [start]
