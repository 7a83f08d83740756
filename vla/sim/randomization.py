"""Seeded domain randomization: object spots, object hues, lighting and camera pose.

:func:`sample` draws everything from a ``numpy.random.Generator`` (built from the episode seed) into a
JSON-serializable dict; :func:`apply` writes it into the compiled model's fields (``geom_rgba``,
``light_*``, ``cam_pos``/``cam_quat``) and the objects' free-joint ``qpos``. Nothing is recompiled.

Frames and units: world frame (x forward, y left, z up), metres, degrees in the record.
"""

from __future__ import annotations

import colorsys
from dataclasses import dataclass

import numpy as np

from vla.errors import ConfigError
from vla.sim import objects as obj
from vla.sim.config import ConditionConfig
from vla.sim.rotations import quat_mul
from vla.sim.scene import KEY_LIGHT

MOVE_SHIFT = 0.16
"""How far (m) a move task carries its object; the spot that far to the side must be free."""
MAX_DRAWS = 10_000
LIGHT_TARGET = np.array([0.45, -0.1, obj.TABLE_TOP_Z])


def sample_band(rng: np.random.Generator, bands: list[float]) -> float:
    """A uniform draw from a union of intervals ``[lo1, hi1, lo2, hi2, ...]`` (an interval is chosen
    with probability proportional to its length; all equally when all are points)."""
    lo = np.asarray(bands[0::2], dtype=np.float64)
    hi = np.asarray(bands[1::2], dtype=np.float64)
    width = hi - lo
    p = width / width.sum() if width.sum() > 0 else np.full(len(lo), 1.0 / len(lo))
    i = int(rng.choice(len(lo), p=p)) if len(lo) > 1 else 0
    return float(lo[i] + rng.random() * width[i])


def in_bands(value: float, bands: list[float], tol: float = 1e-9) -> bool:
    """Whether ``value`` lies in the union of intervals ``bands``."""
    return any(a - tol <= value <= b + tol for a, b in zip(bands[0::2], bands[1::2]))


def _layout_ok(xy: dict[str, np.ndarray], c: ConditionConfig) -> bool:
    names = list(xy)
    for n in names:
        x, y = xy[n]
        if not (c.workspace_x[0] <= x <= c.workspace_x[1] and c.workspace_y[0] <= y <= c.workspace_y[1]):
            return False
    for i, a in enumerate(names):
        for b in names[i + 1 :]:
            if np.linalg.norm(xy[a] - xy[b]) < c.min_separation:
                return False
    # keep the left-to-right order so the cup's left side and the box's right side stay free
    if xy["cup"][1] <= xy["box"][1]:
        return False
    table_y = (
        obj.TABLE_CENTER_Y - obj.TABLE_WIDTH / 2 + 0.05,
        obj.TABLE_CENTER_Y + obj.TABLE_WIDTH / 2 - 0.05,
    )
    for mover, sign in (("cup", 1.0), ("box", -1.0)):
        goal = xy[mover] + np.array([0.0, sign * MOVE_SHIFT])
        if not table_y[0] <= goal[1] <= table_y[1]:
            return False
        for other in names:
            if other != mover and np.linalg.norm(goal - xy[other]) < c.move_clearance:
                return False
    return True


def _offset(rng: np.random.Generator, jx: float, jy: float, min_offset: float) -> np.ndarray:
    """A uniform (dx, dy) offset (m) in the square of half-ranges ``jx``, ``jy`` with ``max(|dx|, |dy|)``
    at least ``min_offset`` (redrawn otherwise). With ``min_offset`` 0 it is one draw, so the seeds of
    a condition without it give the layouts they always gave."""
    off = rng.uniform([-jx, -jy], [jx, jy])
    while np.abs(off).max() < min_offset:
        off = rng.uniform([-jx, -jy], [jx, jy])
    return off


def sample_layout(
    rng: np.random.Generator, c: ConditionConfig, target: str | None = None
) -> dict[str, np.ndarray]:
    """Object centres (x, y) in metres: each nominal spot plus a uniform offset within
    ``position_jitter`` (outside the inner square of half-side ``min_offset``: for every object, or with
    ``min_offset_objects: target`` for ``target`` alone), all redrawn together until the layout rules
    hold."""
    jx, jy = c.position_jitter
    if c.min_offset > 0 and c.min_offset_objects == "target" and target not in obj.OBJECT_BY_NAME:
        raise ConfigError(
            f"condition {c.name}: min_offset_objects=target needs the episode's target object, got "
            f"{target!r}: pass one of {', '.join(obj.OBJECT_BY_NAME)}"
        )

    def floor(name: str) -> float:
        return c.min_offset if c.min_offset_objects == "all" or name == target else 0.0

    for _ in range(MAX_DRAWS):
        xy = {o.name: np.array(o.nominal_xy) + _offset(rng, jx, jy, floor(o.name)) for o in obj.OBJECTS}
        if _layout_ok(xy, c):
            return xy
    raise ConfigError(
        f"condition {c.name}: no valid object layout in {MAX_DRAWS} draws; widen workspace_x/workspace_y "
        "or reduce min_separation/move_clearance"
    )


