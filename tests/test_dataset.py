"""ChunkDataset on real LeRobot datasets: chunks and pad masks, the uint8 frame cache, statistics,
the step sampler, the episode split and augmentation."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch
from bc_data import converted_dataset, lerobot_dataset, shared_dataset, target_of

from vla.data.dataset import (
    AugmentConfig,
    Augmenter,
    ChunkDataset,
    ConcatChunkDataset,
    StepSampler,
    dataset_content_hash,
    eval_rows,
    random_access,
    split_episodes,
)
from vla.errors import ConfigError, DataError

LENGTHS = [16, 20, 12]
K = 6


@pytest.fixture(scope="module")
def dataset_dir(tmp_path_factory):
    return shared_dataset(tmp_path_factory, frames=LENGTHS, size=24)


@pytest.fixture(scope="module")
def ds(dataset_dir, tmp_path_factory):
    return ChunkDataset(dataset_dir, chunk_size=K, cache_dir=tmp_path_factory.mktemp("cache"), progress=False)


@pytest.fixture(scope="module")
def lerobot_chunks(dataset_dir):
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    return LeRobotDataset(
        "local/test",
        root=dataset_dir,
        video_backend="pyav",
        return_uint8=True,
        delta_timestamps={"action": [i / 30 for i in range(K)]},
    )


def test_rows_and_episodes_match_the_dataset(ds):
    assert ds.num_frames == sum(LENGTHS) and ds.num_episodes == 3
    assert ds.episode_from.tolist() == [0, 16, 36] and ds.episode_to.tolist() == [16, 36, 48]
    assert ds.cameras == ("head", "wrist") and ds.image_size == (24, 24)
    assert ds.states.shape == (48, 31) and ds.actions.dtype == np.float32
    # The synthetic action at frame t is the state at frame t + 1 (radians), exactly as written to HDF5.
    np.testing.assert_array_equal(ds.actions[0:15], ds.states[1:16])
    assert ds.tasks[ds.task_index[20]] == "move the blue box to the right"


def test_chunks_and_pad_mask_equal_lerobot_delta_timestamps(ds, lerobot_chunks):
    rows = np.arange(ds.num_frames)
    batch = ds.get_batch(rows)
    assert batch["action"].shape == (48, K, 31) and batch["action_is_pad"].dtype == torch.bool
    for i in rows:
        item = lerobot_chunks[int(i)]
        assert torch.equal(batch["action"][i], item["action"]), i
        assert torch.equal(batch["action_is_pad"][i], item["action_is_pad"]), i
        assert batch["task"][i] == item["task"]
        assert torch.equal(batch["observation.state"][i], item["observation.state"])
        # the episode time (s) is lerobot's own per-frame timestamp
        assert float(batch["timestamp"][i]) == pytest.approx(float(item["timestamp"]), abs=1e-6), i
    assert batch["timestamp"].dtype == torch.float32 and float(batch["timestamp"][16]) == 0.0
    # Last frame of episode 0 (row 15): only its own step is real; padded steps repeat the last action.
    assert batch["action_is_pad"][15].tolist() == [False] + [True] * (K - 1)
    assert torch.equal(batch["action"][15, 1:], batch["action"][15, :1].expand(K - 1, 31))
    # K steps before the end of episode 1 (row 36 - K): no padding; one later: the last step is padded.
    assert not batch["action_is_pad"][36 - K].any() and batch["action_is_pad"][36 - K + 1, -1]
    assert not batch["action_is_pad"][16].any()


def test_frame_cache_equals_decoded_frames(ds, lerobot_chunks):
    for cam in ds.cameras:
        frames = ds.frames[cam]
        assert frames.dtype == np.uint8 and frames.shape == (48, 3, 24, 24)
    for i in range(ds.num_frames):
        item = lerobot_chunks[i]
        for cam in ds.cameras:
            key = f"observation.images.{cam}"
            assert torch.equal(torch.from_numpy(np.array(ds.frames[cam][i])), item[key]), (cam, i)
    batch = ds.get_batch([3, 40])
    assert batch["observation.images.head"].dtype == torch.uint8
    assert batch["observation.images.head"].shape == (2, 3, 24, 24)


def test_frame_cache_is_mapped_for_random_reads(ds):
    import mmap

    for cam in ds.cameras:
        assert isinstance(ds.frames[cam], np.memmap)
        assert random_access(ds.frames[cam]) == hasattr(mmap, "MADV_RANDOM")
    assert not random_access(np.zeros((2, 3, 4, 4), np.uint8))  # nothing mapped, nothing advised


def test_frame_cache_is_reused_and_keyed_by_content(dataset_dir, tmp_path):
    first = ChunkDataset(dataset_dir, chunk_size=K, cache_dir=tmp_path, progress=False)
    files = sorted(first.cache_dir.glob("*.npy"))
    assert [f.name for f in files] == ["head.npy", "wrist.npy"]
    stamps = [f.stat().st_mtime_ns for f in files]
    second = ChunkDataset(dataset_dir, chunk_size=K, cache_dir=tmp_path, progress=False)
    assert second.cache_dir == first.cache_dir
    assert [f.stat().st_mtime_ns for f in files] == stamps  # mapped, not rebuilt
    assert not any(p.name.startswith(".") for p in first.cache_dir.iterdir())  # no temp leftovers
    # Ranks other than 0 only map: a missing cache is an error there, never a second decode.
    with pytest.raises(DataError, match="frame cache"):
        ChunkDataset(
            dataset_dir, chunk_size=K, cache_dir=tmp_path / "empty", progress=False, build_cache=False
        )
    assert dataset_content_hash(dataset_dir, ("head",)) != dataset_content_hash(
        dataset_dir, ("head", "wrist")
    )


def test_png_image_datasets_are_cached_too(tmp_path):
    root = converted_dataset(tmp_path, episodes=2, frames=5, size=16, images="png")
    ds = ChunkDataset(root, chunk_size=3, cache_dir=tmp_path / "cache", progress=False)
    from vla.data.episodes import read_episode

    ep = read_episode(tmp_path / "raw" / "episode_000001.hdf5")
    np.testing.assert_array_equal(ds.frames["wrist"][5:10], ep.images["wrist"].transpose(0, 3, 1, 2))


def test_driven_frames_train_only_their_first_chunk_step(tmp_path, ds):
    """DAgger episodes (``driven_steps``) give the per-frame ``aux.driven`` label; with
    ``driven_chunk="first"`` steps 1.. of a driven frame's chunk are flagged as padding (the loss skips
    them), while expert frames keep their whole chunk; ``"all"`` flags only the steps past the end."""
    from vla.data.episodes import list_episodes, read_episode
    from vla.data.lerobot import verify
    from vla.keys import DRIVEN

    root = converted_dataset(tmp_path, episodes=3, frames=[9, 7, 8], size=24, driven=[4, 0, 8])
    info = json.loads((root / "meta" / "info.json").read_text())
    assert info["features"][DRIVEN] == {"dtype": "bool", "shape": [1], "names": None}
    first = ChunkDataset(root, chunk_size=3, cache_dir=tmp_path / "cache", progress=False)
    want = np.concatenate([np.arange(9) < 4, np.zeros(7, bool), np.arange(8) < 8])
    np.testing.assert_array_equal(first.driven, want)
    rows = [0, 3, 4, 7, 8, 9, 15, 16, 23]
    pad = first.get_batch(rows)["action_is_pad"].numpy()
    np.testing.assert_array_equal(
        pad,
        [[0, 1, 1], [0, 1, 1], [0, 0, 0], [0, 0, 1], [0, 1, 1], [0, 0, 0], [0, 1, 1], [0, 1, 1], [0, 1, 1]],
    )
    every = ChunkDataset(root, chunk_size=3, cache_dir=tmp_path / "cache", progress=False, driven_chunk="all")
    np.testing.assert_array_equal(
        every.get_batch(rows)["action_is_pad"].numpy(),
        [[0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 1], [0, 1, 1], [0, 0, 0], [0, 1, 1], [0, 0, 0], [0, 1, 1]],
    )
    np.testing.assert_array_equal(first.actions, every.actions)  # the labels themselves are unchanged
    expected = []
    for src in list_episodes(tmp_path / "raw"):
        ep = read_episode(src)
        expected.append(
            {"source": src, "state": ep.state, "action": ep.action, "instruction": ep.instruction,
             "probe": {}, "driven_steps": ep.driven_steps}
        )  # fmt: skip
    verify(root, "local/test", expected, "video")
    expected[0]["driven_steps"] = 5
    with pytest.raises(DataError, match="episode 0 aux.driven differs"):
        verify(root, "local/test", expected, "video")
    with pytest.raises(ConfigError, match="driven_chunk='last' is invalid"):
        ChunkDataset(root, chunk_size=3, cache_dir=tmp_path / "cache", driven_chunk="last")
    assert ds.driven is None and DRIVEN not in ds.info["features"]  # expert-only data: no label


def test_datasets_concatenate_into_one(tmp_path, ds):
    """``ConcatChunkDataset`` serves its parts' frames, chunks and tasks in order (episodes and rows
    offset), ``aux.driven`` false where a part has none, and lerobot's aggregate of the statistics;
    parts of another image size or chunk size are refused."""
    from vla.keys import ACTION, OBS_STATE, TASK

    root = converted_dataset(tmp_path / "b", episodes=2, frames=[7, 9], size=24, seed=3, driven=[3, 0])
    part = ChunkDataset(root, chunk_size=K, cache_dir=tmp_path / "cache", progress=False)
    both = ConcatChunkDataset([ds, part])
    assert both.num_frames == 64 and both.num_episodes == 5 and both.roots == (ds.root, part.root)
    assert both.episode_from.tolist() == [0, 16, 36, 48, 55] and both.episode_to.tolist() == [
        16,
        36,
        48,
        55,
        64,
    ]
    np.testing.assert_array_equal(both.episode_index[48:], part.episode_index + 3)
    rows = [0, 20, 45, 47, 48, 50, 54, 55, 63]
    got = both.get_batch(rows)
    a, b = ds.get_batch([0, 20, 45, 47]), part.get_batch([0, 2, 6, 7, 15])
    for key in ("observation.images.head", "observation.images.wrist", OBS_STATE, ACTION, "action_is_pad"):
        np.testing.assert_array_equal(got[key].numpy(), np.concatenate([a[key].numpy(), b[key].numpy()]))
    assert got[TASK] == a[TASK] + b[TASK] and len(set(both.tasks)) == len(both.tasks)
    assert got["action_is_pad"][5].tolist() == [False] + [True] * (K - 1)  # part 2's frame 2 was driven
    np.testing.assert_array_equal(both.driven, np.concatenate([np.zeros(48, bool), part.driven]))
    actions, states = np.concatenate([ds.actions, part.actions]), np.concatenate([ds.states, part.states])
    np.testing.assert_allclose(both.stats[ACTION]["min"], actions.min(0), atol=1e-6)
    np.testing.assert_allclose(both.stats[ACTION]["max"], actions.max(0), atol=1e-6)
    np.testing.assert_allclose(both.stats[OBS_STATE]["mean"], states.mean(0), atol=1e-5)
    np.testing.assert_allclose(both.stats[OBS_STATE]["std"], states.std(0), rtol=1e-3, atol=1e-6)
    assert both.stats[OBS_STATE]["count"] == [64]
    small = converted_dataset(tmp_path / "c", episodes=1, frames=6, size=16)
    with pytest.raises(DataError, match=r"differ in image size \(\(24, 24\) vs \(16, 16\)\)"):
        ConcatChunkDataset(
            [ds, ChunkDataset(small, chunk_size=K, cache_dir=tmp_path / "cache", progress=False)]
        )
    with pytest.raises(DataError, match="differ in chunk size"):
        ConcatChunkDataset(
            [ds, ChunkDataset(root, chunk_size=3, cache_dir=tmp_path / "cache", progress=False)]
        )


def test_normalization_from_dataset_statistics(ds, dataset_dir):
    from vla.policies.normalize import Normalization

    stats = json.loads((dataset_dir / "meta" / "stats.json").read_text())
    norm = Normalization.from_stats(ds.stats, action_norm="minmax")
    np.testing.assert_allclose(norm.state_mean, ds.states.mean(0), atol=1e-5)
    np.testing.assert_allclose(np.maximum(ds.states.std(0), 1e-2), norm.state_std, rtol=1e-4)
    np.testing.assert_allclose(norm.action_low, ds.actions.min(0), atol=1e-6)
    np.testing.assert_allclose(norm.action_high, ds.actions.max(0), atol=1e-6)
    q = Normalization.from_stats(ds.stats, action_norm="quantile")
    np.testing.assert_allclose(q.action_low, stats["action"]["q01"], atol=1e-6)
    np.testing.assert_allclose(q.action_high, stats["action"]["q99"], atol=1e-6)
    assert np.all(q.action_low >= norm.action_low - 1e-6) and np.all(q.action_high <= norm.action_high + 1e-6)


def test_target_label_comes_from_each_episodes_randomization(tmp_path, ds):
    """Episodes that record their target's start position get the ``aux.target_xy`` label, in every frame,
    with lerobot's statistics; a dataset of episodes without it has no label and no such batch key."""
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    from vla.keys import TARGET_XY
    from vla.policies.normalize import Normalization

    root = converted_dataset(tmp_path, episodes=3, frames=[9, 7, 8], size=24, target_xy=True)
    info = json.loads((root / "meta" / "info.json").read_text())
    assert info["features"][TARGET_XY] == {"dtype": "float32", "shape": [2], "names": ["x", "y"]}
    with_label = ChunkDataset(root, chunk_size=3, cache_dir=tmp_path / "cache", progress=False)
    want = np.array([target_of(int(e)) for e in with_label.episode_index], np.float32)
    np.testing.assert_array_equal(with_label.target_xy, want)
    batch = with_label.get_batch([0, 10, 20])
    np.testing.assert_array_equal(batch[TARGET_XY].numpy(), want[[0, 10, 20]])
    norm = Normalization.from_stats(with_label.stats)
    np.testing.assert_allclose(norm.target_mean, want.mean(0), atol=1e-6)
    np.testing.assert_allclose(norm.target_std, want.std(0), rtol=1e-4)
    assert Normalization.from_json(norm.to_json()).target_std.tolist() == norm.target_std.tolist()
    plain = LeRobotDataset("local/test", root=root)  # a plain lerobot load keeps it as a float feature
    assert plain.features[TARGET_XY]["shape"] == (2,) or list(plain.features[TARGET_XY]["shape"]) == [2]
    from vla.data.episodes import list_episodes, read_episode
    from vla.data.lerobot import verify

    expected = []
    for src in list_episodes(tmp_path / "raw"):
        ep = read_episode(src)
        expected.append(
            {"source": src, "state": ep.state, "action": ep.action, "instruction": ep.instruction,
             "probe": {}, "target_xy": np.asarray(target_of(ep.episode_index), np.float32)}
        )  # fmt: skip
    verify(root, "local/test", expected, "video")
    expected[2]["target_xy"] = expected[2]["target_xy"] + np.float32(0.01)
    with pytest.raises(DataError, match="episode 2 aux.target_xy differs"):
        verify(root, "local/test", expected, "video")
    assert ds.target_xy is None and TARGET_XY not in ds.get_batch([0])
    assert Normalization.from_stats(ds.stats).target_mean is None


