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
  rate_hz: 20                # Hz
  timeout_us: 2000           # us: readings clip here (no light seen)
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
  rate_hz: 20                # Hz
  noise_uT: 4                # uT, one sigma per axis
  range_uT: 800              # uT: readings clip to +-range_uT
  # uT per sensor axis (x, y, z): the robot's own hard iron, assumed calibrated out (its
  # range: conf/assumptions/paper.yaml)
  offset_uT: [0.0, 0.0, 0.0]
# Section 3.3: pulses are counted by polling the pins in the main loop. Assumed: the loop
# polls about every millisecond between control ticks, so at these speeds (a pulse is about
# 1 cm) no pulse is missed; a slower poll misses pulses when the wheel passes more than one
# segment between polls.
encoders:
  poll_rate_hz: 1000
  slip: 0.0                  # fraction of the wheel's ground travel the count loses
# Assumed: the paper gives no rate or accuracy for the overhead camera (section 2.3).
camera:
  rate_hz: 10
  position_noise_m: 0.003
  heading_noise_rad: 0.02
  # Host side: a robot seen within this distance of the cell its plan expects is taken to
  # be there. A plan request comes just after the body's middle crossed the border, and a
  # 10 Hz frame can be 0.1 s (1.1 cm at 0.11 m/s) old, plus 3 sigma of noise (0.9 cm).
  cell_tolerance_m: 0.025
