"""Typed schemas for every config group.

Plain dataclasses: Hydra validates the YAML against them at composition, and the code
receives instances of them (``OmegaConf.to_object``), never DictConfigs. Units are in
the field names; the paper's units (us, uT, pulses, duty 0..255) at the edges, SI inside.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum

from omegaconf import MISSING

from mazebot_lab.geometry import Heading

# --------------------------------------------------------------------------- choices
# A key whose values are a fixed set is an Enum: composition refuses any other value. Each
# member's name is its value (what the YAML and the command line say).


class MazeFormat(StrEnum):
    auto = "auto"
    text = "text"
    num = "num"
    maz = "maz"


class ByteOrder(StrEnum):
    auto = "auto"
    xy = "xy"  # index x*16+y
    yx = "yx"  # index y*16+x


class PlannerName(StrEnum):
    bfs = "bfs"
    dijkstra = "dijkstra"
    astar = "astar"
    student = "student"
    process = "process"


class ReflectanceMode(StrEnum):
    on = "on"
    on_and_off = "on_and_off"  # emitters-off reading compensated (the QTR OnAndOff idea)


class LandmarkOrientation(StrEnum):
    vertical = "vertical"  # north pole up
    along_border = "along_border"
    across_border = "across_border"


class LandmarkBorders(StrEnum):
    all = "all"
    open = "open"  # only borders without a partition


class Implementation(StrEnum):
    python = "python"
    firmware = "firmware"


class Strategy(StrEnum):
    y_and_posts = "y_and_posts"
    y_and_z = "y_and_z"


class CameraMode(StrEnum):
    truth = "truth"  # the true pose plus noise (fast)
    image = "image"  # rendered frames through the extractor


class Combine(StrEnum):
    either = "either"  # y_and_z: one axis past its threshold confirms a landmark
    both = "both"  # y_and_z: both axes in the same reading


class PostPairing(StrEnum):
    same_frame = "same_frame"
    within_dip = "within_dip"


class BorderAt(StrEnum):
    detection = "detection"
    midpoint = "midpoint"


class BackendName(StrEnum):
    sim = "sim"
    serial = "serial"
    simavr = "simavr"
    replay = "replay"


class LogCompression(StrEnum):
    """How run.mcap's chunks are compressed (every MCAP reader and Foxglove read all three)."""

    lz4 = "lz4"  # fast: a uk2019f run's recording about 15 us a tick cheaper than zstd's
    zstd = "zstd"  # about a fifth smaller than lz4's
    none = "none"  # about three times lz4's size


class SimavrUart(StrEnum):
    queue = "queue"  # the UART's bytes in-process (deterministic by construction)
    pty = "pty"  # on a new pseudo-terminal, opened with pyserial as the robot's port


# --------------------------------------------------------------------------- maze / task


@dataclass
class MazeConfig:
    """A maze: shipped inline as ``layout`` (micromouse text format) or read from ``path``."""

    name: str = "unnamed"
    description: str = ""
    layout: str | None = None
    path: str | None = None
    format: MazeFormat = MazeFormat.auto
    byte_order: ByteOrder = ByteOrder.auto  # .maz only
    start: list[int] | None = None
    heading: Heading | None = None
    target: list[int] | None = None
    # The kit's partitions (conf/maze/kit/paper.yaml; assumed: conf/assumptions/paper.yaml);
    # the walls of the simulated world. Drawings use the nominal thickness (geometry.py).
    partition_thickness_m: float = MISSING


@dataclass
class TargetChange:
    """The user picks a new target at a sim time, or when the robot's true cell is ``at_cell``."""

    target: list[int] = field(default_factory=list)
    time_s: float | None = None
    at_cell: list[int] | None = None


@dataclass
class TaskConfig:
    start: list[int] | None = None
    heading: Heading | None = None
    target: list[int] | None = None
    target_changes: list[TargetChange] = field(default_factory=list)
    max_replans: int = 8  # more replans than this and the run is lost


# --------------------------------------------------------------------------- planner


@dataclass
class PlannerConfig:
    name: PlannerName = PlannerName.bfs
    entry: str | None = None  # student only: PATH.py:function or module:function
    sparse: bool = False  # pass a scipy.sparse CSR matrix instead of a dense array
    max_dense_vertices: int = 4096  # a dense V x V matrix beyond this is refused
    command: str | None = None  # process only: the program and its arguments (shell words)
    # student and process planners run in a child process, each call under these limits
    timeout_s: float = 5.0  # wall clock; the CPU limit is this rounded up plus 1 s
    memory_limit_mb: int | None = 1024  # address space, where the platform limits it


