defaults:
  - /schema/backend/base@_here_
  - _self_

name: serial
port: /dev/rfcomm0
baudrate: 9600
max_sim_time_s: 600
