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
  # border the side sensors see their posts (one at every cell corner) one after the other:
  # a gap of g mean pulses between the two readings is a yaw of atan(g * 1.0 cm / b), with
  # b the heading_baseline_m below. After the detection the robot drives that yaw back as TL
  # or TR ticks (Table 5's duties). With localization=y_and_posts only (y_and_z reads no
  # posts); it needs localization.post_pairing=within_dip.
  heading_from_posts: true
  # degrees: one tick of TL or TR (duties 50 against 120 for 50 ms) turns the robot about
  # 3.9 degrees in the model (rim speeds 0.044 and 0.165 m/s on a 0.0905 m track, less the
  # motors' lag). Assumed; on the real robot measure it (range 2.5 to 5.5).
  correction_deg_per_tick: 3.9
  # m: the baseline. The side sensors look square out of the body, so their beams turn
  # with it: at a yaw psi the left beam meets its post's face y_f from the line y_f tan(psi)
  # later and the right beam as much earlier, so the readings are 2 y_f tan(psi) apart
  # whatever the sensors' own 94 mm spacing; 2 y_f is the distance between the two posts'
  # faces across the corridor, 184 - 12 = 172 mm. Range 0.094 to 0.2: 0.094 is the
  # sensors' spacing, this controller's first derivation, which doubled every correction
  # (in two failed runs, lab5 seed 19 and uk2019f seed 1, the 23 one-pulse gaps came with
  # about 3 degrees of yaw, not 6). In the model, calibration/heading.py
  # fits 0.12 m at 1 mm steps; in closed loop (100 lab runs, 20 Hz readings, whole
  # pulses) a one-pulse gap comes with 2.9 +- 1.5 degrees (b = 0.19 m) and a two-pulse gap
  # with 8.5 +- 2.0 (b = 0.13 m). On the real robot measure it as calibration/heading.py
  # does, driving past posts at known yaws.
  heading_baseline_m: 0.172
  # at most this many ticks per border (12 degrees): a reading further apart than that is
  # more likely a late glint than a yaw
  max_correction_ticks: 3

localization:
  # the two posts of a yawed robot, seen in different readings of one y dip
  post_pairing: within_dip
  # the entrance counts from halfway between the first post's reading and the second's
  border_at: midpoint
