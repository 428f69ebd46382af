"""mazebot_lab: a config-driven lab for the educational maze robot of Skrabanek et al."""

__version__ = "0.1.0"
