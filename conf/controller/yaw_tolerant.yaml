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
  # Heading from the posts. Table 4 corrects only near partitions; in open areas nothing
  # does, and a robot leaves a correction or a turn at up to 10 degrees of yaw. At every
  # border the side sensors, 94 mm apart, see their posts (one at every cell corner) one
  # after the other: a gap of g mean pulses between the two readings is a yaw of
  # atan(g * 1.0 cm / 9.4 cm), 6 degrees a pulse. After the detection the robot drives
  # that yaw back as TL or TR ticks (Table 5's duties). With localization=y_and_posts only
  # (y_and_z reads no posts); it needs localization.post_pairing=within_dip.
  heading_from_posts: true
  # degrees: one tick of TL or TR (duties 50 against 120 for 50 ms) turns the robot about
  # 3.9 degrees in the model (rim speeds 0.044 and 0.165 m/s on a 0.0905 m track, less the
  # motors' lag). Assumed; on the real robot measure it (range 2.5 to 5.5).
  correction_deg_per_tick: 3.9
  # at most this many ticks per border (12 degrees): a reading further apart than that is
  # more likely a late glint than a yaw
  max_correction_ticks: 3

localization:
  # the two posts of a yawed robot, seen in different readings of one y dip
  post_pairing: within_dip
  # the entrance counts from halfway between the first post's reading and the second's
  border_at: midpoint
