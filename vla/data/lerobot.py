"""``vla convert``: raw HDF5 episodes (``vla.data.episodes``) -> a LeRobot v3.0 dataset, via lerobot itself.

The dataset is written with ``LeRobotDataset.create`` / ``add_frame`` / ``save_episode`` / ``finalize``
into a temporary directory beside ``out``, reloaded with ``LeRobotDataset(repo_id, root=tmp)`` and
checked (frame counts, exact state/action equality, tasks, one decoded image per episode and camera,
``meta/stats.json``), and only then renamed to ``out``. A failed conversion leaves ``out`` untouched.

Episode order: raw directories in the order given, then episode files by index (= file name) within
each directory. Dataset episode k is the k-th file kept in that order; ``meta/vla_sources.json``
records which raw file (and seed, task, success) each dataset episode came from.
"""

from __future__ import annotations

import contextlib
import json
import os
import time
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np

from vla.data.atomic import atomic_dir
from vla.data.episodes import Episode, list_episodes, read_episode
from vla.errors import ConfigError, DataError
from vla.keys import ACTION, ACTION_DIM, CAMERAS, DRIVEN, OBS_STATE, STATE_DIM, TARGET_XY, TASK

ImageMode = Literal["video", "png"]

DEFAULT_VCODEC = "h264"
"""Fastest lerobot-supported codec measured here that pyav decodes (``scripts/bench_convert.py``)."""
DEFAULT_CRF = 18
"""x264 quality; lower = closer to the raw pixels (lerobot's default is 30). At 128x128, crf 18 decoded with a
mean error of about 2.6/255 against the rendered frames, crf 23 about 3.7, crf 30 about 6."""
DEFAULT_VIDEO_FILE_MB = 16
"""New mp4 file per camera past this size: bounds lerobot's per-episode remux of the growing file."""
VIDEO_MAX_MEAN_ABS_ERROR = 12.0
"""Largest mean |decoded - raw| (0-255 scale) accepted per checked video frame; png must be exact."""
SOURCES_NAME = "meta/vla_sources.json"


def image_key(camera: str) -> str:
    """``observation.images.<camera>`` (``vla.keys.OBS_HEAD`` / ``OBS_WRIST``)."""
    return f"observation.images.{camera}"


def ensure_offline() -> None:
    """Make Hugging Face libraries stay offline (set before lerobot/huggingface_hub are imported)."""
    os.environ.setdefault("HF_HUB_OFFLINE", "1")
    os.environ.setdefault("HF_DATASETS_OFFLINE", "1")
    os.environ.setdefault("HF_DATASETS_DISABLE_PROGRESS_BARS", "1")
    # lerobot re-enables datasets' bars after each metadata read; with the variable set, datasets warns.
    warnings.filterwarnings("ignore", message="Cannot enable progress bars", category=UserWarning)
    try:  # huggingface_hub reads the variable at import; honour it if something imported it already
        import huggingface_hub.constants as hc

        if os.environ.get("HF_HUB_OFFLINE") == "1":
            hc.HF_HUB_OFFLINE = True
    except ImportError:  # pragma: no cover - huggingface_hub comes with lerobot
        pass


def lerobot_dataset_class() -> Any:
    """``lerobot.datasets.lerobot_dataset.LeRobotDataset``, imported offline (seconds, the first time)."""
    ensure_offline()
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    return LeRobotDataset


