# A maze read from a file: maze=file maze.path=PATH (.txt/.map text, .num, 256-byte .maz).
# A relative path is taken from the directory the run was started in. The maze is named
# after the file unless maze.name is set.
defaults:
  - /schema/maze/base@_here_
  - /maze/kit/paper@_here_  # the kit's partitions
  - _self_

name: file
description: a maze read from maze.path
path: null  # required: maze.path=PATH
format: auto  # auto (by extension, else by content) | text | num | maz
byte_order: auto  # .maz only: auto | xy (index x*16+y) | yx (index y*16+x)
