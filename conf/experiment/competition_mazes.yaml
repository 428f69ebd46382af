# @package _global_
# The shared 16 x 16 competition mazes, start to goal, standard lighting, 3 seeds each.
# Run from the project's root with the mazes beside it (../shared/mazes):
# python -m mazebot_lab -m +experiment=competition_mazes
defaults:
  - override /maze: file
  - override /lighting: standard
  - override /hydra/launcher: joblib

backend:
  max_sim_time_s: 900

hydra:
  sweep:
    dir: multirun/competition_mazes/${now:%Y-%m-%d_%H-%M-%S-%f}
  sweeper:
    params:
      maze.path: ../shared/mazes/AAMC24Maze.txt,../shared/mazes/Portugal-2025-Final.txt,../shared/mazes/allamerica2013.txt,../shared/mazes/alljapan-001-1980.txt,../shared/mazes/alljapan-044-2023-exp-fin.txt,../shared/mazes/alljapan-045-2024-exp-fin.txt,../shared/mazes/alljapan-046-2025-exp-fin.txt,../shared/mazes/apec2017.txt,../shared/mazes/apec2019.txt,../shared/mazes/apec2023.txt,../shared/mazes/br2025-robochallenge-day1.txt,../shared/mazes/camm2019.txt,../shared/mazes/japan2018.txt,../shared/mazes/japan2019.txt,../shared/mazes/oshwdem2019.txt,../shared/mazes/taiwan2018cef.txt,../shared/mazes/taiwan2024.txt,../shared/mazes/uk2019f.txt,../shared/mazes/uk2022f.txt,../shared/mazes/uk2024-megacon-c-14x14.txt,../shared/mazes/uk2025-minos.txt,../shared/mazes/uknov2017.txt
      seed: range(3)
