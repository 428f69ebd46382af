"""The simulator's inner loops in C (_kernels.c)."""

from collections.abc import Callable, Sequence
from typing import Any, TypeVar

import numpy as np
import numpy.typing as npt

_T = TypeVar("_T")
_Floats = npt.NDArray[np.float64]
_Ints = npt.NDArray[np.int64]
_Four = tuple[float, float, float, float]

class Boxes:
    def __init__(
        self,
        lo_x: _Floats,
        lo_y: _Floats,
        hi_x: _Floats,
        hi_y: _Floats,
        material: _Ints,
        cell_m: float,
    ) -> None: ...
    def trace(
        self,
        x_m: float,
        y_m: float,
        angle_rad: float,
        x0_m: float,
        y0_m: float,
        max_range_m: float,
        wide_reach: int,
    ) -> tuple[float, int, float]: ...

class Optics:
    def __init__(self, params: Sequence[float]) -> None: ...
    def set_reading(
        self,
        gain0: float,
        gain1: float,
        gain2: float,
        gain3: float,
        ambient_td0_us: float,
        ambient_td1_us: float,
        ambient_td2_us: float,
        ambient_td3_us: float,
        timeout_us: float,
        read_noise_us: float,
        resolution_us: float,
        charge_time_us: float,
    ) -> None: ...
    def current(
        self,
        boxes: Boxes,
        x_m: float,
        y_m: float,
        theta_rad: float,
        z0: float,
        z1: float,
        z2: float,
        z3: float,
    ) -> _Four: ...

def digitise(
    td0: float,
    td1: float,
    td2: float,
    td3: float,
    z0: float,
    z1: float,
    z2: float,
    z3: float,
    phase0: float,
    phase1: float,
    phase2: float,
    phase3: float,
    timeout_us: float,
    read_noise_us: float,
    resolution_us: float,
) -> _Four: ...
def dipole_field_uT(
    positions: _Floats, moments: _Floats, x: float, y: float, z: float
) -> tuple[float, float, float]: ...
def drive(
    functions: Sequence[int],
    space: int,
    body: int,
    control: int,
    left: Sequence[float],
    right: Sequence[float],
    dt_s: float,
    half_track_m: float,
    clock: _Floats,
) -> tuple[list[float], list[float]]: ...
def poll_encoder(
    rim: Sequence[float],
    dt_s: float,
    start_m: float,
    per_m: float,
    pin: int,
    count: int,
    t0_s: float,
    t1_s: float,
    poll_rate_hz: float,
    resume_s: float,
) -> tuple[float, int, int]: ...
def magnetometer_reading(
    positions: _Floats,
    moments: _Floats,
    x: float,
    y: float,
    cos_t: float,
    sin_t: float,
    constants: Sequence[float],
    z0: float,
    z1: float,
    z2: float,
) -> tuple[float, float, float]: ...

class Period:
    def __init__(
        self,
        functions: Sequence[int],
        space: int,
        body: int,
        control: int,
        clock: npt.NDArray[np.float64],
        constants: Sequence[float],
    ) -> None: ...
    def run(
        self,
        duty_left: int,
        duty_right: int,
        dir_left: int,
        dir_right: int,
        stop_left_at: int,
        stop_right_at: int,
        stop_sum_at: int,
        v_left: float,
        v_right: float,
        travel_left: float,
        travel_right: float,
        pin_left: int,
        count_left: int,
        pin_right: int,
        count_right: int,
        step_index: int,
        resume_s: float,
    ) -> tuple[float, float, float, float, int, int, int, int, int]: ...
    def set_sensing(
        self,
        position_fn: int,
        optics: Optics,
        boxes: Boxes,
        positions: _Floats,
        moments: _Floats,
        cells_x: _Ints,
        cells_y: _Ints,
        constants: Sequence[float],
        mount_x_m: float,
        mount_y_m: float,
        cell_m: float,
        reach_cells: int,
    ) -> None: ...
    def set_random(self, bit_generator: Any) -> None: ...
    def set_frames(
        self,
        frame_type: type[Any],
        frame_names: tuple[str, ...],
        pose_type: type[tuple[float, float, float]],
        camera_rate_hz: float,
        read_time_us: float,
    ) -> None: ...
    def step_frame(self, cmd: Any) -> tuple[Any, Any, tuple[float, float, float] | None]: ...
    @property
    def state(self) -> tuple[float, float, float, float, int, int, int, int]: ...
    @state.setter
    def state(self, value: Sequence[float]) -> None: ...
    step_index: int
    resume_s: float
    camera_frames: int

def json_object(
    keys: tuple[str, ...],
    values: tuple[Any, ...],
    escape: Callable[[str], str],
    fallback: Callable[[Any], str],
) -> bytes: ...
def log_json(
    logs: tuple[Callable[[bytes, int], Any], ...],
    keys: tuple[tuple[str, ...] | None, ...],
    values: tuple[Any, ...],
    log_time_ns: int,
    escape: Callable[[str], str],
    fallback: Callable[[Any], str],
) -> None: ...
def frame_transform(
    log_time_ns: int, parent: str, child: str, x: float, y: float, theta: float
) -> bytes: ...
def pose_in_frame(log_time_ns: int, frame: str, x: float, y: float, theta: float) -> bytes: ...
def line_strip_scene(
    log_time_ns: int,
    frame: str,
    entity_id: str,
    points: list[tuple[float, float]],
    z: float,
    thickness: float,
    r: float,
    g: float,
    b: float,
    a: float,
) -> bytes: ...
def new_frozen(cls: type[_T], names: tuple[str, ...], *values: Any) -> _T: ...
def cobs_encode(data: bytes) -> bytes: ...
def cobs_decode(encoded: bytes) -> bytes | None: ...
def link_frame(seq: int, kind: int, payload: bytes) -> bytes: ...
def ints_within(values: tuple[int, ...], lows: tuple[int, ...], highs: tuple[int, ...]) -> bool: ...
