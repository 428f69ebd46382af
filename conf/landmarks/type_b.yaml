# Type B: a small disc magnet under the middle of every border, lying flat (axis and
# north pole up): a point dipole. Strong on z right above it, but its y dip narrows
# quickly when the robot drives off the corridor's middle (no length along the border).
# Moment, depth, length and the Earth's field are assumed: their ranges are in
# conf/assumptions/paper.yaml.
defaults:
  - /schema/landmarks/base@_here_
  - _self_

type: type_b
moment_Am2: 0.4             # A m^2 (a 20 x 5 mm NdFeB disc has ~1.5)
depth_m: 0.005              # m: the magnet's centre below the floor surface
orientation: vertical       # vertical | along_border | across_border
length_m: 0.0               # m: a point dipole
segments: 1
borders: all                # all | open (only borders without a partition)
earth_field_uT: [0.0, 20.0, -45.0]  # uT, maze frame (x east, y north, z up)
clutter:
  sources_per_cell: 0.0     # mean number of stray sources per cell (Poisson)
  moment_Am2: 0.05          # A m^2: the strongest (each gets 0.5..1 of it)
  depth_m: 0.003            # m below the floor surface
  tilt_rad: 0.3             # rad: one-sigma tilt of their moments from vertical
