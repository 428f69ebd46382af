# Python logging of a run: the console shows each message as it is, the result line on
# stdout and the progress of long runs (logger mazebot_lab.progress) on stderr; the run
# directory's mazebot_lab.log keeps them all with time, logger and level.
# hydra.verbose=true (or a logger name) adds the debug messages.
version: 1
formatters:
  plain:
    format: "%(message)s"
  detailed:
    format: "[%(asctime)s][%(name)s][%(levelname)s] - %(message)s"
handlers:
  console:
    class: logging.StreamHandler
    formatter: plain
    stream: ext://sys.stdout
  progress:
    class: logging.StreamHandler
    formatter: plain
    stream: ext://sys.stderr
  file:
    class: logging.FileHandler
    formatter: detailed
    filename: ${hydra.runtime.output_dir}/${hydra.job.name}.log
root:
  level: INFO
  handlers: [console, file]
loggers:
  mazebot_lab.progress:
    handlers: [progress, file]
    propagate: false
disable_existing_loggers: false
