"""Overhead frames of the kit: painter's-order faces, the room's light, lens, noise.

The static kit is drawn once into an ideal (distortion-free) pinhole canvas; a frame adds
the robot and redraws the kit's faces in front of it, then applies the light, the lens's
distortion (one remap), blur and sensor noise.
"""

from __future__ import annotations

import cv2
import numpy as np
import numpy.typing as npt

from mazebot_lab.camera.light import light_on_floor
from mazebot_lab.camera.pinhole import (
    CameraPose,
    Intrinsics,
    ideal_to_plane,
    mount_pose,
    project_ideal,
)
from mazebot_lab.camera.scene import Faces, kit_faces, robot_faces
from mazebot_lab.config.schema import OverheadCameraConfig
from mazebot_lab.geometry import CELL_M, Pose
from mazebot_lab.maze.model import Maze

Image = npt.NDArray[np.uint8]
SHIFT = 4  # fixed-point bits of the polygon vertices (1/16 px)
LIGHT_STEP_PX = 8  # the light is computed on this grid and interpolated
ROBOT_SUPERSAMPLE = 4


def _f32(image: object) -> npt.NDArray[np.float32]:
    return np.asarray(image, dtype=np.float32)


def maze_size_m(maze: Maze) -> tuple[float, float]:
    return (maze.width * CELL_M, maze.height * CELL_M)


