# Sunlight through a window (the paper's known failure, section 7): its infrared is as
# strong as the emitters' own reflections, so every td shrinks, and a sensor looking
# toward the window reads below the 60 us front-stop threshold even in open space.
# Walls 100 mm tall cast shadows: a sensor with a wall between it and the window, within
# (wall_height_m - sensor height) / tan(window_elevation_rad), gets no direct light.
# Levels are assumed (the paper gives none): their ranges are in conf/assumptions/paper.yaml.
defaults:
  - /schema/lighting/base@_here_
  - _self_

name: sunlight
ambient_td_us: 150        # us: emitter-off decay time in the diffuse daylight (every sensor)
sensor_spread: 0.2        # relative spread of the diffuse level between sensors (lognormal sigma)
window_azimuth_rad: 0.0   # rad, maze frame: the light comes from the east (+x)
window_elevation_rad: 0.6 # rad: the sun 34 degrees above the horizon (shadows ~12 cm long)
# us: emitter-off decay time of a sensor looking straight at the window. As much infrared
# as its own emitter's reflection from a partition 3.4 cm away (td 50 us); with the diffuse
# light such a sensor reads about 37 us in open space, below the 60 us front stop.
direct_td_us: 50
direct_half_power_rad: 0.5 # rad: 29 degrees off the window a sensor gets half the direct light
wall_height_m: 0.100      # m: partitions and posts
flicker_hz: 0
flicker_depth: 0
