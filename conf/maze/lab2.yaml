# lab2: 5 x 5 cells of the kit; S marks the start, G the target.
defaults:
  - /schema/maze/base@_here_
  - /maze/kit/paper@_here_  # the kit's partitions
  - _self_

name: lab2
description: 5x5 teaching maze with 3 loops; four shortest paths of 16 steps from the start to the target
start: [0, 0]
heading: N
target: [2, 2]
layout: |
  o---o---o---o---o---o
  |                   |
  o   o---o   o---o   o
  |       |           |
  o   o   o---o---o   o
  |   |   | G     |   |
  o---o   o   o   o   o
  |       |           |
  o   o---o   o---o   o
  | S |               |
  o---o---o---o---o---o
