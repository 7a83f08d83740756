"""Small real LeRobot datasets for the dataset and trainer tests.

``converted_dataset`` writes synthetic HDF5 episodes with ``vla.data.episodes.write_episode`` and turns
them into a LeRobot v3 dataset with ``vla convert``'s ``convert`` (the real path: lerobot writes the
parquet, mp4 and statistics). Each episode's images show a square whose position encodes time and
whose colour encodes the episode; the state is a smooth random walk and the action at frame t is the
state at frame t + 1 (radians), so a policy can fit the data. ``lerobot_dataset`` writes a dataset
directly with lerobot for shapes ``convert`` refuses (other cameras or dimensions).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

INSTRUCTIONS = ("pick up the red cup", "move the blue box to the right", "pick up the green bottle")


def episode_arrays(index: int, frames: int, size: int, seed: int = 0) -> dict[str, np.ndarray]:
    """Images (T, size, size, 3) uint8 per camera, state and action (T, 31) float32 radians."""
    rng = np.random.default_rng([seed, index])
    walk = np.cumsum(rng.normal(scale=0.03, size=(frames + 1, 31)), axis=0).astype(np.float32)
    walk += rng.uniform(-0.5, 0.5, size=31).astype(np.float32)
    head = np.zeros((frames, size, size, 3), np.uint8)
    wrist = np.zeros((frames, size, size, 3), np.uint8)
    side = max(3, size // 5)
    for t in range(frames):
        x = int(round(t / max(frames - 1, 1) * (size - side)))
        head[t, size // 3 : size // 3 + side, x : x + side, index % 3] = 230
        head[t, :, :, (index + 1) % 3] += 30
        wrist[t, x : x + side, size // 2 : size // 2 + side, :] = (60 + 60 * (index % 3), 200, 90)
    return {"head": head, "wrist": wrist, "state": walk[:-1].copy(), "action": walk[1:].copy()}


def converted_dataset(
    root: Path,
    episodes: int = 3,
    frames: int | list[int] = 16,
    size: int = 24,
    seed: int = 0,
    images: str = "video",
    target_xy: bool = False,
    driven: list[int] | None = None,
) -> Path:
    """``<root>/raw`` HDF5 episodes -> ``<root>/dataset`` (``vla.data.lerobot.convert``); returns it.

    ``target_xy``: the episodes are ``pick_red_cup`` ones whose randomization places the cup at
    ``target_of(i)``, so the dataset carries the ``aux.target_xy`` label. ``driven``: episode i's
    ``driven_steps`` (DAgger episodes, with ``executed_action`` = the action shifted by 0.01 rad)."""
    from vla.data.episodes import Episode, episode_path, write_episode
    from vla.data.lerobot import convert

    raw = root / "raw"
    raw.mkdir(parents=True, exist_ok=True)
    lengths = frames if isinstance(frames, list) else [frames] * episodes
    for i, t in enumerate(lengths):
        arr = episode_arrays(i, t, size, seed)
        ep = Episode(
            task="pick_red_cup" if target_xy else f"task_{i % len(INSTRUCTIONS)}",
            instruction=INSTRUCTIONS[0 if target_xy else i % len(INSTRUCTIONS)],
            randomization={"objects": {"cup": {"xy": list(target_of(i))}}} if target_xy else {},
            success=True,
            seed=seed + i,
            fps=30.0,
            robot="g1_fixed",
            action=arr["action"],
            state=arr["state"],
            images={"head": arr["head"], "wrist": arr["wrist"]},
            episode_index=i,
            executed_action=arr["action"] + np.float32(0.01) if driven else None,
            driven_steps=driven[i] if driven else 0,
        )
        write_episode(episode_path(raw, i), ep)
    out = root / "dataset"
    convert(raw, out, repo_id="local/test", images=images, progress=False, crf=10)
    return out


def target_of(index: int) -> tuple[float, float]:
    """The cup's start position (world x, y, metres) in synthetic episode ``index`` (``target_xy=True``)."""
    return 0.40 + 0.03 * (index % 3), -0.10 + 0.05 * index


_CACHE: dict[tuple, Path] = {}


def shared_dataset(tmp_path_factory, **kwargs) -> Path:
    """``converted_dataset(**kwargs)`` made once per test session (shared by the test modules)."""
    key = tuple(sorted((k, tuple(v) if isinstance(v, list) else v) for k, v in kwargs.items()))
    if key not in _CACHE or not _CACHE[key].exists():
        _CACHE[key] = converted_dataset(tmp_path_factory.mktemp("lerobot"), **kwargs)
    return _CACHE[key]


def lerobot_dataset(
    root: Path,
    cameras: tuple[str, ...] = ("head", "wrist"),
    state_dim: int = 31,
    action_dim: int = 31,
    episodes: int = 2,
    frames: int = 8,
    size: int = 32,
) -> Path:
    """A LeRobot v3 dataset written directly with ``LeRobotDataset.create`` (any cameras and dims).

    lerobot's default AV1 encoder crashes the process (SIGFPE) on frames below about 32 x 32 pixels.
    """
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    feats = {
        f"observation.images.{c}": {
            "dtype": "video",
            "shape": (size, size, 3),
            "names": ["height", "width", "channels"],
        }
        for c in cameras
    }
    feats["observation.state"] = {
        "dtype": "float32",
        "shape": (state_dim,),
        "names": [f"s{i}" for i in range(state_dim)],
    }
    feats["action"] = {
        "dtype": "float32",
        "shape": (action_dim,),
        "names": [f"a{i}" for i in range(action_dim)],
    }
    ds = LeRobotDataset.create(repo_id="local/odd", fps=30, features=feats, root=root, use_videos=True)
    rng = np.random.default_rng(0)
    for e in range(episodes):
        for t in range(frames):
            frame = {
                k: np.full((size, size, 3), 10 * t + e, np.uint8)
                for k in feats
                if k.startswith("observation.images.")
            }
            frame["observation.state"] = rng.normal(size=state_dim).astype(np.float32)
            frame["action"] = rng.normal(size=action_dim).astype(np.float32)
            frame["task"] = INSTRUCTIONS[e % len(INSTRUCTIONS)]
            ds.add_frame(frame)
        ds.save_episode()
    ds.finalize()
    return root
