# @package _global_
# Sensor calibration (Table 3): runs on every lab maze under the standardised lighting whose
# side-sensor readings, binned by the partitions beside the robot and its place in the cell,
# rebuild Table 3. python -m mazebot_lab -m +experiment=calibration
defaults:
  - override /lighting: standard
  - override /hydra/launcher: joblib

hydra:
  sweep:
    dir: multirun/calibration/${now:%Y-%m-%d_%H-%M-%S-%f}
  sweeper:
    params:
      maze: lab1,lab2,lab3,lab4,lab5
      seed: range(4)
