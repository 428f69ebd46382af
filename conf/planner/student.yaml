# A student's routine: planner.entry=PATH.py:function or planner.entry=module:function
defaults:
  - /schema/planner/base@_here_
  - _self_

name: student
entry: null  # required: planner.entry=PATH.py:function or module:function
sparse: false
