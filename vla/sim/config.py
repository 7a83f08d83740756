"""Typed configs of the simulation: ``SimConfig``, ``RobotConfig``, ``TaskConfig``, ``ConditionConfig``.

Plain dataclasses with defaults and fields of simple types (str, int, float, bool, flat lists), so they
serve as Hydra structured-config schemas: ``configs/task/*.yaml``, ``configs/robot/*.yaml`` and
``configs/condition/*.yaml`` merge into them field by field. Each validates itself in ``__post_init__``
and raises :class:`vla.errors.ConfigError` with a one-line message.

Units: metres, seconds, radians unless a field name ends in ``_deg`` (degrees). Frames: the world frame
has its origin on the floor under the pelvis, x forward, y to the robot's left, z up; for the fixed
pelvis the robot frame is the world frame.

Ranges written as "bands" are flat lists ``[lo1, hi1, lo2, hi2, ...]``: a union of closed intervals
(a flat list because OmegaConf does not coerce ints inside nested lists).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

from vla.errors import ConfigError

CAMERA_NAMES = ("head", "wrist")
RENDER_QUALITIES = ("fast", "full")
TASK_KINDS = ("pick", "move", "multi")
OBJECT_NAMES = ("cup", "box", "bottle")
DIRECTIONS = ("left", "right")
BALANCE_LAYERS = ("none", "wholebody")  # wholebody: vla.sim.balance.WholeBodyBalance (free pelvis)
COLLISION_MODES = ("model", "limbs")  # see RobotConfig.collisions and vla.sim.scene.collision_masks


def configs_dir() -> Path:
    """The repository's ``configs/`` directory (``$VLA_CONFIG_DIR`` overrides it)."""
    from vla.config.paths import CONFIG_DIR

    return CONFIG_DIR


def cache_dir(override: str = "") -> Path:
    """Where derived assets (decimated meshes) are cached: ``override``, else ``$VLA_CACHE``, else
    ``~/.cache/vla``."""
    if override:
        return Path(override).expanduser()
    env = os.environ.get("VLA_CACHE")
    if env:
        return Path(env).expanduser()
    return Path.home() / ".cache" / "vla"


def _check(cond: bool, msg: str) -> None:
    if not cond:
        raise ConfigError(msg)


def _check_bands(name: str, bands: list[float], lo: float = -math.inf, hi: float = math.inf) -> None:
    _check(
        len(bands) >= 2 and len(bands) % 2 == 0,
        f"{name} must be a flat list of interval pairs [lo1, hi1, ...], got {list(bands)}",
    )
    for a, b in zip(bands[0::2], bands[1::2]):
        _check(a <= b, f"{name}: interval [{a}, {b}] has lo > hi")
        _check(lo <= a and b <= hi, f"{name}: interval [{a}, {b}] is outside [{lo}, {hi}]")


@dataclass
class SimConfig:
    """Physics and rendering settings.

    image_size: square image side in pixels. timestep: physics step (s); substeps: physics steps per
    control step (control_dt = timestep * substeps; 16 x 1/480 s = 1/30 s). render_quality: ``fast``
    (CPU: no shadows/reflections/skybox, finite floor, decimated visual meshes, per-camera culling) or
    ``full`` (original meshes and look). decimate_ratio: fraction of faces kept per visual mesh (fast;
    1.0 = original meshes); decimate_min_faces: no mesh is decimated below this many faces;
    weld_tolerance (m): vertices closer than this are merged before decimation. cameras: which cameras
    render (``[]`` = physics only). head_fovy / wrist_fovy: vertical field of view (degrees).
    cache_dir: decimated-mesh cache ("" = ``$VLA_CACHE`` or ``~/.cache/vla``).
    """

    image_size: int = 128
    timestep: float = 1.0 / 480.0
    substeps: int = 16
    render_quality: str = "fast"
    decimate_ratio: float = 0.02
    decimate_min_faces: int = 60
    weld_tolerance: float = 1e-4
    cameras: list[str] = field(default_factory=lambda: ["head", "wrist"])
    head_fovy: float = 60.0
    wrist_fovy: float = 85.0
    cache_dir: str = ""

    def __post_init__(self) -> None:
        _check(
            16 <= int(self.image_size) <= 2048, f"sim.image_size must be in 16..2048, got {self.image_size}"
        )
        _check(0 < self.timestep <= 0.01, f"sim.timestep must be in (0, 0.01] s, got {self.timestep}")
        _check(1 <= int(self.substeps) <= 1000, f"sim.substeps must be in 1..1000, got {self.substeps}")
        _check(
            self.render_quality in RENDER_QUALITIES,
            f"sim.render_quality must be one of {list(RENDER_QUALITIES)}, got {self.render_quality!r}",
        )
        _check(
            0 < self.decimate_ratio <= 1, f"sim.decimate_ratio must be in (0, 1], got {self.decimate_ratio}"
        )
        _check(
            self.decimate_min_faces >= 4,
            f"sim.decimate_min_faces must be >= 4, got {self.decimate_min_faces}",
        )
        _check(
            0 <= self.weld_tolerance < 0.01,
            f"sim.weld_tolerance must be in [0, 0.01) m, got {self.weld_tolerance}",
        )
        self.cameras = list(self.cameras)
        for cam in self.cameras:
            _check(cam in CAMERA_NAMES, f"sim.cameras: unknown camera {cam!r}; valid: {list(CAMERA_NAMES)}")
        _check(len(set(self.cameras)) == len(self.cameras), f"sim.cameras has duplicates: {self.cameras}")
        for name in ("head_fovy", "wrist_fovy"):
            v = getattr(self, name)
            _check(10 <= v <= 160, f"sim.{name} must be in 10..160 degrees, got {v}")

    @property
    def control_dt(self) -> float:
        """Seconds per control step."""
        return self.timestep * self.substeps


