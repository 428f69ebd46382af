# @package _global_
# Where the paper's controller, read literally, is as reliable as section 7 says: its success
# rate over a grid of the two assumptions the sensitivity study ranks first for its missed
# borders (the magnetometer's mount along the body and the range of the posts' glint), each
# across its plausible range (conf/assumptions/paper.yaml), the others nominal, on every lab
# maze under the standardised lighting.
# python -m mazebot_lab -m +experiment=paper_region
# Report (the success rate as a grid of the two keys):
# python -m mazebot_lab.report multirun/paper_region/<date>
defaults:
  - override /controller: paper
  - override /lighting: standard
  - override /hydra/launcher: joblib

backend:
  record: false        # the grid reads summary.json only
  max_sim_time_s: 180  # a lab run takes under 90 s of simulated time

hydra:
  sweep:
    dir: multirun/paper_region/${now:%Y-%m-%d_%H-%M-%S-%f}
  sweeper:
    params:
      robot.magnetometer_x_m: 0.0,0.0125,0.025,0.0375,0.05        # m ahead of the centre
      sensors.reflectance.post_glint_range_m: 0.05,0.075,0.1,0.125,0.15  # m
      maze: lab1,lab2,lab3,lab4,lab5
      seed: range(2)
