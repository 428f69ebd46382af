# The paper's onboard controller read literally: Tables 2, 4 and 5 and its thresholds as
# printed, a border when y is below -300 uT in the same reading as both side sensors inside
# their post intervals (localization.post_pairing=same_frame), the entrance's 15 pulses
# counted from that reading (localization.border_at=detection), no hold and no settling.
defaults:
  - /schema/controller/base@_here_
  - _self_

name: paper
implementation: python  # python | firmware (the firmware's control core built for the host)
loop_rate_hz: 20  # the reflective sensors are read at 20 Hz

# Table 2: spot-turn settings per action code (Table 1); pairs are (left, right).
# dir: rd = 1 forward ("clockwise"), rd = 0 backward. pulses: ne, counted per wheel.
spot_turns:
  - {action: 0, duty: [0, 0], dir: [1, 1], pulses: [0, 0]}      # keep direction
  - {action: 1, duty: [90, 90], dir: [0, 1], pulses: [6, 6]}    # turn left
  - {action: 2, duty: [90, 90], dir: [1, 0], pulses: [6, 6]}    # turn right
  - {action: 3, duty: [90, 90], dir: [0, 1], pulses: [13, 13]}  # turn back
  - {action: 4, duty: [0, 0], dir: [1, 1], pulses: [0, 0]}      # stop

linear:
  # Table 4: rows are tdL bins, columns tdR bins (us, inclusive).
  td_left_bins_us: [[0, 38], [39, 80], [81, 150], [151, 2000]]
  td_right_bins_us: [[0, 39], [40, 80], [81, 140], [141, 2000]]
  table:
    - [KD, KD, TR, TR]
    - [KD, KD, KD, KD]
    - [TL, KD, KD, TL]
    - [TL, KD, TR, KD]
  # Table 5: PWM duty (left, right) per control action.
  duty:
    KD: [90, 90]
    TL: [50, 120]
    TR: [120, 50]

forward_dir: [1, 1]          # linear displacement only forward
front_stop_us: 60            # either front sensor below this: full stop, wait for a human
entrance_pulses: 15          # ne for 'entrance to adjacent cell'
plan_request_body_fraction: 0.5  # ask for plan updates once more than half the body is in
# m: how far short of the border line the side sensors may still be when the border shows;
# the request waits for the body to be in even then. Not in the paper (it says only "more
# than 50 % of the robot body"). A post glints while a sensor is abeam of its 12 mm face
# (6 mm), and a close partition read as a post within the y dip fires the rule earlier
# still: measured over the 2741 plan requests of 200 lab runs (both controllers, seeds
# 0-19), a 6 mm lead let 2 requests go out at 48.8 and 49.6 % of the body; 16 mm (one
# pulse more) at no less than 59 %. Range 6-25 mm.
detection_lead_m: 0.016
# The paper describes no wait around a spot turn and no hold at borders: Table 4 runs
# throughout the linear displacement. (controller=yaw_tolerant adds both.)
turn_settle_ticks: 0
turn_settle_quiet_ticks: 1
hold_at_borders: false
hold_below_uT: -150  # unused while hold_at_borders is false
# Nor does it correct the heading from the posts (controller=yaw_tolerant does).
heading_from_posts: false
correction_deg_per_tick: 3.9  # unused while heading_from_posts is false
heading_baseline_m: 0.172     # unused while heading_from_posts is false
max_correction_ticks: 3       # unused while heading_from_posts is false

border:                      # section 6.3
  y_threshold_uT: -300
  post_left_us: [0, 38]
  post_right_us: [0, 39]
