defaults:
  - /schema/lighting/base@_here_
  - _self_

name: standard
ambient_td_us: 1.0e5   # the paper's standardised lighting: little infrared
sensor_spread: 0.1
