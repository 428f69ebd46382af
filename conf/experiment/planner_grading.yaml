# @package _global_
# Grading a class's planners: every student routine on every lab maze, driven in simulation.
# List the class's files in planner.entry (PATH.py:function or module:function), e.g.
#   python -m mazebot_lab -m +experiment=planner_grading \
#       'planner.entry=students/ana.py:plan,students/ben.py:plan'
# The shipped entries are the built-in routines, so the study runs as it is.
# Hand back: python -m mazebot_lab.report multirun/planner_grading/<date> (grades.csv, .html).
defaults:
  - override /planner: student
  - override /hydra/launcher: joblib

hydra:
  sweep:
    dir: multirun/planner_grading/${now:%Y-%m-%d_%H-%M-%S-%f}
  sweeper:
    params:
      planner.entry: mazebot_lab.planning.builtin:bfs,mazebot_lab.planning.builtin:dijkstra
      maze: lab1,lab2,lab3,lab4,lab5
