# The paper's robot (section 2.4, Fig. 2). Robot frame: x forward, y left, origin at the
# body centre. Values marked "assumed" are not in the paper; they are chosen to agree with
# its tables, and the reason is given.
defaults:
  - /schema/robot/base@_here_
  - _self_

name: paper
body_length_m: 0.110
body_width_m: 0.094
body_height_m: 0.083
mass_kg: 0.45                # assumed
wheel_diameter_m: 0.061
# Assumed: Table 2 turns 90 degrees with 6 pulses (about 6 cm) on each wheel in opposite
# directions, so the track is 2 * 0.06 m / (pi / 2) = 0.0764 m.
wheel_track_m: 0.0764
axle_x_m: 0.0
# About 1 cm of wheel travel per pulse (see DESIGN: pi * 6.1 cm / 19).
encoder_counts_per_rev: 19
# Assumed: the front sensors sit 25 mm behind the body's face. At a cell centre facing a
# partition the face is 31 mm from it, which would read below the 60 us stop threshold,
# yet the paper's robot turns in such cells; from 56 mm it reads above it.
sensors:
  - {name: front_left, x_m: 0.030, y_m: 0.030, angle_rad: 0.0}
  - {name: front_right, x_m: 0.030, y_m: -0.030, angle_rad: 0.0}
  - {name: side_left, x_m: 0.040, y_m: 0.047, angle_rad: 1.5707963}
  - {name: side_right, x_m: 0.040, y_m: -0.047, angle_rad: -1.5707963}
# Assumed: the magnetometer sits level with the side sensors, so a landmark and the posts
# of its border are seen at the same time (section 6.3).
magnetometer_x_m: 0.040
magnetometer_y_m: 0.0
magnetometer_height_m: 0.030
motors:
  max_wheel_speed_mps: 0.40
  dead_zone_duty: 25
  time_constant_s: 0.05
  left_gain: 1.0
  right_gain: 1.0
  battery_level: 1.0
  coast_time_constant_s: 0.08
max_force_n: 20.0
max_torque_nm: 1.0
