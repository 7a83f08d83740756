"""The raw HDF5 episode format written by ``vla collect`` (schema_version 1; ``docs/data_format.md``).

One file per episode, ``<out>/episode_<i:06d>.hdf5``, written under a temporary name in the same
directory and renamed when complete (``vla.data.atomic``), so a file with the final name is always a
whole episode. ``read_episode`` validates everything it reads and raises ``DataError`` naming the file
and the problem; ``is_complete`` is the cheap metadata-only check used to resume a collect run.

Frame t holds the observation at control step t (``obs/state``, ``obs/images/*``) and the action
commanded from it (``action``); time of frame t is ``t / fps`` seconds from the episode start.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from vla.data.atomic import atomic_file, atomic_write_json, is_temp_name
from vla.errors import DataError
from vla.keys import ACTION_DIM, CAMERAS, STATE_DIM

SCHEMA_VERSION = 1
EPISODE_RE = re.compile(r"^episode_(\d{6,})\.hdf5$")
SUMMARY_NAME = "summary.json"

# Dataset paths inside an episode file.
ACTION_DS = "action"
EXECUTED_DS = "executed_action"
STATE_DS = "obs/state"
IMAGES_GROUP = "obs/images"

REQUIRED_ATTRS = ("task", "instruction", "success", "seed", "fps", "robot", "randomization", "schema_version")

DEFAULT_COMPRESSION = "lzf"
"""Image compression used unless told otherwise: the cheapest compressed write measured for 128x128
rendered frames (``scripts/bench_convert.py --hdf5``; numbers in ``docs/data_format.md``)."""

COMPRESSIONS: dict[str, tuple[str | None, int | None]] = {
    "lzf": ("lzf", None),
    "gzip1": ("gzip", 1),
    "gzip4": ("gzip", 4),
    "none": (None, None),
}


def default_joint_names() -> tuple[str, ...]:
    """The 31 upper-body joint names in action/state order (``vla.sim.robots.UPPER_BODY_JOINTS``)."""
    from vla.sim.robots import UPPER_BODY_JOINTS  # lazy: the data layer does not need MuJoCo

    return tuple(UPPER_BODY_JOINTS)


def episode_path(out_dir: Path | str, index: int) -> Path:
    """``<out_dir>/episode_<index:06d>.hdf5``."""
    if index < 0:
        raise ValueError(f"episode index must be >= 0, got {index}")
    return Path(out_dir) / f"episode_{index:06d}.hdf5"


def episode_index_of(path: Path | str) -> int:
    """The integer index in an ``episode_<i>.hdf5`` file name (``DataError`` for any other name)."""
    m = EPISODE_RE.match(Path(path).name)
    if not m:
        raise DataError(f"{path}: not an episode file name (expected episode_<6+ digits>.hdf5)")
    return int(m.group(1))


@dataclass
class Episode:
    """One demonstration: per-frame arrays plus the attributes of the HDF5 root.

    Arrays (T = number of control steps, one frame per step at ``fps`` Hz):
      action: (T, 31) float32, joint position targets in radians, order ``joint_names``.
      state: (T, 31) float32, measured joint positions in radians at frame t (before action t).
      images: camera name -> (T, H, W, 3) uint8 RGB; empty when read with ``images=False``.
      executed_action: None, or (T, 31) float32 radians, the action the simulator actually executed
        when collect injected DART noise or a trained policy drove (``action`` is then the expert's
        label from that state).
    driven_steps: the leading frames a trained policy drove (DAgger collection, ``collect driver.*``);
    0 for expert-driven episodes.
    ``cameras`` and ``image_shapes`` describe the file's cameras even when pixels were not loaded.
    """

    task: str
    instruction: str
    success: bool
    seed: int
    fps: float
    robot: str
    action: np.ndarray
    state: np.ndarray
    images: dict[str, np.ndarray] = field(default_factory=dict)
    joint_names: tuple[str, ...] = field(default_factory=default_joint_names)
    randomization: dict[str, Any] = field(default_factory=dict)
    episode_index: int = -1
    failure_mode: str = ""
    config_hash: str = ""
    cameras: tuple[str, ...] = ()
    image_shapes: dict[str, tuple[int, int, int]] = field(default_factory=dict)
    executed_action: np.ndarray | None = None
    driven_steps: int = 0

    def __post_init__(self) -> None:
        self.success = bool(self.success)
        self.driven_steps = int(self.driven_steps)
        self.seed = int(self.seed)
        self.fps = float(self.fps)
        self.episode_index = int(self.episode_index)
        self.joint_names = tuple(str(n) for n in self.joint_names)
        if not self.cameras:
            self.cameras = tuple(self.images)
        self.cameras = tuple(self.cameras)
        for cam, arr in self.images.items():
            self.image_shapes.setdefault(cam, tuple(int(s) for s in arr.shape[1:]))  # type: ignore[arg-type]
        self.validate()

    @property
    def num_frames(self) -> int:
        """T, the number of frames (control steps)."""
        return int(self.action.shape[0])

    def validate(self) -> None:
        """Raise ``DataError`` (no file name) for any schema violation."""
        for name in ("task", "instruction", "robot"):
            if not isinstance(getattr(self, name), str) or not getattr(self, name):
                raise DataError(f"attribute {name!r} must be a non-empty string")
        if not (math.isfinite(self.fps) and self.fps > 0):
            raise DataError(f"attribute 'fps' must be a positive number, got {self.fps}")
        arrays = [(ACTION_DS, self.action, ACTION_DIM), (STATE_DS, self.state, STATE_DIM)]
        if self.executed_action is not None:
            arrays.append((EXECUTED_DS, self.executed_action, ACTION_DIM))
        for name, arr, dim in arrays:
            if not isinstance(arr, np.ndarray) or arr.dtype != np.float32:
                raise DataError(f"{name} must be a float32 array, got {getattr(arr, 'dtype', type(arr))}")
            if arr.ndim != 2 or arr.shape[1] != dim or arr.shape[0] == 0:
                raise DataError(f"{name} must have shape (T>0, {dim}), got {arr.shape}")
            if not np.isfinite(arr).all():
                bad = np.argwhere(~np.isfinite(arr))[0]
                raise DataError(f"{name} has a non-finite value at frame {bad[0]}, dof {bad[1]}")
        t = self.num_frames
        if self.state.shape[0] != t:
            raise DataError(f"{STATE_DS} has {self.state.shape[0]} frames but {ACTION_DS} has {t}")
        if self.executed_action is not None and self.executed_action.shape[0] != t:
            n = self.executed_action.shape[0]
            raise DataError(f"{EXECUTED_DS} has {n} frames but {ACTION_DS} has {t}")
        if not 0 <= self.driven_steps <= t:
            raise DataError(
                f"attribute 'driven_steps' must be in [0, {t}] (the frames), got {self.driven_steps}"
            )
        if self.driven_steps and self.executed_action is None:
            raise DataError(f"attribute 'driven_steps' is {self.driven_steps} but {EXECUTED_DS} is missing")
        if len(self.joint_names) != ACTION_DIM or len(set(self.joint_names)) != ACTION_DIM:
            raise DataError(f"joint_names must be {ACTION_DIM} distinct names, got {len(self.joint_names)}")
        missing = [c for c in CAMERAS if c not in self.cameras]
        if missing:
            raise DataError(f"camera(s) {missing} missing (required: {list(CAMERAS)})")
        if self.images and set(self.images) != set(self.cameras):
            raise DataError(f"images {sorted(self.images)} do not match cameras {list(self.cameras)}")
        for cam in self.cameras:
            shape = self.image_shapes.get(cam)
            if shape is None or len(shape) != 3 or shape[2] != 3 or min(shape) <= 0:
                raise DataError(f"{IMAGES_GROUP}/{cam} must have shape (T, H, W, 3), got (T, *{shape})")
        for cam, arr in self.images.items():
            if not isinstance(arr, np.ndarray) or arr.dtype != np.uint8:
                raise DataError(f"{IMAGES_GROUP}/{cam} must be uint8, got {getattr(arr, 'dtype', type(arr))}")
            if arr.ndim != 4 or arr.shape[0] != t or arr.shape[3] != 3:
                raise DataError(f"{IMAGES_GROUP}/{cam} must have shape ({t}, H, W, 3), got {arr.shape}")
        if not isinstance(self.randomization, dict):
            raise DataError("attribute 'randomization' must be a JSON object")


def _json_default(obj: Any) -> Any:
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    raise TypeError(f"not JSON serializable: {type(obj).__name__}")


def write_episode(
    path: Path | str,
    episode: Episode,
    compression: str = DEFAULT_COMPRESSION,
    overwrite: bool = True,
) -> Path:
    """Write ``episode`` to ``path`` atomically (temporary sibling, then ``os.replace``); returns ``path``.

    ``compression`` (images only): one of ``COMPRESSIONS`` (default lzf). Images are chunked one frame
    per chunk so a reader can decode frame t alone. ``episode.validate()`` runs first, so an invalid
    episode (e.g. NaN in the action) is never written.
    """
    episode.validate()
    if not episode.images:
        raise DataError("cannot write an episode without images (it was read with images=False)")
    if compression not in COMPRESSIONS:
        raise DataError(f"unknown compression {compression!r}; choose one of {sorted(COMPRESSIONS)}")
    filt, level = COMPRESSIONS[compression]
    path = Path(path)
    with atomic_file(path, overwrite=overwrite) as tmp:
        with h5py.File(tmp, "w") as f:
            a = f.attrs
            a["schema_version"] = SCHEMA_VERSION
            a["task"] = episode.task
            a["instruction"] = episode.instruction
            a["success"] = bool(episode.success)
            a["seed"] = np.int64(episode.seed)
            a["fps"] = np.float64(episode.fps)
            a["robot"] = episode.robot
            a["randomization"] = json.dumps(episode.randomization, sort_keys=True, default=_json_default)
            a["episode_index"] = np.int64(episode.episode_index)
            a["failure_mode"] = episode.failure_mode
            a["joint_names"] = json.dumps(list(episode.joint_names))
            a["config_hash"] = episode.config_hash
            if episode.driven_steps:  # only when a policy drove: earlier files stay byte-identical
                a["driven_steps"] = np.int64(episode.driven_steps)
            a["camera_names"] = json.dumps(list(episode.cameras))
            a["num_frames"] = np.int64(episode.num_frames)
            f.create_dataset(ACTION_DS, data=episode.action, chunks=episode.action.shape, fletcher32=True)
            f.create_dataset(STATE_DS, data=episode.state, chunks=episode.state.shape, fletcher32=True)
            if episode.executed_action is not None:
                arr = episode.executed_action
                f.create_dataset(EXECUTED_DS, data=arr, chunks=arr.shape, fletcher32=True)
            for cam in episode.cameras:
                arr = np.ascontiguousarray(episode.images[cam])
                f.create_dataset(
                    f"{IMAGES_GROUP}/{cam}",
                    data=arr,
                    chunks=(1, *arr.shape[1:]),
                    compression=filt,
                    compression_opts=level,
                    fletcher32=True,
                )
    return path


def _attr_str(attrs: h5py.AttributeManager, name: str, default: str | None = None) -> str:
    if name not in attrs:
        if default is not None:
            return default
        raise DataError(f"attribute {name!r} is missing")
    v = attrs[name]
    if isinstance(v, bytes):
        v = v.decode("utf-8")
    if not isinstance(v, str):
        raise DataError(f"attribute {name!r} must be a string, got {type(v).__name__}")
    return v


def _attr_json(attrs: h5py.AttributeManager, name: str, default: Any = None) -> Any:
    if name not in attrs and default is not None:
        return default
    text = _attr_str(attrs, name)
    try:
        return json.loads(text)
    except json.JSONDecodeError as e:
        raise DataError(f"attribute {name!r} is not valid JSON ({e.msg})") from None


def _attr_scalar(attrs: h5py.AttributeManager, name: str, kind: type, default: Any = None) -> Any:
    if name not in attrs:
        if default is not None:
            return default
        raise DataError(f"attribute {name!r} is missing")
    v = attrs[name]
    if isinstance(v, np.ndarray) and v.shape == ():
        v = v[()]
    if kind is bool:
        if not isinstance(v, (bool, np.bool_)) and not (isinstance(v, (int, np.integer)) and v in (0, 1)):
            raise DataError(f"attribute {name!r} must be a bool, got {v!r}")
        return bool(v)
    if kind is int:
        if not isinstance(v, (int, np.integer)) or isinstance(v, (bool, np.bool_)):
            raise DataError(f"attribute {name!r} must be an integer, got {v!r}")
        return int(v)
    if not isinstance(v, (int, float, np.integer, np.floating)) or isinstance(v, (bool, np.bool_)):
        raise DataError(f"attribute {name!r} must be a number, got {v!r}")
    return float(v)


def _dataset(f: h5py.File, name: str) -> h5py.Dataset:
    obj = f.get(name)
    if obj is None:
        raise DataError(f"dataset {name!r} is missing")
    if not isinstance(obj, h5py.Dataset):
        raise DataError(f"{name!r} is not a dataset")
    return obj


def _check_ds(ds: h5py.Dataset, dtype: np.dtype, ndim: int, name: str) -> None:
    if ds.dtype != dtype:
        raise DataError(f"dataset {name!r} has dtype {ds.dtype}, expected {dtype}")
    if ds.ndim != ndim:
        raise DataError(f"dataset {name!r} has shape {ds.shape}, expected {ndim} dimensions")


def _read(f: h5py.File, images: bool) -> Episode:
    a = f.attrs
    version = _attr_scalar(a, "schema_version", int)
    if version != SCHEMA_VERSION:
        raise DataError(f"schema_version {version} is not supported (this vla reads {SCHEMA_VERSION})")
    for name in REQUIRED_ATTRS:
        if name not in a:
            raise DataError(f"attribute {name!r} is missing")
    randomization = _attr_json(a, "randomization")
    joint_names = _attr_json(a, "joint_names", default=None) if "joint_names" in a else default_joint_names()
    if not isinstance(joint_names, list) and not isinstance(joint_names, tuple):
        raise DataError("attribute 'joint_names' must be a JSON list")
    if IMAGES_GROUP not in f or not isinstance(f[IMAGES_GROUP], h5py.Group):
        raise DataError(f"group {IMAGES_GROUP!r} is missing")
    cams = _attr_json(a, "camera_names") if "camera_names" in a else sorted(f[IMAGES_GROUP].keys())
    if not isinstance(cams, list) or not all(isinstance(c, str) for c in cams):
        raise DataError("attribute 'camera_names' must be a JSON list of strings")

    act_ds, st_ds = _dataset(f, ACTION_DS), _dataset(f, STATE_DS)
    _check_ds(act_ds, np.dtype(np.float32), 2, ACTION_DS)
    _check_ds(st_ds, np.dtype(np.float32), 2, STATE_DS)
    t = act_ds.shape[0]
    executed = None
    if EXECUTED_DS in f:
        ex_ds = _dataset(f, EXECUTED_DS)
        _check_ds(ex_ds, np.dtype(np.float32), 2, EXECUTED_DS)
        executed = ex_ds[()]
    if "num_frames" in a and _attr_scalar(a, "num_frames", int) != t:
        raise DataError(f"attribute num_frames={int(a['num_frames'])} but {ACTION_DS} has {t} frames")
    shapes: dict[str, tuple[int, int, int]] = {}
    pixels: dict[str, np.ndarray] = {}
    for cam in cams:
        name = f"{IMAGES_GROUP}/{cam}"
        ds = _dataset(f, name)
        _check_ds(ds, np.dtype(np.uint8), 4, name)
        if ds.shape[0] != t:
            raise DataError(f"dataset {name!r} has {ds.shape[0]} frames but {ACTION_DS} has {t}")
        shapes[cam] = tuple(int(s) for s in ds.shape[1:])  # type: ignore[assignment]
        if images:
            pixels[cam] = ds[()]
    return Episode(
        task=_attr_str(a, "task"),
        instruction=_attr_str(a, "instruction"),
        success=_attr_scalar(a, "success", bool),
        seed=_attr_scalar(a, "seed", int),
        fps=_attr_scalar(a, "fps", float),
        robot=_attr_str(a, "robot"),
        action=act_ds[()],
        state=st_ds[()],
        images=pixels,
        joint_names=tuple(joint_names),
        randomization=randomization,
        episode_index=_attr_scalar(a, "episode_index", int, default=-1),
        failure_mode=_attr_str(a, "failure_mode", default=""),
        config_hash=_attr_str(a, "config_hash", default=""),
        cameras=tuple(cams),
        image_shapes=shapes,
        executed_action=executed,
        driven_steps=_attr_scalar(a, "driven_steps", int, default=0),
    )


def read_episode(path: Path | str, images: bool = True) -> Episode:
    """Read and fully validate one episode file.

    With ``images=True`` every image chunk is decompressed, so a corrupt chunk is caught here.
    Any problem (missing file, truncated or non-HDF5 file, missing dataset/attribute, wrong dtype or
    shape, mismatched T, NaN/inf in action/state, unsupported schema_version) raises ``DataError``
    with the file name and the problem on one line.
    """
    path = Path(path)
    if not path.is_file():
        raise DataError(f"{path}: episode file not found")
    try:
        with h5py.File(path, "r") as f:
            return _read(f, images)
    except DataError as e:
        raise DataError(f"{path}: {e}") from None
    except (OSError, KeyError, ValueError, TypeError, RuntimeError) as e:
        msg = " ".join(str(e).split()) or type(e).__name__
        raise DataError(
            f"{path}: corrupt or truncated episode file ({msg[:200]}); delete it and re-collect"
        ) from None


def is_complete(path: Path | str) -> bool:
    """Cheap resumption check: a final (non-temporary) episode name whose metadata and shapes are valid.

    Reads attributes and dataset headers only (no pixel data), never raises.
    """
    path = Path(path)
    if is_temp_name(path.name) or not EPISODE_RE.match(path.name) or not path.is_file():
        return False
    try:
        with h5py.File(path, "r") as f:
            a = f.attrs
            if any(n not in a for n in REQUIRED_ATTRS) or int(a["schema_version"]) != SCHEMA_VERSION:
                return False
            act, st = f.get(ACTION_DS), f.get(STATE_DS)
            grp = f.get(IMAGES_GROUP)
            if not isinstance(act, h5py.Dataset) or not isinstance(st, h5py.Dataset):
                return False
            if not isinstance(grp, h5py.Group):
                return False
            t = act.shape[0]
            if t == 0 or act.shape != (t, ACTION_DIM) or st.shape != (t, STATE_DIM):
                return False
            for cam in CAMERAS:
                ds = grp.get(cam)
                if not isinstance(ds, h5py.Dataset) or ds.ndim != 4 or ds.shape[0] != t:
                    return False
            return True
    except Exception:
        return False


def list_episodes(directory: Path | str) -> list[Path]:
    """Episode files in ``directory`` sorted by episode index (= file name order), temporaries ignored.

    A missing directory gives ``[]``; a path that is not a directory raises ``DataError``.
    """
    directory = Path(directory)
    if not directory.exists():
        return []
    if not directory.is_dir():
        raise DataError(f"{directory} is not a directory of episode_*.hdf5 files")
    found = [p for p in directory.iterdir() if EPISODE_RE.match(p.name) and p.is_file()]
    return sorted(found, key=lambda p: (episode_index_of(p), p.name))


@dataclass(frozen=True)
class TaskCounts:
    """Per-task totals in ``summary.json``."""

    episodes: int
    successes: int

    def __post_init__(self) -> None:
        if not (0 <= self.successes <= self.episodes):
            raise DataError(
                f"summary counts need 0 <= successes <= episodes, got {self.successes}/{self.episodes}"
            )


def summarize(paths: Iterable[Path | str]) -> dict[str, TaskCounts]:
    """Per-task episode and success counts over episode files (reads attributes, state and action)."""
    counts: dict[str, list[int]] = {}
    for p in paths:
        ep = read_episode(p, images=False)
        c = counts.setdefault(ep.task, [0, 0])
        c[0] += 1
        c[1] += int(ep.success)
    return {t: TaskCounts(n, k) for t, (n, k) in sorted(counts.items())}


def write_summary(directory: Path | str, counts: Mapping[str, TaskCounts] | None = None) -> Path:
    """Write ``<directory>/summary.json`` = {"tasks": {task: {"episodes": n, "successes": k}}} atomically.

    With ``counts=None`` the counts are computed from the episode files in ``directory``.
    """
    directory = Path(directory)
    if counts is None:
        counts = summarize(list_episodes(directory))
    tasks = {t: {"episodes": c.episodes, "successes": c.successes} for t, c in sorted(counts.items())}
    return atomic_write_json(directory / SUMMARY_NAME, {"tasks": tasks})


def read_summary(directory: Path | str) -> dict[str, TaskCounts]:
    """Read ``<directory>/summary.json`` (``DataError`` if missing or malformed)."""
    path = Path(directory) / SUMMARY_NAME
    try:
        obj = json.loads(path.read_text(encoding="utf-8"))
        tasks = obj["tasks"]
        return {str(t): TaskCounts(int(v["episodes"]), int(v["successes"])) for t, v in sorted(tasks.items())}
    except FileNotFoundError:
        raise DataError(f"{path}: summary not found (run vla collect first)") from None
    except (json.JSONDecodeError, KeyError, TypeError, AttributeError, ValueError) as e:
        raise DataError(f"{path}: malformed summary ({type(e).__name__}: {e})") from None
