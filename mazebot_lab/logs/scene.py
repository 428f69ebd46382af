"""Foxglove's messages for a run: the 3D scene, the robot's transform, events, camera poses.

They are foxglove-sdk's typed messages (protobuf, Foxglove's official schemas): the maze
kit's partitions and posts as cubes in the maze frame, the robot body as a cube locked to
the robot frame, a transform maze -> robot per pose, the trail as one line strip holding
the whole path so far (complete on its own, so a seek shows it whole). Lengths in m, angles
in rad, times in ns of log time.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from foxglove.messages import (
    CameraCalibration,
    Color,
    CompressedImage,
    CubePrimitive,
    FrameTransform,
    LinePrimitive,
    LinePrimitiveLineType,
    Log,
    LogLevel,
    Point3,
    PoseInFrame,
    Quaternion,
    SceneEntity,
    SceneUpdate,
    Timestamp,
    Vector3,
)
from foxglove.messages import Pose as FoxglovePose

from mazebot_lab.geometry import CELL_M, PARTITION_THICKNESS_M, POST_M, WALL_HEIGHT_M, Pose
from mazebot_lab.logs.topics import CAMERA_FRAME, MAZE_FRAME, ROBOT_FRAME
from mazebot_lab.maze.model import Maze

Rgba = tuple[float, float, float, float]

PARTITION_RGBA: Rgba = (0.95, 0.95, 0.95, 1.0)  # white, one uniform shade
POST_RGBA: Rgba = (0.70, 0.72, 0.76, 1.0)  # bare aluminium
FLOOR_RGBA: Rgba = (0.25, 0.25, 0.27, 1.0)
ROBOT_RGBA: Rgba = (0.15, 0.45, 0.85, 0.9)
TRAIL_RGBA: Rgba = (0.85, 0.15, 0.15, 1.0)
TRAIL_THICKNESS_M = 0.004
TRAIL_ENTITY = "trail"
FLOOR_THICKNESS_M = 0.002
# A partition spans the gap between two posts (the 170 mm board sits in the posts' slots).
PARTITION_SPAN_M = CELL_M - POST_M
# Events that mean the run went wrong show as warnings in Foxglove's Log panel.
WARNING_EVENTS = frozenset({"collision", "front_stop", "link_lost"})


def timestamp(log_time_ns: int) -> Timestamp:
    sec, nsec = divmod(log_time_ns, 1_000_000_000)
    return Timestamp(sec=sec, nsec=nsec)


def yaw_quaternion(theta_rad: float) -> Quaternion:
    """A rotation by theta about +z (counter-clockwise seen from above)."""
    return Quaternion(x=0.0, y=0.0, z=math.sin(theta_rad / 2), w=math.cos(theta_rad / 2))


def _color(rgba: Rgba) -> Color:
    return Color(r=rgba[0], g=rgba[1], b=rgba[2], a=rgba[3])


def _pose(x_m: float, y_m: float, z_m: float, theta_rad: float = 0.0) -> FoxglovePose:
    return FoxglovePose(
        position=Vector3(x=x_m, y=y_m, z=z_m), orientation=yaw_quaternion(theta_rad)
    )


def cube(
    centre_m: tuple[float, float, float], size_m: tuple[float, float, float], rgba: Rgba
) -> CubePrimitive:
    return CubePrimitive(
        pose=_pose(*centre_m),
        size=Vector3(x=size_m[0], y=size_m[1], z=size_m[2]),
        color=_color(rgba),
    )


def entity(
    log_time_ns: int,
    frame_id: str,
    entity_id: str,
    cubes: Sequence[CubePrimitive] = (),
    lines: Sequence[LinePrimitive] = (),
    frame_locked: bool = False,
) -> SceneEntity:
    """A SceneEntity that lives until it is replaced (no lifetime)."""
    return SceneEntity(
        timestamp=timestamp(log_time_ns),
        frame_id=frame_id,
        id=entity_id,
        frame_locked=frame_locked,
        cubes=list(cubes),
        lines=list(lines),
    )


def maze_scene(maze: Maze, log_time_ns: int) -> SceneUpdate:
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
    return SceneUpdate(
        entities=[
            entity(log_time_ns, MAZE_FRAME, "maze/floor", [floor]),
            entity(log_time_ns, MAZE_FRAME, "maze/partitions", partitions),
            entity(log_time_ns, MAZE_FRAME, "maze/posts", posts),
        ]
    )


def robot_scene(body_size_m: tuple[float, float, float], log_time_ns: int) -> SceneUpdate:
    """The robot body (length along x, width, height), drawn in the robot frame."""
    body = cube((0.0, 0.0, body_size_m[2] / 2), body_size_m, ROBOT_RGBA)
    return SceneUpdate(
        entities=[entity(log_time_ns, ROBOT_FRAME, "robot/body", [body], frame_locked=True)]
    )


def trail_scene(points: list[Point3], log_time_ns: int, height_m: float = 0.0) -> SceneUpdate:
    """The whole trail so far as one line strip; each message replaces the last. The line's
    pose lifts it ``height_m`` above the maze frame (the points' z, 0 for the trail, left out
    of their bytes). (The recorder writes its bytes in C, ``_kernels.line_strip_scene``; this
    is the reference tests/test_logs_recorder.py holds that to.)"""
    line = LinePrimitive(
        type=LinePrimitiveLineType.LineStrip,
        pose=_pose(0.0, 0.0, height_m),
        thickness=TRAIL_THICKNESS_M,
        scale_invariant=False,
        points=points,
        color=_color(TRAIL_RGBA),
    )
    return SceneUpdate(entities=[entity(log_time_ns, MAZE_FRAME, TRAIL_ENTITY, lines=[line])])


def frame_transform(log_time_ns: int, pose: Pose) -> FrameTransform:
    """Where the robot frame is in the maze frame. (The recorder writes its bytes in C,
    ``_kernels.frame_transform``; this is the reference the tests hold that to.)"""
    return FrameTransform(
        timestamp=timestamp(log_time_ns),
        parent_frame_id=MAZE_FRAME,
        child_frame_id=ROBOT_FRAME,
        translation=Vector3(x=pose.x_m, y=pose.y_m, z=0.0),
        rotation=yaw_quaternion(pose.theta_rad),
    )


def pose_in_frame(log_time_ns: int, pose: Pose) -> PoseInFrame:
    """A pose in the maze frame (an arrow in Foxglove's 3D panel). (The recorder writes its
    bytes in C, ``_kernels.pose_in_frame``; this is the reference the tests hold that to.)"""
    return PoseInFrame(
        timestamp=timestamp(log_time_ns),
        frame_id=MAZE_FRAME,
        pose=_pose(pose.x_m, pose.y_m, 0.0, pose.theta_rad),
    )


def event_log(log_time_ns: int, event_type: str, detail: str) -> Log:
    """An event for Foxglove's Log panel: its type as the name, its detail as the message."""
    level = LogLevel.Warning if event_type in WARNING_EVENTS else LogLevel.Info
    return Log(
        timestamp=timestamp(log_time_ns),
        level=level,
        name=event_type,
        message=detail or event_type,
    )