@dataclass
class RobotConfig:
    """Which G1 and how it is held.

    name: ``g1_fixed`` (pelvis welded in place) or a free-pelvis variant such as ``g1_standing``.
    fixed_base: delete the pelvis free joint. pelvis_height: pelvis z at reset (m). leg_kp: position
    gain of the 12 leg actuators (N m / rad). leg_posture: the 12 leg joint targets (rad, model order,
    held by the leg actuators). home_posture: the 31 upper-body joint positions at reset (rad, order
    ``vla.sim.robots.UPPER_BODY_JOINTS``). hand_capsule_collision: keep the 5 cm capsules around the
    hands (FACTS: the right one pushes objects away; off by default). exclude_elbow_wrist: exclude
    contacts between each elbow capsule and its wrist links (they overlap). collisions: which contact
    pairs the physics checks (``COLLISION_MODES``): ``model`` keeps every pair the menagerie model
    allows (any two robot links that are not parent and child); ``limbs`` gives each limb a contact
    bitmask so that the world (floor, table, objects) collides with everything and each arm (shoulder to
    fingertips) collides with the world, the torso and pelvis, the legs and the other arm, but never with
    its own links (the overlapping wrist meshes and the finger links' hulls were checked, and often in
    contact, at every substep); torso, pelvis and legs collide with the world and the arms only. The
    expert's collision limits (hand and forearm vs table, right arm vs torso and pelvis, hand vs other
    objects) all pass these masks. ``limbs`` makes physics alone about 1.15x faster (scripts/bench_sim.py)
    but changes contacts, so it is opt-in: the recorded datasets and measured policies use ``model``.
    balance: the layer that turns
    upper-body targets into all actuator targets (``none``: legs hold ``leg_posture``). fall_height (m) /
    fall_tilt_deg: a free pelvis below this height or tilted more than this counts as a fall.
    waist_max_velocity: the balance layer's speed bound on the waist yaw, roll and pitch joints (rad/s,
    that order; ``[]``: none): the layer's QP moves the waist no faster, and the expert plans within it
    (``balance: wholebody`` only). ankle_feedback: ``[kp, kd]``, the balance layer's ankle strategy on
    the measured pelvis pitch: each tick it adds ``kp * pitch + kd * pitch_rate`` (rad per rad, rad per
    rad/s; the pelvis's pitch relative to its reset orientation and its body-frame rate), clipped to
    ``vla.sim.balance.ANKLE_FEEDBACK_LIMIT``, to both ankle pitch targets; ``[0, 0]``: none, the legs
    follow the kinematic reference alone (``balance: wholebody`` only). arm_yield_margin (m): when the
    measured centre of pressure of the feet comes within this distance of the support polygon's edge,
    the balance layer stops pressing with the arms that touch something (their targets yield to the
    measured arm, held against gravity) until it is back inside; 0: off (``balance: wholebody`` only;
    :class:`vla.sim.balance.WholeBodyBalance`).
    """

    name: str = "g1_fixed"
    fixed_base: bool = True
    pelvis_height: float = 0.793
    leg_kp: float = 500.0
    leg_posture: list[float] = field(default_factory=lambda: [0.0] * 12)
    home_posture: list[float] = field(default_factory=list)
    hand_capsule_collision: bool = False
    exclude_elbow_wrist: bool = True
    collisions: str = "model"
    balance: str = "none"
    fall_height: float = 0.55
    fall_tilt_deg: float = 45.0
    waist_max_velocity: list[float] = field(default_factory=list)
    ankle_feedback: list[float] = field(default_factory=lambda: [0.0, 0.0])
    arm_yield_margin: float = 0.0

    def __post_init__(self) -> None:
        _check(bool(self.name), "robot.name must not be empty")
        _check(
            0.3 < self.pelvis_height < 1.5,
            f"robot.pelvis_height must be in (0.3, 1.5) m, got {self.pelvis_height}",
        )
        _check(self.leg_kp > 0, f"robot.leg_kp must be > 0, got {self.leg_kp}")
        self.leg_posture = [float(v) for v in self.leg_posture]
        _check(len(self.leg_posture) == 12, f"robot.leg_posture needs 12 values, got {len(self.leg_posture)}")
        self.home_posture = [float(v) for v in self.home_posture]
        _check(
            len(self.home_posture) in (0, 31),
            f"robot.home_posture needs 31 values (or [] for the default), got {len(self.home_posture)}",
        )
        _check(
            self.collisions in COLLISION_MODES,
            f"robot.collisions must be one of {list(COLLISION_MODES)}, got {self.collisions!r}",
        )
        _check(
            self.balance in BALANCE_LAYERS,
            f"robot.balance must be one of {list(BALANCE_LAYERS)}, got {self.balance!r}",
        )
        _check(
            0 < self.fall_tilt_deg <= 90, f"robot.fall_tilt_deg must be in (0, 90], got {self.fall_tilt_deg}"
        )
        self.waist_max_velocity = [float(v) for v in self.waist_max_velocity]
        _check(
            len(self.waist_max_velocity) in (0, 3) and all(v > 0 for v in self.waist_max_velocity),
            "robot.waist_max_velocity needs 3 speeds > 0 rad/s (waist yaw, roll, pitch) or [] for none, "
            f"got {self.waist_max_velocity}",
        )
        _check(
            not self.waist_max_velocity or self.balance != "none",
            "robot.waist_max_velocity bounds the balance layer's waist: set robot.balance=wholebody "
            "(with fixed_base: false) or leave it []",
        )
        gains = list(self.ankle_feedback)
        _check(
            len(gains) == 2
            and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in gains)
            and all(math.isfinite(v) and v >= 0 for v in gains),
            f"robot.ankle_feedback needs [kp, kd], two finite gains >= 0, got {gains}",
        )
        self.ankle_feedback = [float(v) for v in gains]
        _check(
            not any(self.ankle_feedback) or self.balance != "none",
            "robot.ankle_feedback is part of the balance layer: set robot.balance=wholebody "
            "(with fixed_base: false) or leave it [0, 0]",
        )
        _check(
            isinstance(self.arm_yield_margin, (int, float))
            and not isinstance(self.arm_yield_margin, bool)
            and math.isfinite(self.arm_yield_margin)
            and 0 <= self.arm_yield_margin < 0.05,
            f"robot.arm_yield_margin must be a distance in [0, 0.05) m, got {self.arm_yield_margin}",
        )
        self.arm_yield_margin = float(self.arm_yield_margin)
        _check(
            not self.arm_yield_margin or self.balance != "none",
            "robot.arm_yield_margin is part of the balance layer: set robot.balance=wholebody "
            "(with fixed_base: false) or leave it 0",
        )