def load_dataset(root: Path | str, repo_id: str | None = None, **kwargs: Any) -> Any:
    """``LeRobotDataset(repo_id, root=root, video_backend="pyav", **kwargs)``, offline.

    ``repo_id`` defaults to the one in ``<root>/meta/vla_sources.json`` (or ``local/<dir name>``).
    Raises ``DataError`` if ``root`` is not a readable LeRobot dataset.
    """
    root = Path(root)
    if not (root / "meta" / "info.json").is_file():
        raise DataError(f"{root} is not a LeRobot dataset (no meta/info.json); run vla convert first")
    if repo_id is None:
        try:
            repo_id = json.loads((root / SOURCES_NAME).read_text())["repo_id"]
        except (OSError, KeyError, json.JSONDecodeError):
            repo_id = f"local/{root.name}"
    kwargs.setdefault("video_backend", "pyav")
    try:
        return lerobot_dataset_class()(repo_id, root=root, **kwargs)
    except (OSError, ValueError, KeyError) as e:
        raise DataError(f"{root}: cannot load the LeRobot dataset ({type(e).__name__}: {e})") from None


def features_for(
    image_shapes: dict[str, tuple[int, int, int]],
    joint_names: Sequence[str],
    images: ImageMode,
    target_xy: bool = False,
    driven: bool = False,
) -> dict[str, dict]:
    """The LeRobot feature spec: two cameras (video or image), state and action (float32, 31 named joints),
    with ``target_xy`` the training label ``aux.target_xy`` (float32 (2,), world x, y in metres), and with
    ``driven`` the DAgger label ``aux.driven`` (bool (1,): a trained policy drove up to this frame)."""
    dtype = "video" if images == "video" else "image"
    feats: dict[str, dict] = {}
    for cam in CAMERAS:
        feats[image_key(cam)] = {
            "dtype": dtype,
            "shape": tuple(image_shapes[cam]),
            "names": ["height", "width", "channels"],
        }
    names = list(joint_names)
    feats[OBS_STATE] = {"dtype": "float32", "shape": (STATE_DIM,), "names": names}
    feats[ACTION] = {"dtype": "float32", "shape": (ACTION_DIM,), "names": names}
    if target_xy:
        feats[TARGET_XY] = {"dtype": "float32", "shape": (2,), "names": ["x", "y"]}
    if driven:
        feats[DRIVEN] = {"dtype": "bool", "shape": (1,), "names": None}
    return feats


def target_start_xy(episode: Episode, target: str | None) -> np.ndarray | None:
    """The start position (world frame x, y, metres) of object ``target`` (the episode's task's target,
    see ``_task_targets``) from the episode's ``randomization``; None when it records none or ``target`` is
    None."""
    if target is None:
        return None
    xy = episode.randomization.get("objects", {}).get(target, {}).get("xy")
    if xy is None:
        return None
    arr = np.asarray(xy, dtype=np.float32).reshape(-1)
    return arr if arr.shape == (2,) and np.isfinite(arr).all() else None


@dataclass
class ConvertReport:
    """What ``convert`` did. ``skipped`` = (raw file, reason) for every episode left out."""

    out: Path
    repo_id: str
    images: ImageMode
    vcodec: str | None
    fps: int
    episodes_written: int
    frames: int
    seconds: float
    skipped: list[tuple[Path, str]] = field(default_factory=list)
    sources: list[Path] = field(default_factory=list)
    timings: dict[str, float] = field(default_factory=dict)
    """Seconds per phase: scan (metadata of every file), read (full HDF5 reads), write (lerobot
    add_frame + save_episode: encoding and statistics), finalize, verify (reload and compare)."""

    @property
    def frames_per_s(self) -> float:
        """Converted frames (each with both cameras) per wall-clock second, verification included."""
        return self.frames / self.seconds if self.seconds > 0 else 0.0

    def table(self) -> Any:
        """A rich Table summarising the conversion."""
        from rich.table import Table

        t = Table(title=f"vla convert -> {self.out}", show_header=True)
        t.add_column("item")
        t.add_column("value", justify="right")
        t.add_row("repo_id", self.repo_id)
        t.add_row("images", self.images if self.images == "png" else f"video ({self.vcodec})")
        t.add_row("fps", str(self.fps))
        t.add_row("episodes written", str(self.episodes_written))
        t.add_row("episodes skipped", str(len(self.skipped)))
        t.add_row("frames", str(self.frames))
        t.add_row("seconds", f"{self.seconds:.1f}")
        t.add_row("frames/s", f"{self.frames_per_s:.1f}")
        for phase, sec in self.timings.items():
            t.add_row(f"  {phase} s", f"{sec:.1f}")
        return t

    def skipped_table(self) -> Any:
        """A rich Table of skipped episodes and why (empty table when none)."""
        from rich.table import Table

        t = Table(title="skipped episodes", show_header=True)
        t.add_column("file")
        t.add_column("reason")
        for p, reason in self.skipped:
            t.add_row(str(p), reason)
        return t


