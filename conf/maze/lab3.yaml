# lab3: 6 x 6, two loops around the middle so several shortest paths exist.
defaults:
  - /schema/maze/base@_here_
  - _self_

name: lab3
description: 6x6 teaching maze with two loops
start: [0, 0]
heading: N
target: [3, 3]
layout: |
  o---o---o---o---o---o---o
  |           |           |
  o   o---o   o   o---o   o
  |   |               |   |
  o   o   o---o---o   o   o
  |       |       |       |
  o---o   o   o   o   o---o
  |       |   |   |       |
  o   o---o   o---o---o   o
  |                   |   |
  o   o---o---o---o   o   o
  | S |               |   |
  o---o---o---o---o---o---o
