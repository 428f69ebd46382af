# The paper's tables, run by the Python onboard controller.
defaults:
  - paper
  - _self_

implementation: python