@dataclass
class TaskConfig:
    """One language task (or ``kind: multi``: a list of task names, e.g. ``task=all``).

    kind: ``pick`` or ``move``. object: ``cup``, ``box`` or ``bottle``. direction: ``left`` (+y) or
    ``right`` (-y) for moves, null for picks. instruction: the canonical sentence; paraphrases: other
    phrasings for training variety. max_seconds: episode limit (s). lift_height (m): a pick needs the
    object's lowest point this far above the table top; move_distance (m): a move needs this
    displacement in the named direction; max_tilt_deg: "upright" means tilted less than this;
    hold_seconds: how long the success condition must hold before the episode ends in success.
    """

    name: str = "pick_red_cup"
    kind: str = "pick"
    object: str = "cup"
    direction: str | None = None
    instruction: str = "pick up the red cup"
    paraphrases: list[str] = field(default_factory=list)
    max_seconds: float = 14.0
    tasks: list[str] = field(default_factory=list)
    lift_height: float = 0.05
    move_distance: float = 0.10
    max_tilt_deg: float = 15.0
    hold_seconds: float = 0.5

    def __post_init__(self) -> None:
        _check(bool(self.name), "task.name must not be empty")
        _check(
            self.kind in TASK_KINDS,
            f"task {self.name}: kind must be one of {list(TASK_KINDS)}, got {self.kind!r}",
        )
        self.paraphrases = [str(p) for p in self.paraphrases]
        self.tasks = [str(t) for t in self.tasks]
        if self.kind == "multi":
            _check(len(self.tasks) > 0, f"task {self.name}: kind multi needs a non-empty tasks list")
            return
        _check(not self.tasks, f"task {self.name}: only kind multi may list tasks")
        _check(
            self.object in OBJECT_NAMES,
            f"task {self.name}: object must be one of {list(OBJECT_NAMES)}, got {self.object!r}",
        )
        if self.kind == "move":
            _check(
                self.direction in DIRECTIONS,
                f"task {self.name}: a move needs direction in {list(DIRECTIONS)}, got {self.direction!r}",
            )
        else:
            _check(
                self.direction is None,
                f"task {self.name}: a pick takes direction null, got {self.direction!r}",
            )
        _check(bool(self.instruction.strip()), f"task {self.name}: instruction must not be empty")
        _check(self.max_seconds > 0, f"task {self.name}: max_seconds must be > 0, got {self.max_seconds}")
        _check(0 < self.lift_height < 0.5, f"task {self.name}: lift_height must be in (0, 0.5) m")
        _check(0 < self.move_distance < 0.5, f"task {self.name}: move_distance must be in (0, 0.5) m")
        _check(0 < self.max_tilt_deg < 90, f"task {self.name}: max_tilt_deg must be in (0, 90)")
        _check(
            0 <= self.hold_seconds < self.max_seconds,
            f"task {self.name}: hold_seconds must be in [0, max_seconds)",
        )

    @property
    def is_multi(self) -> bool:
        return self.kind == "multi"


