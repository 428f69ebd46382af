# This paper (section 6.3): y below the threshold while both side sensors see posts.
# The y threshold and the post intervals are the controller's (controller.border).
defaults:
  - /schema/localization/base@_here_
  - _self_

strategy: y_and_posts
z_threshold_uT: 150  # unused by this strategy
combine: either      # unused by this strategy (y_and_z's)
# Mean wheel pulses since the exit began before a border may be seen. None: the border just
# crossed is 15 pulses behind when the exit begins, while the side sensors at a cell centre
# are only 9.2 - 5.5 = 3.7 cm from the next border's posts; a robot that stopped past the
# centre, or turned with a lateral offset, may be between those posts as its exit begins.
min_pulses_between_borders: 0
# How "simultaneous" is read (mazebot_lab/robot/localization.py): same_frame (the paper),
# both posts and the dip in one reading; within_dip, each post seen while y is below the
# threshold. At a yaw psi the side sensors first see their posts about 172 mm * tan(psi)
# apart (their beams turn with the body; 2.1 cm at 10 deg in the model, calibration/
# heading.py) and a post glints over about 2 cm: same_frame misses borders after an
# imprecise turn. controller=yaw_tolerant sets within_dip.
post_pairing: same_frame
# Where the entrance's 15 pulses count from: detection, the reading that completes the
# signal (for a yawed robot its second post, 1.6 cm late at 10 degrees, so it stops that
# much past the centre); midpoint, halfway (in pulses) between the readings that saw the
# first post and the second: where the middle of its front crossed the border.
# detection is the paper's; controller=yaw_tolerant sets midpoint.
border_at: detection
