# @package _global_
# The paper's experiment: every lab maze, 20 seeds each, the standardised lighting.
# python -m mazebot_lab -m +experiment=paper_results
defaults:
  - override /lighting: standard
  - override /hydra/launcher: joblib

hydra:
  sweep:
    dir: multirun/paper_results/${now:%Y-%m-%d_%H-%M-%S-%f}
  sweeper:
    params:
      maze: lab1,lab2,lab3,lab4,lab5
      seed: range(20)
