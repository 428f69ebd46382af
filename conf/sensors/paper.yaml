# Sensor noise profile calibrated to the paper (sections 3.1-3.3, Table 3). Every value the
# paper does not give is listed once, with its plausible range and the paper number it was
# fitted to, in conf/assumptions/paper.yaml.
defaults:
  - /schema/sensors/base@_here_
  - _self_

name: paper
# Reflective sensors (QTR-RC): td is the RC decay time, inversely proportional to the
# phototransistor's current; shorter = more light. Calibrated so that Table 3 holds at the
# positions it names (calibration/table3.py): a centred 94 mm body in the 178 mm corridor
# has 4.2 cm each side, the close/middle boundary is a 2.5 cm gap (td 38), the far side of
# a robot close to one wall about 5.9 cm (td 80): about 12.4 us per cm, 7.6 us at 0 cm.
reflectance:
  mode: "on"                 # on | on_and_off (emitters-off reading compensated, QTR OnAndOff)
  # on_and_off: on/off pairs per sample, their ambient-free currents averaged. In direct sun
  # the off reading is ~37 us, and one pair's difference carries the 4 us timer's steps.
  on_and_off_pairs: 4
  # The sensors are read once per control tick (controller.loop_rate_hz, 20 Hz in the
  # paper); each read blocks the main loop's encoder polling while it lasts.
  timeout_us: 2000           # us: readings clip here (no light seen)
  # us: the QTR-RC read charges the lines first (Pololu's library: 10 us). Assumed from
  # the library's default; range 5-20 us, no visible effect next to the decay times.
  charge_time_us: 10
  resolution_us: 4           # us: micros() ticks on the 16 MHz AVR
  read_noise_us: 3           # us, one sigma per reading
  gain_spread: 0.03          # relative sensitivity spread between sensors, drawn once per run
  max_range_m: 0.40          # m: no reflected light seen beyond
  beam_half_angle_rad: 0.26  # rad: the emitter's cone (15 degrees)
  n_rays: 5                  # rays across the cone
  partition_intercept_us: 7.6  # us: td of a partition at 0 cm (the line extended)
  partition_slope_us_per_cm: 12.35     # us/cm from 0 to partition_linear_max_cm
  partition_far_slope_us_per_cm: 190   # us/cm beyond: reaches the timeout near 40 cm
  partition_linear_max_cm: 32          # cm
  post_mean_us: 12           # us: median td of an aluminium post's glint (square on, within range)
  post_spread_us: 10         # us: its erratic spread (lognormal)
  post_glint_range_m: 0.08   # m: the glint saturates up to here, then fades as 1/l^3
  # rad: one-sigma width of the bare (mill-finish) aluminium's specular lobe. A narrow lobe:
  # the glint is seen while the sensor is abeam of the 12 mm face, give or take a few mm,
  # so "the posts might be invisible for the robot" (section 3.1) from a few cm off it.
  post_specular_width_rad: 0.06
# Magnetometer HMC5883L, in the paper's units.
magnetometer:
  # us: one reading over I2C (Wire at 100 kHz: the register pointer written, 6 data bytes
  # read, about 80 bits with addressing), blocking the main loop. Assumed: 400-1200 us.
  read_time_us: 800
  noise_uT: 4                # uT, one sigma per axis
  range_uT: 800              # uT: readings clip to +-range_uT
  # uT per sensor axis (x, y, z): the robot's own hard iron, assumed calibrated out (its
  # range: conf/assumptions/paper.yaml)
  offset_uT: [0.0, 0.0, 0.0]
# Section 3.3: pulses are counted by polling the pins in the main loop. Assumed: the loop
# polls about every millisecond between control ticks (range 200-10000 Hz: a bare loop
# polls far faster, serial handling slows it), and not at all while it reads the sensors
# (the QTR-RC reads, up to a 2000 us timeout each, and the magnetometer's I2C read). An
# edge in that time counts when the loop polls again; at these speeds (a pulse is about
# 1 cm, 90 ms at D = 90) none is lost, but a count may reach its limit a few ms late.
encoders:
  poll_rate_hz: 1000
  # The disc turns with the wheel: the count is the wheel's rotation. slip is the fraction
  # of the rim's travel that the ground does not see (the body moves 1 - slip of it), so a
  # slipping wheel over-counts. Assumed 0 on the maze's floor; range 0-0.05.
  slip: 0.0
# Assumed: the paper gives no rate or accuracy for the overhead camera (section 2.3).
camera:
  rate_hz: 10
  position_noise_m: 0.003
  heading_noise_rad: 0.02
  # Host side: a robot seen within this distance of the cell its plan expects is taken to
  # be there. A plan request comes just after the body's middle crossed the border, and a
  # 10 Hz frame can be 0.1 s (1.1 cm at 0.11 m/s) old, plus 3 sigma of noise (0.9 cm).
  cell_tolerance_m: 0.025
  # With mode=image, the frames also go into the log (/camera/image, JPEG, with the lens on
  # /camera/calibration) this many times a second, at most rate_hz; 0: none.
  image_log_hz: 0
