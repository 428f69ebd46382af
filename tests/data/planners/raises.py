"""Divides by zero while planning."""


def plan(adjacency, start, target):
    return [start, target, 1 / 0]
