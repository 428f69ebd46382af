defaults:
  - /schema/lighting/base@_here_
  - _self_

name: office
ambient_td_us: 2.0e4   # fluorescent light
sensor_spread: 0.2
flicker_hz: 100
flicker_depth: 0.3