# --------------------------------------------------------------------------- robot


@dataclass
class SensorMount:
    """A reflective sensor in the robot frame (x forward, y left, origin at the body centre)."""

    name: str = MISSING
    x_m: float = MISSING
    y_m: float = MISSING
    angle_rad: float = MISSING  # beam direction, counter-clockwise from +x
    height_m: float = MISSING  # above the floor: a wall shadows the sensor from low sunlight


@dataclass
class MotorConfig:
    """Duty to wheel speed: v = max_speed * (D - dead_zone) / (255 - dead_zone), first order lag."""

    max_wheel_speed_mps: float = MISSING
    dead_zone_duty: int = MISSING
    time_constant_s: float = MISSING
    left_gain: float = MISSING
    right_gain: float = MISSING
    battery_level: float = MISSING  # 1.0 full; scales both sides (the paper neglects it)
    coast_time_constant_s: float = MISSING


@dataclass
class RobotConfig:
    """The robot's body, drive and sensor mounts (conf/robot/*.yaml gives every value)."""

    name: str = MISSING
    body_length_m: float = MISSING
    body_width_m: float = MISSING
    body_height_m: float = MISSING
    body_corner_radius_m: float = MISSING  # the body's plan: a rectangle with rounded corners
    mass_kg: float = MISSING
    wheel_diameter_m: float = MISSING
    wheel_track_m: float = MISSING  # fitted to Table 2 (conf/robot/paper.yaml)
    axle_x_m: float = MISSING  # axle position along x in the robot frame
    encoder_counts_per_rev: int = MISSING
    sensors: list[SensorMount] = MISSING
    magnetometer_x_m: float = MISSING
    magnetometer_y_m: float = MISSING
    magnetometer_height_m: float = MISSING
    # The magnetometer's axes as robot-frame axes (x forward, y left, z up), in the sensor's
    # x, y, z order: ["-y", "x", "z"] means the sensor's x points right, its y forward (the
    # paper's frame: a landmark shows on y) and its z up.
    magnetometer_axes: list[str] = MISSING
    motors: MotorConfig = field(default_factory=MotorConfig)
    max_force_n: float = MISSING  # tyre traction, about mu m g
    max_torque_nm: float = MISSING  # traction at half the track


# --------------------------------------------------------------------------- sensors


@dataclass
class ReflectanceConfig:
    """QTR-RC reflective sensors: decay time td (us) against distance, beam cone, noise.

    td for a partition square to the beam is piecewise linear in the distance l (cm): the
    paper's characteristic, linear from 2 to 32 cm, steeper beyond. td is inversely
    proportional to the phototransistor current, so light sources add as 1/td.
    """

    mode: ReflectanceMode = MISSING
    # on_and_off: emitter-on/emitter-off pairs read per 20 Hz sample, their ambient-free
    # currents averaged (each pair takes about 2 timeouts, 4 ms; 4 pairs fit the 50 ms loop)
    on_and_off_pairs: int = MISSING
    timeout_us: float = MISSING
    charge_time_us: float = MISSING  # the lines are charged this long before each read
    resolution_us: float = MISSING  # micros() ticks on a 16 MHz AVR
    read_noise_us: float = MISSING  # one sigma, per reading
    gain_spread: float = MISSING  # relative, per sensor, drawn once per run
    max_range_m: float = MISSING  # beyond this no reflected light is seen
    beam_half_angle_rad: float = MISSING  # the emitter's cone
    n_rays: int = MISSING  # rays across the cone
    partition_intercept_us: float = MISSING
    partition_slope_us_per_cm: float = MISSING
    partition_far_slope_us_per_cm: float = MISSING  # beyond partition_linear_max_cm
    partition_linear_max_cm: float = MISSING
    # Posts (bare aluminium) glint: a specular return that saturates the phototransistor
    # (td near zero, erratic) while a post face is square to the beam within
    # post_glint_range_m, then fades as 1/l^3 (a small mirror: its share of the beam ~ 1/l,
    # the emitter's image ~ 1/l^2).
    post_mean_us: float = MISSING  # median td of a square-on glint at post_glint_range_m
    post_spread_us: float = MISSING  # its erratic spread (lognormal)
    post_glint_range_m: float = MISSING
    post_specular_width_rad: float = MISSING  # one-sigma roughness of the specular lobe


