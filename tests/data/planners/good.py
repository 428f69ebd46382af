"""A student's breadth-first planner, written the way the course teaches it."""

from collections import deque

import numpy as np


def plan(adjacency, start, target):
    matrix = adjacency.toarray() if hasattr(adjacency, "toarray") else np.asarray(adjacency)
    previous = {start: None}
    queue = deque([start])
    while queue:
        u = queue.popleft()
        if u == target:
            break
        for v in np.flatnonzero(matrix[u]):
            if int(v) not in previous:
                previous[int(v)] = u
                queue.append(int(v))
    path = [target]
    while previous[path[-1]] is not None:
        path.append(previous[path[-1]])
    return path[::-1]
