# A run: pick one option per group, override anything on the command line.
defaults:
  - run_schema
  - maze: lab3
  - lighting: standard
  - sensors: paper
  - landmarks: type_a
  - controller: paper
  - localization: y_and_posts
  - planner: bfs
  - robot: paper
  - backend: sim
  # sweeps: a job whose config does not compose is recorded (outcome error), not fatal
  - override hydra/sweeper: mazebot_basic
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
  callbacks:
    progress:
      _target_: mazebot_lab.sweep.callback.SweepProgress
    aggregate:
      _target_: mazebot_lab.sweep.callback.AggregateResults
  job:
    chdir: false
    config:
      override_dirname:
        kv_sep: "="
        item_sep: ","
