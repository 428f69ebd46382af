# python -m mazebot_lab --help (and mazebot-lab --help)
app_name: mazebot_lab
header: |-
  mazebot_lab: plan, drive and record the educational maze robot of Skrabanek et al. in
  simulation (a pymunk world of the maze kit, the robot's sensors and its two-level
  control), one run or a sweep of many. Each run writes summary.json, run.mcap (open it in
  Foxglove) and trajectory.png into its run directory.

  Usage: python -m mazebot_lab [KEY=VALUE ...]        (or: mazebot-lab [KEY=VALUE ...])
         python -m mazebot_lab -m KEY=A,B 'seed=range(N)' ...   (a sweep)
footer: |-
  Companion commands: python -m mazebot_lab.report DIR, python -m mazebot_lab.replay RUN.mcap,
  python -m mazebot_lab.logs info|recover|layout, python -m mazebot_lab.aggregate SWEEP_DIR.
  Exit status: 0 when the run was carried out (whatever its outcome), 2 for bad input.
template: |-
  ${hydra.help.header}

  Config groups (pick one option each: GROUP=OPTION):
    maze          lab1 lab2 lab3 lab4 lab5, file (maze.path=PATH: .txt .map .num .maz),
                  image (maze.path=PHOTO: the overhead camera's view)
    planner       bfs dijkstra astar, student (planner.entry=FILE.py:function),
                  process (planner.command='PROGRAM ARGS': JSON on stdin and stdout)
    controller    yaw_tolerant (default), paper (the paper read literally), python firmware
                  (the default's tables on either implementation)
    localization  y_and_posts (this paper's border detection), y_and_z (the 2016 system's)
    lighting      dark standard office sunlight
    sensors       paper (sensors.reflectance.mode=on|on_and_off)
    landmarks     type_a type_b
    robot         paper
    backend       sim, replay (backend.log=RUN.mcap), serial, simavr
    camera        webcam (the overhead camera: intrinsics, mounting, exposure, noise)
    console       default (python -m mazebot_lab.console: host, port, planners offered)
    assumptions   paper (every assumed model value with its range, for the sensitivity study)
    +experiment   paper_results competition_mazes lighting_study localization_study
                  planner_grading calibration sensitivity paper_region (studies to run
                  with -m)

  Other keys: seed=N  dry_run=true  live=true (serve the run to Foxglove)
              task.start=[x,y] task.heading=N|E|S|W task.target=[x,y]
              backend.max_sim_time_s=S  hydra.run.dir=DIR  hydra.verbose=true

  Examples:
    python -m mazebot_lab                                    # lab3, standard lighting
    python -m mazebot_lab maze=lab5 lighting=sunlight sensors.reflectance.mode=on_and_off
    python -m mazebot_lab maze=lab3 dry_run=true             # plan and convert only
    python -m mazebot_lab maze=file maze.path=mazes/apec2017.txt planner=student \
        planner.entry=my_plan.py:plan
    python -m mazebot_lab live=true                          # watch it in Foxglove
    python -m mazebot_lab -m maze=lab1,lab2 'seed=range(20)' hydra/launcher=joblib
    python -m mazebot_lab -m +experiment=lighting_study

  Show the composed config: --cfg job (add --package GROUP for one group).
  Hydra's own options: --hydra-help.

  ${hydra.help.footer}
