# lab1: 4 x 4 cells of the kit; S marks the start, G the target.
defaults:
  - /schema/maze/base@_here_
  - /maze/kit/paper@_here_  # the kit's partitions
  - _self_

name: lab1
description: 4x4 first teaching maze with 2 loops; three shortest paths of 10 steps from the start to the target
start: [0, 0]
heading: N
target: [3, 3]
layout: |
  o---o---o---o---o
  |             G |
  o---o---o---o   o
  |           |   |
  o   o   o   o   o
  |   |       |   |
  o   o   o   o   o
  | S |           |
  o---o---o---o---o
