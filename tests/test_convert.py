"""vla convert: raw HDF5 episodes -> LeRobot v3.0 with the real lerobot library (no mocks)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import h5py
import numpy as np
import pytest
from test_episodes import make_episode

from vla.data.episodes import episode_path, read_episode, write_episode
from vla.data.lerobot import convert, verify
from vla.errors import DataError
from vla.keys import ACTION, OBS_HEAD, OBS_STATE, OBS_WRIST
from vla.sim.robots import UPPER_BODY_JOINTS

REPO_ID = "local/test_convert"


@pytest.fixture(scope="module")
def raw(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """3 episodes x 12 frames at 32x32; episode 1 failed."""
    d = tmp_path_factory.mktemp("raw")
    for i in range(3):
        write_episode(episode_path(d, i), make_episode(index=i, frames=12 + i, size=32, success=i != 1))
    return d


@pytest.fixture(scope="module")
def converted(raw: Path, tmp_path_factory: pytest.TempPathFactory):
    out = tmp_path_factory.mktemp("conv") / "dataset"
    return out, convert(raw, out, REPO_ID, progress=False)


def _lerobot(root: Path, **kw):
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    return LeRobotDataset(REPO_ID, root=root, **kw)


def _rows(ds, column: str, episode: int) -> np.ndarray:
    hf = ds.hf_dataset.with_format("numpy")
    sel = np.asarray(hf["episode_index"]) == episode
    return np.stack(hf[column])[sel]


def test_video_round_trip(raw: Path, converted) -> None:
    out, report = converted
    assert report.episodes_written == 2 and report.frames == 12 + 14 and report.fps == 30
    assert [p.name for p in report.sources] == ["episode_000000.hdf5", "episode_000002.hdf5"]
    assert [(p.name, "success=false" in why) for p, why in report.skipped] == [("episode_000001.hdf5", True)]
    assert report.frames_per_s > 0 and report.vcodec == "h264"
    assert (out / "meta" / "stats.json").is_file()
    assert not [p for p in out.parent.iterdir() if p.name != "dataset"]  # no temporary left beside out

    ds = _lerobot(out)  # plain LeRobotDataset, as a user would load it
    assert ds.num_episodes == 2 and ds.num_frames == 26 and ds.fps == 30
    assert ds.features[OBS_HEAD]["dtype"] == "video" and tuple(ds.features[OBS_WRIST]["shape"]) == (32, 32, 3)
    assert ds.features[OBS_STATE]["names"] == list(UPPER_BODY_JOINTS)
    assert ds.features[ACTION]["names"] == list(UPPER_BODY_JOINTS)
    for k, src in enumerate(report.sources):
        ep = read_episode(src)
        assert int(ds.meta.episodes[k]["length"]) == ep.num_frames
        assert np.array_equal(_rows(ds, OBS_STATE, k), ep.state)
        assert np.array_equal(_rows(ds, ACTION, k), ep.action)
        first = int(ds.meta.episodes[k]["dataset_from_index"])
        item = ds[first + 5]
        assert item["task"] == ep.instruction
        head = (item[OBS_HEAD].numpy().transpose(1, 2, 0) * 255).round()
        assert np.abs(head - ep.images["head"][5]).mean() < 12  # lossy but the same picture
    stats = json.loads((out / "meta" / "stats.json").read_text())
    states = np.concatenate([read_episode(p, images=False).state for p in report.sources])
    assert np.allclose(stats[OBS_STATE]["mean"], states.mean(0), atol=1e-5)
    sources = json.loads((out / "meta" / "vla_sources.json").read_text())
    assert [e["seed"] for e in sources["episodes"]] == [0, 2]


def test_existing_out_is_refused_then_overwritten_with_failures(raw: Path, converted, tmp_path: Path) -> None:
    out = tmp_path / "dataset"
    shutil.copytree(converted[0], out)
    before = sorted(p.relative_to(out) for p in out.rglob("*"))
    with pytest.raises(DataError, match="overwrite=true"):
        convert(raw, out, REPO_ID, progress=False)
    assert sorted(p.relative_to(out) for p in out.rglob("*")) == before

    report = convert(raw, out, REPO_ID, include_failed=True, overwrite=True, images="png", progress=False)
    assert report.episodes_written == 3 and report.skipped == [] and report.images == "png"
    ds = _lerobot(out)
    assert ds.num_episodes == 3 and ds.features[OBS_HEAD]["dtype"] == "image"
    for k in range(3):
        ep = read_episode(episode_path(raw, k))
        assert np.array_equal(_rows(ds, ACTION, k), ep.action)
        first = int(ds.meta.episodes[k]["dataset_from_index"])
        img = (ds[first + ep.num_frames - 1][OBS_WRIST].numpy().transpose(1, 2, 0) * 255).round()
        assert np.array_equal(img.astype(np.uint8), ep.images["wrist"][-1])  # png is lossless
    assert not [p for p in out.parent.iterdir() if p.name != "dataset"]


def test_shards_in_order_and_corrupt_files_skipped(tmp_path: Path) -> None:
    a, b = tmp_path / "shard_b", tmp_path / "shard_a"  # given order wins over names
    for i in (0, 2):
        write_episode(episode_path(a, i), make_episode(index=i, frames=10, size=16))
    for i in (1, 3, 5):
        write_episode(episode_path(b, i), make_episode(index=i, frames=8, size=16))
    truncated = episode_path(b, 3)
    truncated.write_bytes(truncated.read_bytes()[:3000])
    corrupt = episode_path(a, 2)
    with h5py.File(corrupt, "r") as f:
        offset = f["obs/images/wrist"].id.get_chunk_info(4).byte_offset
    with open(corrupt, "r+b") as fh:  # metadata intact, one image chunk damaged: caught by the full read
        fh.seek(offset + 4)
        fh.write(b"\x00" * 64)

    out = tmp_path / "ds"
    report = convert([a, b], out, REPO_ID, progress=False)
    assert [p.name for p in report.sources] == [
        "episode_000000.hdf5",
        "episode_000001.hdf5",
        "episode_000005.hdf5",
    ]
    assert [p.parent.name for p in report.sources] == ["shard_b", "shard_a", "shard_a"]
    skipped = dict(report.skipped)
    assert set(skipped) == {truncated, corrupt}
    assert all("corrupt or truncated" in why for why in skipped.values())
    ds = _lerobot(out, video_backend="pyav")
    assert ds.num_episodes == 3 and ds.num_frames == 26
    assert np.array_equal(_rows(ds, OBS_STATE, 2), read_episode(episode_path(b, 5)).state)
    recorded = json.loads((out / "meta" / "vla_sources.json").read_text())
    assert {Path(s["source"]) for s in recorded["skipped"]} == {truncated, corrupt}


def test_verify_catches_a_mismatch(raw: Path, converted) -> None:
    out, report = converted
    expected = []
    for src in report.sources:
        ep = read_episode(src)
        expected.append(
            {
                "source": src,
                "state": ep.state,
                "action": ep.action,
                "instruction": ep.instruction,
                "probe": {0: {c: ep.images[c][0] for c in ("head", "wrist")}},
            }
        )
    verify(out, REPO_ID, expected, "video")  # the real data passes
    tweaked = [dict(e) for e in expected]
    tweaked[1]["action"] = expected[1]["action"].copy()
    tweaked[1]["action"][3, 4] = np.nextafter(tweaked[1]["action"][3, 4], np.float32(10))  # one ulp
    with pytest.raises(DataError, match="episode 1 action differs"):
        verify(out, REPO_ID, tweaked, "video")
    shifted = [dict(e) for e in expected]
    shifted[0]["probe"] = {0: {c: 255 - e for c, e in expected[0]["probe"][0].items()}}
    with pytest.raises(DataError, match="mean error"):
        verify(out, REPO_ID, shifted, "video")


def test_refusals_write_nothing(tmp_path: Path) -> None:
    mixed, failed = tmp_path / "mixed", tmp_path / "failed"
    write_episode(episode_path(mixed, 0), make_episode(index=0, frames=4, size=8))
    write_episode(episode_path(mixed, 1), make_episode(index=1, frames=4, size=8, fps=15.0))
    write_episode(episode_path(failed, 0), make_episode(index=0, frames=4, size=8, success=False))
    out = tmp_path / "out"
    with pytest.raises(DataError, match="fps 15.0 differ"):
        convert(mixed, out, REPO_ID, progress=False)
    with pytest.raises(DataError, match="nothing to convert"):
        convert(failed, out, REPO_ID, progress=False)
    with pytest.raises(DataError, match="does not exist"):
        convert(tmp_path / "nope", out, REPO_ID, progress=False)
    with pytest.raises(DataError, match="images="):
        convert(failed, out, REPO_ID, images="gif", progress=False)
    with pytest.raises(DataError, match="vcodec"):
        convert(failed, out, REPO_ID, include_failed=True, vcodec="nonsense", progress=False)
    with pytest.raises(DataError, match="would replace the raw episodes"):
        convert(failed, tmp_path, REPO_ID, include_failed=True, overwrite=True, progress=False)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["failed", "mixed"]


def test_videos_split_across_files_load_frame_for_frame(tmp_path: Path) -> None:
    """With a small ``video_file_mb`` lerobot starts new mp4 files; every frame still maps to its episode."""
    from vla.data.dataset import ChunkDataset

    raw = tmp_path / "raw"
    rng = np.random.default_rng(0)
    for i in range(6):
        ep = make_episode(index=i, frames=80, size=128)
        for cam in ep.images:  # fine noise compresses badly: each episode's video is a few hundred kB
            noise = rng.integers(-16, 17, ep.images[cam].shape)
            ep.images[cam] = np.clip(ep.images[cam].astype(np.int64) + noise, 0, 255).astype(np.uint8)
        write_episode(episode_path(raw, i), ep)
    out = tmp_path / "ds"
    convert(raw, out, REPO_ID, progress=False, video_file_mb=1)
    files = sorted((out / "videos" / OBS_HEAD).rglob("*.mp4"))
    assert len(files) >= 2, files
    ds = ChunkDataset(
        out, chunk_size=2, cameras=["head", "wrist"], cache_dir=tmp_path / "cache", progress=False
    )
    heads = [read_episode(episode_path(raw, i)).images["head"].astype(np.float32) for i in range(6)]
    for i in range(6):
        got = ds.frames["head"][ds.frames_of([i])].transpose(0, 2, 3, 1).astype(np.float32)
        errors = [np.abs(got - h).mean() for h in heads]  # against every episode's frames
        assert int(np.argmin(errors)) == i and errors[i] < 12.0, (i, errors)