@dataclass
class MagnetometerConfig:
    """HMC5883L: three axes, read every control tick, in the paper's units (uT)."""

    read_time_us: float = MISSING  # the I2C transfer of one reading blocks the main loop
    noise_uT: float = MISSING  # one sigma, per axis
    range_uT: float = MISSING  # readings clip to +-range_uT
    # constant offset per sensor axis (x, y, z): the robot's own hard iron (motor magnets)
    offset_uT: list[float] = MISSING


@dataclass
class EncoderConfig:
    poll_rate_hz: float = MISSING
    slip: float = MISSING  # fraction of the wheel's rim travel the ground does not see


@dataclass
class CameraConfig:
    """The host's view of the robot through the overhead camera: rate, noise, tolerance."""

    rate_hz: float = MISSING
    position_noise_m: float = MISSING
    heading_noise_rad: float = MISSING
    # The host takes a robot seen this close to the cell its plan expects as being there.
    cell_tolerance_m: float = MISSING
    # truth: the true pose plus noise (fast); image: rendered frames through the extractor
    mode: CameraMode = MISSING
    # image mode: the frames into the log (/camera/image, JPEG) this often; 0: none
    image_log_hz: float = MISSING


class Table3Position(StrEnum):
    """Table 3's places across the corridor."""

    RL = "RL"  # close to the left partition: the left gap below close_gap_m
    RC = "RC"  # in the middle: both gaps at least close_gap_m
    RR = "RR"  # close to the right partition


@dataclass
class Table3Row:
    """One cell of Table 3: the partitions beside the robot (pL, pR; 1: present), its place
    across the corridor and the paper's intervals of the side readings (us, both ends in)."""

    partitions: list[int] = MISSING  # [pL, pR]
    position: Table3Position = MISSING
    td_left_us: list[int] = MISSING  # [low, high] of tdL
    td_right_us: list[int] = MISSING  # [low, high] of tdR


@dataclass
class Table3Config:
    """The paper's Table 3, what the reflectance model is calibrated against (no run reads
    it: calibration/table3.py and the sensor-calibration report compare readings to it)."""

    close_gap_m: float = MISSING  # "close" to a partition: a gap below this
    rows: list[Table3Row] = MISSING


@dataclass
class SensorsConfig:
    name: str = MISSING
    reflectance: ReflectanceConfig = field(default_factory=ReflectanceConfig)
    magnetometer: MagnetometerConfig = field(default_factory=MagnetometerConfig)
    encoders: EncoderConfig = field(default_factory=EncoderConfig)
    camera: CameraConfig = field(default_factory=CameraConfig)
    table3: Table3Config = field(default_factory=Table3Config)


# --------------------------------------------------------------------------- overhead camera


@dataclass
class CameraMountConfig:
    """Where the overhead camera hangs (conf/camera/*.yaml gives the ranges and reasons)."""

    height_m: float | None = MISSING  # lens above the floor; None: the maze fills fill_fraction
    fill_fraction: float = MISSING  # of the frame the maze spans (the tighter way), height_m None
    x_m: float | None = MISSING  # None: the optical axis meets the floor at the maze's centre
    y_m: float | None = MISSING
    tilt_rad: float = MISSING  # optical axis from the vertical
    tilt_azimuth_rad: float = MISSING  # maze-frame direction the axis leans toward
    turn_rad: float = MISSING  # about the vertical: image rows against the maze's x axis


@dataclass
class CameraSceneConfig:
    """How the kit looks to the camera: reflectances and the room's light."""

    floor_albedo: float = MISSING
    wall_albedo: float = MISSING
    post_albedo: float = MISSING
    robot_albedo: float = MISSING
    card_albedo: float = MISSING
    marker_card_m: float = MISSING  # white card the marker is printed on
    side_light: float = MISSING  # a vertical face's light relative to a top face's
    gradient: float = MISSING  # relative fall-off of the lamp light across the maze
    gradient_azimuth_rad: float = MISSING
    sun_gain: float = MISSING  # extra light in the sunlit patch, relative to the lamps (0: none)
    sun_x_m: float = MISSING
    sun_y_m: float = MISSING
    sun_size_m: list[float] = MISSING
    sun_angle_rad: float = MISSING
    sun_edge_m: float = MISSING  # penumbra width
    glare_gain: float = MISSING  # a lamp's specular spot on the floor, relative to the lamps
    glare_x_m: float = MISSING
    glare_y_m: float = MISSING
    glare_radius_m: float = MISSING