@dataclass
class ConditionConfig:
    """A domain-randomization distribution (``nominal`` or ``randomized``), sampled per reset from the seed.

    position_jitter: half-ranges (m) of the uniform x and y offsets of each object around its nominal
    spot; min_offset (m): smallest Chebyshev offset max(|dx|, |dy|) of each object from its nominal spot
    (0 keeps the whole square; above 0 only the band outside that inner square is drawn, for data aimed
    at the far spots); min_offset_objects: which objects ``min_offset`` holds for, ``all`` or ``target``
    (only the episode's task object; the others are drawn in the whole square); workspace_x /
    workspace_y: [min, max] (m) every object centre must lie in (redrawn otherwise);
    min_separation (m): smallest distance between object centres (redrawn otherwise); move_clearance (m):
    the cup's spot 0.16 m to the left and the box's 0.16 m to the right must be this far from the other
    objects. hue_offset_deg: band of hue rotations (degrees) applied to each object's nominal colour.
    light_diffuse / light_ambient: bands of the key light's diffuse and the ambient intensity (0..1);
    light_azimuth_deg: band of the key light's azimuth offset from straight ahead; light_elevation_deg:
    band of its elevation above the horizon. camera_rot_deg: band of each camera's rotation offset about
    each of its three axes (degrees); camera_pos: band of each camera's position offset per axis (m).
    """

    name: str = "nominal"
    position_jitter: list[float] = field(default_factory=lambda: [0.10, 0.10])
    min_offset: float = 0.0
    min_offset_objects: str = "all"
    workspace_x: list[float] = field(default_factory=lambda: [0.29, 0.62])
    workspace_y: list[float] = field(default_factory=lambda: [-0.38, 0.12])
    min_separation: float = 0.13
    move_clearance: float = 0.10
    hue_offset_deg: list[float] = field(default_factory=lambda: [-30.0, 30.0])
    light_diffuse: list[float] = field(default_factory=lambda: [0.55, 0.85])
    light_ambient: list[float] = field(default_factory=lambda: [0.2, 0.35])
    light_azimuth_deg: list[float] = field(default_factory=lambda: [-30.0, 30.0])
    light_elevation_deg: list[float] = field(default_factory=lambda: [55.0, 80.0])
    camera_rot_deg: list[float] = field(default_factory=lambda: [-2.0, 2.0])
    camera_pos: list[float] = field(default_factory=lambda: [-0.005, 0.005])

    def __post_init__(self) -> None:
        _check(bool(self.name), "condition.name must not be empty")
        self.position_jitter = [float(v) for v in self.position_jitter]
        _check(
            len(self.position_jitter) == 2 and all(0 <= v <= 0.3 for v in self.position_jitter),
            f"condition {self.name}: position_jitter needs [x, y] half-ranges in [0, 0.3] m",
        )
        _check(
            self.min_offset == 0 or 0 < self.min_offset < max(self.position_jitter),
            f"condition {self.name}: min_offset must be in [0, max(position_jitter)) m",
        )
        _check(
            self.min_offset_objects in ("all", "target"),
            f"condition {self.name}: min_offset_objects={self.min_offset_objects!r} must be all | target",
        )
        for name in ("workspace_x", "workspace_y"):
            v = [float(x) for x in getattr(self, name)]
            setattr(self, name, v)
            _check(
                len(v) == 2 and v[0] < v[1], f"condition {self.name}: {name} needs [min, max] with min < max"
            )
        _check(0 <= self.min_separation < 0.5, f"condition {self.name}: min_separation must be in [0, 0.5) m")
        _check(0 <= self.move_clearance < 0.5, f"condition {self.name}: move_clearance must be in [0, 0.5) m")
        _check_bands(f"condition {self.name}: hue_offset_deg", self.hue_offset_deg, -180, 180)
        _check_bands(f"condition {self.name}: light_diffuse", self.light_diffuse, 0, 2)
        _check_bands(f"condition {self.name}: light_ambient", self.light_ambient, 0, 1)
        _check_bands(f"condition {self.name}: light_azimuth_deg", self.light_azimuth_deg, -180, 180)
        _check_bands(f"condition {self.name}: light_elevation_deg", self.light_elevation_deg, 5, 90)
        _check_bands(f"condition {self.name}: camera_rot_deg", self.camera_rot_deg, -20, 20)
        _check_bands(f"condition {self.name}: camera_pos", self.camera_pos, -0.1, 0.1)


