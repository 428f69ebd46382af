defaults:
  - /schema/lighting/base@_here_
  - _self_

name: dark
ambient_td_us: 1.0e7   # no ambient infrared
sensor_spread: 0.0
