"""Behavior-cloning data from a LeRobot v3 dataset: action chunks, a uint8 frame cache, augmentation.

``ChunkDataset`` opens the dataset with lerobot (``LeRobotDataset(repo_id, root=..., video_backend="pyav")``)
for its metadata, statistics and rows, then takes a fast path so that training never decodes video
per step:

- states, actions, episode and task indices are read once from the parquet rows into numpy arrays;
- every camera's video is decoded once into an on-disk uint8 cache, one ``.npy`` file (N, 3, H, W) per
  camera (row i = dataset frame i, the exact frame lerobot's pyav decoder returns for it), under
  ``<cache_root>/<content hash>/``. The hash covers ``meta/info.json``, the episode metadata and the
  video bytes, so an edited dataset never reuses a stale cache. Files are written under a temporary
  name and renamed when complete; a later run (or another rank) memory-maps them, with the kernel's
  read-ahead turned off (``MADV_RANDOM``): a batch reads frames at random rows, and read-ahead on each
  miss reads about ten times the frame (133 KiB for a 12 KiB 64 px frame, measured), which evicts
  frames still in use when the caches outgrow memory.

A batch is built by numpy indexing: frame t of an episode holds the observation at control step t and
the chunk target is ``action[t : t + k]``; steps past the episode end repeat its last action and are
flagged in ``action_is_pad`` (as lerobot does). In frames a trained policy drove (``aux.driven``, DAgger
data) only step 0 of the chunk is the expert's answer to that frame's state; with ``driven_chunk="first"``
steps 1.. of such frames are flagged in ``action_is_pad`` too, so the loss skips them.

Batches follow the policy batch contract (``vla.keys``):
images uint8 (B, 3, H, W) RGB, ``observation.state`` float32 (B, 31) and ``action`` float32 (B, k, 31)
in radians (raw, unnormalized: the policy normalizes inside), ``action_is_pad`` bool (B, k), ``task``
list[str], ``timestamp`` float32 (B,) seconds since the episode's start (``frame_index / fps``).

``StepSampler`` makes the frames of a step a pure function of (seed, step), so a resumed run draws
exactly the batches of an uninterrupted one, and DDP ranks take disjoint slices of the global batch.
``Augmenter`` applies random shift (replicate-pad + random crop, DrQ-style) and colour jitter to
uint8 image batches in torch, from an explicit generator.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch

from vla.data.atomic import atomic_file, atomic_write_json
from vla.data.lerobot import table_column
from vla.errors import ConfigError, DataError
from vla.keys import ACTION, DRIVEN, OBS_STATE, TARGET_XY, TASK, TIMESTAMP

CACHE_FORMAT = 1
"""Bump when the cache layout changes: old caches are then ignored (they live under another key)."""

DRIVEN_CHUNKS = ("first", "all")
"""``driven_chunk`` choices: which chunk steps of a policy-driven frame are training targets."""

CACHE_DIRNAME = ".vla_cache"
TIMESTAMP_TOLERANCE_S = 1e-4
"""Largest allowed gap (seconds) between a row's timestamp and its decoded video frame (lerobot's default)."""


def image_key(camera: str) -> str:
    """``observation.images.<camera>``."""
    return f"observation.images.{camera}"


def cache_root_for(dataset_root: Path, cache_dir: str | os.PathLike | None = None) -> Path:
    """The frame-cache root: ``cache_dir``, else ``$VLA_CACHE/frames``, else ``<dataset>/.vla_cache``."""
    if cache_dir:
        return Path(cache_dir)
    env = os.environ.get("VLA_CACHE")
    if env:
        return Path(env) / "frames"
    return Path(dataset_root) / CACHE_DIRNAME


def dataset_content_hash(root: Path, cameras: Sequence[str] = ()) -> str:
    """sha256 (hex) over the cache format, ``meta/info.json``, the episode metadata and the camera files.

    Video bytes are hashed in full (cheap next to decoding them), so any change to the dataset changes it.
    """
    root = Path(root)
    h = hashlib.sha256(f"vla-frame-cache-v{CACHE_FORMAT}".encode())
    files = [root / "meta" / "info.json", *sorted((root / "meta" / "episodes").rglob("*.parquet"))]
    for cam in cameras:
        vdir = root / "videos" / image_key(cam)
        files += sorted(vdir.rglob("*.mp4")) if vdir.is_dir() else sorted((root / "data").rglob("*.parquet"))
    for path in files:
        h.update(str(path.relative_to(root)).encode())
        with open(path, "rb") as f:
            while block := f.read(1 << 22):
                h.update(block)
    return h.hexdigest()


def random_access(arr: np.ndarray) -> bool:
    """Tell the kernel that a memory-mapped array is read at random rows (``MADV_RANDOM``: no read-ahead).
    Returns whether the advice was given (False for an in-memory array or where the OS lacks it)."""
    import mmap

    m = getattr(arr, "_mmap", None)
    if m is None or not hasattr(mmap, "MADV_RANDOM"):
        return False
    m.madvise(mmap.MADV_RANDOM)
    return True


def split_episodes(num_episodes: int, val_episodes: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """(train, val) episode indices: ``val_episodes`` held out, chosen by a permutation seeded with ``seed``.

    Both arrays are sorted. Deterministic in (num_episodes, val_episodes, seed).
    """
    if not 0 <= val_episodes < num_episodes:
        raise ConfigError(
            f"val_episodes={val_episodes} must be >= 0 and less than the dataset's {num_episodes} episodes"
        )
    perm = np.random.default_rng([int(seed), 0x5A11]).permutation(num_episodes)
    return np.sort(perm[val_episodes:]), np.sort(perm[:val_episodes])


class ChunkRows:
    """Chunk targets and batches over in-memory rows; shared by ``ChunkDataset`` and ``ConcatChunkDataset``.

    A subclass sets ``chunk_size``, ``driven_chunk``, ``cameras``, ``tasks``, the row arrays (``states``,
    ``actions``, ``episode_index``, ``frame_index``, ``task_index``, ``episode_end``, ``target_xy``,
    ``driven``), ``episode_from``/``episode_to``, ``roots`` and ``stats``, and implements ``_images``.
    """

    chunk_size: int
    driven_chunk: str
    cameras: tuple[str, ...]
    roots: tuple[Path, ...]
    stats: dict

    @property
    def name(self) -> str:
        """The dataset folders' names, joined by `` + ``."""
        return " + ".join(r.name for r in self.roots)

    def _images(self, cam: str, rows: np.ndarray) -> np.ndarray:  # pragma: no cover - abstract
        """uint8 (B, 3, H, W) frames of camera ``cam`` at ``rows``."""
        raise NotImplementedError

    @property
    def num_frames(self) -> int:
        return len(self.states)

    @property
    def num_episodes(self) -> int:
        return len(self.episode_from)

    @property
    def state_dim(self) -> int:
        return self.states.shape[1]

    @property
    def action_dim(self) -> int:
        return self.actions.shape[1]

    def frames_of(self, episodes: Sequence[int] | np.ndarray) -> np.ndarray:
        """Row indices of every frame of the given episodes (int64, in episode order)."""
        episodes = np.asarray(episodes, dtype=np.int64)
        if len(episodes) == 0:
            return np.zeros(0, dtype=np.int64)
        return np.concatenate([np.arange(self.episode_from[e], self.episode_to[e]) for e in episodes])

    def chunk_indices(self, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(action rows (B, k), is_pad (B, k)) for chunk targets starting at ``rows``.

        is_pad flags the steps past the episode end and, with ``driven_chunk="first"``, steps 1.. of
        policy-driven frames (their labels are not the expert's chunk from that frame's state).
        """
        rows = np.asarray(rows, dtype=np.int64)
        offsets = np.arange(self.chunk_size)[None, :]
        steps = rows[:, None] + offsets
        end = self.episode_end[rows][:, None]
        is_pad = steps >= end
        if self.driven is not None and self.driven_chunk == "first":
            is_pad |= self.driven[rows][:, None] & (offsets > 0)
        return np.minimum(steps, end - 1), is_pad

    def get_batch(self, rows: np.ndarray | Sequence[int]) -> dict[str, Any]:
        """The batch of frames ``rows`` (batch contract in the module docstring); CPU tensors."""
        rows = np.asarray(rows, dtype=np.int64)
        action_rows, is_pad = self.chunk_indices(rows)
        batch: dict[str, Any] = {image_key(c): torch.from_numpy(self._images(c, rows)) for c in self.cameras}
        batch[OBS_STATE] = torch.from_numpy(self.states[rows])
        batch[ACTION] = torch.from_numpy(self.actions[action_rows])
        batch["action_is_pad"] = torch.from_numpy(is_pad)
        batch[TASK] = [self.tasks[t] for t in self.task_index[rows]]
        batch[TIMESTAMP] = torch.from_numpy((self.frame_index[rows] / self.fps).astype(np.float32))
        if self.target_xy is not None:
            batch[TARGET_XY] = torch.from_numpy(self.target_xy[rows])
        return batch

    def __len__(self) -> int:
        return self.num_frames

    def __getitem__(self, i: int) -> dict[str, Any]:
        """One frame as a batch of one, squeezed (images (3, H, W), action (k, 31), task str)."""
        b = self.get_batch([int(i)])
        return {k: v[0] for k, v in b.items()}


class ChunkDataset(ChunkRows):
    """A LeRobot v3 dataset in memory (rows) and on disk (uint8 frame cache), served as action-chunk batches.

    Args:
      root: the dataset folder (holds ``meta/``, ``data/``, ``videos/``).
      chunk_size: k, the number of future actions per target (>= 1).
      cameras: camera names (``observation.images.<name>``) to serve; default: every camera in the dataset.
      cache_dir: frame-cache root (see ``cache_root_for``).
      repo_id: the LeRobot repo id (default: the one ``vla convert`` recorded, else ``local/<folder>``).
      progress: show a rich progress bar while building the cache.
      build_cache: if False, a missing cache raises ``DataError`` instead of being built (DDP ranks > 0).
      driven_chunk: in frames a trained policy drove (``aux.driven``): ``"first"`` keeps chunk step 0 as
        the only target (the later steps are flagged in ``action_is_pad``), ``"all"`` keeps every step.
        The labels a_t+1.. of a driven frame are the expert's answers along the policy's own path, not
        its continuation from s_t. No effect on datasets without ``aux.driven``.

    Attributes (N = frames, E = episodes): ``states``/``actions`` float32 (N, 31) radians,
    ``episode_index``/``frame_index``/``task_index`` int64 (N,), ``episode_from``/``episode_to`` int64 (E,)
    (row range of each episode), ``episode_end`` int64 (N,) (exclusive end row of the frame's episode),
    ``target_xy`` float32 (N, 2) metres (the ``aux.target_xy`` label; None when the dataset has none),
    ``driven`` bool (N,) (the ``aux.driven`` label; None when the dataset has none),
    ``tasks`` list[str], ``frames`` {camera: uint8 (N, 3, H, W) memmap}, ``fps``, ``info``, ``stats``.
    """

    def __init__(
        self,
        root: str | os.PathLike,
        chunk_size: int = 10,
        cameras: Sequence[str] | None = None,
        cache_dir: str | os.PathLike | None = None,
        repo_id: str | None = None,
        progress: bool = True,
        build_cache: bool = True,
        driven_chunk: str = "first",
    ):
        if chunk_size < 1:
            raise ConfigError(f"chunk_size={chunk_size} must be >= 1")
        if driven_chunk not in DRIVEN_CHUNKS:
            raise ConfigError(
                f"driven_chunk={driven_chunk!r} is invalid: expected {' | '.join(DRIVEN_CHUNKS)}"
            )
        self.driven_chunk = driven_chunk
        self.root = Path(root).expanduser().resolve()
        self.chunk_size = int(chunk_size)
        self.repo_id = repo_id
        self.info = _read_info(self.root)
        self.stats = _read_stats(self.root)
        self.fps = int(self.info["fps"])
        self.robot: str | None = self.info.get("robot_type")
        """The robot configuration the episodes were collected with (``robot_type``), when recorded."""
        feats = self.info["features"]
        dataset_cameras = [
            k.split(".", 2)[2] for k, v in feats.items() if k.startswith("observation.images.")
        ]
        dataset_cameras = [
            c
            for c, k in ((c, image_key(c)) for c in dataset_cameras)
            if feats[k]["dtype"] in ("video", "image")
        ]
        self.cameras = tuple(dataset_cameras if cameras is None else cameras)
        for key in (OBS_STATE, ACTION):
            if key not in feats:
                raise DataError(
                    f"{self.root}: the dataset has no {key!r} feature (features: {', '.join(feats)})"
                )
        missing = [c for c in self.cameras if image_key(c) not in feats]
        if missing:
            raise DataError(
                f"{self.root}: the dataset has no camera {missing[0]!r} "
                f"(dataset cameras: {', '.join(dataset_cameras) or 'none'})"
            )
        self.roots = (self.root,)
        self._lerobot = _open_lerobot(self.root, repo_id)
        self._load_rows()
        self.cache_dir = (
            cache_root_for(self.root, cache_dir) / dataset_content_hash(self.root, self.cameras)[:24]
        )
        self.frames: dict[str, np.ndarray] = {}
        for cam in self.cameras:
            self.frames[cam] = self._cached_frames(cam, progress=progress, build=build_cache)

    # ------------------------------------------------------------------ rows
    def _load_rows(self) -> None:
        table = self._lerobot.hf_dataset.data  # a pyarrow-backed table of every row (all episodes)
        index = table_column(table, "index").astype(np.int64)
        n = len(index)
        if not np.array_equal(index, np.arange(n)):
            raise DataError(
                f"{self.root}: frame 'index' column is not 0..{n - 1} in row order; re-convert the dataset"
            )
        self.states = table_column(table, OBS_STATE).astype(np.float32).reshape(n, -1)
        self.actions = table_column(table, ACTION).astype(np.float32).reshape(n, -1)
        self.episode_index = table_column(table, "episode_index").astype(np.int64)
        self.frame_index = table_column(table, "frame_index").astype(np.int64)
        self.timestamps = table_column(table, "timestamp").astype(np.float64)
        self.task_index = table_column(table, "task_index").astype(np.int64)
        self.target_xy: np.ndarray | None = None
        checked = [("observation.state", self.states), ("action", self.actions)]
        if TARGET_XY in self.info["features"]:
            self.target_xy = table_column(table, TARGET_XY).astype(np.float32).reshape(n, 2)
            checked.append((TARGET_XY, self.target_xy))
        self.driven: np.ndarray | None = None
        if DRIVEN in self.info["features"]:
            self.driven = table_column(table, DRIVEN).astype(bool).reshape(n)
        for name, arr in checked:
            if not np.isfinite(arr).all():
                bad = int(np.argwhere(~np.isfinite(arr))[0, 0])
                raise DataError(
                    f"{self.root}: {name} of frame {bad} (episode {self.episode_index[bad]}) is not finite"
                )
        tasks = self._lerobot.meta.tasks
        self.tasks = [None] * len(tasks)
        for text, row in zip(tasks.index, tasks["task_index"]):
            self.tasks[int(row)] = str(text)
        episodes = self._lerobot.meta.episodes.data  # arrow table (column access without row decoding)
        e = episodes.num_rows
        self.episode_from = table_column(episodes, "dataset_from_index").astype(np.int64)
        self.episode_to = table_column(episodes, "dataset_to_index").astype(np.int64)
        ep_ids = table_column(episodes, "episode_index").astype(np.int64)
        if not np.array_equal(ep_ids, np.arange(e)):
            raise DataError(f"{self.root}: episode indices are not 0..{e - 1}; re-convert the dataset")
        if n != int(self.episode_to[-1] if e else 0) or not np.array_equal(
            self.episode_index, np.repeat(np.arange(e), self.episode_to - self.episode_from)
        ):
            raise DataError(f"{self.root}: rows do not match the episode metadata; re-convert the dataset")
        self.episode_end = self.episode_to[self.episode_index]
        self._episodes_meta = episodes

    @property
    def image_size(self) -> tuple[int, int]:
        """(H, W) pixels of the served cameras (all must agree)."""
        shapes = {tuple(self.info["features"][image_key(c)]["shape"][:2]) for c in self.cameras}
        if len(shapes) != 1:
            raise DataError(
                f"{self.root}: cameras {', '.join(self.cameras)} have different image sizes {shapes}"
            )
        return shapes.pop()

    def _images(self, cam: str, rows: np.ndarray) -> np.ndarray:
        return self.frames[cam][rows]

    # ------------------------------------------------------------------ frame cache
    def _cached_frames(self, cam: str, progress: bool, build: bool) -> np.ndarray:
        path = self.cache_dir / f"{cam}.npy"
        h, w = self.info["features"][image_key(cam)]["shape"][:2]
        expect = (self.num_frames, 3, int(h), int(w))
        if not path.exists():
            if not build:
                raise DataError(f"frame cache {path} is missing (it is built by rank 0 / a first run)")
            self._build_cache(cam, path, expect, progress)
        try:
            arr = np.load(path, mmap_mode="r")
        except (ValueError, OSError) as ex:
            raise DataError(f"frame cache {path} is unreadable ({ex}); delete it to rebuild") from None
        if arr.shape != expect or arr.dtype != np.uint8:
            raise DataError(
                f"frame cache {path} has shape {arr.shape} {arr.dtype}, expected {expect} uint8; delete it"
            )
        random_access(arr)
        return arr

    def _build_cache(self, cam: str, path: Path, shape: tuple[int, ...], progress: bool) -> None:
        key = image_key(cam)
        path.parent.mkdir(parents=True, exist_ok=True)
        try:
            with atomic_file(path, overwrite=False) as tmp:
                out = np.lib.format.open_memmap(tmp, mode="w+", dtype=np.uint8, shape=shape)
                with _progress(progress, f"caching {cam} frames", self.num_frames) as advance:
                    if self.info["features"][key]["dtype"] == "video":
                        self._decode_videos(key, out, advance)
                    else:
                        self._decode_images(key, out, advance)
                out.flush()
                del out
        except DataError:
            if path.exists():  # another process (a DDP rank, a parallel run) finished it first
                return
            raise
        atomic_write_json(
            path.parent / "meta.json",
            {"format": CACHE_FORMAT, "dataset": str(self.root), "frames": self.num_frames},
        )

    def _decode_videos(self, key: str, out: np.ndarray, advance) -> None:
        """Decode each video file once; row i gets the frame nearest its timestamp (as lerobot does)."""
        import av

        meta = self._episodes_meta
        chunk = table_column(meta, f"videos/{key}/chunk_index").astype(np.int64)
        file = table_column(meta, f"videos/{key}/file_index").astype(np.int64)
        from_ts = table_column(meta, f"videos/{key}/from_timestamp").astype(np.float64)
        pattern = self.info["video_path"]
        for c, f in sorted({(int(a), int(b)) for a, b in zip(chunk, file)}):
            eps = np.flatnonzero((chunk == c) & (file == f))
            rows = self.frames_of(eps)
            query = from_ts[self.episode_index[rows]] + self.timestamps[rows]
            order = np.argsort(query, kind="stable")
            q_sorted, rows_sorted = query[order], rows[order]
            done = np.zeros(len(rows), dtype=bool)
            video = self.root / pattern.format(video_key=key, chunk_index=c, file_index=f)
            if not video.exists():
                raise DataError(f"{video}: video file is missing from the dataset")
            try:
                with av.open(str(video)) as container:
                    stream = container.streams.video[0]
                    stream.thread_type = "AUTO"
                    for frame in container.decode(stream):
                        if frame.pts is None:
                            continue
                        ts = float(frame.pts * stream.time_base)
                        lo = np.searchsorted(q_sorted, ts - TIMESTAMP_TOLERANCE_S, side="left")
                        hi = np.searchsorted(q_sorted, ts + TIMESTAMP_TOLERANCE_S, side="right")
                        if hi > lo:
                            img = frame.to_ndarray(format="rgb24").transpose(2, 0, 1)
                            out[rows_sorted[lo:hi]] = img
                            done[lo:hi] = True
                            advance(int(hi - lo))
                        if q_sorted.size and ts > q_sorted[-1] + TIMESTAMP_TOLERANCE_S:
                            break
            except av.FFmpegError as ex:
                raise DataError(f"{video}: cannot decode ({ex})") from None
            if not done.all():
                r = int(rows_sorted[np.flatnonzero(~done)[0]])
                raise DataError(
                    f"{video}: no frame at {query[rows == r][0]:.4f} s for frame {self.frame_index[r]} "
                    f"of episode {self.episode_index[r]}; the video and the parquet rows disagree"
                )

    def _decode_images(self, key: str, out: np.ndarray, advance) -> None:
        """PNG-image features (``images=png`` datasets): decode every row's image once."""
        import io

        from PIL import Image

        column = self._lerobot.hf_dataset.data.column(key)
        for i, cell in enumerate(column.to_pylist()):
            data = cell.get("bytes") if isinstance(cell, dict) else None
            if data is None and isinstance(cell, dict) and cell.get("path"):
                data = (self.root / cell["path"]).read_bytes()
            if data is None:
                raise DataError(f"{self.root}: frame {i} of {key} has no image bytes")
            out[i] = np.asarray(Image.open(io.BytesIO(data)).convert("RGB")).transpose(2, 0, 1)
            advance(1)


class ConcatChunkDataset(ChunkRows):
    """Several ``ChunkDataset`` parts served as one, in the given order (LeRobot's ``MultiLeRobotDataset``
    for the fast path): DAgger rounds train on the aggregate of the expert demonstrations and each round's
    episodes without converting them again.

    Episode e of the whole is the parts' episodes in order (part 0's first); rows likewise. Tasks are the
    union of the parts' instructions (first appearance first). The parts must agree on cameras, image
    size, state and action dims, fps, chunk size and ``driven_chunk`` (``DataError`` naming both);
    ``target_xy`` is kept only when every part has it, ``driven`` when any part has it (false elsewhere).
    ``stats`` are lerobot's ``aggregate_stats`` of the parts' (min/max exact, mean/std pooled by count,
    quantiles count-weighted means), over the features every part has.
    """

    def __init__(self, parts: Sequence[ChunkDataset]):
        parts = list(parts)
        if not parts:
            raise ConfigError("no dataset given; pass dataset=<dir> or dataset=[<dir>, ...]")
        first = parts[0]
        check_same_scene([(p.root, p.info) for p in parts])
        for p in parts[1:]:
            for what, a, b in (
                ("served cameras", first.cameras, p.cameras),
                ("chunk size", first.chunk_size, p.chunk_size),
                ("driven_chunk", first.driven_chunk, p.driven_chunk),
            ):
                if a != b:
                    raise DataError(f"datasets {first.root} and {p.root} differ in {what} ({a} vs {b})")
        self.parts = parts
        self.chunk_size, self.driven_chunk, self.cameras, self.fps, self.robot = (
            first.chunk_size,
            first.driven_chunk,
            first.cameras,
            first.fps,
            first.robot,
        )
        self.roots = tuple(p.root for p in parts)
        frames = np.array([p.num_frames for p in parts], dtype=np.int64)
        self.part_from = np.concatenate([[0], np.cumsum(frames)[:-1]]).astype(np.int64)
        ep_from = np.concatenate([[0], np.cumsum([p.num_episodes for p in parts])[:-1]]).astype(np.int64)
        self.tasks = list(dict.fromkeys(t for p in parts for t in p.tasks))
        task_id = {t: i for i, t in enumerate(self.tasks)}
        self.states = np.concatenate([p.states for p in parts])
        self.actions = np.concatenate([p.actions for p in parts])
        self.frame_index = np.concatenate([p.frame_index for p in parts])
        self.episode_index = np.concatenate([p.episode_index + e0 for p, e0 in zip(parts, ep_from)])
        self.task_index = np.concatenate(
            [np.array([task_id[t] for t in p.tasks], dtype=np.int64)[p.task_index] for p in parts]
        )
        self.episode_from = np.concatenate([p.episode_from + r0 for p, r0 in zip(parts, self.part_from)])
        self.episode_to = np.concatenate([p.episode_to + r0 for p, r0 in zip(parts, self.part_from)])
        self.episode_end = self.episode_to[self.episode_index]
        self.target_xy = None
        if all(p.target_xy is not None for p in parts):
            self.target_xy = np.concatenate([p.target_xy for p in parts])
        self.driven = None
        if any(p.driven is not None for p in parts):
            self.driven = np.concatenate(
                [p.driven if p.driven is not None else np.zeros(p.num_frames, bool) for p in parts]
            )
        self.stats = _aggregate_stats([p.stats for p in parts])

    @property
    def image_size(self) -> tuple[int, int]:
        return self.parts[0].image_size

    def _images(self, cam: str, rows: np.ndarray) -> np.ndarray:
        part = np.searchsorted(self.part_from, rows, side="right") - 1
        out = np.empty((len(rows), *self.parts[0].frames[cam].shape[1:]), dtype=np.uint8)
        for k in np.unique(part):
            sel = part == k
            out[sel] = self.parts[k].frames[cam][rows[sel] - self.part_from[k]]
        return out


def check_same_scene(infos: Sequence[tuple[Path | str, dict]]) -> None:
    """``DataError`` naming the first dataset whose ``meta/info.json`` (given as (root, info) pairs) differs
    from the first one's in what a policy sees: cameras, image size, state and action dims, fps or robot.
    Datasets trained on as one must agree on all of them."""

    def scene(info: dict) -> list[tuple[str, Any]]:
        feats = info.get("features", {})
        cams = sorted(k for k in feats if k.startswith("observation.images."))
        shape = {k: tuple(v.get("shape", ())) for k, v in feats.items()}
        return [
            ("cameras", [k.split(".", 2)[2] for k in cams]),
            ("image size", shape[cams[0]][:2] if cams else None),
            ("state dim", shape.get(OBS_STATE)),
            ("action dim", shape.get(ACTION)),
            ("fps", info.get("fps")),
            ("robot", info.get("robot_type")),
        ]

    (root0, info0), *rest = infos
    want = scene(info0)
    for root, info in rest:
        for (what, a), (_, b) in zip(want, scene(info)):
            if a != b:
                raise DataError(
                    f"datasets {root0} and {root} differ in {what} ({a} vs {b}); "
                    "train on datasets of one scene"
                )


def open_chunks(roots: Sequence[str | os.PathLike], **kwargs: Any) -> ChunkDataset | ConcatChunkDataset:
    """``ChunkDataset(root, **kwargs)`` for one root, ``ConcatChunkDataset`` of one per root for several."""
    if len(roots) == 1:
        return ChunkDataset(roots[0], **kwargs)
    return ConcatChunkDataset([ChunkDataset(r, **kwargs) for r in roots])


def _aggregate_stats(stats_list: list[dict]) -> dict:
    """lerobot's ``aggregate_stats`` over the features every part has, as JSON-style lists again."""
    from lerobot.datasets.compute_stats import aggregate_stats

    common = set.intersection(*(set(s) for s in stats_list))
    arrays = [{k: {n: np.asarray(v) for n, v in s[k].items()} for k in common} for s in stats_list]
    merged = aggregate_stats(arrays)
    return {k: {n: np.asarray(v).tolist() for n, v in merged[k].items()} for k in sorted(merged)}


@dataclass
class StepSampler:
    """The frames of training step s: a pure function of (seed, step), epoch-wise without replacement.

    The global batch of step s is positions ``[s*G, (s+1)*G)`` (G = batch_size * world_size) of an endless
    stream made of independent permutations of ``pool`` (permutation e seeded by (seed, e)); rank r takes
    positions ``[r*B, (r+1)*B)`` of it (the DistributedSampler split). A resumed run therefore needs only
    ``step`` to continue the exact stream.

    groups: optional group id per pool entry (e.g. the task of each frame), shape (len(pool),). When given,
    every epoch (still ``len(pool)`` draws) gives each group an equal share: a group with fewer frames than
    its share contributes all of them, repeated, plus a random subset for the remainder; a larger group
    contributes a random subset without repetition (drawn afresh per epoch, seeded by (seed, e)).
    """

    pool: np.ndarray
    batch_size: int
    seed: int
    world_size: int = 1
    rank: int = 0
    groups: np.ndarray | None = None

    def __post_init__(self) -> None:
        self.pool = np.asarray(self.pool, dtype=np.int64)
        if len(self.pool) == 0:
            raise ConfigError("no training frames: the training split is empty")
        if self.groups is not None:
            self.groups = np.asarray(self.groups, dtype=np.int64)
            if self.groups.shape != self.pool.shape:
                raise ConfigError(
                    f"groups has shape {self.groups.shape} but the pool {self.pool.shape}; "
                    "pass one group id per pool frame"
                )
            # the pool positions of each group, in group-id order (fixed for the run; drawn from per epoch)
            self._members = [np.flatnonzero(self.groups == g) for g in np.unique(self.groups)]
        if self.batch_size < 1:
            raise ConfigError(f"batch_size={self.batch_size} must be >= 1")
        if not 0 <= self.rank < self.world_size:
            raise ConfigError(f"rank {self.rank} is outside world size {self.world_size}")
        self._perms: dict[int, np.ndarray] = {}

    @property
    def global_batch_size(self) -> int:
        return self.batch_size * self.world_size

    def _perm(self, epoch: int) -> np.ndarray:
        perm = self._perms.get(epoch)
        if perm is None:
            if len(self._perms) > 4:
                self._perms.pop(min(self._perms))
            rng = np.random.default_rng([int(self.seed), int(epoch), 0xB47C])
            if self.groups is None:
                perm = rng.permutation(len(self.pool))
            else:
                perm = rng.permutation(self._balanced_positions(rng))
            self._perms[epoch] = perm
        return perm

    @property
    def group_sizes(self) -> list[int]:
        """Pool frames per group, in group-id order (empty without ``groups``)."""
        return [len(m) for m in self._members] if self.groups is not None else []

    def _balanced_positions(self, rng: np.random.Generator) -> np.ndarray:
        """Pool positions of one group-balanced epoch (``len(pool)`` of them, unordered)."""
        n_groups = len(self._members)
        share = np.full(n_groups, len(self.pool) // n_groups, dtype=np.int64)
        share[: len(self.pool) % n_groups] += 1
        parts = []
        for members, want in zip(self._members, share):
            reps, rest = divmod(int(want), len(members))
            parts.extend([members] * reps)
            parts.append(rng.choice(members, size=rest, replace=False))
        return np.concatenate(parts)

    def global_rows(self, step: int) -> np.ndarray:
        """Dataset rows of the whole global batch of ``step`` (0-based), shape (G,)."""
        n, g = len(self.pool), self.global_batch_size
        pos = step * g + np.arange(g, dtype=np.int64)
        epoch, within = pos // n, pos % n
        out = np.empty(g, dtype=np.int64)
        for e in np.unique(epoch):
            sel = epoch == e
            out[sel] = self.pool[self._perm(int(e))[within[sel]]]
        return out

    def rows(self, step: int) -> np.ndarray:
        """This rank's rows of ``step``, shape (batch_size,)."""
        return self.global_rows(step)[self.rank * self.batch_size : (self.rank + 1) * self.batch_size]

    def epoch_of(self, step: int) -> float:
        """Epochs completed after ``step`` steps (fractional)."""
        return step * self.global_batch_size / len(self.pool)


def eval_rows(pool: np.ndarray, max_samples: int) -> np.ndarray:
    """A fixed, evenly spaced subset (at most ``max_samples``) of ``pool`` for validation."""
    pool = np.asarray(pool, dtype=np.int64)
    if len(pool) <= max_samples:
        return pool
    return pool[np.linspace(0, len(pool) - 1, max_samples).round().astype(np.int64)]


@dataclass
class AugmentConfig:
    """Image augmentation of training batches (never in validation).

    shift: random shift in pixels: each image is moved by an integer offset in [-shift, shift] per axis,
        the border replicated (DrQ's pad + random crop). 0 = off.
    brightness, contrast, saturation: colour jitter strengths: each factor is drawn uniformly from
        [1 - x, 1 + x] per image (torchvision's definitions). 0 = off.
    paraphrase_prob: probability that a sample's instruction is replaced by one of its task's
        ``paraphrases`` (``configs/task/*.yaml``, drawn uniformly): language variety for demonstrations
        recorded with the canonical sentence. Held-out phrasings (``configs/paraphrases/``) are never used.
        0 = off; instructions without a known task keep their text.
    """

    enabled: bool = True
    shift: int = 4
    brightness: float = 0.1
    contrast: float = 0.1
    saturation: float = 0.1
    paraphrase_prob: float = 0.5

    def __post_init__(self) -> None:
        if self.shift < 0:
            raise ConfigError(f"augment.shift={self.shift} must be >= 0 pixels")
        for name in ("brightness", "contrast", "saturation"):
            v = getattr(self, name)
            if not 0.0 <= v < 1.0:
                raise ConfigError(f"augment.{name}={v} must be in [0, 1)")
        if not 0.0 <= self.paraphrase_prob <= 1.0:
            raise ConfigError(f"augment.paraphrase_prob={self.paraphrase_prob} must be in [0, 1]")


def task_phrasings() -> dict[str, list[str]]:
    """Each task's canonical instruction -> its training paraphrases (from ``configs/task/*.yaml``)."""
    from vla.sim.tasks import expand_tasks, load_task

    return {t.instruction: list(t.paraphrases) for t in expand_tasks(load_task("all")) if t.paraphrases}


class Augmenter:
    """Random shift and colour jitter on uint8 (B, 3, H, W) image tensors, in torch, on their device;
    and instruction paraphrasing (``phrasings``: canonical sentence -> alternatives)."""

    def __init__(
        self, cfg: AugmentConfig, image_keys: Sequence[str], phrasings: dict[str, list[str]] | None = None
    ):
        self.cfg = cfg
        self.image_keys = tuple(image_keys)
        self.phrasings = dict(phrasings or {})

    @property
    def images_active(self) -> bool:
        c = self.cfg
        return c.enabled and (c.shift > 0 or c.brightness > 0 or c.contrast > 0 or c.saturation > 0)

    @property
    def text_active(self) -> bool:
        return self.cfg.enabled and self.cfg.paraphrase_prob > 0 and bool(self.phrasings)

    @property
    def active(self) -> bool:
        return self.images_active or self.text_active

    def __call__(self, batch: dict[str, Any], generator: torch.Generator) -> dict[str, Any]:
        """A new batch with augmented images and instructions (other entries shared); draws from
        ``generator`` (CPU): images first, then one uniform and one index per sample for the text."""
        if not self.active:
            return batch
        out = dict(batch)
        if self.images_active:
            for key in self.image_keys:
                if key in batch:
                    out[key] = self.augment(batch[key], generator)
        if self.text_active and TASK in batch:
            out[TASK] = self.paraphrase(list(batch[TASK]), generator)
        return out

    def paraphrase(self, texts: list[str], generator: torch.Generator) -> list[str]:
        """Replace each known instruction by one of its paraphrases with probability ``paraphrase_prob``."""
        n = len(texts)
        u = torch.rand(n, generator=generator)
        pick = torch.rand(n, generator=generator)
        out = []
        for i, t in enumerate(texts):
            alts = self.phrasings.get(t)
            if alts and float(u[i]) < self.cfg.paraphrase_prob:
                t = alts[min(int(float(pick[i]) * len(alts)), len(alts) - 1)]
            out.append(t)
        return out

    def augment(self, images: torch.Tensor, generator: torch.Generator) -> torch.Tensor:
        c = self.cfg
        b, ch, h, w = images.shape
        dev = images.device
        x = images
        if c.shift > 0:
            d = torch.randint(-c.shift, c.shift + 1, (2, b), generator=generator).to(dev)
            rows = (torch.arange(h, device=dev)[None, :] + d[0][:, None]).clamp_(0, h - 1)  # (B, H)
            cols = (torch.arange(w, device=dev)[None, :] + d[1][:, None]).clamp_(0, w - 1)  # (B, W)
            x = x.gather(2, rows[:, None, :, None].expand(b, ch, h, w))
            x = x.gather(3, cols[:, None, None, :].expand(b, ch, h, w))
        if c.brightness > 0 or c.contrast > 0 or c.saturation > 0:
            # brightness b, contrast c (about the mean gray m of the input), saturation s (about each
            # pixel's gray g) are affine and the gray weights sum to 1, so the three compose into
            # y = s*b*c*x + (1-s)*b*c*g + b*(1-c)*m: one pass instead of three (clamped once at the end).
            def factor(strength: float) -> torch.Tensor:
                u = torch.rand(b, generator=generator) * 2 - 1
                return 1 + strength * u

            one = torch.ones(b)
            fb = factor(c.brightness) if c.brightness > 0 else one
            fc = factor(c.contrast) if c.contrast > 0 else one
            fs = factor(c.saturation) if c.saturation > 0 else one
            f = x.float()
            gray = _gray(f)
            mean = gray.mean(dim=(1, 2, 3))
            coef_x = (fs * fb * fc).to(dev).view(b, 1, 1, 1)
            coef_g = ((1 - fs) * fb * fc).to(dev).view(b, 1, 1, 1)
            shift = (fb * (1 - fc)).to(dev) * mean
            f.mul_(coef_x).add_(gray * coef_g).add_(shift.view(b, 1, 1, 1))
            x = f.clamp_(0, 255).round_().to(torch.uint8)
        return x


def _gray(f: torch.Tensor) -> torch.Tensor:
    """ITU-R 601 luma of float RGB (B, 3, H, W) -> (B, 1, H, W)."""
    return (0.299 * f[:, 0:1] + 0.587 * f[:, 1:2] + 0.114 * f[:, 2:3]).to(f.dtype)


# ---------------------------------------------------------------------- helpers
def _read_info(root: Path) -> dict:
    path = root / "meta" / "info.json"
    if not path.is_file():
        raise DataError(f"{root}: not a LeRobot dataset (no meta/info.json); create one with `vla convert`")
    try:
        info = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as ex:
        raise DataError(f"{path}: unreadable ({ex})") from None
    if str(info.get("codebase_version", "")).split(".")[0] != "v3":
        raise DataError(f"{root}: LeRobot dataset version {info.get('codebase_version')!r}; v3.0 is required")
    return info


def _read_stats(root: Path) -> dict:
    path = root / "meta" / "stats.json"
    if not path.is_file():
        raise DataError(f"{root}: the dataset has no meta/stats.json (normalization needs it); re-convert it")
    try:
        return json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as ex:
        raise DataError(f"{path}: unreadable ({ex})") from None


def _open_lerobot(root: Path, repo_id: str | None):
    """``LeRobotDataset(repo_id, root=root, video_backend="pyav")``, offline (``load_dataset``)."""
    import logging

    from vla.data.lerobot import load_dataset

    logging.getLogger("lerobot").setLevel(logging.WARNING)
    try:
        return load_dataset(root, repo_id)
    except DataError:
        raise
    except Exception as ex:  # lerobot raises many kinds for a broken folder
        msg = str(ex).strip().splitlines()[0] if str(ex).strip() else type(ex).__name__
        raise DataError(f"{root}: lerobot cannot open the dataset ({msg})") from None


class _progress:
    """A rich progress bar (or nothing) yielding ``advance(n)``."""

    def __init__(self, enabled: bool, description: str, total: int):
        self.enabled, self.description, self.total = enabled, description, total
        self._bar = None

    def __enter__(self):
        if not self.enabled:
            return lambda n: None
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

        self._bar = Progress(
            TextColumn("{task.description}"),
            BarColumn(),
            MofNCompleteColumn(),
            TimeElapsedColumn(),
            transient=True,
        )
        self._bar.start()
        task = self._bar.add_task(self.description, total=self.total)
        return lambda n: self._bar.advance(task, n)

    def __exit__(self, *exc):
        if self._bar is not None:
            self._bar.stop()
        return False
