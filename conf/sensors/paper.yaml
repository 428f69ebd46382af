# Sensor noise profile calibrated to the paper (sections 3.1-3.3, Table 3).
defaults:
  - /schema/sensors/base@_here_
  - _self_

name: paper
reflectance:
  mode: "on"                 # on | on_and_off (emitters-off reading subtracted)
  rate_hz: 20
  timeout_us: 2000
  resolution_us: 4
  read_noise_us: 3
  gain_spread: 0.03
  max_range_m: 0.40
  beam_half_angle_rad: 0.26
  partition_intercept_us: 0
  partition_slope_us_per_cm: 15.2
  partition_far_slope_us_per_cm: 60
  partition_linear_max_cm: 32
  post_mean_us: 12
  post_spread_us: 10
magnetometer:
  rate_hz: 20
  noise_uT: 4
  range_uT: 800
encoders:
  poll_rate_hz: 1000
  slip: 0.0
camera:
  rate_hz: 10
  position_noise_m: 0.003
  heading_noise_rad: 0.02
