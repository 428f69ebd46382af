# @package _global_
# The paper's tables with the departures this project found useful, each a switch of its
# own: all of them handle a robot that is not square to the corridor. Evidence for each is
# in the README's results (the command beside every number) and in calibration/border.py.
# It sets localization keys too, so it comes after the localization group in config.yaml.
defaults:
  - /controller/paper@controller
  - _self_

controller:
  name: yaw_tolerant
  # "The motions are always run separately" (section 4): before and after a spot turn the
  # robot stands until turn_settle_quiet_ticks ticks in a row bring no new encoder pulse
  # (the wheels have stopped coasting; one pulse is 13 degrees of a spot turn, so one quiet
  # tick is not enough), at most turn_settle_ticks ticks (20 = 1 s).
  turn_settle_ticks: 20
  turn_settle_quiet_ticks: 3
  # While the magnetometer's y is below hold_below_uT a landmark is near, the side sensors
  # are passing a border's posts, and a near-zero side reading is a post's glint, not a
  # partition 1 cm away: keep direction (KD) instead of Table 4's TL/TR. The hold starts
  # before y reaches the border threshold (-300) because the side sensors, 24 mm ahead of
  # the magnetometer, meet the posts first (calibration/border.py measures both windows).
  hold_at_borders: true
  hold_below_uT: -150

localization:
  # the two posts of a yawed robot, seen in different readings of one y dip
  post_pairing: within_dip
  # the entrance counts from halfway between the first post's reading and the second's
  border_at: midpoint
