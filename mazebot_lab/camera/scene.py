"""The kit as flat faces in 3D: partitions, posts, the robot's body and its marker.

Faces are quads (N, 4, 3) in the maze frame with z up (metres), each with its outward
normal and its shade: the surface's albedo times the light a face of that orientation
gets (top faces 1, vertical faces ``side_light``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache

import cv2
import numpy as np
import numpy.typing as npt

from mazebot_lab.config.schema import CameraSceneConfig
from mazebot_lab.geometry import CELL_M, PARTITION_THICKNESS_M, POST_M, WALL_HEIGHT_M, Pose
from mazebot_lab.maze.model import Maze

Array = npt.NDArray[np.float64]

MARKER_DICTIONARY = cv2.aruco.DICT_4X4_50
MARKER_ID = 0
MARKER_M = 0.040  # the marker's black square, centred on the body's top face
MARKER_CELLS = 6  # 4 x 4 bits and a one-cell black border
INK_ALBEDO = 0.05  # printed black


@dataclass(frozen=True)
class Faces:
    quads_m: Array  # (N, 4, 3)
    normals: Array  # (N, 3)
    shade: Array  # (N,) in [0, 1]

    @classmethod
    def concat(cls, parts: list[Faces]) -> Faces:
        return cls(
            np.concatenate([p.quads_m for p in parts]),
            np.concatenate([p.normals for p in parts]),
            np.concatenate([p.shade for p in parts]),
        )


_SIDE_NORMALS = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])


def boxes(
    lo_m: Array, hi_m: Array, albedo: float, side_light: float, with_top: bool = True
) -> Faces:
    """Axis-aligned boxes (lo, hi corners, each (N, 3)): the top and four sides of each."""
    n = len(lo_m)
    x0, y0, z0 = lo_m.T
    x1, y1, z1 = hi_m.T
    corners = np.stack(
        [
            np.stack([x0, y0], 1),
            np.stack([x1, y0], 1),
            np.stack([x1, y1], 1),
            np.stack([x0, y1], 1),
        ],
        1,
    )  # (N, 4, 2), counter-clockwise from the south-west
    quads = []
    for k in range(4):  # the side from corner k to corner k+1: S, E, N, W
        a, b = corners[:, k], corners[:, (k + 1) % 4]
        quads.append(
            np.stack(
                [
                    np.column_stack([a, z0]),
                    np.column_stack([b, z0]),
                    np.column_stack([b, z1]),
                    np.column_stack([a, z1]),
                ],
                1,
            )
        )
    normals = [np.repeat(_SIDE_NORMALS[k][None], n, 0) for k in range(4)]
    shades = [np.full(n, albedo * side_light)] * 4
    if with_top:
        quads.append(np.concatenate([corners, np.repeat(z1[:, None, None], 4, 1)], 2))
        normals.append(np.repeat(np.array([[0.0, 0.0, 1.0]]), n, 0))
        shades.append(np.full(n, albedo))
    return Faces(np.concatenate(quads), np.concatenate(normals), np.concatenate(shades))


def kit_faces(maze: Maze, scene: CameraSceneConfig) -> Faces:
    """Every post (one at each cell corner) and partition of the maze."""
    gx, gy = np.meshgrid(np.arange(maze.width + 1), np.arange(maze.height + 1))
    centres = np.column_stack([gx.ravel(), gy.ravel()]) * CELL_M
    half = POST_M / 2
    zeros = np.zeros((len(centres), 1))
    posts = boxes(
        np.hstack([centres - half, zeros]),
        np.hstack([centres + half, zeros + WALL_HEIGHT_M]),
        scene.post_albedo,
        scene.side_light,
    )
    # A partition spans the gap between two posts' faces (it slots into their tracks).
    t = PARTITION_THICKNESS_M / 2
    j, x = np.nonzero(maze.h_walls)
    y, i = np.nonzero(maze.v_walls)
    lo = np.concatenate(
        [
            np.column_stack([x * CELL_M + half, j * CELL_M - t]),
            np.column_stack([i * CELL_M - t, y * CELL_M + half]),
        ]
    )
    hi = np.concatenate(
        [
            np.column_stack([(x + 1) * CELL_M - half, j * CELL_M + t]),
            np.column_stack([i * CELL_M + t, (y + 1) * CELL_M - half]),
        ]
    )
    n = len(lo)
    walls = boxes(
        np.hstack([lo, np.zeros((n, 1))]),
        np.hstack([hi, np.full((n, 1), WALL_HEIGHT_M)]),
        scene.wall_albedo,
        scene.side_light,
    )
    return Faces.concat([posts, walls])


@cache
def marker_bits() -> npt.NDArray[np.bool_]:
    """The marker's cells (MARKER_CELLS square, row 0 at its top edge): True where black."""
    dictionary = cv2.aruco.getPredefinedDictionary(MARKER_DICTIONARY)
    image = cv2.aruco.generateImageMarker(dictionary, MARKER_ID, MARKER_CELLS)
    return np.asarray(image < 128)


