defaults:
  - /schema/backend/base@_here_
  - _self_

name: simavr
physics_rate_hz: 200
max_sim_time_s: 300