def _task_targets(tasks: set[str]) -> dict[str, str | None]:
    """Each task's target object (``configs/task/<task>.yaml``), None for a task that is not a config."""
    from vla.sim.tasks import load_task

    targets: dict[str, str | None] = {}
    for task in tasks:
        try:
            targets[task] = load_task(task).object
        except ConfigError:
            targets[task] = None
    return targets


@dataclass
class _Plan:
    path: Path
    meta: Episode  # read with images=False
    target_xy: np.ndarray | None = None  # the aux.target_xy label (target_start_xy), when recorded


def _gather(raw: Sequence[Path | str], include_failed: bool) -> tuple[list[_Plan], list[tuple[Path, str]]]:
    """Episode files in conversion order, metadata-validated; failures/invalid ones become skips."""
    if not raw:
        raise DataError("no raw episode directory given; pass raw=<dir> (or a list of shard dirs)")
    dirs = [Path(r) for r in raw]
    seen: set[Path] = set()
    for d in dirs:
        if not d.is_dir():
            raise DataError(f"raw episode directory {d} does not exist (or is not a directory)")
        if d.resolve() in seen:
            raise DataError(f"raw directory {d} is given twice; list each shard once")
        seen.add(d.resolve())
    plans: list[_Plan] = []
    skipped: list[tuple[Path, str]] = []
    for d in dirs:
        for p in list_episodes(d):
            try:
                meta = read_episode(p, images=False)
            except DataError as e:
                skipped.append((p, str(e).removeprefix(f"{p}: ")))
                continue
            if not meta.success and not include_failed:
                skipped.append((p, "failed episode (success=false); pass include_failed=true to keep it"))
                continue
            plans.append(_Plan(p, meta))
    if not plans:
        n = sum(len(list_episodes(d)) for d in dirs)
        why = f"{n} episode file(s) found, {len(skipped)} skipped" if n else "no episode_*.hdf5 files found"
        raise DataError(f"nothing to convert in {', '.join(map(str, dirs))}: {why}")
    return plans, skipped


def _common(plans: list[_Plan]) -> tuple[int, tuple[str, ...], dict[str, tuple[int, int, int]], str]:
    """fps, joint names, image shapes and robot shared by all episodes (``DataError`` naming a misfit)."""
    first = plans[0]
    for p in plans[1:]:
        for what, a, b in (
            ("fps", p.meta.fps, first.meta.fps),
            ("joint_names", p.meta.joint_names, first.meta.joint_names),
            (
                "image shapes",
                {c: p.meta.image_shapes[c] for c in CAMERAS},
                {c: first.meta.image_shapes[c] for c in CAMERAS},
            ),
        ):
            if a != b:
                raise DataError(
                    f"{p.path}: {what} {a} differ from {first.path.name}'s {b}; "
                    "convert such episodes separately"
                )
    fps = first.meta.fps
    if abs(fps - round(fps)) > 1e-9:
        raise DataError(f"{first.path}: fps {fps} is not an integer; LeRobot datasets need an integer fps")
    robots = sorted({p.meta.robot for p in plans})
    shapes = {c: first.meta.image_shapes[c] for c in CAMERAS}
    return int(round(fps)), first.meta.joint_names, shapes, ",".join(robots)