def test_step_sampler_is_a_pure_function_of_seed_and_step():
    pool = np.arange(100, 137)
    a = StepSampler(pool, batch_size=8, seed=3)
    b = StepSampler(pool, batch_size=8, seed=3)
    for step in (5, 0, 9, 5):
        np.testing.assert_array_equal(a.rows(step), b.rows(step))
    assert not np.array_equal(a.rows(1), StepSampler(pool, batch_size=8, seed=4).rows(1))
    # An epoch visits every frame exactly once (37 frames = 4 steps of 8 + 5 of the next).
    seen = np.concatenate([a.rows(s) for s in range(4)] + [a.global_rows(4)[:5]])
    assert sorted(seen.tolist()) == pool.tolist()
    # DDP: ranks take disjoint slices that make up the single-process global batch of the same step.
    ranks = [StepSampler(pool, batch_size=4, seed=3, world_size=2, rank=r) for r in range(2)]
    for step in range(6):
        both = np.concatenate([r.rows(step) for r in ranks])
        np.testing.assert_array_equal(both, a.rows(step))


def test_step_sampler_balances_groups_per_epoch():
    # Task 0 has 30 frames, task 1 has 6: an epoch of 36 draws gives each task 18.
    pool = np.arange(500, 536)
    groups = np.array([0] * 30 + [1] * 6)
    a = StepSampler(pool, batch_size=9, seed=1, groups=groups)
    for epoch in (0, 1):
        rows = np.concatenate([a.rows(s) for s in range(epoch * 4, epoch * 4 + 4)])
        small = rows[rows >= 530]
        assert len(small) == 18 and np.bincount(small - 530).tolist() == [3] * 6
        big = rows[rows < 530]
        assert len(big) == 18 and len(set(big.tolist())) == 18  # a subset, without repetition
    # The large task's subset is drawn afresh per epoch, and the stream is a pure function of (seed, step).
    e0 = set(np.concatenate([a.rows(s) for s in range(4)]).tolist())
    e1 = set(np.concatenate([a.rows(s) for s in range(4, 8)]).tolist())
    assert e0 != e1
    b = StepSampler(pool, batch_size=9, seed=1, groups=groups)
    for step in (6, 0, 3):
        np.testing.assert_array_equal(a.rows(step), b.rows(step))
    # Without groups the stream is the unbalanced one (every frame once per epoch).
    plain = np.concatenate([StepSampler(pool, batch_size=9, seed=1).rows(s) for s in range(4)])
    assert sorted(plain.tolist()) == pool.tolist()
    with pytest.raises(ConfigError, match="one group id per pool frame"):
        StepSampler(pool, batch_size=9, seed=1, groups=groups[:-1])


