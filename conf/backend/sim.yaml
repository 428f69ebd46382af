# The pymunk world, the sensor models and the onboard controller (python or the firmware's
# core), the link between it and the host carrying the protocol's bytes at backend.baudrate.
defaults:
  - /schema/backend/base@_here_
  - /backend/common/run@_here_  # what every backend shares
  - _self_

name: sim