def _to_uint8_hwc(img: Any) -> np.ndarray:
    arr = img.numpy() if hasattr(img, "numpy") else np.asarray(img)
    if arr.ndim == 3 and arr.shape[0] in (1, 3) and arr.shape[-1] not in (1, 3):
        arr = np.transpose(arr, (1, 2, 0))
    if arr.dtype != np.uint8:
        arr = np.clip(np.rint(arr.astype(np.float64) * 255.0), 0, 255).astype(np.uint8)
    return arr


def table_column(table, name: str) -> np.ndarray:
    """Column ``name`` of a pyarrow table (``LeRobotDataset.hf_dataset.data``) as numpy in one pass: numeric
    columns as (N,), fixed-size-list columns as (N, width). Reading through ``hf_dataset[name]`` instead goes
    row by row (minutes for a few hundred thousand frames)."""
    import pyarrow as pa

    try:
        col = table.column(name)
    except KeyError:
        raise DataError(f"dataset rows have no {name!r} column") from None
    arr = col.combine_chunks() if isinstance(col, pa.ChunkedArray) else col
    if pa.types.is_fixed_size_list(arr.type) or pa.types.is_list(arr.type):
        n = len(arr)
        return arr.flatten().to_numpy(zero_copy_only=False).reshape(n, -1)
    return arr.to_numpy(zero_copy_only=False)


def verify(
    root: Path,
    repo_id: str,
    expected: list[dict[str, Any]],
    images: ImageMode,
) -> None:
    """Reload ``root`` with ``LeRobotDataset`` and compare it to what was written; ``DataError`` on mismatch.

    ``expected[k]`` holds episode k's ``source``, ``state``, ``action``, ``instruction`` and ``probe``
    (camera -> {frame index: raw uint8 image}) taken from the HDF5 file.
    """
    if not (root / "meta" / "stats.json").is_file():
        raise DataError(f"{root}: lerobot wrote no meta/stats.json; the dataset is incomplete")
    ds = load_dataset(root, repo_id)
    if ds.num_episodes != len(expected):
        raise DataError(f"{root}: reloaded {ds.num_episodes} episodes, wrote {len(expected)}")
    total = sum(len(e["action"]) for e in expected)
    if ds.num_frames != total:
        raise DataError(f"{root}: reloaded {ds.num_frames} frames, wrote {total}")
    table = ds.hf_dataset.data
    ep_col = table_column(table, "episode_index")
    state_col = table_column(table, OBS_STATE).astype(np.float32, copy=False)
    action_col = table_column(table, ACTION).astype(np.float32, copy=False)
    index_col = table_column(table, "index")
    target_col = (
        table_column(table, TARGET_XY).astype(np.float32, copy=False) if TARGET_XY in ds.features else None
    )
    driven_col = table_column(table, DRIVEN).astype(bool).reshape(-1) if DRIVEN in ds.features else None
    for k, e in enumerate(expected):
        rows = np.flatnonzero(ep_col == k)
        src = e["source"]
        length = int(ds.meta.episodes[k]["length"])
        if len(rows) != len(e["action"]) or length != len(e["action"]):
            raise DataError(
                f"{root}: episode {k} ({src}) has {len(rows)} rows / length {length}, "
                f"raw has {len(e['action'])}"
            )
        if not np.array_equal(state_col[rows], e["state"]):
            raise DataError(f"{root}: episode {k} observation.state differs from {src}")
        if not np.array_equal(action_col[rows], e["action"]):
            raise DataError(f"{root}: episode {k} action differs from {src}")
        if target_col is not None and (
            e.get("target_xy") is None
            or not np.array_equal(target_col[rows], np.broadcast_to(e["target_xy"], (len(rows), 2)))
        ):
            raise DataError(f"{root}: episode {k} {TARGET_XY} differs from the randomization of {src}")
        if driven_col is not None and not np.array_equal(
            driven_col[rows], np.arange(len(rows)) < e.get("driven_steps", 0)
        ):
            raise DataError(f"{root}: episode {k} {DRIVEN} differs from the driven_steps of {src}")
        tasks = ds.meta.episodes[k]["tasks"]
        if list(tasks) != [e["instruction"]]:
            raise DataError(
                f"{root}: episode {k} tasks {list(tasks)} != instruction {e['instruction']!r} of {src}"
            )
        for t, frames in e["probe"].items():
            try:
                item = ds[int(index_col[rows[t]])]
            except Exception as ex:  # lerobot's decoders raise assorted types (e.g. a missing timestamp)
                raise DataError(
                    f"{root}: episode {k} frame {t} does not decode ({type(ex).__name__}: {ex}) ({src})"
                ) from None
            if item[TASK] != e["instruction"]:
                raise DataError(f"{root}: episode {k} frame {t} task {item[TASK]!r} != {e['instruction']!r}")
            for cam, raw_img in frames.items():
                got = _to_uint8_hwc(item[image_key(cam)])
                if got.shape != raw_img.shape:
                    raise DataError(
                        f"{root}: episode {k} {cam} frame {t} shape {got.shape} != raw {raw_img.shape}"
                    )
                err = float(np.abs(got.astype(np.int16) - raw_img.astype(np.int16)).mean())
                limit = 0.0 if images == "png" else VIDEO_MAX_MEAN_ABS_ERROR
                if err > limit:
                    raise DataError(
                        f"{root}: episode {k} {cam} frame {t} decodes with mean error {err:.2f} > {limit} "
                        f"({src})"
                    )


