"""plan is a list, not a function."""

plan = [0, 1, 2]
