# lab3: 6 x 6 cells of the kit; S marks the start, G the target.
defaults:
  - /schema/maze/base@_here_
  - /maze/kit/paper@_here_  # the kit's partitions
  - _self_

name: lab3
description: 6x6 teaching maze with 3 loops; three shortest paths of 12 steps from the start to the target
start: [0, 0]
heading: N
target: [3, 3]
layout: |
  o---o---o---o---o---o---o
  |       |               |
  o   o---o   o   o---o---o
  |           |   |       |
  o   o---o   o   o   o   o
  |   |       | G     |   |
  o   o---o   o---o---o   o
  |                   |   |
  o---o---o---o---o---o   o
  |                       |
  o   o---o---o---o   o   o
  | S                     |
  o---o---o---o---o---o---o