def convert(
    raw: Sequence[Path | str] | Path | str,
    out: Path | str,
    repo_id: str,
    images: ImageMode = "video",
    include_failed: bool = False,
    overwrite: bool = False,
    vcodec: str = DEFAULT_VCODEC,
    crf: int | None = DEFAULT_CRF,
    progress: bool = True,
    video_file_mb: int = DEFAULT_VIDEO_FILE_MB,
) -> ConvertReport:
    """Convert raw HDF5 episode directories into a LeRobot v3.0 dataset at ``out``.

    Args:
      raw: one directory or several shard directories of ``episode_*.hdf5``; order = given order, then
        episode index within a directory.
      out: the dataset root to create. An existing ``out`` raises ``DataError`` unless ``overwrite``.
      repo_id: the LeRobot repo id stored in the dataset (e.g. ``local/g1_pick``); nothing is uploaded.
      images: ``"video"`` (mp4, ``vcodec``) or ``"png"`` (lossless images in the parquet files).
      include_failed: keep episodes with ``success=false`` (skipped and reported otherwise).
      vcodec: a lerobot codec name (``h264``, ``hevc``, ``libsvtav1``, ...); crf: its quality (None =
        lerobot default).
      progress: show a rich progress bar.
      video_file_mb: the size (MB) at which lerobot starts a new mp4 per camera. lerobot appends each
        episode to the current file by remuxing the whole file, so this bounds that cost per episode
        (with lerobot's default of 200 MB a conversion grows quadratically with its length).

    Every kept episode is read and validated in full before any of its frames are added; a corrupt or
    truncated file is skipped and named in ``ConvertReport.skipped``. Mismatched fps, joint names or
    image shapes across kept episodes raise ``DataError`` (nothing is written).
    """
    raw_list = [raw] if isinstance(raw, (str, Path)) else list(raw)
    out = Path(out)
    if images not in ("video", "png"):
        raise DataError(f"images={images!r} is not supported; use images=video or images=png")
    if not repo_id or repo_id.strip() != repo_id:
        raise DataError(f"repo_id {repo_id!r} is invalid; pass repo_id=<user>/<name> (e.g. local/g1)")
    if out.exists() and not overwrite:
        raise DataError(f"{out} already exists; pass overwrite=true to replace it (or choose another out)")
    for r in raw_list:
        if Path(r).resolve() == out.resolve() or out.resolve() in Path(r).resolve().parents:
            raise DataError(f"out={out} would replace the raw episodes in {r}; choose an out outside them")
    LeRobotDataset = lerobot_dataset_class()  # imported before the clock starts (several seconds, once)
    _quiet_libav()
    t_start = time.perf_counter()
    plans, skipped = _gather(raw_list, include_failed)
    timings = {"scan": time.perf_counter() - t_start, "read": 0.0, "write": 0.0}
    fps, joint_names, shapes, robot = _common(plans)
    # the auxiliary localization label, when every kept episode records its target's start position
    targets = _task_targets({p.meta.task for p in plans})
    for p in plans:
        p.target_xy = target_start_xy(p.meta, targets[p.meta.task])
    with_target = all(p.target_xy is not None for p in plans)
    # the DAgger label, when a trained policy drove any kept episode (expert-only datasets stay as they were)
    with_driven = any(p.meta.driven_steps > 0 for p in plans)
    features = features_for(shapes, joint_names, images, target_xy=with_target, driven=with_driven)
    rgb_encoder = _rgb_encoder(vcodec, crf) if images == "video" else None
    max_len = max(p.meta.num_frames for p in plans)

    total_frames = sum(p.meta.num_frames for p in plans)
    with atomic_dir(out, overwrite=overwrite) as tmp, _progress(progress) as bar:
        task_id = bar.add_task("convert", total=total_frames) if bar is not None else None
        ds = LeRobotDataset.create(
            repo_id=repo_id,
            fps=fps,
            features=features,
            root=tmp,
            robot_type=robot,
            use_videos=images == "video",
            rgb_encoder=rgb_encoder,
            streaming_encoding=images == "video",
            encoder_queue_maxsize=max_len + 1,
            image_writer_threads=2 if images == "png" else 0,
            video_backend="pyav",
            video_files_size_in_mb=video_file_mb,
        )
        try:
            expected = _write_episodes(ds, plans, skipped, bar, task_id, timings)
        except BaseException:
            with contextlib.suppress(Exception):  # drop the partial episode, release lerobot's writers
                if ds.has_pending_frames():
                    ds.clear_episode_buffer()
                ds.finalize()
            raise
        t0 = time.perf_counter()
        ds.finalize()
        timings["finalize"] = time.perf_counter() - t0
        if not expected:
            first = f"{skipped[0][0]}: {skipped[0][1]}"
            raise DataError(f"every episode was skipped (first: {first}); nothing written")
        if bar is not None:
            bar.update(task_id, description="verify")
        t0 = time.perf_counter()
        verify(tmp, repo_id, expected, images)
        timings["verify"] = time.perf_counter() - t0
        _write_sources(tmp, repo_id, expected, skipped, images, vcodec if images == "video" else None)
    frames = sum(len(e["action"]) for e in expected)
    return ConvertReport(
        out=out,
        repo_id=repo_id,
        images=images,
        vcodec=vcodec if images == "video" else None,
        fps=fps,
        episodes_written=len(expected),
        frames=frames,
        seconds=time.perf_counter() - t_start,
        skipped=skipped,
        sources=[e["source"] for e in expected],
        timings=timings,
    )


