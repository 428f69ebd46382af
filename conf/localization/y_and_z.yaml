# The earlier system (Skrabanek and Vodicka 2016): the y and z axes together, either one
# confirming a landmark (y below controller.border.y_threshold_uT or z above z_threshold_uT).
defaults:
  - /schema/localization/base@_here_
  - _self_

strategy: y_and_z
z_threshold_uT: 150
min_pulses_between_borders: 0  # see y_and_posts.yaml
