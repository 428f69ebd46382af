# This paper (section 6.3): y below the threshold while both side sensors see posts.
# The y threshold and the post intervals are the controller's (controller.border).
defaults:
  - /schema/localization/base@_here_
  - _self_

strategy: y_and_posts
z_threshold_uT: 150  # unused by this strategy
# Mean wheel pulses since the exit began before a border may be seen: from a cell centre
# the side sensors are 9.2 - 4.0 = 5.2 cm (about 5 pulses) from the next border.
min_pulses_between_borders: 2
