# Built-in planner: dijkstra.
defaults:
  - /schema/planner/base@_here_
  - _self_

name: dijkstra
sparse: false
