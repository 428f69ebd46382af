"""The four reflective sensors (IR emitter + phototransistor, read the Pololu QTR-RC way).

The RC decay time td is inversely proportional to the phototransistor's current, so light
sources add as currents (1/td):

- Partitions (white, diffuse): the paper's characteristic td_lin(l) for a partition square
  to the beam at l cm, summed over the beam's rays with a Gaussian beam profile and
  Lambert's cosine, normalised so a square-on partition reads exactly td_lin(l).
- Posts (bare aluminium): a ray meeting a post face near head-on returns a specular glint
  that saturates the phototransistor within a few cm: near zero and erratic, with no
  usable distance dependence there. Farther away it fades as 1/l^3, or the front sensors
  would stop the robot at every post across a long corridor.
- Ambient infrared (lighting.py) adds its own current: td = 1 / (1/td_r + 1/td_ambient).

Then per-sensor gain (drawn once), read noise, the timer's 4 us ticks and the 2000 us
timeout. In ``on_and_off`` mode a second reading with the emitters off is taken and the
ambient current is subtracted: 1/td_comp = 1/td_on - 1/td_off.

A reading runs in C (``_kernels.c``: the rays, the glint, the timer), one call each; the
numpy methods below (``reference_current``, ``reference_digitise``) are the same model
written out array by array, the reference the compiled kernel is tested against
(tests/test_kernels.py: the same readings to within rounding).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pymunk

from mazebot_lab.config.schema import LightingConfig, ReflectanceConfig, SensorMount
from mazebot_lab.errors import ConfigError
from mazebot_lab.geometry import CELL_M, Pose
from mazebot_lab.sim import _kernels, rays
from mazebot_lab.sim.lighting import ambient_td_us
from mazebot_lab.sim.rays import FloatArray, IntArray

Td4 = tuple[float, float, float, float]
MODES = ("on", "on_and_off")
MAX_RAYS = 64  # rays across one beam (_kernels.c MAX_RAYS)
# How long the emitters-off reading starts after the emitters-on one (s): QTR reads both
# within one loop iteration, about one timeout apart.
_OFF_READ_DELAY_S = 0.002


@dataclass(frozen=True)
class ReflectanceReading:
    """One 20 Hz reading, us, in mount order (front_left, front_right, side_left, side_right).

    In on_and_off mode ``td_us`` is the compensated value and ``off_td_us`` the
    emitters-off reading; in on mode ``off_td_us`` is None.
    """

    td_us: Td4
    off_td_us: Td4 | None = None
    # How long the reads blocked the main loop, us: each QTR-RC read charges the lines, then
    # waits until every sensor has decayed or timed out (all four are timed together).
    read_time_us: float = 0.0


def partition_td_us(distance_m: FloatArray, cfg: ReflectanceConfig) -> FloatArray:
    """td (us) of a partition square to the beam at ``distance_m``: linear, steeper beyond."""
    l_cm = np.maximum(distance_m, 0.0) * 100.0
    linear_max = cfg.partition_linear_max_cm
    near = cfg.partition_intercept_us + cfg.partition_slope_us_per_cm * l_cm
    far = (
        cfg.partition_intercept_us
        + cfg.partition_slope_us_per_cm * linear_max
        + cfg.partition_far_slope_us_per_cm * (l_cm - linear_max)
    )
    return np.where(l_cm <= linear_max, near, far)


class ReflectanceArray:
    """The robot's reflective sensors; each sensor's gain and ambient share drawn once."""

    def __init__(
        self,
        mounts: Sequence[SensorMount],
        cfg: ReflectanceConfig,
        lighting: LightingConfig,
        rng: np.random.Generator,
    ) -> None:
        if len(mounts) != 4:
            raise ConfigError(
                f"reflectance needs 4 sensor mounts (front_left, front_right, side_left, "
                f"side_right), got {len(mounts)}: {[m.name for m in mounts]}"
            )
        if cfg.mode not in MODES:
            raise ConfigError(f"sensors.reflectance.mode={cfg.mode!r} is not one of {MODES}")
        if not 1 <= cfg.n_rays <= MAX_RAYS:
            raise ConfigError(f"sensors.reflectance.n_rays={cfg.n_rays} must be in 1..{MAX_RAYS}")
        self.mounts = tuple(mounts)
        self.cfg = cfg
        self.lighting = lighting
        self.gains = np.clip(1.0 + cfg.gain_spread * rng.standard_normal(4), 0.5, 1.5)
        # The diffuse level differs between sensors (housing, aim): a lognormal share.
        self.ambient_shares = np.exp(lighting.sensor_spread * rng.standard_normal(4))
        self._mount_x = np.array([m.x_m for m in mounts])
        self._mount_y = np.array([m.y_m for m in mounts])
        self._mount_angle = np.array([m.angle_rad for m in mounts])
        n = cfg.n_rays
        half = cfg.beam_half_angle_rad
        self._offsets = np.linspace(-half, half, n) if n > 1 else np.zeros(1)
        sigma = max(half / 2.0, 1e-9)
        self._weights = np.exp(-0.5 * (self._offsets / sigma) ** 2)
        # A square-on partition: ray i meets it at l / cos(a_i) with incidence a_i, and
        # td_lin is proportional to distance, so its current share is w_i cos^2(a_i).
        self._norm = float(np.sum(self._weights * np.cos(self._offsets) ** 2))
        self._glint_sigma = math.log1p(cfg.post_spread_us / max(cfg.post_mean_us, 1e-9))
        self._ambient_gain = self.gains * self.ambient_shares
        # Without direct sun the ambient light is the same everywhere; without flicker it
        # is also the same at all times, and is worked out once.
        self._ambient_uniform = lighting.window_azimuth_rad is None or lighting.direct_td_us is None
        self._steady_ambient_td_us: Td4 | None = None
        self._steady = self._ambient_uniform and lighting.flicker_hz <= 0.0
        self._optics = _kernels.Optics(self.optics_params())
        self._reading_set = False  # steady_on_optics has set the optics' reading
        self._gain4 = _td4(self.gains)

    def optics_params(self) -> tuple[float, ...]:
        """The constants of ``_kernels.Optics``, in its order."""
        cfg = self.cfg
        wide_reach = math.ceil((cfg.max_range_m + rays.ORIGIN_SPREAD_M) / CELL_M)
        return (
            float(cfg.n_rays),
            *self._mount_x.tolist(),
            *self._mount_y.tolist(),
            *self._mount_angle.tolist(),
            *self._offsets.tolist(),
            *self._weights.tolist(),
            self._norm,
            cfg.beam_half_angle_rad,
            cfg.max_range_m,
            cfg.post_specular_width_rad,
            cfg.post_glint_range_m,
            cfg.partition_intercept_us,
            cfg.partition_slope_us_per_cm,
            cfg.partition_far_slope_us_per_cm,
            cfg.partition_linear_max_cm,
            0.5 * cfg.resolution_us,
            cfg.post_mean_us,
            self._glint_sigma,
            float(wide_reach),
        )

    def sensor_origins(self, pose: Pose) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Each sensor's position (m) and beam direction (rad) in the maze frame."""
        cos_t, sin_t = math.cos(pose.theta_rad), math.sin(pose.theta_rad)
        x = pose.x_m + self._mount_x * cos_t - self._mount_y * sin_t
        y = pose.y_m + self._mount_x * sin_t + self._mount_y * cos_t
        return x, y, pose.theta_rad + self._mount_angle

    def reflected_current(self, space: pymunk.Space, pose: Pose, z: Sequence[float]) -> Td4:
        """The emitters' light that comes back to each sensor (1/us, nominal gain) at
        ``pose``, ``z`` the glint's four standard normal draws (compiled)."""
        z0, z1, z2, z3 = z
        boxes = rays.boxes_of(space).compiled
        return self._optics.current(boxes, pose.x_m, pose.y_m, pose.theta_rad, z0, z1, z2, z3)

    def reference_current(
        self,
        space: pymunk.Space,
        x: FloatArray,
        y: FloatArray,
        beam: FloatArray,
        z: FloatArray,
    ) -> FloatArray:
        """``reflected_current`` in numpy, from the sensors' origins and beams."""
        cfg = self.cfg
        boxes = rays.boxes_of(space)
        n = len(self._offsets)
        rays_n = 4 * n
        # The glint's lines of sight go into the same trace as the beams' rays.
        glint, rows, cols, aim, glint_dist = self._glint(boxes, x, y, beam)
        ray_x, ray_y = np.repeat(x, n), np.repeat(y, n)
        ray_angle = (beam[:, None] + self._offsets).ravel()
        if len(rows):
            ray_x = np.concatenate([ray_x, x[rows]])
            ray_y = np.concatenate([ray_y, y[rows]])
            ray_angle = np.concatenate([ray_angle, aim])
        traced = boxes.trace(ray_x, ray_y, ray_angle, cfg.max_range_m)
        material = traced.material[:rays_n].reshape(4, n)
        met = material != rays.NO_MATERIAL
        dist = np.where(met, traced.distance_m[:rays_n].reshape(4, n), 1.0)
        # Partitions and the diffuse part of posts: Lambert's cosine.
        cos_incidence = traced.cos_incidence[:rays_n].reshape(4, n)
        # A sensor pressed against a wall (distance 0) saturates rather than divides by 0.
        td_us = np.maximum(partition_td_us(dist, cfg), 0.5 * cfg.resolution_us)
        diffuse = np.where(met, cos_incidence / td_us, 0.0)
        diffuse_current: FloatArray = (diffuse * self._weights).sum(axis=1) / self._norm
        glint_td_us = cfg.post_mean_us * np.exp(self._glint_sigma * np.asarray(z))
        if len(rows):  # a wall between the sensor and the glint point blocks it
            blocked = traced.distance_m[rays_n:] < glint_dist - 1e-3
            glint[rows[blocked], cols[blocked]] = 0.0
        current: FloatArray = diffuse_current + glint.sum(axis=1) / glint_td_us
        return current

    def _glint(
        self, boxes: rays.MazeBoxes, x: FloatArray, y: FloatArray, beam: FloatArray
    ) -> tuple[FloatArray, IntArray, IntArray, FloatArray, FloatArray]:
        """How much of each emitter's light a post mirrors back into its detector, per
        (sensor, post face pair), before walls block it; and the pairs worth a line of sight:
        their sensor and face indices, direction and distance.

        A flat aluminium face returns light from the point whose normal passes (nearly)
        through the sensor, so the glint is seen while that point lies on the face: while
        the sensor is abeam of the 12 mm face, give or take the roughness of the surface,
        whatever the robot's heading, as long as the point is inside the beam. Per face:
        specular lobe (angle from the face normal) x beam profile x 1/l^3 fade, counted
        only when no wall stands in between.
        """
        cfg = self.cfg
        faces = boxes.post_faces_near(float(x[0]), float(y[0]))
        if len(faces.n_lo) == 0:
            none = np.zeros(0, np.int64)
            return np.zeros((4, 1)), none, none, np.zeros(0), np.zeros(0)
        # (sensors, face pairs): each pair's coordinates along and across its normal.
        sx, sy = x[:, None], y[:, None]
        normal_x = faces.normal_x
        s_n = np.where(normal_x, sx, sy)
        s_t = np.where(normal_x, sy, sx)
        beyond = s_n > faces.n_hi
        d = np.where(beyond, s_n - faces.n_hi, faces.n_lo - s_n)  # > 0 on the visible side
        face_n = np.where(beyond, faces.n_hi, faces.n_lo)
        # the face point nearest the normal's foot
        t = np.minimum(np.maximum(s_t, faces.t_lo), faces.t_hi)
        u = np.abs(s_t - t)
        gx = np.where(normal_x, face_n, t)
        gy = np.where(normal_x, t, face_n)
        dist = np.hypot(d, u)
        aim = np.arctan2(gy - sy, gx - sx)
        off_axis = np.angle(np.exp(1j * (aim - beam[:, None])))
        half = cfg.beam_half_angle_rad
        profile = np.where(
            np.abs(off_axis) <= half, np.exp(-0.5 * (off_axis / max(half / 2, 1e-9)) ** 2), 0.0
        )
        lobe = np.exp(-0.5 * (np.arctan2(u, d) / cfg.post_specular_width_rad) ** 2)
        fade = (cfg.post_glint_range_m / np.maximum(dist, 1e-3)) ** 3
        weight = np.where((d > 0) & (dist <= cfg.max_range_m), lobe * profile * fade, 0.0)
        rows, cols = np.nonzero(weight > 1e-4)
        return weight, rows, cols, aim[rows, cols], dist[rows, cols]

    def _digitise(self, td_us: Sequence[float], rng: np.random.Generator) -> Td4:
        """Noise, then the timer: td counted in whole ticks from a random tick phase (so the
        count is unbiased), clipped to [0, timeout] (compiled)."""
        cfg = self.cfg
        z0, z1, z2, z3 = rng.standard_normal(4).tolist()
        p0, p1, p2, p3 = rng.uniform(0.0, cfg.resolution_us, 4).tolist()
        a, b, c, d = td_us
        return _kernels.digitise(
            a, b, c, d, z0, z1, z2, z3, p0, p1, p2, p3,
            cfg.timeout_us, cfg.read_noise_us, cfg.resolution_us,
        )  # fmt: skip

    def reference_digitise(self, td_us: FloatArray, z: FloatArray, phase: FloatArray) -> FloatArray:
        """``_digitise`` in numpy, from its draws: ``z`` standard normal, ``phase`` in
        [0, resolution)."""
        cfg = self.cfg
        noisy = np.minimum(td_us, cfg.timeout_us) + cfg.read_noise_us * z
        ticks = np.floor((noisy + phase) / cfg.resolution_us) * cfg.resolution_us
        # The read gives up at the timeout: no light seen is exactly the timeout.
        return np.where(
            td_us >= cfg.timeout_us, cfg.timeout_us, np.clip(ticks, 0.0, cfg.timeout_us)
        )

    def _ambient_td_us(self, pose: Pose, t_s: float, space: pymunk.Space) -> Td4:
        lighting = self.lighting
        if self._ambient_uniform:  # no sun: the diffuse level alone, the same at every pose
            if self._steady_ambient_td_us is not None:
                return self._steady_ambient_td_us
            a, b, c, d = (
                ambient_td_us(lighting, (0.0, 0.0), 0.0, t_s, space, float(g))
                for g in self._ambient_gain
            )
            if self._steady:
                self._steady_ambient_td_us = (a, b, c, d)
            return (a, b, c, d)
        x, y, beam = self.sensor_origins(pose)
        a, b, c, d = (
            ambient_td_us(
                lighting,
                (float(x[i]), float(y[i])),
                float(beam[i]),
                t_s,
                space,
                float(self._ambient_gain[i]),
                self.mounts[i].height_m,
            )
            for i in range(4)
        )
        return (a, b, c, d)

    @property
    def steady_on(self) -> bool:
        """Whether the compiled step can read (``_kernels.Period.step_frame``, with
        ``steady_on_optics``): the emitters-on mode under light that is the same everywhere
        and at all times."""
        return self.cfg.mode == "on" and self._steady

    def steady_on_optics(self, space: pymunk.Space) -> _kernels.Optics:
        """The compiled optics, their reading's constants set (``Optics.set_reading``:
        gains, the steady ambient light worked out once as ``read`` does, the timer)."""
        if not self._reading_set:
            ambient = self._ambient_td_us(Pose(0.0, 0.0, 0.0), 0.0, space)
            cfg = self.cfg
            self._optics.set_reading(
                *self._gain4, *ambient, cfg.timeout_us, cfg.read_noise_us, cfg.resolution_us,
                cfg.charge_time_us,
            )  # fmt: skip
            self._reading_set = True
        return self._optics

    def read(
        self, space: pymunk.Space, pose: Pose, t_s: float, rng: np.random.Generator
    ) -> ReflectanceReading:
        """One reading of all four sensors at ``pose`` (maze frame) and sim time ``t_s``."""
        current = self.reflected_current(space, pose, rng.standard_normal(4).tolist())
        reflected = [g * c for g, c in zip(self._gain4, current, strict=True)]
        ambient_td = self._ambient_td_us(pose, t_s, space)
        on_td = self._digitise(_sum_td(reflected, ambient_td), rng)
        if self.cfg.mode == "on":
            return ReflectanceReading(on_td, None, self._read_time_us(on_td))
        # on_and_off: pairs of readings a few ms apart (the robot moves < 1 mm meanwhile);
        # the ambient-free currents 1/td_on - 1/td_off are averaged, then read as a td.
        pairs = max(1, self.cfg.on_and_off_pairs)
        current_sum = np.zeros(4)
        read_time_us = 0.0
        off_td = on_td
        for k in range(pairs):
            t_k = t_s + 2 * k * _OFF_READ_DELAY_S
            if k:
                ambient_td = self._ambient_td_us(pose, t_k, space)
                on_td = self._digitise(_sum_td(reflected, ambient_td), rng)
            off_td = self._digitise(self._ambient_td_us(pose, t_k + _OFF_READ_DELAY_S, space), rng)
            current_sum += self.ambient_free_current(np.array(on_td), np.array(off_td))
            read_time_us += self._read_time_us(on_td) + self._read_time_us(off_td)
        mean = current_sum / pairs
        timeout = self.cfg.timeout_us
        floor_us = 0.5 * self.cfg.resolution_us
        compensated = np.where(
            mean <= 1.0 / timeout, timeout, 1.0 / np.minimum(mean, 1.0 / floor_us)
        )
        return ReflectanceReading(_td4(compensated), off_td, read_time_us)

    def _read_time_us(self, td_us: Sequence[float]) -> float:
        """One QTR-RC read's duration: the charge, then the slowest sensor or the timeout."""
        return self.cfg.charge_time_us + min(max(td_us), self.cfg.timeout_us)

    def ambient_free_current(self, on_td_us: FloatArray, off_td_us: FloatArray) -> FloatArray:
        """Subtract the ambient current: 1/td_on - 1/td_off (1/us), at least 1/timeout.

        A reading at the timeout means less light than the timer can see: an emitters-on
        one gives the timeout's current, an emitters-off one subtracts nothing.
        """
        timeout = self.cfg.timeout_us
        floor_us = 0.5 * self.cfg.resolution_us
        on_current = 1.0 / np.maximum(on_td_us, floor_us)
        off_current = np.where(off_td_us >= timeout, 0.0, 1.0 / np.maximum(off_td_us, floor_us))
        current: FloatArray = np.where(
            on_td_us >= timeout, 1.0 / timeout, np.maximum(on_current - off_current, 1.0 / timeout)
        )
        return current


def _sum_td(current: Sequence[float], ambient_td_us: Sequence[float]) -> Td4:
    """td of the reflected currents (1/us) and the ambient light together: currents add
    (as numpy's 1 / (current + 1 / td_ambient), a zero read as infinite)."""
    a, b, c, d = (_inverse(r + _inverse(t)) for r, t in zip(current, ambient_td_us, strict=True))
    return (a, b, c, d)


def _inverse(value: float) -> float:
    return 1.0 / value if value != 0.0 else math.inf


def _td4(values: FloatArray) -> Td4:
    a, b, c, d = (float(v) for v in values)
    return (a, b, c, d)
