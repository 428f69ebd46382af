"""A planner for planner=process in Python: breadth-first search over the request's
neighbour lists. Run it as planner.command='python3 protocol_bfs.py'."""

import json
import sys
from collections import deque

request = json.load(sys.stdin)
start, target = request["start"], request["target"]
previous = {start: None}
queue = deque([start])
while queue:
    v = queue.popleft()
    if v == target:
        break
    for n in request["neighbours"][v]:
        if n not in previous:
            previous[n] = v
            queue.append(n)
path = [target]
while previous[path[-1]] is not None:
    path.append(previous[path[-1]])
json.dump({"path": path[::-1]}, sys.stdout)
