# Every model value the paper does not give, listed once. The nominal value is the one the
# composed config holds at `key` (never repeated here); low and high bound what is plausible
# for the paper's robot and kit; `fitted_to` names the paper number a value was chosen to
# reproduce (so that number cannot also validate it). `tied` keys move with `key` (the other
# sensor of a pair), `tied_negated` keys take its negation; `when` names the config in which a
# value is in use at all (a sunlight level in the standard lighting is not); `group` is the
# mechanism it acts through (Morris's method can move a group as one factor).
# The sensitivity study (+experiment=sensitivity) varies every entry whose `when` holds.
# tests/test_assumptions.py checks every entry, and the model against paper facts that no
# value was fitted to (the README's sensitivity section lists both).
defaults:
  - /schema/assumptions/base@_here_
  - _self_

name: paper
entries:
  # --------------------------------------------------------------- the kit
  - key: maze.partition_thickness_m
    group: kit
    low: 0.003
    high: 0.010
    reason: >-
      not in the paper; partitions slide into tracks in the 12 mm posts (section 2.2), so they
      are thinner than a post: 3 mm (a plastic or plywood sheet) to 10 mm (1 mm of post each side)
  # --------------------------------------------------------------- the body
  - key: robot.body_corner_radius_m
    group: body
    low: 0.005
    high: 0.025
    reason: >-
      the body is "approximately a block" (section 2.4): 5 mm is a nearly sharp block, 25 mm a
      body whose corners are its wheels' and sensors' mounts
  - key: robot.mass_kg
    group: body
    low: 0.30
    high: 0.60
    reason: not in the paper; an UNO, two motors, four AA cells and a chassis weigh 0.3 to 0.6 kg
  - key: robot.max_force_n
    group: body
    low: 2.0
    high: 5.0
    reason: tyre traction mu m g for mu 0.5 to 1.1 at 0.45 kg; not in the paper
  - key: robot.max_torque_nm
    group: body
    low: 0.09
    high: 0.23
    reason: the traction above at half the track (0.045 m); not in the paper
  # --------------------------------------------------------------- sensor mounts
  - key: robot.sensors.0.x_m
    group: front_sensors
    tied: [robot.sensors.1.x_m]
    low: 0.015
    high: 0.040
    reason: >-
      the front sensors' recess behind the 55 mm face: Fig. 2 shows them near the front; at the
      face (0.055) they would read below the 60 us stop at a cell centre facing a partition,
      where the paper's robot turns; 0.015 puts them 40 mm back
    fitted_to: >-
      sections 4 and 6.2: the robot changes orientation at cell centres, also facing a
      partition, so the front sensors read above the 60 us stop there (calibration/table3.py front_at_cell_centre)
  - key: robot.sensors.0.y_m
    group: front_sensors
    tied_negated: [robot.sensors.1.y_m]
    low: 0.015
    high: 0.040
    reason: half the front sensors' spacing; not in the paper (the body is 94 mm wide)
  - key: robot.sensors.2.x_m
    group: side_sensors
    tied: [robot.sensors.3.x_m]
    low: 0.035
    high: 0.055
    reason: >-
      the side sensors' position along the body: section 6.3's border signal means "the front of
      the robot is just crossing a border", so they sit at or a little behind the 55 mm face
    fitted_to: >-
      section 6.2: ne = 15 pulses from the border detection bring the body to the next centre
      (9.2 cm + 5.5 cm)
  - key: robot.magnetometer_x_m
    group: magnetometer_mount
    low: 0.0
    high: 0.050
    reason: >-
      not in the paper; placed so that the y dip is centred on the side sensors passing the
      posts; anywhere on the body's front half is plausible
    fitted_to: >-
      section 6.3: y below -300 uT at the same time as both side sensors read a post
      (calibration/border.py)
  - key: robot.magnetometer_height_m
    group: magnetometer_mount
    low: 0.020
    high: 0.050
    reason: not in the paper; a breakout board on the 83 mm body, 2 to 5 cm above the floor
  # --------------------------------------------------------------- drive
  - key: robot.wheel_track_m
    group: turns
    low: 0.085
    high: 0.095
    reason: >-
      Table 2 alone gives 0.090 m; a tyre's contact patch is a few mm wide, so the effective
      track is uncertain by about 5 mm
    fitted_to: Table 2's turns (6 pulses a quarter turn, 13 a turn back), with the coasting
  - key: robot.motors.coast_time_constant_s
    group: turns
    low: 0.08
    high: 0.25
    reason: >-
      how long a cut wheel keeps turning: 0.9 to 2.8 cm of coasting from D = 90; the paper gives
      no number
    fitted_to: Table 2's turns (a turn back's 13 pulses are twice a quarter turn's 6 plus one)
  - key: robot.motors.max_wheel_speed_mps
    group: motors
    low: 0.25
    high: 0.55
    reason: >-
      the motor gain (wheel speed at D = 255); the paper gives no speed; 0.25 to 0.55 m/s
      covers small geared DC motors on 61 mm wheels, and a battery's sag
  - key: robot.motors.dead_zone_duty
    group: motors
    low: 10
    high: 45
    reason: the duty below which the motors do not turn; not in the paper; Table 5's 50 must move
  - key: robot.motors.time_constant_s
    group: motors
    low: 0.02
    high: 0.12
    reason: the motors' speed lag; not in the paper; small geared DC motors take 20 to 120 ms
  - key: robot.motors.left_gain
    group: motors
    low: 0.93
    high: 1.07
    reason: >-
      the left motor's speed relative to the right's at the same duty ("any asymmetry of a
      wheel may cause deviation", section 6.2); +-7 % is a spread of two motors of one type
  # --------------------------------------------------------------- reflective sensors
  - key: sensors.reflectance.partition_slope_us_per_cm
    group: partition_reflectance
    low: 11.1
    high: 13.6
    reason: >-
      td against a partition's distance; Table 3's boundaries give 12.35 us/cm; +-10 % is the
      spread of two sensors' characteristics
    fitted_to: Table 3's intervals (38 us at a 2.5 cm gap, 80 us at 5.9 cm)
  - key: sensors.reflectance.partition_intercept_us
    group: partition_reflectance
    low: 3.0
    high: 12.0
    reason: td of a partition at 0 cm, the line extended; section 3.1 shows a line from 2 cm
    fitted_to: Table 3's intervals (38 us at a 2.5 cm gap, 80 us at 5.9 cm)
  - key: sensors.reflectance.partition_far_slope_us_per_cm
    group: partition_reflectance
    low: 100.0
    high: 300.0
    reason: >-
      beyond 32 cm section 3.1's characteristic leaves its line and reaches the 2000 us timeout
      near 40 cm; 100 to 300 us/cm puts the timeout between 37 and 48 cm
  - key: sensors.reflectance.max_range_m
    group: partition_reflectance
    low: 0.35
    high: 0.50
    reason: no reflected light beyond this; section 3.1 measures up to 40 cm
  - key: sensors.reflectance.beam_half_angle_rad
    group: partition_reflectance
    low: 0.15
    high: 0.35
    reason: the emitter's cone; IR LEDs of reflective sensors have 9 to 20 degree half angles
  - key: sensors.reflectance.read_noise_us
    group: sensor_noise
    low: 1.0
    high: 8.0
    reason: one reading's noise; the paper gives none; Table 3's intervals are 40 us wide
  - key: sensors.reflectance.gain_spread
    group: sensor_noise
    low: 0.0
    high: 0.08
    reason: the sensitivity spread between the four sensors; not in the paper
  - key: sensors.reflectance.post_mean_us
    group: post_glint
    low: 4.0
    high: 30.0
    reason: >-
      the post glint's strength (median td square on); section 6.3: between posts the side
      sensors read "close to zero", inside Table 4's 0-38 and 0-39
  - key: sensors.reflectance.post_spread_us
    group: post_glint
    low: 5.0
    high: 20.0
    reason: the glint's erratic spread (section 3.1, no usable dependence on distance)
  - key: sensors.reflectance.post_glint_range_m
    group: post_glint
    low: 0.05
    high: 0.15
    reason: >-
      the distance up to which the glint saturates; section 3.1: posts read near zero over the
      measured range, "might be invisible" at some angles
  - key: sensors.reflectance.post_specular_width_rad
    group: post_glint
    low: 0.03
    high: 0.15
    reason: >-
      the post glint's width (one sigma of the mill-finish aluminium's lobe); section 3.1 says
      the posts "might be invisible for the robot" off their face; 0.03 rad is a polished face,
      0.15 rad a brushed one
  # --------------------------------------------------------------- magnetometer and landmarks
  - key: sensors.magnetometer.noise_uT
    group: magnetic
    low: 2.0
    high: 15.0
    reason: HMC5883L noise at its gain setting in the paper's units; the paper gives none
  - key: sensors.magnetometer.offset_uT.1
    group: magnetic
    low: -60.0
    high: 60.0
    reason: >-
      a constant offset on the y axis from the robot's own hard iron (motor magnets a few cm
      away) left uncalibrated; the paper's -300 uT threshold worked, so it is well below 300
  - key: landmarks.moment_Am2
    group: magnetic
    low: 0.3
    high: 1.2
    reason: >-
      type A's field is not published (Skrabanek and Vodicka 2016 give its type only); a
      ferrite bar of 80 x 10 x 5 mm has about 1 A m^2
    fitted_to: >-
      section 6.3: y below -300 uT at every border crossing, up to 3 cm off the corridor's
      middle (calibration/border.py)
  - key: landmarks.depth_m
    group: magnetic
    low: 0.002
    high: 0.012
    reason: the magnet's centre below the floor surface; a bar under a thin floor sheet
  - key: landmarks.length_m
    group: magnetic
    low: 0.04
    high: 0.10
    reason: the bar's length along the border; type A is a bar ("its longer side", section 3.2)
  - key: landmarks.earth_field_uT.1
    group: magnetic
    low: 10.0
    high: 30.0
    reason: >-
      the horizontal field indoors (maze north); Central Europe's is about 20 uT, a steel-framed
      building bends it by +-10 uT
  # --------------------------------------------------------------- host: camera and link
  - key: sensors.camera.position_noise_m
    group: host
    low: 0.001
    high: 0.010
    reason: the overhead camera's position error; the paper gives none (section 2.3)
  - key: sensors.camera.heading_noise_rad
    group: host
    low: 0.005
    high: 0.06
    reason: the camera's heading error; the paper gives none
  - key: sensors.camera.rate_hz
    group: host
    low: 5.0
    high: 30.0
    reason: >-
      the camera's frame rate; it sets the camera's latency (a frame is up to 1 / rate old when
      a plan request arrives; no processing delay is modelled beyond it)
  - key: sensors.camera.cell_tolerance_m
    group: host
    low: 0.015
    high: 0.040
    reason: how far from the expected cell centre the host still takes the robot to be there
  - key: backend.link.latency_s
    group: host
    low: 0.005
    high: 0.10
    reason: one way over the HC-05 at 9600 baud; a short message takes 5 to 100 ms
  # --------------------------------------------------------------- encoders
  - key: sensors.encoders.poll_rate_hz
    group: sensor_noise
    low: 500.0
    high: 2000.0
    reason: how often the main loop polls the encoder pins between control ticks (section 3.3)
  # --------------------------------------------------------------- lighting levels
  - key: lighting.ambient_td_us
    group: lighting
    when: [lighting.name=standard]
    low: 3.0e4
    high: 1.0e6
    scale: log
    reason: >-
      the standardised lighting's infrared, as the emitter-off decay time it causes: from as
      much as the office's fluorescent lamps to nearly dark
  - key: lighting.sensor_spread
    group: lighting
    when: [lighting.name=standard]
    low: 0.0
    high: 0.3
    reason: the diffuse level's spread between sensors; not in the paper
  - key: lighting.ambient_td_us
    group: lighting
    when: [lighting.name=office]
    low: 5.0e3
    high: 1.0e5
    scale: log
    reason: fluorescent office light's infrared; not in the paper
  - key: lighting.flicker_depth
    group: lighting
    when: [lighting.name=office]
    low: 0.1
    high: 0.6
    reason: the 100 Hz modulation of fluorescent lamps on magnetic ballasts
  - key: lighting.direct_td_us
    group: lighting
    when: [lighting.name=sunlight]
    low: 25.0
    high: 150.0
    scale: log
    reason: >-
      direct sun through a window, as the emitter-off td of a sensor facing it: the paper only
      says sunlight's infrared breaks the sensors (section 7); 25 us is full sun, 150 us a hazy sky
  - key: lighting.ambient_td_us
    group: lighting
    when: [lighting.name=sunlight]
    low: 80.0
    high: 500.0
    scale: log
    reason: the diffuse daylight in a room with a sunny window; not in the paper
  - key: lighting.window_elevation_rad
    group: lighting
    when: [lighting.name=sunlight]
    low: 0.3
    high: 1.0
    reason: the sun 17 to 57 degrees above the horizon (walls' shadows 6 to 30 cm long)
  # --------------------------------------------------------------- the other landmark type
  - key: landmarks.moment_Am2
    group: magnetic
    when: [landmarks.type=type_b]
    low: 0.2
    high: 1.5
    reason: a small NdFeB disc; a 20 x 5 mm one has about 1.5 A m^2
  - key: landmarks.depth_m
    group: magnetic
    when: [landmarks.type=type_b]
    low: 0.002
    high: 0.012
    reason: the disc's centre below the floor surface

# Values drawn at random in every run (from the run's seed), so every seed is a draw: the
# study's seeds vary them.
drawn:
  encoder phase: >-
    where each disc stands at power-on: uniform over one pulse (mazebot_lab/sim/simulator.py)
  sensor gains: sensors.reflectance.gain_spread, per sensor, once per run
  lighting spread: lighting.sensor_spread, per sensor, once per run