def test_episode_split_is_deterministic_and_disjoint():
    train, val = split_episodes(20, 3, seed=7)
    train2, val2 = split_episodes(20, 3, seed=7)
    assert train.tolist() == train2.tolist() and val.tolist() == val2.tolist()
    assert len(val) == 3 and not set(train) & set(val) and sorted([*train, *val]) == list(range(20))
    assert split_episodes(20, 3, seed=8)[1].tolist() != val.tolist()
    with pytest.raises(ConfigError, match="val_episodes"):
        split_episodes(2, 2, seed=0)
    rows = eval_rows(np.arange(1000), 10)
    assert len(rows) == 10 and rows[0] == 0 and rows[-1] == 999


def test_random_shift_moves_images_with_replicated_borders():
    gen = torch.Generator().manual_seed(0)
    img = torch.randint(0, 256, (6, 3, 12, 10), dtype=torch.uint8, generator=gen)
    aug = Augmenter(AugmentConfig(shift=3, brightness=0, contrast=0, saturation=0), ["im"])
    out = aug({"im": img, "task": ["x"] * 6}, torch.Generator().manual_seed(1))
    again = aug({"im": img}, torch.Generator().manual_seed(1))["im"]
    assert out["im"].dtype == torch.uint8 and out["im"].shape == img.shape and torch.equal(out["im"], again)
    assert out["task"] == ["x"] * 6
    moved = 0
    for b in range(6):  # each output is the input shifted by some (dy, dx) in [-3, 3]^2, edges replicated
        match = None
        for dy in range(-3, 4):
            for dx in range(-3, 4):
                rows = np.clip(np.arange(12) + dy, 0, 11)
                cols = np.clip(np.arange(10) + dx, 0, 9)
                if torch.equal(img[b][:, rows][:, :, cols], out["im"][b]):
                    match = (dy, dx)
        assert match is not None, b
        moved += match != (0, 0)
    assert moved >= 4


