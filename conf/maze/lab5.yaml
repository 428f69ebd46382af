# lab5: 8 x 8 cells of the kit; S marks the start, G the target.
defaults:
  - /schema/maze/base@_here_
  - /maze/kit/paper@_here_  # the kit's partitions
  - _self_

name: lab5
description: 8x8 teaching maze with 5 loops; three shortest paths of 30 steps from the start to the target
start: [0, 0]
heading: N
target: [4, 4]
layout: |
  o---o---o---o---o---o---o---o---o
  |                               |
  o   o   o   o   o---o---o---o   o
  |   |   |           |       |   |
  o   o   o---o---o   o   o   o   o
  |   |       |           |       |
  o   o---o   o---o   o---o---o   o
  |       |       | G |           |
  o---o   o---o   o---o   o   o   o
  |           |           |       |
  o   o---o---o---o---o   o   o   o
  |       |       |           |   |
  o---o---o   o   o   o---o---o---o
  |       |   |   |               |
  o   o   o   o   o---o---o---o   o
  | S |       |                   |
  o---o---o---o---o---o---o---o---o
