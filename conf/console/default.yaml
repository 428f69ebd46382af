# The lab console: python -m mazebot_lab.console [run overrides] [console.port=0]
defaults:
  - /schema/console/base@_here_
  - _self_

host: 127.0.0.1  # serve this machine only; another address exposes the console to the network
port: 8765  # 0 picks a free port
# The planners offered in the page; planner=student planner.entry=... adds the student's.
planners: [bfs, dijkstra, astar]
runs_dir: outputs/console  # relative to the directory the console was started in
