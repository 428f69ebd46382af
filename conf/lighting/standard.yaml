# The paper's standardised lighting: lamps with little infrared. A partition at 8 cm
# (about 122 us) reads under 1 us shorter than in the dark.
# Levels are assumed (the paper gives none): their ranges are in conf/assumptions/paper.yaml.
defaults:
  - /schema/lighting/base@_here_
  - _self_

name: standard
ambient_td_us: 1.0e5      # us: emitter-off decay time in the diffuse light
sensor_spread: 0.1        # relative spread of the diffuse level between sensors (lognormal sigma)
window_azimuth_rad: null  # no window
# The window's light (unused without a window: lighting=sunlight gives its reasons).
window_elevation_rad: 0.6
direct_td_us: null
direct_half_power_rad: 0.5
wall_height_m: 0.100
flicker_hz: 0
flicker_depth: 0
