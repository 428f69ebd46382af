"""The robot's body in pymunk: a dynamic box steered through a kinematic control body.

Setting a body's velocity directly would push it through a partition; instead a kinematic
control body moves at the wheels' speed and drags the robot along with a force-limited
pivot joint (translation) and gear joint (rotation), as in pymunk's ``examples/tank.py``.
A wall then simply out-pushes the joints and the robot stops. The joint limits stand for
the tyres' traction. Robot frame: x forward, y left, origin at the body centre.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pymunk
from pymunk._chipmunk import ffi, lib

from mazebot_lab.config.schema import RobotConfig
from mazebot_lab.errors import ConfigError
from mazebot_lab.geometry import Pose
from mazebot_lab.sim import _kernels
from mazebot_lab.sim.world import PARTITION, POST, ROBOT_GROUP

ROBOT = 3  # collision type of the robot's shape (the world's walls use 1 and 2)
WALL_KINDS = {PARTITION: "partition", POST: "post"}
CONTACT_SLOP_M = 0.0002  # overlap left uncorrected between the robot and a wall
# Chipmunk's functions that RobotBody.drive's compiled loop calls, by address (pymunk's own
# build of Chipmunk), in _kernels.drive's order.
_CHIPMUNK = tuple(
    int(ffi.cast("uintptr_t", ffi.addressof(lib, name)))
    for name in (
        "cpSpaceStep",
        "cpBodyGetAngle",
        "cpBodySetVelocity",
        "cpBodySetAngularVelocity",
        "cpBodyGetVelocity",
        "cpBodyGetAngularVelocity",
    )
)


# cpBodyGetPosition, for _kernels.Period.step_frame's reading of the pose
BODY_POSITION_FN = int(ffi.cast("uintptr_t", ffi.addressof(lib, "cpBodyGetPosition")))


def _address(cdata: Any) -> int:
    return int(ffi.cast("uintptr_t", cdata))


@dataclass(frozen=True, slots=True)
class Collision:
    """A contact between the robot and a wall began: when, where (maze frame) and with what."""

    t_s: float
    x_m: float
    y_m: float
    hit: str  # the wall's kind, e.g. "partition" or "post"


class RobotBody:
    """The robot in a space that holds the maze's static walls (``world.build_space``).

    Every contact that begins with a partition or a post is appended to ``collisions``.
    """

    def __init__(self, space: pymunk.Space, cfg: RobotConfig):
        for name in ("wheel_track_m", "mass_kg", "body_length_m", "body_width_m"):
            if not getattr(cfg, name) > 0:
                raise ConfigError(f"robot.{name} {getattr(cfg, name)} must be positive")
        self.space = space
        self.half_track_m = cfg.wheel_track_m / 2
        self._clock = np.zeros(1)  # the body's time, s: advanced by each physics step
        self.collisions: list[Collision] = []

        size = (cfg.body_length_m, cfg.body_width_m)
        r = cfg.body_corner_radius_m
        if not 0 <= r < min(size) / 2:
            raise ConfigError(f"robot.body_corner_radius_m {r} must be in [0, {min(size) / 2})")
        self.body = pymunk.Body(cfg.mass_kg, pymunk.moment_for_box(cfg.mass_kg, size))
        # A box with rounded corners: pymunk's radius grows the polygon by r on every side.
        self.shape = pymunk.Poly.create_box(self.body, (size[0] - 2 * r, size[1] - 2 * r), r)
        self.shape.collision_type = ROBOT
        self.shape.friction = 0.3
        self.shape.elasticity = 0.0
        self.shape.filter = pymunk.ShapeFilter(group=ROBOT_GROUP)  # sensor rays skip it
        self.control = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        # The robot is the space's only moving body, so its scale sets the contact tolerance:
        # pymunk's default slop (0.1) is for pixels and would let it sink 10 cm into a wall.
        space.collision_slop = CONTACT_SLOP_M

        # The wheels push at the axle; max_bias 0 makes both joints pure velocity
        # constraints, so the control body's drifting position never matters.
        pivot = pymunk.PivotJoint(self.control, self.body, (0.0, 0.0), (cfg.axle_x_m, 0.0))
        pivot.max_bias = 0.0
        pivot.max_force = cfg.max_force_n
        gear = pymunk.GearJoint(self.control, self.body, 0.0, 1.0)
        gear.error_bias = 0.0
        gear.max_bias = 0.0
        gear.max_force = cfg.max_torque_nm
        space.add(self.body, self.shape, self.control, pivot, gear)

        for wall_type, hit in WALL_KINDS.items():
            space.on_collision(ROBOT, wall_type, begin=self._on_begin, data=hit)
        self._addresses = (
            _address(space._space),
            _address(self.body._body),
            _address(self.control._body),
        )

    @property
    def t_s(self) -> float:
        """The time of the physics step being run (collisions are stamped with it), s."""
        return float(self._clock[0])

    @t_s.setter
    def t_s(self, value: float) -> None:
        self._clock[0] = value

    def _on_begin(self, arbiter: pymunk.Arbiter, space: pymunk.Space, hit: Any) -> None:
        points = arbiter.contact_point_set.points
        x_m, y_m = points[0].point_a if points else self.body.position
        self.collisions.append(Collision(self.t_s, float(x_m), float(y_m), str(hit)))

    def place(self, pose: Pose) -> None:
        """Put the robot at rest at a pose (body centre, maze frame)."""
        for body in (self.body, self.control):
            body.position = (pose.x_m, pose.y_m)
            body.angle = pose.theta_rad
            body.velocity = (0.0, 0.0)
            body.angular_velocity = 0.0
        self.space.reindex_shapes_for_body(self.body)

    def drive(
        self, left_mps: Sequence[float], right_mps: Sequence[float], dt_s: float
    ) -> tuple[list[float], list[float]]:
        """Run one physics step of ``dt_s`` per pair of wheel rim speeds (m/s, + forward).

        Returns each wheel's ground speed (m/s) over each step, from the body's actual
        motion: what the wheel really rolled, however hard the motor pushed.

        The steps run in C (``_kernels.drive``) through pymunk's Chipmunk, as pymunk's
        ``Space.step`` runs them: the collision callbacks are called from inside each step.
        The space holds no post-step callbacks and adds or removes nothing while stepping,
        which is all ``Space.step`` does besides. ``drive_reference`` is the same loop in
        Python.
        """
        space, body, control = self._addresses
        return _kernels.drive(
            _CHIPMUNK, space, body, control, left_mps, right_mps, dt_s, self.half_track_m,
            self._clock,
        )  # fmt: skip

    def period_kernel(self, constants: Sequence[float]) -> _kernels.Period:
        """A compiled control period (``_kernels.Period``: motors, these physics steps,
        encoders) that steps this body; ``constants`` as ``_kernels.c`` lists them."""
        space, body, control = self._addresses
        return _kernels.Period(_CHIPMUNK, space, body, control, self._clock, constants)

    def drive_reference(
        self, left_mps: Sequence[float], right_mps: Sequence[float], dt_s: float
    ) -> tuple[list[float], list[float]]:
        """``drive`` written in Python through pymunk's API (the reference it is tested
        against)."""
        body = self.body
        control = self.control
        step = self.space.step
        half_track_m = self.half_track_m
        cos = math.cos
        sin = math.sin
        ground_left: list[float] = []
        ground_right: list[float] = []
        for v_left, v_right in zip(left_mps, right_mps, strict=True):
            angle = body.angle
            cos_a = cos(angle)
            sin_a = sin(angle)
            v_mps = (v_left + v_right) * 0.5
            control.velocity = (v_mps * cos_a, v_mps * sin_a)
            control.angular_velocity = (v_right - v_left) / (2 * half_track_m)
            self.t_s += dt_s
            step(dt_s)
            # The axle's forward speed equals the body's (rotation about any point on the
            # x axis adds nothing along x); each wheel adds its share of the rotation.
            vx, vy = body.velocity
            forward_mps = vx * cos_a + vy * sin_a
            spin_mps = body.angular_velocity * half_track_m
            ground_left.append(forward_mps - spin_mps)
            ground_right.append(forward_mps + spin_mps)
        return ground_left, ground_right

    def pose(self) -> Pose:
        """The body centre and heading, theta in [-pi, pi]."""
        x_m, y_m = self.body.position
        return Pose(float(x_m), float(y_m), math.remainder(self.body.angle, math.tau))
