# Built-in planner: bfs.
defaults:
  - /schema/planner/base@_here_
  - _self_

name: bfs
sparse: false