def _plate(pose: Pose, half_x: Array, half_y: Array, x_r: Array, y_r: Array, z_m: float) -> Array:
    """Rectangles on the plane z (N, 4, 3), centred at robot-frame (x_r, y_r)."""
    c, s = math.cos(pose.theta_rad), math.sin(pose.theta_rad)
    corners = np.array([[1, 1], [1, -1], [-1, -1], [-1, 1]], dtype=float)  # front-left first
    px = x_r[:, None] + corners[None, :, 0] * half_x[:, None]
    py = y_r[:, None] + corners[None, :, 1] * half_y[:, None]
    wx = pose.x_m + c * px - s * py
    wy = pose.y_m + s * px + c * py
    return np.stack([wx, wy, np.full_like(wx, z_m)], 2)


def robot_faces(
    pose: Pose, size_m: tuple[float, float, float], scene: CameraSceneConfig
) -> tuple[Faces, Faces]:
    """The body (sides and top) and, on its top, the marker's card and black cells.

    The marker's top edge faces the robot's front (+x of the robot frame).
    """
    length, width, height = size_m
    top = _plate(
        pose, np.array([length / 2]), np.array([width / 2]), np.zeros(1), np.zeros(1), height
    )
    base = top.copy()
    base[..., 2] = 0.0
    quads, normals = [], []
    for k in range(4):  # front, right, back, left sides (corners run clockwise from front-left)
        a, b = k, (k + 1) % 4
        quads.append(np.stack([base[0, a], base[0, b], top[0, b], top[0, a]]))
        mid = (top[0, a] + top[0, b]) / 2 - np.array([pose.x_m, pose.y_m, height])
        normals.append(mid / np.linalg.norm(mid))
    body = Faces(
        np.concatenate([np.stack(quads), top]),
        np.vstack([np.stack(normals), [[0.0, 0.0, 1.0]]]),
        np.array([scene.robot_albedo * scene.side_light] * 4 + [scene.robot_albedo]),
    )
    cell = MARKER_M / MARKER_CELLS
    rows, cols = np.nonzero(marker_bits())
    card_half = np.array([scene.marker_card_m / 2])
    card = _plate(pose, card_half, card_half, np.zeros(1), np.zeros(1), height)
    ink = _plate(
        pose,
        np.full(len(rows), cell / 2),
        np.full(len(rows), cell / 2),
        ((MARKER_CELLS / 2 - 0.5 - rows) * cell).astype(np.float64),
        (-(cols - (MARKER_CELLS / 2 - 0.5)) * cell).astype(np.float64),
        height,
    )
    up = np.array([[0.0, 0.0, 1.0]])
    marker = Faces(
        np.concatenate([card, ink]),
        np.repeat(up, 1 + len(rows), 0),
        np.array([scene.card_albedo] + [INK_ALBEDO] * len(rows)),
    )
    return body, marker
