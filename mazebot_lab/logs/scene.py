"""Foxglove scene messages (``foxglove.SceneUpdate``, ``foxglove.FrameTransform``) as JSON.

They let a log open in Foxglove's 3D panel with the maze kit and the robot drawn: the
partitions and posts as cubes in the maze frame, the robot body as a cube locked to the
robot frame, and a transform maze -> robot per pose. Lengths in m, angles in rad.
"""

from __future__ import annotations

import math
from typing import Any

from mazebot_lab.geometry import CELL_M, PARTITION_THICKNESS_M, POST_M, WALL_HEIGHT_M, Pose
from mazebot_lab.logs.topics import MAZE_FRAME, ROBOT_FRAME
from mazebot_lab.maze.model import Maze

Json = dict[str, Any]
Rgba = tuple[float, float, float, float]

PARTITION_RGBA: Rgba = (0.95, 0.95, 0.95, 1.0)  # white, one uniform shade
POST_RGBA: Rgba = (0.70, 0.72, 0.76, 1.0)  # bare aluminium
FLOOR_RGBA: Rgba = (0.25, 0.25, 0.27, 1.0)
ROBOT_RGBA: Rgba = (0.15, 0.45, 0.85, 0.9)
TRAIL_RGBA: Rgba = (0.85, 0.15, 0.15, 1.0)
TRAIL_THICKNESS_M = 0.004
LINE_STRIP = 0  # foxglove.LinePrimitive type
FLOOR_THICKNESS_M = 0.002
# A partition spans the gap between two posts (the 170 mm board sits in the posts' slots).
PARTITION_SPAN_M = CELL_M - POST_M


def timestamp(log_time_ns: int) -> Json:
    sec, nsec = divmod(log_time_ns, 1_000_000_000)
    return {"sec": sec, "nsec": nsec}


def yaw_quaternion(theta_rad: float) -> Json:
    """A rotation by theta about +z (counter-clockwise seen from above)."""
    return {"x": 0.0, "y": 0.0, "z": math.sin(theta_rad / 2), "w": math.cos(theta_rad / 2)}


def cube(
    centre_m: tuple[float, float, float],
    size_m: tuple[float, float, float],
    rgba: Rgba,
    theta_rad: float = 0.0,
) -> Json:
    x, y, z = centre_m
    return {
        "pose": {"position": {"x": x, "y": y, "z": z}, "orientation": yaw_quaternion(theta_rad)},
        "size": {"x": size_m[0], "y": size_m[1], "z": size_m[2]},
        "color": {"r": rgba[0], "g": rgba[1], "b": rgba[2], "a": rgba[3]},
    }


def entity(
    log_time_ns: int,
    frame_id: str,
    entity_id: str,
    cubes: list[Json],
    frame_locked: bool = False,
    lines: list[Json] | None = None,
) -> Json:
    """A SceneEntity that lives for ever (lifetime 0) and holds cubes (and lines)."""
    # Foxglove's SceneEntity has one list per primitive; the unused ones are sent empty.
    return {
        "timestamp": timestamp(log_time_ns),
        "frame_id": frame_id,
        "id": entity_id,
        "lifetime": {"sec": 0, "nsec": 0},
        "frame_locked": frame_locked,
        "metadata": [],
        "arrows": [],
        "cubes": cubes,
        "spheres": [],
        "cylinders": [],
        "lines": lines or [],
        "triangles": [],
        "texts": [],
        "models": [],
    }


def scene_update(entities: list[Json]) -> Json:
    return {"deletions": [], "entities": entities}


def maze_scene(maze: Maze, log_time_ns: int = 0) -> Json:
    """The maze kit: a floor, a cube per partition and one per post."""
    half = WALL_HEIGHT_M / 2
    partitions = [
        cube(
            (b.midpoint_m[0], b.midpoint_m[1], half),
            (PARTITION_SPAN_M, PARTITION_THICKNESS_M, WALL_HEIGHT_M)
            if b.horizontal
            else (PARTITION_THICKNESS_M, PARTITION_SPAN_M, WALL_HEIGHT_M),
            PARTITION_RGBA,
        )
        for b in maze.borders()
        if b.wall
    ]
    posts = [
        cube((x, y, half), (POST_M, POST_M, WALL_HEIGHT_M), POST_RGBA) for x, y in maze.posts_m()
    ]
    width_m, height_m = maze.width * CELL_M, maze.height * CELL_M
    floor = cube(
        (width_m / 2, height_m / 2, -FLOOR_THICKNESS_M / 2),
        (width_m + POST_M, height_m + POST_M, FLOOR_THICKNESS_M),
        FLOOR_RGBA,
    )
    return scene_update(
        [
            entity(log_time_ns, MAZE_FRAME, "maze/floor", [floor]),
            entity(log_time_ns, MAZE_FRAME, "maze/partitions", partitions),
            entity(log_time_ns, MAZE_FRAME, "maze/posts", posts),
        ]
    )


def robot_scene(body_size_m: tuple[float, float, float], log_time_ns: int = 0) -> Json:
    """The robot body (length along x, width, height), drawn in the robot frame."""
    body = cube((0.0, 0.0, body_size_m[2] / 2), body_size_m, ROBOT_RGBA)
    return scene_update([entity(log_time_ns, ROBOT_FRAME, "robot/body", [body], frame_locked=True)])


def trail_scene(points: list[Pose], index: int, log_time_ns: int) -> Json:
    """One piece of the robot's trail as a line strip in the maze frame. Each piece is an
    entity of its own (``trail/<index>``), so Foxglove keeps them all and draws the path."""
    line = {
        "type": LINE_STRIP,
        "pose": {
            "position": {"x": 0.0, "y": 0.0, "z": 0.0},
            "orientation": yaw_quaternion(0.0),
        },
        "thickness": TRAIL_THICKNESS_M,
        "scale_invariant": False,
        "points": [{"x": p.x_m, "y": p.y_m, "z": 0.001} for p in points],
        "color": {"r": TRAIL_RGBA[0], "g": TRAIL_RGBA[1], "b": TRAIL_RGBA[2], "a": TRAIL_RGBA[3]},
        "colors": [],
        "indices": [],
    }
    return scene_update([entity(log_time_ns, MAZE_FRAME, f"trail/{index}", [], lines=[line])])


def frame_transform(log_time_ns: int, pose: Pose) -> Json:
    """Where the robot frame is in the maze frame."""
    return {
        "timestamp": timestamp(log_time_ns),
        "parent_frame_id": MAZE_FRAME,
        "child_frame_id": ROBOT_FRAME,
        "translation": {"x": pose.x_m, "y": pose.y_m, "z": 0.0},
        "rotation": yaw_quaternion(pose.theta_rad),
    }
