# The paper's robot (section 2.4, Fig. 2). Robot frame: x forward, y left, origin at the
# body centre. Values marked "assumed" are not in the paper; they are chosen to agree with
# its tables, and the reason is given. Every assumed value is listed once, with its plausible
# range and the paper number it was fitted to, in conf/assumptions/paper.yaml.
defaults:
  - /schema/robot/base@_here_
  - _self_

name: paper
body_length_m: 0.110
body_width_m: 0.094
body_height_m: 0.083
# Assumed: the body is "approximately a block" (section 2.4) with rounded corners. A sharp
# 110 x 94 mm block sweeps a circle of 72 mm radius in a spot turn, leaving 17 mm to the
# partitions of the 178 mm corridor (mazebot_lab/geometry.py), about the 18 mm off-centre
# that Table 3 still calls "middle" (both gaps >= 2.5 cm): with 15 mm corners it sweeps 66 mm.
body_corner_radius_m: 0.015
mass_kg: 0.45                # assumed (conf/assumptions/paper.yaml)
wheel_diameter_m: 0.061
# From Table 2: a turn back takes 13 pulses a wheel, a quarter turn 6, so the 7 extra
# pulses (7 cm of travel, c = pi * 6.1 cm / 19 a pulse) turn the robot pi / 2:
# track = 2 * 7 c / (pi / 2) = 0.090 m. A quarter turn then travels 7 pulses a wheel for
# its 6 counted: the rest is the wheels' coasting after the main loop cuts them (see
# motors below). Fitted together with the coasting so that both turns come out right in
# closed loop (calibration/turns.py); 0.0905 m gives a quarter turn +0.3 +- 1.7 degrees and
# a turn back -0.1 +- 1.7 degrees.
wheel_track_m: 0.0905
axle_x_m: 0.0
# About 1 cm of wheel travel per pulse (see DESIGN: pi * 6.1 cm / 19).
encoder_counts_per_rev: 19
# Reflective sensors, robot frame (x forward, y left, origin at the body centre), m and rad.
# Assumed: the front sensors sit 30 mm behind the body's face. At a cell centre facing a
# partition the face is 34 mm from it, which would read below the 60 us stop threshold,
# yet the paper's robot turns in such cells; from 64 mm it reads about 87 us, and a robot
# that stops up to 2 cm past the centre (coasting) still reads above 60 us.
# The side sensors sit on the body's sides (their distance to a partition is the gap
# Table 3 talks about), at the front face: the paper's border signal means "the front
# of the robot is just crossing a border" (section 6.3), and from there ne = 15 pulses
# (15.1 cm) bring the body centre to the next cell's centre (9.2 cm + 5.5 cm, section 6.2).
# height_m matters for sunlight shadows.
sensors:
  - {name: front_left, x_m: 0.025, y_m: 0.030, angle_rad: 0.0, height_m: 0.02}
  - {name: front_right, x_m: 0.025, y_m: -0.030, angle_rad: 0.0, height_m: 0.02}
  - {name: side_left, x_m: 0.055, y_m: 0.047, angle_rad: 1.5707963, height_m: 0.02}
  - {name: side_right, x_m: 0.055, y_m: -0.047, angle_rad: -1.5707963, height_m: 0.02}
# Assumed: the magnetometer sits 24 mm behind the side sensors, 30 mm above the floor.
# A landmark's y dip is deepest when the sensor is still half its height above the magnet
# (about 1.8 cm) before it, so from here the dip is centred on the side sensors passing
# the border's posts: section 6.3 needs y < -300 uT and both side sensors on the posts at
# the same time (calibration/border.py measures the overlap).
magnetometer_x_m: 0.031
magnetometer_y_m: 0.0
magnetometer_height_m: 0.030
# The sensor's x, y, z axes as robot axes: x to the right, y forward (the paper's Fig. 1
# frame: a landmark shows on y), z up.
magnetometer_axes: ["-y", "x", "z"]
# Assumed (the paper gives no speed): 0.40 m/s at D = 255 and a dead zone of 25, so D = 90
# drives about 0.11 m/s. The coasting time constant is what Table 2 implies: a turn back's
# 13 pulses must travel twice a quarter turn's 6, so each motion overruns its count by the
# same c = 1 + a pulses (a: the part of a pulse lost to the disc's phase at the start, about
# half). 0.16 s, about 1.8 cm of coasting from D = 90, fits it with the track above.
motors:
  max_wheel_speed_mps: 0.40
  dead_zone_duty: 25
  time_constant_s: 0.05
  left_gain: 1.0
  right_gain: 1.0
  battery_level: 1.0
  coast_time_constant_s: 0.16
# Assumed: the tyres' traction, about mu m g = 0.8 * 0.45 kg * 9.81 m/s^2, and that force at
# half the track as the torque; a wall pushes back harder and stops the robot.
max_force_n: 3.5
max_torque_nm: 0.16
