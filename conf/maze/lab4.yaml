# lab4: 7 x 7 cells of the kit; S marks the start, G the target.
defaults:
  - /schema/maze/base@_here_
  - /maze/kit/paper@_here_  # the kit's partitions
  - _self_

name: lab4
description: 7x7 teaching maze with 4 loops; two shortest paths of 20 steps from the start to the target
start: [0, 0]
heading: N
target: [3, 3]
layout: |
  o---o---o---o---o---o---o---o
  |                           |
  o   o   o   o---o   o---o   o
  |   |       |   |   |       |
  o   o---o---o   o   o   o   o
  |       |       |       |   |
  o   o   o   o   o---o---o   o
  |   |   |   | G             |
  o   o   o---o---o   o---o---o
  |   |           |   |       |
  o---o   o   o   o   o   o   o
  |       |   |   |       |   |
  o   o   o---o   o---o---o   o
  | S             |           |
  o---o---o---o---o---o---o---o