def compressed_image(log_time_ns: int, data: bytes, image_format: str = "jpeg") -> CompressedImage:
    """One of the overhead camera's frames, already compressed (``jpeg`` or ``png``)."""
    return CompressedImage(
        timestamp=timestamp(log_time_ns), frame_id=CAMERA_FRAME, data=data, format=image_format
    )


def camera_calibration(
    log_time_ns: int,
    size_px: tuple[int, int],
    matrix: Sequence[Sequence[float]],
    distortion: Sequence[float],
) -> CameraCalibration:
    """The overhead camera's lens: OpenCV's camera matrix and (k1, k2, p1, p2, k3) distortion
    (Foxglove's ``plumb_bob``) for frames of ``size_px`` (width, height)."""
    k = [float(v) for row in matrix for v in row]
    if len(k) != 9 or len(distortion) != 5:
        raise ValueError(
            f"a camera matrix is 3x3 and plumb_bob distortion 5 values, got {len(k)} and "
            f"{len(distortion)}"
        )
    fx, cx, fy, cy = k[0], k[2], k[4], k[5]
    return CameraCalibration(
        timestamp=timestamp(log_time_ns),
        frame_id=CAMERA_FRAME,
        width=size_px[0],
        height=size_px[1],
        distortion_model="plumb_bob",
        D=[float(v) for v in distortion],
        K=k,
        R=[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        P=[fx, 0.0, cx, 0.0, 0.0, fy, cy, 0.0, 0.0, 0.0, 1.0, 0.0],
    )