def from_dict[T](cls: type[T], data: dict[str, Any], what: str) -> T:
    """Build a config dataclass from a plain dict through OmegaConf (type checks, unknown keys)."""
    from omegaconf import OmegaConf
    from omegaconf.errors import OmegaConfBaseException

    try:
        merged = OmegaConf.merge(OmegaConf.structured(cls), OmegaConf.create(data))
        return OmegaConf.to_object(merged)  # type: ignore[return-value]
    except OmegaConfBaseException as e:
        first = str(e).splitlines()[0] if str(e) else type(e).__name__
        raise ConfigError(f"{what}: {first}") from None


def group_names(group: str) -> list[str]:
    """Names of the yaml files in ``configs/<group>/`` (without ``.yaml``), sorted."""
    d = configs_dir() / group
    if not d.is_dir():
        return []
    return sorted(p.stem for p in d.glob("*.yaml"))


def load_group[T](group: str, name: str, cls: type[T]) -> T:
    """Read ``configs/<group>/<name>.yaml`` into ``cls``; an unknown name raises ConfigError listing the
    valid ones.

    A file may start from other files of its group as Hydra composes it: ``defaults: [randomized, _self_]``
    merges ``randomized.yaml`` first and this file's own fields over it (``_self_`` last when left out), so
    this loader and the Hydra apps give the same config."""
    return from_dict(cls, _group_fields(group, name, ()), str(configs_dir() / group / f"{name}.yaml"))


def _group_fields(group: str, name: str, chain: tuple[str, ...]) -> dict[str, Any]:
    """The merged fields of ``configs/<group>/<name>.yaml`` with its defaults list resolved in its group."""
    import yaml
    from omegaconf import OmegaConf

    names = group_names(group)
    if name not in names:
        where = f" (in the defaults of {group}/{chain[-1]}.yaml)" if chain else ""
        raise ConfigError(f"unknown {group} {name!r}{where}; valid: {', '.join(names) or '(none found)'}")
    if name in chain:
        raise ConfigError(f"{group} defaults loop: {' -> '.join((*chain, name))}; remove one of them")
    path = configs_dir() / group / f"{name}.yaml"
    try:
        data = yaml.safe_load(path.read_text()) or {}
    except yaml.YAMLError as e:
        raise ConfigError(f"{path}: not valid YAML ({str(e).splitlines()[0]})") from None
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: expected a mapping of fields")
    defaults = data.pop("defaults", None) or []
    if not isinstance(defaults, list) or not all(isinstance(d, str) for d in defaults):
        raise ConfigError(f"{path}: defaults must be a list of {group} names (and _self_), got {defaults!r}")
    if "_self_" not in defaults:
        defaults = [*defaults, "_self_"]
    parts = [data if d == "_self_" else _group_fields(group, d, (*chain, name)) for d in defaults]
    return OmegaConf.to_container(OmegaConf.merge(*[OmegaConf.create(p) for p in parts]))  # type: ignore[return-value]


def to_dict(cfg: Any) -> dict[str, Any]:
    """A config dataclass as a plain JSON-serializable dict."""
    return {f.name: getattr(cfg, f.name) for f in fields(cfg)}