def test_colour_jitter_follows_torchvision_definitions():
    import torchvision.transforms.v2.functional as F

    img = torch.randint(
        60, 190, (5, 3, 10, 12), dtype=torch.uint8, generator=torch.Generator().manual_seed(2)
    )
    aug = Augmenter(AugmentConfig(shift=0, brightness=0.2, contrast=0.2, saturation=0.2), ["im"])
    out = aug.augment(img, torch.Generator().manual_seed(5))
    gen = torch.Generator().manual_seed(5)  # the factors, in the order the augmenter draws them
    fb, fc, fs = (1 + 0.2 * (torch.rand(5, generator=gen) * 2 - 1) for _ in range(3))
    for i in range(5):
        ref = F.adjust_brightness(img[i].float() / 255, float(fb[i]))
        ref = F.adjust_saturation(F.adjust_contrast(ref, float(fc[i])), float(fs[i]))
        diff = (ref * 255).round() - out[i].float()
        assert diff.abs().max() <= 1.0, (i, diff.abs().max())


def test_colour_jitter_stays_in_range_and_can_be_switched_off():
    img = torch.full((4, 3, 8, 8), 128, dtype=torch.uint8)
    img[:, 0] = 200
    jitter = Augmenter(AugmentConfig(shift=0, brightness=0.3, contrast=0.3, saturation=0.3), ["im"])
    out = jitter({"im": img}, torch.Generator().manual_seed(0))["im"]
    assert out.dtype == torch.uint8 and not torch.equal(out, img)
    ratio = out.float().mean() / img.float().mean()
    assert 0.5 < float(ratio) < 1.5
    off = Augmenter(AugmentConfig(enabled=False), ["im"])
    batch = {"im": img}
    assert off(batch, torch.Generator()) is batch
    with pytest.raises(ConfigError, match="augment.shift"):
        AugmentConfig(shift=-1)


