defaults:
  - /schema/backend/base@_here_
  - /backend/common/run@_here_  # what every backend shares
  - _self_

# The firmware (.elf, built from firmware/ for this config's tables) in simavr, its pins
# driven by the simulated world in lock step: one physics step per 16 MHz / physics_rate_hz
# AVR cycles (80000 at 200 Hz).
name: simavr
baudrate: 9600  # the UART's rate at the wire (the HC-05's): bytes enter one byte-time apart
uart: queue  # queue: in-process byte queues; pty: a pseudo-terminal, its path unique to the run
