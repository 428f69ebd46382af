# The paper's tables, run by the firmware's control core compiled for the host.
defaults:
  - paper
  - _self_

implementation: firmware
