"""Returns a description instead of a vertex sequence."""


def plan(adjacency, start, target):
    return f"from {start} go east to {target}"
