defaults:
  - /schema/backend/base@_here_
  - /backend/common/run@_here_  # what every backend shares
  - _self_

name: replay
log: null  # required: backend.log=RUN.mcap
