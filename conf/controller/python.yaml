# @package _global_
# The default controller (yaw_tolerant) run by the Python onboard controller.
defaults:
  - /controller/yaw_tolerant
  - _self_

controller:
  implementation: python
