defaults:
  - /schema/backend/base@_here_
  - _self_

name: sim
physics_rate_hz: 200
max_sim_time_s: 300
link:
  latency_s: 0.02
  loss_rate: 0.0
record: true
