# A disc magnet standing on its axis (vertical dipole): strongest on z.
defaults:
  - /schema/landmarks/base@_here_
  - _self_

type: type_b
moment_Am2: 0.3
depth_m: 0.005
orientation: vertical
borders: all
earth_field_uT: [0.0, 20.0, -45.0]
