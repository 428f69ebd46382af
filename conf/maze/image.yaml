# A maze read from an overhead photo of the kit: maze=image maze.path=PHOTO (.png, .jpg, ...).
# The walls come from the extractor (python -m mazebot_lab.camera extract); the start is the
# cell the robot stands in when it is in the photo. The lens is the run's camera config's.
defaults:
  - /schema/maze/base@_here_
  - /maze/kit/paper@_here_  # the kit's partitions
  - _self_

name: image
description: a maze read from an overhead photo at maze.path
path: docs/figures/camera_photo.png  # the README's example photo; maze.path=PHOTO for yours
format: auto
