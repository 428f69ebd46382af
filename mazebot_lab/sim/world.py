"""The maze's static geometry in pymunk: partitions and posts as boxes, in the maze frame.

Metres; origin at the centre of the south-west post; x east, y north. Every shape hangs
on ``space.static_body`` and carries its material as ``collision_type`` so contacts and
sensor rays can tell white partitions from bare aluminium posts.
"""

from __future__ import annotations

import pymunk

from mazebot_lab.geometry import CELL_M, PARTITION_THICKNESS_M, POST_M
from mazebot_lab.maze.model import Maze

PARTITION = 1  # white painted, diffuse
POST = 2  # bare aluminium, specular
MATERIALS = (PARTITION, POST)

# Shapes in this filter group are skipped by the sensor rays: the robot's own body shapes
# should carry ``pymunk.ShapeFilter(group=ROBOT_GROUP)`` so a sensor on the body's face
# does not see the body itself.
ROBOT_GROUP = 1
SENSOR_FILTER = pymunk.ShapeFilter(group=ROBOT_GROUP)

# A partition fills the gap between the posts' faces (it slots into their tracks).
PARTITION_LENGTH_M = CELL_M - POST_M


def _box(
    space: pymunk.Space, x0_m: float, y0_m: float, x1_m: float, y1_m: float, material: int
) -> pymunk.Poly:
    shape = pymunk.Poly(space.static_body, [(x0_m, y0_m), (x1_m, y0_m), (x1_m, y1_m), (x0_m, y1_m)])
    shape.collision_type = material
    shape.friction = 0.6
    shape.elasticity = 0.0
    return shape


def build_space(maze: Maze, partition_thickness_m: float = PARTITION_THICKNESS_M) -> pymunk.Space:
    """A pymunk space holding every partition and post of ``maze`` as static boxes."""
    space = pymunk.Space()
    half_post = POST_M / 2
    half_thick = partition_thickness_m / 2
    shapes: list[pymunk.Shape] = [
        _box(space, x - half_post, y - half_post, x + half_post, y + half_post, POST)
        for x, y in maze.posts_m()
    ]
    for border in maze.borders():
        if not border.wall:
            continue
        mx, my = border.midpoint_m
        half_len = PARTITION_LENGTH_M / 2
        if border.horizontal:
            shapes.append(
                _box(
                    space, mx - half_len, my - half_thick, mx + half_len, my + half_thick, PARTITION
                )
            )
        else:
            shapes.append(
                _box(
                    space, mx - half_thick, my - half_len, mx + half_thick, my + half_len, PARTITION
                )
            )
    space.add(*shapes)
    return space
