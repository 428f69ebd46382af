# A run: pick one option per group, override anything on the command line.
defaults:
  - run_schema
  - maze: lab3
  - lighting: standard
  - sensors: paper
  - landmarks: type_a
  - localization: y_and_posts
  # after localization: controller=yaw_tolerant sets localization keys of its own
  - controller: yaw_tolerant
  - planner: bfs
  - robot: paper
  - backend: sim
  - console: default
  # every assumed model value with its range (read by +experiment=sensitivity)
  - assumptions: paper
  - camera: webcam
  # sweeps: a job whose config does not compose is recorded (outcome error), not fatal
  - override hydra/sweeper: mazebot_basic
  # the result line and progress through logging (also into the run's mazebot_lab.log)
  - override hydra/job_logging: mazebot_lab
  - override hydra/help: mazebot_lab
  - _self_

seed: 0
dry_run: false
overwrite: false  # true: replace a run already in the run directory

hydra:
  run:
    dir: outputs/${now:%Y-%m-%d}/${now:%H-%M-%S-%f}_${maze.name}
  sweep:
    dir: multirun/${now:%Y-%m-%d}/${now:%H-%M-%S-%f}
    subdir: ${hydra.job.num}_${path_safe:${hydra.job.override_dirname}}
  # Hydra ends callbacks in reverse order: the progress bar closes, with the last count,
  # before the results table is announced.
  callbacks:
    aggregate:
      _target_: mazebot_lab.sweep.callback.AggregateResults
    progress:
      _target_: mazebot_lab.sweep.callback.SweepProgress
  job:
    name: mazebot_lab
    chdir: false
    config:
      override_dirname:
        kv_sep: "="
        item_sep: ","
