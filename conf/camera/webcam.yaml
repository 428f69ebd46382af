# The overhead camera of the paper's host (sections 2.3, 2.5). The paper names no camera:
# every value here is an assumption, given with its plausible range and the reason for it.
defaults:
  - /schema/camera/base@_here_
  - _self_

name: webcam
# sim: frames rendered from the simulated kit (backend=sim with sensors.camera.mode=image);
# device:N (a camera) or a video file, read through cv2.VideoCapture by
# `python -m mazebot_lab.camera watch SOURCE`.
source: sim
# A file written by `python -m mazebot_lab.camera calibrate`: the lens the host assumes
# when it takes the maze and the pose from frames (null: the values below).
calibration: null
# A 1.2 Mpx webcam mode (4:3). Range: 640x480 to 1920x1440.
width_px: 1280
height_px: 960
# px: a typical webcam's 65 degree horizontal field of view at 1280 px (range 700-1300 px,
# 50-85 degrees). Square pixels; the principal point at the centre (null) or [cx, cy].
focal_px: 1000
principal_px: null
# OpenCV's k1, k2, p1, p2, k3: a webcam lens's mild barrel distortion (k1 -0.1 to 0).
distortion: [-0.03, 0.0, 0.0, 0.0, 0.0]
mount:
  # m: lens above the floor. null: high enough that the maze spans fill_fraction of the
  # frame the tighter way (a 4x4 maze about 1.1 m, a 16x16 one about 3.9 m: a stand arm or
  # a ceiling bracket).
  height_m: null
  fill_fraction: 0.8  # 0.6-0.9: a margin for tilt, turn and distortion
  x_m: null           # null: the optical axis meets the floor at the maze's centre
  y_m: null
  tilt_rad: 0.0       # 0-0.17 (10 degrees): a stand arm is set up by eye
  tilt_azimuth_rad: 0.0
  turn_rad: 0.0       # -0.17 to 0.17 about the vertical: the image's top edge stays north
# Exposure: grey level of a white (albedo 1) top face in the lamp light; auto exposure
# puts the brightest large surfaces (albedo 0.85 wall tops: 170) below saturation.
exposure_dn: 200
read_noise_dn: 2.0    # one sigma; webcams 1-4 grey levels
shot_noise_dn: 0.05   # variance per grey level (photon noise at a webcam's full well)
blur_px: 0.6          # Gaussian sigma of the lens and the demosaicing, 0.3-1.2 px
scene:
  floor_albedo: 0.30  # a grey lab floor or a board under the maze (0.15-0.45)
  wall_albedo: 0.85   # the kit's white partitions (0.75-0.9)
  post_albedo: 0.60   # bare aluminium seen off its specular direction (0.4-0.7)
  robot_albedo: 0.12  # the dark chassis and boards (0.05-0.25)
  card_albedo: 0.90   # the white card the marker is printed on
  marker_card_m: 0.052  # m: the 40 mm marker with a 6 mm white margin
  side_light: 0.55    # a vertical face under ceiling lamps gets about half a top face's light
  gradient: 0.3       # the lamp light falls off by this fraction across the maze (0-0.5)
  gradient_azimuth_rad: 0.0
  sun_gain: 0.0       # no sun: a sunlit patch adds this (1-2.5) times the lamp light
  sun_x_m: 0.0
  sun_y_m: 0.0
  sun_size_m: [0.5, 0.3]
  sun_angle_rad: 0.0
  sun_edge_m: 0.03    # the penumbra of a window frame's shadow
  glare_gain: 0.0     # a lamp's specular spot on a glossy floor (0-1.5)
  glare_x_m: 0.0
  glare_y_m: 0.0
  glare_radius_m: 0.05
