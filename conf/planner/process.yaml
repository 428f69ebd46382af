# Any program as the planner: it reads one JSON request on stdin and writes {"path": [...]}
# on stdout (README, "Planners in any language"): planner.command='PROGRAM ARGS'
defaults:
  - /schema/planner/base@_here_
  - _self_

name: process
command: null  # required: planner.command='python3 my_plan.py' or './my_plan'
sparse: false
