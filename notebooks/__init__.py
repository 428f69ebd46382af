"""The analysis notebooks (jupytext percent files), shipped as mazebot_lab.notebooks.

They are run by ``python -m mazebot_lab.report``, not imported.
"""
