defaults:
  - /schema/backend/base@_here_
  - /backend/common/run@_here_  # what every backend shares
  - _self_

# The real robot over its HC-05 (docs/real_robot.md). port: a device path (/dev/rfcomm0,
# /dev/cu.HC-05-DevB, COM5) or a pyserial URL (socket://HOST:PORT, loop://).
name: serial
port: /dev/rfcomm0
max_sim_time_s: 600       # wall-clock seconds on the real robot
# link.silence_s (3 s): nothing from the robot this long ends the run link_silent; the
# robot's own watchdog (link.watchdog_s, 2 s) stops its motors when the host falls silent.
