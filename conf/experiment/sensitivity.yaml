# @package _global_
# Sensitivity of the lab results to the model's assumptions (conf/assumptions/paper.yaml):
# every assumed value one at a time at its low and its high end (OAT), and Morris's
# elementary effects (SALib) over all of them at once, for the paper's controller read
# literally and for yaw_tolerant, on every lab maze, under the standardised lighting.
# python -m mazebot_lab -m +experiment=sensitivity
# Jobs: (1 + 2 k OAT points + trajectories * (g + 1) Morris points) x 2 controllers x 5 mazes
# x seeds, k the number of assumptions in use, g the number of their groups (each Morris step
# moves one group; morris_groups=false moves one assumption, g = k). Printed at the start.
# A smaller version:
#   python -m mazebot_lab -m +experiment=sensitivity assumptions.study.methods=[oat] maze=lab1
# Report: python -m mazebot_lab.report multirun/sensitivity/<date>
defaults:
  - override /lighting: standard
  - override /hydra/launcher: joblib

# the design's size (mazebot_lab/config/schema.py SensitivityDesign)
assumptions:
  study:
    methods: [oat, morris]
    trajectories: 2
    levels: 4
    design_seed: 0
    morris_groups: true

backend:
  # the study reads summary.json only; a lab run takes under 90 s of simulated time
  record: false
  max_sim_time_s: 180

hydra:
  sweep:
    dir: multirun/sensitivity/${now:%Y-%m-%d_%H-%M-%S-%f}
    # a job's overrides hold every assumption's value: too long for a directory name
    subdir: ${hydra.job.num}_${maze.name}_${controller.name}
  sweeper:
    # the design sweeper (hydra_plugins/mazebot_lab_launchers/design.py): each point of the
    # design runs under every combination of these lists
    _target_: hydra_plugins.mazebot_lab_launchers.design.MazebotDesignSweeper
    params:
      controller: paper,yaw_tolerant
      maze: lab1,lab2,lab3,lab4,lab5
      seed: range(1)
