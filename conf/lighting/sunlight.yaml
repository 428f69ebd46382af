defaults:
  - /schema/lighting/base@_here_
  - _self_

name: sunlight
ambient_td_us: 150     # diffuse sunlight through a window
sensor_spread: 0.2
window_azimuth_rad: 0.0   # light comes from the east
window_elevation_rad: 0.6
direct_td_us: 25       # a sensor looking into the sun
wall_height_m: 0.100
