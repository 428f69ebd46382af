# The earlier system (Skrabanek and Vodicka 2016): the y and z axes together.
defaults:
  - /schema/localization/base@_here_
  - _self_

strategy: y_and_z
z_threshold_uT: 150
min_pulses_between_borders: 8
