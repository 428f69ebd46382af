# No ambient infrared: the sensors read the emitters' light only (the paper's calibration
# experiments, section 3.1, were done "without any ambient light").
defaults:
  - /schema/lighting/base@_here_
  - _self_

name: dark
ambient_td_us: 1.0e7      # us: emitter-off decay time in the diffuse light (far beyond the 2000 us timeout)
sensor_spread: 0.0        # relative spread of the diffuse level between sensors
window_azimuth_rad: null  # no window
# The window's light (unused without a window: lighting=sunlight gives its reasons).
window_elevation_rad: 0.6
direct_td_us: null
direct_half_power_rad: 0.5
wall_height_m: 0.100
flicker_hz: 0
flicker_depth: 0
