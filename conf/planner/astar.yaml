# Built-in planner: astar.
defaults:
  - /schema/planner/base@_here_
  - _self_

name: astar
sparse: false