class KitRenderer:
    """Frames of one maze seen by one fixed camera; ``render(robot_pose, rng)`` each."""

    def __init__(
        self,
        maze: Maze,
        cfg: OverheadCameraConfig,
        robot_size_m: tuple[float, float, float],
        pose: CameraPose | None = None,
    ):
        self.cfg = cfg
        self.intrinsics = Intrinsics.from_config(cfg)
        self.size_m = maze_size_m(maze)
        self.pose = pose if pose is not None else mount_pose(cfg, self.intrinsics, self.size_m)
        self.robot_size_m = robot_size_m
        w, h = cfg.width_px, cfg.height_px
        # Where each output pixel looks in the ideal image (computed on a coarse grid).
        step = 4
        gu, gv = np.meshgrid(
            np.arange(0, w + step, step, dtype=np.float64),
            np.arange(0, h + step, step, dtype=np.float64),
        )
        ideal = self.intrinsics.undistort(np.column_stack([gu.ravel(), gv.ravel()]))
        lo = np.floor(ideal.min(axis=0)) - 2
        hi = np.ceil(ideal.max(axis=0)) + 2
        self._offset = -lo
        self._canvas_size = (int(hi[0] - lo[0]), int(hi[1] - lo[1]))
        coarse = (ideal + self._offset).reshape((*gu.shape, 2)).astype(np.float32)
        self._map_x, self._map_y = self._fine_maps(coarse, w, h, step)
        # The light, in output pixels.
        light_ideal = self._canvas_light()
        gain = cv2.remap(light_ideal[0], self._map_x, self._map_y, cv2.INTER_LINEAR)
        glare = cv2.remap(light_ideal[1], self._map_x, self._map_y, cv2.INTER_LINEAR)
        self._gain = _f32(gain) * np.float32(cfg.exposure_dn / 255.0)
        self._glare = _f32(glare) * np.float32(cfg.exposure_dn)
        # The static kit, drawn once.
        self._kit = self._visible(kit_faces(maze, cfg.scene))
        self._kit_px = self._to_canvas(self._kit.quads_m)
        self._kit_depth = self._depth(self._kit.quads_m)
        order = np.argsort(-self._kit_depth)
        cw, ch = self._canvas_size
        floor = round(255 * cfg.scene.floor_albedo)
        self._static = np.full((ch, cw), floor, dtype=np.uint8)
        self._draw(self._static, self._kit_px[order], self._kit.shade[order])
        self._kit_lo = self._kit_px.min(axis=1)
        self._kit_hi = self._kit_px.max(axis=1)

    @staticmethod
    def _fine_maps(
        coarse: npt.NDArray[np.float32], w: int, h: int, step: int
    ) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.float32]]:
        """Bilinear interpolation of the coarse node maps at every output pixel."""
        u = (np.arange(w, dtype=np.float32) / step)[None, :].repeat(h, 0)
        v = (np.arange(h, dtype=np.float32) / step)[:, None].repeat(w, 1)
        map_x = cv2.remap(coarse[..., 0], u, v, cv2.INTER_LINEAR)
        map_y = cv2.remap(coarse[..., 1], u, v, cv2.INTER_LINEAR)
        return _f32(map_x), _f32(map_y)

    def _canvas_light(self) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.float32]]:
        cw, ch = self._canvas_size
        gu, gv = np.meshgrid(
            np.arange(0, cw + LIGHT_STEP_PX, LIGHT_STEP_PX, dtype=np.float64),
            np.arange(0, ch + LIGHT_STEP_PX, LIGHT_STEP_PX, dtype=np.float64),
        )
        ideal = np.column_stack([gu.ravel(), gv.ravel()]) - self._offset
        floor_xy = ideal_to_plane(self.pose, self.intrinsics, ideal, 0.0)
        gain, glare = light_on_floor(floor_xy, self.cfg.scene, self.size_m)
        u = (np.arange(cw, dtype=np.float32) / LIGHT_STEP_PX)[None, :].repeat(ch, 0)
        v = (np.arange(ch, dtype=np.float32) / LIGHT_STEP_PX)[:, None].repeat(cw, 1)
        out = []
        for field in (gain, glare):
            grid = field.reshape(gu.shape).astype(np.float32)
            out.append(_f32(cv2.remap(grid, u, v, cv2.INTER_LINEAR)))
        return out[0], out[1]

    def _visible(self, faces: Faces) -> Faces:
        """The faces whose outer side looks at the camera."""
        toward = self.pose.centre_m[None, :] - faces.quads_m.mean(axis=1)
        keep = np.einsum("ij,ij->i", toward, faces.normals) > 0
        return Faces(faces.quads_m[keep], faces.normals[keep], faces.shade[keep])

    def _depth(self, quads_m: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        return np.asarray(
            np.linalg.norm(quads_m.mean(axis=1) - self.pose.centre_m, axis=1), dtype=np.float64
        )

    def _to_canvas(self, quads_m: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        px = project_ideal(self.pose, self.intrinsics, quads_m.reshape(-1, 3)) + self._offset
        return np.asarray(px.reshape(-1, 4, 2), dtype=np.float64)

    @staticmethod
    def _draw(
        canvas: Image, quads_px: npt.NDArray[np.float64], shade: npt.NDArray[np.float64]
    ) -> None:
        fixed = np.round(quads_px * (1 << SHIFT)).astype(np.int32)
        grey = np.round(shade * 255).astype(int)
        for quad, value in zip(fixed, grey, strict=True):
            cv2.fillConvexPoly(canvas, quad, int(value), cv2.LINE_AA, SHIFT)

    def ideal_frame(self, robot: Pose | None) -> Image:
        """The shaded scene in the ideal canvas, before light, lens and noise."""
        if robot is None:
            return self._static.copy()
        canvas = self._static.copy()
        body, marker = robot_faces(robot, self.robot_size_m, self.cfg.scene)
        body = self._visible(body)
        body_px = self._to_canvas(body.quads_m)
        order = np.argsort(-self._depth(body.quads_m))
        lo, hi = body_px.reshape(-1, 2).min(axis=0), body_px.reshape(-1, 2).max(axis=0)
        # The robot is small (its marker's cells 2-3 px over a large maze): it is drawn
        # ROBOT_SUPERSAMPLE times finer and averaged down, as a sensor's pixels integrate.
        x0, y0 = (int(v) for v in np.maximum(np.floor(lo) - 2, 0))
        x1, y1 = (int(v) for v in np.minimum(np.ceil(hi) + 3, canvas.shape[::-1]))
        if x1 > x0 and y1 > y0:
            k = ROBOT_SUPERSAMPLE
            fine_size = ((x1 - x0) * k, (y1 - y0) * k)
            crop = np.asarray(
                cv2.resize(canvas[y0:y1, x0:x1], fine_size, interpolation=cv2.INTER_NEAREST),
                dtype=np.uint8,
            )
            shift = np.array([x0, y0], dtype=np.float64)
            # Pixel centres: canvas pixel i spans the fine pixels k*i .. k*i + k - 1.
            body_fine = (body_px[order] - shift + 0.5) * k - 0.5
            marker_fine = (self._to_canvas(marker.quads_m) - shift + 0.5) * k - 0.5
            self._draw(crop, body_fine, body.shade[order])
            self._draw(crop, marker_fine, marker.shade)
            canvas[y0:y1, x0:x1] = cv2.resize(
                crop, (x1 - x0, y1 - y0), interpolation=cv2.INTER_AREA
            )
        # Redraw the kit's faces that overlap the robot and are nearer the camera.
        overlap = np.all(self._kit_hi >= lo, axis=1) & np.all(self._kit_lo <= hi, axis=1)
        nearer = overlap & (self._kit_depth < self._depth(body.quads_m).min())
        idx = np.nonzero(nearer)[0]
        idx = idx[np.argsort(-self._kit_depth[idx])]
        self._draw(canvas, self._kit_px[idx], self._kit.shade[idx])
        return canvas

    def render(self, robot: Pose | None, rng: np.random.Generator) -> Image:
        """One grey-level frame (height_px, width_px) with the robot at ``robot`` (or none)."""
        ideal = self.ideal_frame(robot)
        shaded = cv2.remap(ideal, self._map_x, self._map_y, cv2.INTER_LINEAR)
        signal = _f32(cv2.multiply(shaded, self._gain, dtype=cv2.CV_32F)) + self._glare
        if self.cfg.blur_px > 0:
            signal = _f32(cv2.GaussianBlur(signal, (0, 0), self.cfg.blur_px))
        variance = np.maximum(signal, 0) * self.cfg.shot_noise_dn + self.cfg.read_noise_dn**2
        noise = rng.standard_normal(signal.shape, dtype=np.float32)
        signal += noise * _f32(cv2.sqrt(variance))
        return np.asarray(np.clip(signal, 0, 255).astype(np.uint8))
