# What every backend shares: each backend option lists this file in its defaults and sets
# its own values after it. The schema (mazebot_lab/config/schema.py BackendConfig) has no
# values of its own.
physics_rate_hz: 200     # Hz: pymunk steps (sim, simavr, and the serial backend's stand-in)
max_sim_time_s: 300      # s: a run that has not ended by then ends max_time
port: null               # backend=serial: a device path or a pyserial URL
baudrate: 9600           # the HC-05's rate: the link's bytes, simulated or real
uart: queue              # backend=simavr: queue (in-process) or pty (/dev/pts/N, per run)
log: null                # backend=replay: the MCAP log to replay
record: true             # write run.mcap
log_compression: lz4     # run.mcap's chunks: lz4 (fast), zstd (a fifth smaller) or none
# Log time = this date + sim time (Foxglove shows a date; the same seed, the same log).
log_epoch: "2026-01-01T00:00:00Z"
live_port: 8765          # live=true: Foxglove's WebSocket server on 127.0.0.1 (0: any free)
live_speed: 1.0          # live=true: sim seconds per wall second (0: as fast as it runs)
# backend=serial (docs/real_robot.md): opening is tried connect_attempts times, retry_delay_s
# apart, each given connect_timeout_s; so is the handshake.
connect_timeout_s: 5.0
connect_attempts: 3
retry_delay_s: 1.0
max_robot_resets: 1      # resets handshaken again and replanned; one more ends the run
standin: false           # true: a simulated robot on a local socket:// (set port: null)
standin_speed: 1.0       # the stand-in's and the host's clock, times real time
# The link (docs/link_protocol.md); its rate is baudrate above.
link:
  latency_s: 0.02        # sim: from the last bit sent to the bytes' arrival
  loss_rate: 0.0         # sim: the share of frames lost whole (drawn per frame)
  corruption_rate: 0.0   # sim: the share of bytes with one bit flipped (per byte)
  telemetry_every: 2     # control ticks per telemetry frame (0: no telemetry)
  tx_budget: 0           # bytes the robot sends in a tick at most; 0: baudrate / 10 per tick
  watchdog_s: 2.0        # robot: the host unheard this long stops the motors (0: off)
  silence_s: 3.0         # host: the robot unheard this long is silent
  heartbeat_s: 0.5       # either side: nothing else sent this long, a heartbeat
  resend_s: 0.4          # either side: an unacknowledged frame is sent again after this
  max_resends: 20        # then given up (0: never)
