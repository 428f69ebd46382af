"""The lab console: a local web page where a student picks the target, starts a run and
watches the robot (``python -m mazebot_lab.console [overrides]``)."""
