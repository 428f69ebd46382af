# Type A landmarks (Skrabanek and Vodicka 2016): a bar magnet under the middle of every
# cell border, its long side parallel to the border. Its field is not published; it is
# modelled as a block magnetised through its thickness (north pole up), as a row of
# dipoles along its length. A vertical moment is the one that dips on the sensor's
# forward (y) axis in both directions of travel: negative while approaching, positive
# after passing, with a strong z peak right above it (a horizontal moment would flip sign
# with the direction of travel). Calibrated (calibration/border.py) so that y < -300 uT
# for about 4 cm around each crossing, centred on the side sensors passing the posts,
# up to 3 cm off the corridor's middle.
# Moment, depth, length and the Earth's field are assumed: their ranges are in
# conf/assumptions/paper.yaml.
defaults:
  - /schema/landmarks/base@_here_
  - _self_

type: type_a
moment_Am2: 0.6             # A m^2: total moment (a ferrite bar of 80 x 10 x 5 mm has ~1)
depth_m: 0.005              # m: the magnet's centre below the floor surface
orientation: vertical       # vertical | along_border | across_border
length_m: 0.08              # m: along the border
segments: 5                 # dipoles along the length
borders: all                # all | open (only borders without a partition)
earth_field_uT: [0.0, 20.0, -45.0]  # uT, maze frame (x east, y north, z up): mid-latitudes
clutter:
  sources_per_cell: 0.0     # mean number of stray sources per cell (Poisson); raise to study z
  moment_Am2: 0.05          # A m^2: the strongest (each gets 0.5..1 of it): a steel screw, a fitting
  depth_m: 0.003            # m below the floor surface
  tilt_rad: 0.3             # rad: one-sigma tilt of their moments from vertical
