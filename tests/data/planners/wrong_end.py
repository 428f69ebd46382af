"""Never gets going: the plan ends where it starts."""


def plan(adjacency, start, target):
    return [start]
