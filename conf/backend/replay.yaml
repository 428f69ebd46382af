defaults:
  - /schema/backend/base@_here_
  - _self_

name: replay
log: null  # required: backend.log=RUN.mcap
