"""Returns its path as a numpy array of vertex indices (int64), which is a valid plan."""

import numpy as np
from scipy.sparse import csgraph


def plan(adjacency, start, target):
    _, previous = csgraph.breadth_first_order(adjacency, start, return_predecessors=True)
    path = [target]
    while path[-1] != start:
        path.append(previous[path[-1]])
    return np.array(path[::-1], dtype=np.int64)
