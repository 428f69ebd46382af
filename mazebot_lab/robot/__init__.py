"""The robot's onboard control logic: frames, supervisor, executive, border detection, tables.

The package imports nothing itself, so the link's messages can take Table 1's codes from
``robot.actions`` while the supervisor takes the messages from ``link``.
"""
