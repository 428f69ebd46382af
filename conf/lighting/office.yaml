# Fluorescent office light: more infrared than the standard lighting, flickering at twice
# the mains frequency. Still far weaker than the emitters at maze distances.
# Levels are assumed (the paper gives none): their ranges are in conf/assumptions/paper.yaml.
defaults:
  - /schema/lighting/base@_here_
  - _self_

name: office
ambient_td_us: 2.0e4      # us: emitter-off decay time in the diffuse light
sensor_spread: 0.2        # relative spread of the diffuse level between sensors (lognormal sigma)
window_azimuth_rad: null  # no window
# The window's light (unused without a window: lighting=sunlight gives its reasons).
window_elevation_rad: 0.6
direct_td_us: null
direct_half_power_rad: 0.5
wall_height_m: 0.100
flicker_hz: 100           # Hz: twice the 50 Hz mains
flicker_depth: 0.3        # the diffuse level swings +-30 %