@dataclass
class OverheadCameraConfig:
    """The overhead camera: lens, mounting, exposure, noise, and the rendered scene."""

    name: str = MISSING
    source: str = MISSING  # sim (rendered) | device:N | a video file (camera watch)
    calibration: str | None = MISSING  # a calibration file (python -m mazebot_lab.camera calibrate)
    width_px: int = MISSING
    height_px: int = MISSING
    focal_px: float = MISSING
    principal_px: list[float] | None = MISSING  # None: the image centre
    distortion: list[float] = MISSING
    mount: CameraMountConfig = field(default_factory=CameraMountConfig)
    exposure_dn: float = MISSING  # grey level of a white (albedo 1) top face in the lamp light
    read_noise_dn: float = MISSING
    shot_noise_dn: float = MISSING  # variance per grey level
    blur_px: float = MISSING  # lens blur, Gaussian sigma
    scene: CameraSceneConfig = field(default_factory=CameraSceneConfig)


# --------------------------------------------------------------------------- lighting


@dataclass
class LightingConfig:
    """Ambient infrared, as the emitter-off decay time it causes (long = dark).

    Diffuse light reaches every sensor; a window adds direct light to sensors that look
    toward it unless a 100 mm wall between them and the window casts a shadow.
    """

    name: str = MISSING
    ambient_td_us: float = MISSING  # emitter-off td in the diffuse light
    sensor_spread: float = MISSING  # relative spread of the diffuse level between sensors
    window_azimuth_rad: float | None = MISSING  # maze-frame direction the light comes from
    window_elevation_rad: float = MISSING  # the sun's height above the horizon
    direct_td_us: float | None = MISSING  # emitter-off td of a sensor facing the window
    direct_half_power_rad: float = MISSING  # off-axis angle: half the direct light
    wall_height_m: float = MISSING  # partitions and posts: their shadows of the sun
    flicker_hz: float = MISSING  # mains lamps: 100 Hz
    flicker_depth: float = MISSING  # relative modulation of the diffuse level


# --------------------------------------------------------------------------- landmarks


@dataclass
class ClutterConfig:
    """Weak magnetic sources in the maze's metal parts (screws, fittings), at random positions.

    Their moments are mostly vertical, so they show mostly on z.
    """

    sources_per_cell: float = MISSING  # mean number per cell (Poisson), drawn once per run
    moment_Am2: float = MISSING  # largest moment; each source gets 0.5..1 of it
    depth_m: float = MISSING  # below the floor
    tilt_rad: float = MISSING  # one-sigma tilt of the moments from vertical


@dataclass
class LandmarksConfig:
    """A magnetic landmark under the middle of every cell border, modelled as dipoles.

    A bar of ``length_m`` along the border is ``segments`` dipoles sharing ``moment_Am2``.
    """

    type: str = MISSING
    moment_Am2: float = MISSING
    depth_m: float = MISSING  # of the magnet's centre below the floor
    orientation: LandmarkOrientation = MISSING
    length_m: float = MISSING  # 0: a point dipole
    segments: int = MISSING
    borders: LandmarkBorders = MISSING
    earth_field_uT: list[float] = MISSING  # maze frame
    clutter: ClutterConfig = field(default_factory=ClutterConfig)


# --------------------------------------------------------------------------- controller


@dataclass
class SpotTurn:
    """Table 2: one action's driver settings; pairs are (left, right)."""

    action: int = MISSING
    duty: list[int] = MISSING
    dir: list[int] = MISSING
    pulses: list[int] = MISSING


@dataclass
class LinearTable:
    """Table 4 (rows tdL bins, columns tdR bins) and Table 5 (duty per control action)."""

    td_left_bins_us: list[list[int]] = MISSING
    td_right_bins_us: list[list[int]] = MISSING
    table: list[list[str]] = MISSING
    duty: dict[str, list[int]] = MISSING


@dataclass
class BorderConfig:
    """Border detection thresholds (section 6.3)."""

    y_threshold_uT: float = MISSING
    post_left_us: list[int] = MISSING
    post_right_us: list[int] = MISSING


