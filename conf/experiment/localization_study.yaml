# @package _global_
# Localization study (section 6.3): this paper's border detection (y and the posts) against
# the 2016 system's (y and z) as metal clutter in the floor grows. Clutter shows mostly on z,
# so y_and_z should report false borders where y_and_posts does not.
# python -m mazebot_lab -m +experiment=localization_study
defaults:
  - override /maze: lab3
  - override /hydra/launcher: joblib

hydra:
  sweep:
    dir: multirun/localization_study/${now:%Y-%m-%d_%H-%M-%S-%f}
  sweeper:
    params:
      localization: y_and_posts,y_and_z
      landmarks.clutter.sources_per_cell: 0,1,2   # mean stray sources per cell
      landmarks.clutter.moment_Am2: 0.1,0.3        # A m^2: a screw, a steel fitting
      seed: range(5)
