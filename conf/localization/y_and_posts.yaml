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
# How "simultaneous" is read (mazebot_lab/robot/localization.py): within_dip, each post
# seen while y is below the threshold; same_frame, both posts and the dip in one reading.
# At a yaw psi the side sensors pass their posts 94 mm * sin(psi) apart (1.6 cm at 10 deg)
# and a post glints over about 3 cm: same_frame misses borders after an imprecise turn.
post_pairing: within_dip
