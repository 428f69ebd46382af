# @package _global_
# The default controller (yaw_tolerant) run by the firmware's control core built for the
# host (controller.implementation=firmware).
defaults:
  - /controller/yaw_tolerant
  - _self_

controller:
  implementation: firmware