@dataclass
class ControllerConfig:
    name: str = MISSING
    implementation: Implementation = MISSING
    loop_rate_hz: float = MISSING
    spot_turns: list[SpotTurn] = MISSING
    linear: LinearTable = field(default_factory=LinearTable)
    forward_dir: list[int] = MISSING
    front_stop_us: int = MISSING
    entrance_pulses: int = MISSING
    plan_request_body_fraction: float = MISSING
    detection_lead_m: float = MISSING  # the side sensors at most this short of the border line
    # "The motions are always run separately" (section 4): after a spot turn the robot stands
    # until a tick brings no new pulse (the wheels stopped), at most this many ticks.
    turn_settle_ticks: int = MISSING
    turn_settle_quiet_ticks: int = MISSING  # stopped: this many ticks in a row without a pulse
    # Keep direction while y shows a landmark: the side sensors see the border's posts then.
    hold_at_borders: bool = MISSING
    hold_below_uT: float = MISSING  # ... while y is below this (a landmark is near)
    # Heading from the posts: at a border the two side sensors see their posts apart by the
    # yaw; after the detection the robot turns back by TL/TR ticks (Table 5's duties).
    heading_from_posts: bool = MISSING
    correction_deg_per_tick: float = MISSING  # the heading one TL or TR tick turns the robot
    heading_baseline_m: float = MISSING  # travel between the posts' readings = this * tan(yaw)
    max_correction_ticks: int = MISSING
    border: BorderConfig = field(default_factory=BorderConfig)


@dataclass
class LocalizationConfig:
    """Border detection (section 6.3); thresholds shared with the controller in its ``border``."""

    strategy: Strategy = MISSING
    z_threshold_uT: float = MISSING  # y_and_z: z above this shows a landmark
    combine: Combine = MISSING  # y_and_z: either axis confirms a landmark, or both
    # Mean wheel pulses since the exit began before a border may be seen. The side sensors
    # start 9.2 - 5.5 = 3.7 cm before the next border's posts.
    min_pulses_between_borders: int = MISSING
    # y_and_posts: same_frame (both posts in the dip's same reading) | within_dip (each post
    # seen while y is below the threshold)
    post_pairing: PostPairing = MISSING
    # Where the entrance's pulses count from: detection (the reading that completes the
    # signal) | midpoint (within_dip: halfway between the readings that saw the first post
    # and the second, where the middle of a yawed robot's front crossed the border)
    border_at: BorderAt = MISSING


# --------------------------------------------------------------------------- backend


@dataclass
class LinkConfig:
    """The link (docs/link_protocol.md); its rate is ``backend.baudrate``."""

    latency_s: float = MISSING  # sim: from the last bit sent to the bytes' arrival
    loss_rate: float = MISSING  # sim: the share of frames lost whole (drawn per frame)
    corruption_rate: float = MISSING  # sim: the share of bytes with one bit flipped (per byte)
    telemetry_every: int = MISSING  # control ticks per telemetry frame (0: no telemetry)
    tx_budget: int = MISSING  # bytes the robot sends in a tick at most; 0: baudrate / 10 per tick
    watchdog_s: float = MISSING  # robot: the host unheard this long stops the motors (0: off)
    silence_s: float = MISSING  # host: the robot unheard this long is silent
    heartbeat_s: float = MISSING  # either side: nothing else sent this long, a heartbeat
    resend_s: float = MISSING  # either side: an unacknowledged frame is sent again after this
    max_resends: int = MISSING  # then given up (0: never)


@dataclass
class BackendConfig:
    name: BackendName = MISSING
    physics_rate_hz: float = MISSING
    max_sim_time_s: float = MISSING
    link: LinkConfig = field(default_factory=LinkConfig)
    port: str | None = MISSING
    baudrate: int = MISSING
    uart: SimavrUart = MISSING  # backend=simavr: where the firmware's UART goes
    log: str | None = MISSING
    record: bool = MISSING
    log_compression: LogCompression = MISSING  # run.mcap's chunks: lz4, zstd or none
    # Log time = this date + sim time (Foxglove shows a date; the same seed, the same log).
    log_epoch: str = MISSING
    live_port: int = MISSING  # live=true: Foxglove's WebSocket server on 127.0.0.1 (0: any free)
    live_speed: float = MISSING  # live=true: sim seconds per wall second (0: as fast as it runs)
    # backend=serial (docs/real_robot.md): port is a device path or a pyserial URL (loop://,
    # socket://HOST:PORT). Opening is tried connect_attempts times, retry_delay_s apart, each
    # given connect_timeout_s; so is the handshake (the robot's reply to the host's hello).
    connect_timeout_s: float = MISSING
    connect_attempts: int = MISSING
    retry_delay_s: float = MISSING
    # A robot that resets mid-run is handshaken again and replanned from the camera's cell,
    # this many times; one more reset ends the run robot_reset.
    max_robot_resets: int = MISSING
    # The robot stand-in (sim world + onboard controller + the robot's link end) on a local
    # socket:// in place of the robot, with the simulated camera as the pose source.
    standin: bool = MISSING
    standin_speed: float = MISSING  # the stand-in's and the host's clock, times real time


