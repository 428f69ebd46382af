# @package _global_
# Lighting study (sections 3.1 and 7): does ambient infrared break the reflective sensors, and
# does the emitters-off compensation (the QTR OnAndOff idea) save them?
# Every lighting profile x reflectance mode x 10 seeds on lab3, in parallel on this machine's
# cores: python -m mazebot_lab -m +experiment=lighting_study
# Report: python -m mazebot_lab.report multirun/lighting_study/<date>
defaults:
  - override /maze: lab3
  - override /hydra/launcher: joblib

hydra:
  sweep:
    dir: multirun/lighting_study/${now:%Y-%m-%d_%H-%M-%S-%f}
  sweeper:
    params:
      lighting: dark,standard,office,sunlight
      sensors.reflectance.mode: on,on_and_off
      seed: range(10)