def test_paraphrase_augmentation_uses_training_phrasings_only():
    import yaml

    from vla.config import CONFIG_DIR
    from vla.data.dataset import task_phrasings

    phr = task_phrasings()
    assert len(phr) == 5 and all(len(v) >= 3 for v in phr.values())
    heldout = {
        s
        for v in yaml.safe_load((CONFIG_DIR / "paraphrases" / "heldout.yaml").read_text()).values()
        for s in v
    }
    assert not heldout & {s for v in phr.values() for s in v}
    cup = "pick up the red cup"
    aug = Augmenter(
        AugmentConfig(shift=0, brightness=0, contrast=0, saturation=0, paraphrase_prob=0.5), ["im"], phr
    )
    texts = [cup] * 400 + ["an unknown sentence"] * 10
    out = aug({"task": texts}, torch.Generator().manual_seed(0))["task"]
    assert out[400:] == ["an unknown sentence"] * 10  # unknown instructions keep their text
    replaced = [t for t in out[:400] if t != cup]
    assert 150 < len(replaced) < 250 and set(replaced) <= set(phr[cup])
    assert len(set(replaced)) == len(phr[cup])  # every paraphrase is drawn
    again = aug({"task": texts}, torch.Generator().manual_seed(0))["task"]
    assert again == out
    never = Augmenter(AugmentConfig(paraphrase_prob=0.0), ["im"], phr)
    batch = {"task": [cup]}
    assert never(batch, torch.Generator())["task"] == [cup]
    with pytest.raises(ConfigError, match="paraphrase_prob"):
        AugmentConfig(paraphrase_prob=1.5)


def test_missing_camera_and_non_datasets_are_one_line_errors(tmp_path, dataset_dir):
    with pytest.raises(DataError, match="no meta/info.json"):
        ChunkDataset(tmp_path, chunk_size=K)
    with pytest.raises(DataError, match="no camera 'left'.*head, wrist"):
        ChunkDataset(dataset_dir, chunk_size=K, cameras=("left",), cache_dir=tmp_path)


def test_non_finite_dataset_values_are_refused(tmp_path):
    root = lerobot_dataset(tmp_path / "odd", cameras=("head",), episodes=1, frames=4)
    import pyarrow.parquet as pq

    path = next((root / "data").rglob("*.parquet"))
    table = pq.read_table(path)
    actions = np.stack(table.column("action").to_pylist()).astype(np.float32)
    actions[2, 5] = np.nan
    import pyarrow as pa

    col = pa.FixedSizeListArray.from_arrays(pa.array(actions.reshape(-1)), 31)
    table = table.set_column(table.schema.get_field_index("action"), "action", col)
    pq.write_table(table, path)
    with pytest.raises(DataError, match="action of frame 2 .*not finite"):
        ChunkDataset(root, chunk_size=3, cache_dir=tmp_path / "cache", progress=False)