def _write_episodes(
    ds: Any,
    plans: list[_Plan],
    skipped: list[tuple[Path, str]],
    bar: Any,
    task_id: Any,
    timings: dict[str, float],
) -> list[dict[str, Any]]:
    """Add every plan's frames to ``ds`` (one ``save_episode`` each); returns what ``verify`` checks.

    Each file is read and validated in full first: a corrupt one is appended to ``skipped`` and none
    of its frames reach the dataset.
    """
    expected: list[dict[str, Any]] = []
    for plan in plans:
        t0 = time.perf_counter()
        try:
            ep = read_episode(plan.path, images=True)
        except DataError as e:
            skipped.append((plan.path, str(e).removeprefix(f"{plan.path}: ")))
            if bar is not None:
                bar.update(task_id, total=bar.tasks[0].total - plan.meta.num_frames)
            continue
        t1 = time.perf_counter()
        timings["read"] += t1 - t0
        try:
            _add_episode(ds, ep, plan.target_xy if TARGET_XY in ds.features else None, DRIVEN in ds.features)
            ds.save_episode()
            timings["write"] += time.perf_counter() - t1
        except (ValueError, RuntimeError, OSError) as e:
            raise DataError(f"lerobot could not write {plan.path} ({type(e).__name__}: {e})") from None
        last = ep.num_frames - 1
        probe = {t: {c: ep.images[c][t].copy() for c in CAMERAS} for t in sorted({0, last // 2, last})}
        expected.append(
            {
                "source": plan.path,
                "state": ep.state,
                "action": ep.action,
                "target_xy": plan.target_xy,
                "driven_steps": ep.driven_steps,
                "instruction": ep.instruction,
                "probe": probe,
                "seed": ep.seed,
                "task": ep.task,
                "success": ep.success,
                "episode_index": ep.episode_index,
            }
        )
        if bar is not None:
            bar.update(task_id, advance=ep.num_frames)
    return expected


def _add_episode(ds: Any, ep: Episode, target: np.ndarray | None, driven: bool = False) -> None:
    """Add ``ep``'s frames; ``target``: its ``aux.target_xy`` label (None when the dataset has none);
    ``driven``: write ``aux.driven`` (true in the first ``ep.driven_steps`` frames)."""
    for t in range(ep.num_frames):
        frame: dict[str, Any] = {image_key(c): ep.images[c][t] for c in CAMERAS}
        frame[OBS_STATE] = ep.state[t]
        frame[ACTION] = ep.action[t]
        frame[TASK] = ep.instruction
        if target is not None:
            frame[TARGET_XY] = target
        if driven:
            frame[DRIVEN] = np.array([t < ep.driven_steps], dtype=bool)
        ds.add_frame(frame)


def _quiet_libav() -> None:
    """Silence FFmpeg's per-file encoder statistics on stderr (lerobot restores FFmpeg's own printer)."""
    import av.logging

    av.logging.set_libav_level(av.logging.ERROR)


def _rgb_encoder(vcodec: str, crf: int | None) -> Any:
    ensure_offline()
    from lerobot.configs.video import RGBEncoderConfig

    kwargs: dict[str, Any] = {"vcodec": vcodec}
    if crf is not None:
        kwargs["crf"] = crf
    try:
        return RGBEncoderConfig(**kwargs)
    except ValueError as e:
        raise DataError(
            f"vcodec={vcodec!r} is not usable here ({e}); try vcodec=h264 or images=png"
        ) from None


def _write_sources(
    root: Path,
    repo_id: str,
    expected: list[dict[str, Any]],
    skipped: list[tuple[Path, str]],
    images: ImageMode,
    vcodec: str | None,
) -> None:
    obj = {
        "repo_id": repo_id,
        "images": images,
        "vcodec": vcodec,
        "episodes": [
            {
                "dataset_episode": k,
                "source": str(e["source"]),
                "episode_index": e["episode_index"],
                "seed": e["seed"],
                "task": e["task"],
                "success": e["success"],
                "frames": len(e["action"]),
            }
            for k, e in enumerate(expected)
        ],
        "skipped": [{"source": str(p), "reason": r} for p, r in skipped],
    }
    (root / SOURCES_NAME).write_text(json.dumps(obj, indent=2) + "\n", encoding="utf-8")


class _NoBar:
    def __enter__(self) -> None:
        return None

    def __exit__(self, *exc: object) -> None:
        return None


def _progress(enabled: bool) -> Any:
    if not enabled:
        return _NoBar()
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    return Progress(
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("frames"),
        TimeElapsedColumn(),
        TimeRemainingColumn(),
        transient=False,
    )