def rotate_hue(rgb: tuple[float, float, float], degrees: float) -> tuple[float, float, float]:
    """``rgb`` (0..1) with its hue rotated by ``degrees``."""
    h, s, v = colorsys.rgb_to_hsv(*rgb)
    return colorsys.hsv_to_rgb((h + degrees / 360.0) % 1.0, s, v)


def light_direction(azimuth_deg: float, elevation_deg: float) -> np.ndarray:
    """Unit direction the key light shines in (world). Azimuth 0: from behind the robot, over its head;
    positive azimuth moves the light to the robot's left. Elevation: angle above the horizon."""
    az, el = np.deg2rad(azimuth_deg), np.deg2rad(elevation_deg)
    return np.array([np.cos(el) * np.cos(az), -np.cos(el) * np.sin(az), -np.sin(el)])


def _rotvec_quat(rotvec: np.ndarray) -> np.ndarray:
    angle = float(np.linalg.norm(rotvec))
    if angle < 1e-12:
        return np.array([1.0, 0.0, 0.0, 0.0])
    axis = rotvec / angle
    return np.concatenate([[np.cos(angle / 2)], np.sin(angle / 2) * axis])


def sample(
    rng: np.random.Generator,
    c: ConditionConfig,
    cameras: tuple[str, ...] = ("head", "wrist"),
    target: str | None = None,
) -> dict:
    """Everything one episode randomizes, as a JSON-serializable dict (floats and lists). ``target``:
    the task's object (``cup``, ``box``, ``bottle``), needed only by ``min_offset_objects: target``."""
    xy = sample_layout(rng, c, target)
    objects = {}
    for o in obj.OBJECTS:
        hue = sample_band(rng, c.hue_offset_deg)
        objects[o.name] = {
            "xy": [float(v) for v in xy[o.name]],
            "hue_offset_deg": hue,
            "rgb": [float(v) for v in rotate_hue(o.rgb, hue)],
        }
    light = {
        "diffuse": sample_band(rng, c.light_diffuse),
        "ambient": sample_band(rng, c.light_ambient),
        "azimuth_deg": sample_band(rng, c.light_azimuth_deg),
        "elevation_deg": sample_band(rng, c.light_elevation_deg),
    }
    light["dir"] = [float(v) for v in light_direction(light["azimuth_deg"], light["elevation_deg"])]
    cams = {}
    for name in cameras:
        cams[name] = {
            "rot_deg": [sample_band(rng, c.camera_rot_deg) for _ in range(3)],
            "pos": [sample_band(rng, c.camera_pos) for _ in range(3)],
        }
    return {"condition": c.name, "objects": objects, "light": light, "cameras": cams}


@dataclass
class ModelDefaults:
    """Nominal model values that randomization perturbs (captured once after compiling)."""

    cam_pos: np.ndarray
    cam_quat: np.ndarray
    geom_rgba: np.ndarray

    @classmethod
    def capture(cls, model) -> ModelDefaults:
        return cls(model.cam_pos.copy(), model.cam_quat.copy(), model.geom_rgba.copy())


def apply(model, data, record: dict, defaults: ModelDefaults) -> None:
    """Write a :func:`sample` record into ``model`` (colours, lights, cameras) and ``data`` (object
    poses: upright at rest on the table, yaw 0). Call ``mj_forward`` afterwards."""
    import mujoco

    model.geom_rgba[:] = defaults.geom_rgba
    model.cam_pos[:] = defaults.cam_pos
    model.cam_quat[:] = defaults.cam_quat
    for o in obj.OBJECTS:
        r = record["objects"][o.name]
        g = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, o.geom_name)
        model.geom_rgba[g, :3] = r["rgb"]
        j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, o.joint_name)
        qa, da = model.jnt_qposadr[j], model.jnt_dofadr[j]
        data.qpos[qa : qa + 7] = (r["xy"][0], r["xy"][1], o.rest_z, 1.0, 0.0, 0.0, 0.0)
        data.qvel[da : da + 6] = 0.0
    key = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_LIGHT, KEY_LIGHT)
    lt = record["light"]
    d = np.asarray(lt["dir"])
    model.light_dir[key] = d
    model.light_pos[key] = LIGHT_TARGET - 3.0 * d
    model.light_diffuse[key] = lt["diffuse"]
    model.light_ambient[key] = lt["ambient"]
    for name, cr in record["cameras"].items():
        c = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, name)
        model.cam_pos[c] = defaults.cam_pos[c] + np.asarray(cr["pos"])
        dq = _rotvec_quat(np.deg2rad(np.asarray(cr["rot_deg"])))
        q = quat_mul(defaults.cam_quat[c], dq)  # rotate about the camera's own axes
        model.cam_quat[c] = q / np.linalg.norm(q)


def condition_names() -> list[str]:
    """Conditions available as ``configs/condition/<name>.yaml``."""
    from vla.sim.config import group_names

    return group_names("condition")


def load_condition(name: str) -> ConditionConfig:
    """``configs/condition/<name>.yaml`` as a ConditionConfig (unknown name: ConfigError listing the
    valid ones)."""
    from vla.sim.config import load_group

    return load_group("condition", name, ConditionConfig)
