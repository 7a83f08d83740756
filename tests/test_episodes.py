"""The raw HDF5 episode format (vla.data.episodes) and the atomic-write helpers (vla.data.atomic)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

from vla.data.atomic import (
    atomic_dir,
    atomic_file,
    atomic_write_json,
    is_temp_name,
    remove_stale_temps,
    temp_path_for,
)
from vla.data.episodes import (
    COMPRESSIONS,
    SCHEMA_VERSION,
    Episode,
    TaskCounts,
    episode_index_of,
    episode_path,
    is_complete,
    list_episodes,
    read_episode,
    read_summary,
    summarize,
    write_episode,
    write_summary,
)
from vla.errors import DataError
from vla.sim.robots import UPPER_BODY_JOINTS

REPO = Path(__file__).resolve().parents[1]


def smooth_images(rng: np.random.Generator, frames: int, size: int) -> np.ndarray:
    """(T, size, size, 3) uint8: a colour gradient with a bright blob drifting over time (codec-friendly)."""
    yy, xx = np.mgrid[0:size, 0:size] / size
    base = rng.uniform(0.2, 1.0, 3)
    cx, cy = rng.uniform(0.3, 0.7, 2)
    vx, vy = rng.uniform(-0.4, 0.4, 2) / max(frames, 1)
    out = np.empty((frames, size, size, 3), np.uint8)
    for t in range(frames):
        blob = np.exp(-((xx - cx - vx * t) ** 2 + (yy - cy - vy * t) ** 2) / 0.03)
        img = np.stack([base[0] * xx + 0.6 * blob, base[1] * yy + 0.4 * blob, base[2] * (1 - xx) * 0.8], -1)
        out[t] = np.clip(img * 180 + 30, 0, 255).astype(np.uint8)
    return out


def make_episode(
    index: int = 0, frames: int = 12, size: int = 32, success: bool = True, seed: int = 0, fps: float = 30.0
) -> Episode:
    """A deterministic synthetic episode: smooth random-walk joints (radians), drifting-blob images."""
    rng = np.random.default_rng([seed, index])
    walk = np.cumsum(rng.normal(scale=0.02, size=(frames + 1, 31)), axis=0).astype(np.float32)
    return Episode(
        task=("pick_cup", "move_box_right")[index % 2],
        instruction=("pick up the red cup", "move the blue box to the right")[index % 2],
        success=success,
        seed=seed + index,
        fps=fps,
        robot="g1_fixed",
        action=walk[1:].copy(),
        state=walk[:-1].copy(),
        images={"head": smooth_images(rng, frames, size), "wrist": smooth_images(rng, frames, size)},
        randomization={"condition": "nominal", "objects": {"cup": {"xy": [0.4, -0.02]}}},
        episode_index=index,
        failure_mode="" if success else "dropped",
        config_hash="abc123",
    )


def assert_same_episode(a: Episode, b: Episode, images: bool = True) -> None:
    assert np.array_equal(a.action, b.action) and a.action.dtype == b.action.dtype == np.float32
    assert np.array_equal(a.state, b.state) and a.state.dtype == np.float32
    for name in (
        "task",
        "instruction",
        "success",
        "seed",
        "fps",
        "robot",
        "randomization",
        "episode_index",
        "failure_mode",
        "config_hash",
        "joint_names",
        "cameras",
        "image_shapes",
    ):
        assert getattr(a, name) == getattr(b, name), name
    if images:
        assert set(a.images) == set(b.images) == {"head", "wrist"}
        for cam in a.images:
            assert np.array_equal(a.images[cam], b.images[cam])


# ----------------------------------------------------------------------------------------------------
# round trip and schema


@pytest.mark.parametrize("compression", sorted(COMPRESSIONS))
def test_round_trip(tmp_path: Path, compression: str) -> None:
    ep = make_episode(index=3, success=False)
    path = write_episode(episode_path(tmp_path, 3), ep, compression=compression)
    assert path == tmp_path / "episode_000003.hdf5"
    assert os.listdir(tmp_path) == ["episode_000003.hdf5"]  # no temporary left behind
    back = read_episode(path)
    assert_same_episode(ep, back)
    assert back.success is False and back.failure_mode == "dropped"
    assert back.joint_names == UPPER_BODY_JOINTS
    assert is_complete(path)


def test_file_layout_matches_the_documented_schema(tmp_path: Path) -> None:
    ep = make_episode(frames=7, size=16)
    path = write_episode(tmp_path / "episode_000000.hdf5", ep)
    with h5py.File(path, "r") as f:
        a = f.attrs
        assert int(a["schema_version"]) == SCHEMA_VERSION == 1
        assert (
            a["task"] == "pick_cup" and a["instruction"] == "pick up the red cup" and a["robot"] == "g1_fixed"
        )
        assert isinstance(a["success"], (bool, np.bool_)) and bool(a["success"])
        assert int(a["seed"]) == 0 and float(a["fps"]) == 30.0 and int(a["num_frames"]) == 7
        assert json.loads(a["randomization"])["condition"] == "nominal"
        assert json.loads(a["joint_names"]) == list(UPPER_BODY_JOINTS)
        assert json.loads(a["camera_names"]) == ["head", "wrist"]
        assert f["action"].shape == (7, 31) and f["action"].dtype == np.float32
        assert f["obs/state"].shape == (7, 31) and f["obs/state"].dtype == np.float32
        for cam in ("head", "wrist"):
            ds = f[f"obs/images/{cam}"]
            assert ds.shape == (7, 16, 16, 3) and ds.dtype == np.uint8
            assert ds.chunks == (1, 16, 16, 3) and ds.compression == "lzf"


def test_read_without_images_keeps_shapes(tmp_path: Path) -> None:
    path = write_episode(tmp_path / "episode_000001.hdf5", make_episode(index=1, frames=5, size=24))
    meta = read_episode(path, images=False)
    assert meta.images == {} and meta.num_frames == 5
    assert meta.image_shapes == {"head": (24, 24, 3), "wrist": (24, 24, 3)}
    with pytest.raises(DataError, match="without images"):
        write_episode(tmp_path / "episode_000002.hdf5", meta)


def test_invalid_episodes_are_refused_before_writing(tmp_path: Path) -> None:
    ep = make_episode()
    bad_action = ep.action.copy()
    bad_action[4, 7] = np.nan
    with pytest.raises(DataError, match=r"action has a non-finite value at frame 4, dof 7"):
        Episode(**{**_fields(ep), "action": bad_action})
    with pytest.raises(DataError, match="float32"):
        Episode(**{**_fields(ep), "state": ep.state.astype(np.float64)})
    with pytest.raises(DataError, match="frames"):
        Episode(**{**_fields(ep), "state": ep.state[:-1]})
    with pytest.raises(DataError, match="wrist"):
        Episode(**{**_fields(ep), "images": {"head": ep.images["head"]}})
    with pytest.raises(DataError, match="31 distinct"):
        Episode(**{**_fields(ep), "joint_names": UPPER_BODY_JOINTS[:30]})
    with pytest.raises(DataError, match="compression"):
        write_episode(tmp_path / "episode_000000.hdf5", ep, compression="zstd")
    assert list(tmp_path.iterdir()) == []


def _fields(ep: Episode) -> dict:
    return {k: getattr(ep, k) for k in ep.__dataclass_fields__ if k not in ("cameras", "image_shapes")}


# ----------------------------------------------------------------------------------------------------
# damaged files -> DataError naming the file


@pytest.fixture
def good_file(tmp_path: Path) -> Path:
    return write_episode(tmp_path / "episode_000000.hdf5", make_episode(frames=12, size=32))


def _edit(path: Path, fn) -> None:
    with h5py.File(path, "r+") as f:
        fn(f)


@pytest.mark.parametrize(
    ("edit", "match"),
    [
        (lambda f: f["action"].__setitem__((2, 5), np.nan), "action has a non-finite value at frame 2"),
        (lambda f: f["obs/state"].__setitem__((0, 0), np.inf), "obs/state has a non-finite value"),
        (lambda f: f.__delitem__("obs/state"), "'obs/state' is missing"),
        (lambda f: f.__delitem__("obs/images/wrist"), "'obs/images/wrist' is missing"),
        (lambda f: f.attrs.__delitem__("instruction"), "'instruction' is missing"),
        (lambda f: f.attrs.__setitem__("schema_version", 2), "schema_version 2 is not supported"),
        (lambda f: f.attrs.__setitem__("randomization", "{not json"), "'randomization' is not valid JSON"),
        (lambda f: f.attrs.__setitem__("seed", "seven"), "'seed' must be an integer"),
        (
            lambda f: (f.__delitem__("action"), f.create_dataset("action", data=np.zeros((12, 31)))),
            "'action' has dtype float64",
        ),
        (
            lambda f: (
                f.__delitem__("obs/state"),
                f.create_dataset("obs/state", data=np.zeros((11, 31), np.float32)),
            ),
            "11 frames but action has 12",
        ),
        (
            lambda f: (
                f.__delitem__("action"),
                f.create_dataset("action", data=np.zeros((12, 30), np.float32)),
            ),
            r"shape \(T>0, 31\)",
        ),
    ],
)
def test_schema_violations_raise_data_error(good_file: Path, edit, match: str) -> None:
    _edit(good_file, edit)
    with pytest.raises(DataError, match=match) as info:
        read_episode(good_file, images=False)
    assert str(good_file) in str(info.value) and "\n" not in str(info.value)


def test_truncated_file_raises_data_error(good_file: Path) -> None:
    data = good_file.read_bytes()
    good_file.write_bytes(data[: len(data) // 2])
    assert not is_complete(good_file)
    with pytest.raises(DataError, match="corrupt or truncated") as info:
        read_episode(good_file)
    assert str(good_file) in str(info.value)


def test_corrupt_image_chunk_raises_data_error(good_file: Path) -> None:
    with h5py.File(good_file, "r") as f:
        offset = f["obs/images/head"].id.get_chunk_info(5).byte_offset
    with open(good_file, "r+b") as fh:  # overwrite the middle of frame 5's compressed bytes
        fh.seek(offset + 8)
        fh.write(b"\xff" * 200)
    read_episode(good_file, images=False)  # metadata is intact: only a full read can see it
    with pytest.raises(DataError, match="corrupt or truncated") as info:
        read_episode(good_file, images=True)
    assert str(good_file) in str(info.value)


def test_not_hdf5_and_missing_files(tmp_path: Path) -> None:
    junk = tmp_path / "episode_000004.hdf5"
    junk.write_bytes(b"this is not an HDF5 file" * 10)
    with pytest.raises(DataError, match="episode_000004.hdf5: corrupt or truncated"):
        read_episode(junk)
    assert not is_complete(junk)
    with pytest.raises(DataError, match="not found"):
        read_episode(tmp_path / "episode_000009.hdf5")


# ----------------------------------------------------------------------------------------------------
# atomic writes and listing


_KILL_SCRIPT = """
import sys, numpy as np
sys.path.insert(0, {repo!r})
sys.path.insert(0, {tests!r})
from test_episodes import make_episode
from vla.data.episodes import write_episode
ep = make_episode(frames=600, size=128)
print("ready", flush=True)
write_episode({path!r}, ep, compression="gzip4")
"""


def test_killed_writer_never_leaves_a_valid_episode(tmp_path: Path) -> None:
    """kill -9 during write_episode: only a temporary remains; listing, reading and resumption ignore it."""
    final = tmp_path / "episode_000000.hdf5"
    script = _KILL_SCRIPT.format(repo=str(REPO), tests=str(REPO / "tests"), path=str(final))
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "ready"
        deadline = time.monotonic() + 30
        temps: list[Path] = []
        while not temps and time.monotonic() < deadline:
            temps = [p for p in tmp_path.iterdir() if is_temp_name(p.name)]
            time.sleep(0.005)
        assert temps, "the writer never created its temporary file"
        proc.kill()
    finally:
        proc.wait(timeout=30)
    assert not final.exists(), "the writer finished before it could be killed; the episode was too small"
    (temp,) = [p for p in tmp_path.iterdir() if is_temp_name(p.name)]
    assert temp.name.startswith(".episode_000000.hdf5.tmp-")
    assert list_episodes(tmp_path) == []
    assert not is_complete(temp)
    assert remove_stale_temps(tmp_path) == [temp]
    assert list(tmp_path.iterdir()) == []


def test_list_episodes_sorts_and_ignores_other_names(tmp_path: Path) -> None:
    for i in (10, 2, 1):
        write_episode(episode_path(tmp_path, i), make_episode(index=i, frames=3, size=8))
    (tmp_path / ".episode_000003.hdf5.tmp-123").write_bytes(b"partial")
    (tmp_path / "episode_3.hdf5").write_bytes(b"")  # not 6 digits
    (tmp_path / "summary.json").write_text("{}")
    (tmp_path / "episode_000099.hdf5").mkdir()  # a directory is not an episode
    assert [p.name for p in list_episodes(tmp_path)] == [
        "episode_000001.hdf5",
        "episode_000002.hdf5",
        "episode_000010.hdf5",
    ]
    assert episode_index_of(tmp_path / "episode_000010.hdf5") == 10
    assert list_episodes(tmp_path / "missing") == []
    with pytest.raises(DataError, match="not a directory"):
        list_episodes(tmp_path / "summary.json")


def test_atomic_file_and_dir(tmp_path: Path) -> None:
    target = tmp_path / "a.json"
    with pytest.raises(RuntimeError, match="boom"):
        with atomic_file(target) as tmp:
            tmp.write_text("half")
            raise RuntimeError("boom")
    assert list(tmp_path.iterdir()) == []
    atomic_write_json(target, {"x": 1})
    assert json.loads(target.read_text()) == {"x": 1}
    with pytest.raises(DataError, match="overwrite=true"):
        atomic_write_json(target, {"x": 2}, overwrite=False)
    assert json.loads(target.read_text()) == {"x": 1}

    out = tmp_path / "ds"
    with atomic_dir(out) as tmp:
        tmp.mkdir()
        (tmp / "f").write_text("1")
        assert not out.exists()
    assert (out / "f").read_text() == "1"
    with pytest.raises(DataError, match="overwrite=true"):
        with atomic_dir(out):
            pass
    with pytest.raises(ValueError):
        with atomic_dir(out, overwrite=True) as tmp:
            tmp.mkdir()
            (tmp / "f").write_text("2")
            raise ValueError("fail")
    assert (out / "f").read_text() == "1"  # the old result survives a failed replacement
    with atomic_dir(out, overwrite=True) as tmp:
        tmp.mkdir()
        (tmp / "g").write_text("3")
    assert sorted(p.name for p in out.iterdir()) == ["g"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.json", "ds"]


def test_remove_stale_temps_keeps_live_writers(tmp_path: Path) -> None:
    mine = temp_path_for(tmp_path / "episode_000001.hdf5")
    mine.write_bytes(b"in progress")
    dead = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True
    )
    stale = tmp_path / f".episode_000002.hdf5.tmp-{int(dead.stdout)}"
    stale.write_bytes(b"left by a killed run")
    stale_dir = tmp_path / f".out.tmp-{int(dead.stdout)}-abcd1234"
    stale_dir.mkdir()
    assert is_temp_name(mine.name) and is_temp_name(stale.name) and is_temp_name(stale_dir.name)
    assert not is_temp_name("episode_000001.hdf5")
    assert sorted(remove_stale_temps(tmp_path)) == sorted([stale, stale_dir])
    assert mine.exists()


# ----------------------------------------------------------------------------------------------------
# summary.json


def test_summary_round_trip(tmp_path: Path) -> None:
    for i, ok in enumerate([True, False, True, True]):
        write_episode(episode_path(tmp_path, i), make_episode(index=i, frames=3, size=8, success=ok))
    counts = summarize(list_episodes(tmp_path))
    assert counts == {"move_box_right": TaskCounts(2, 1), "pick_cup": TaskCounts(2, 2)}
    path = write_summary(tmp_path)  # computed from the files
    assert json.loads(path.read_text()) == {
        "tasks": {
            "move_box_right": {"episodes": 2, "successes": 1},
            "pick_cup": {"episodes": 2, "successes": 2},
        }
    }
    assert read_summary(tmp_path) == counts
    write_summary(tmp_path, {"pick_cup": TaskCounts(5, 4)})
    assert read_summary(tmp_path) == {"pick_cup": TaskCounts(5, 4)}
    path.write_text('{"tasks": {"pick_cup": {"episodes": 1}}}')
    with pytest.raises(DataError, match="malformed summary"):
        read_summary(tmp_path)
    with pytest.raises(DataError, match="successes <= episodes"):
        TaskCounts(1, 2)
    with pytest.raises(DataError, match="summary not found"):
        read_summary(tmp_path / "nowhere")


def test_executed_action_round_trips_and_is_validated(tmp_path: Path) -> None:
    ep = make_episode()
    executed = ep.action + np.float32(0.01)
    noisy = Episode(**{**_fields(ep), "executed_action": executed})
    path = write_episode(tmp_path / "episode_000000.hdf5", noisy)
    back = read_episode(path)
    np.testing.assert_array_equal(back.executed_action, executed)
    np.testing.assert_array_equal(back.action, ep.action)
    assert read_episode(write_episode(tmp_path / "episode_000001.hdf5", ep)).executed_action is None
    with pytest.raises(DataError, match="executed_action has 11 frames but action has 12"):
        Episode(**{**_fields(ep), "executed_action": executed[:-1]})
    bad = executed.copy()
    bad[3, 2] = np.inf
    with pytest.raises(DataError, match="executed_action has a non-finite value at frame 3, dof 2"):
        Episode(**{**_fields(ep), "executed_action": bad})
