defaults:
  - /schema/backend/base@_here_
  - _self_

name: sim
physics_rate_hz: 200
max_sim_time_s: 300
link:
  latency_s: 0.02
  loss_rate: 0.0
  corruption_rate: 0.0
  telemetry_every: 2
  tx_budget: 0
  watchdog_s: 2.0
  silence_s: 3.0
  heartbeat_s: 0.5
  resend_s: 0.4
  max_resends: 20
record: true
