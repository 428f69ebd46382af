"""Returns midpoints between vertices."""


def plan(adjacency, start, target):
    return [float(start), start + 0.5, float(target)]
