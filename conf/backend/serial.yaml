defaults:
  - /schema/backend/base@_here_
  - _self_

# The real robot over its HC-05 (docs/real_robot.md). port: a device path (/dev/rfcomm0,
# /dev/cu.HC-05-DevB, COM5) or a pyserial URL (socket://HOST:PORT, loop://).
name: serial
port: /dev/rfcomm0
baudrate: 9600
max_sim_time_s: 600       # wall-clock seconds on the real robot
connect_timeout_s: 5.0    # opening the port (RFCOMM connects then), and each handshake attempt
connect_attempts: 3       # opening the port and the handshake, each
retry_delay_s: 1.0
max_robot_resets: 1       # resets handshaken again and replanned; one more ends the run
# link.silence_s (3 s): nothing from the robot this long ends the run link_silent; the
# robot's own watchdog (link.watchdog_s, 2 s) stops its motors when the host falls silent.
standin: false            # true: a simulated robot on a local socket:// (set port: null)
standin_speed: 1.0        # the stand-in's and the host's clock, times real time