# --------------------------------------------------------------------------- console


@dataclass
class ConsoleConfig:
    """The lab console (``python -m mazebot_lab.console``): where it listens, what it offers."""

    host: str = "127.0.0.1"
    port: int = 8765  # 0 picks a free port
    planners: list[str] = field(default_factory=lambda: ["bfs", "dijkstra", "astar"])
    runs_dir: str = "outputs/console"  # each run started from the page gets a directory here


# --------------------------------------------------------------------------- assumptions


@dataclass
class AssumptionEntry:
    """A model value the paper does not give: its config key (the nominal is that key's value
    in the composed config), its plausible range and why, and the paper number it was fitted
    to, if any. ``tied`` keys take the same value, ``tied_negated`` its negation (the other
    sensor of a symmetric pair). ``when`` names the config under which the value is in use
    (``key=value`` pairs, e.g. ``lighting.name=sunlight``); empty: always."""

    key: str = ""
    low: float = 0.0
    high: float = 0.0
    reason: str = ""
    fitted_to: str | None = None
    group: str = ""  # the mechanism it acts through; Morris can move a group as one factor
    scale: str = "linear"  # linear | log (varied evenly in log10 of the value)
    tied: list[str] = field(default_factory=list)
    tied_negated: list[str] = field(default_factory=list)
    when: list[str] = field(default_factory=list)


@dataclass
class SensitivityDesign:
    """How +experiment=sensitivity samples the ranges: OAT (each value at its low and high
    end, the others nominal) and/or Morris (``trajectories`` on a grid of ``levels``)."""

    methods: list[str] = field(default_factory=lambda: ["oat", "morris"])
    trajectories: int = 4
    levels: int = 4
    design_seed: int = 0
    # Morris over the entries' groups (each step moves one group): len(groups) + 1 points a
    # trajectory instead of one per assumption plus one
    morris_groups: bool = False
    # OAT ends only for the entries of these groups (empty: every entry); the rest stay nominal
    oat_groups: list[str] = field(default_factory=list)


@dataclass
class AssumptionsConfig:
    """Every assumed model value, listed once (conf/assumptions/paper.yaml)."""

    name: str = "paper"
    entries: list[AssumptionEntry] = field(default_factory=list)
    study: SensitivityDesign = field(default_factory=SensitivityDesign)
    # Values drawn at random in every run rather than set: what they are drawn from.
    drawn: dict[str, str] = field(default_factory=dict)


# --------------------------------------------------------------------------- root


@dataclass
class RunConfig:
    maze: MazeConfig = field(default_factory=MazeConfig)
    lighting: LightingConfig = field(default_factory=LightingConfig)
    sensors: SensorsConfig = field(default_factory=SensorsConfig)
    landmarks: LandmarksConfig = field(default_factory=LandmarksConfig)
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    localization: LocalizationConfig = field(default_factory=LocalizationConfig)
    planner: PlannerConfig = field(default_factory=PlannerConfig)
    robot: RobotConfig = field(default_factory=RobotConfig)
    backend: BackendConfig = field(default_factory=BackendConfig)
    task: TaskConfig = field(default_factory=TaskConfig)
    console: ConsoleConfig = field(default_factory=ConsoleConfig)
    assumptions: AssumptionsConfig = field(default_factory=AssumptionsConfig)
    camera: OverheadCameraConfig = field(default_factory=OverheadCameraConfig)
    seed: int = 0
    dry_run: bool = False
    live: bool = False  # serve the run to Foxglove as it happens (backend.live_port)
    overwrite: bool = False  # replace a run already in the run directory


GROUPS: dict[str, type] = {
    "maze": MazeConfig,
    "lighting": LightingConfig,
    "sensors": SensorsConfig,
    "landmarks": LandmarksConfig,
    "controller": ControllerConfig,
    "localization": LocalizationConfig,
    "planner": PlannerConfig,
    "robot": RobotConfig,
    "backend": BackendConfig,
    "console": ConsoleConfig,
    "assumptions": AssumptionsConfig,
    "camera": OverheadCameraConfig,
}
