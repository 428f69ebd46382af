# The earlier system (Skrabanek and Vodicka 2016): the y and z axes, no reflective sensors
# (y below controller.border.y_threshold_uT, z above z_threshold_uT).
defaults:
  - /schema/localization/base@_here_
  - _self_

strategy: y_and_z
# uT: the z threshold is not given in this paper. Assumed: 150 (range 100-300), above the
# Earth's and the clutter's z at the sensor, below a landmark's z right above it.
z_threshold_uT: 150
# How the two axes are read together: either, one axis past its threshold confirms a
# landmark; both, the two in the same reading. The paper says the 2016 system used them
# "simultaneously" and that z showed signals far from the landmarks, which can only cause
# false borders if z alone suffices: either is the reading that shows the failure it
# reports (mazebot_lab/robot/localization.py).
combine: either
min_pulses_between_borders: 0  # see y_and_posts.yaml
post_pairing: within_dip     # unused by this strategy (y_and_posts')
border_at: midpoint          # unused by this strategy (y_and_posts')
