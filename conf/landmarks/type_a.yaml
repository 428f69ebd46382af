# Type A landmarks (Skrabanek and Vodicka 2016): a bar magnet under the middle of every
# cell border, its long side parallel to the border. Its field is not published: it is
# modelled as a dipole whose strength puts y below -300 uT within about 2 cm of the border.
defaults:
  - /schema/landmarks/base@_here_
  - _self_

type: type_a
moment_Am2: 0.5
depth_m: 0.005
orientation: along_border
borders: all
earth_field_uT: [0.0, 20.0, -45.0]
clutter:
  sources_per_cell: 0.0
  moment_Am2: 0.0
  depth_m: 0.02
