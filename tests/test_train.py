"""The behavior-cloning trainer end to end on a real LeRobot dataset: overfitting each policy, exact
resume, checkpoints, NaN stop, refused inputs through the CLI, bf16 autocast and DDP with 2 CPU processes."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch
from bc_data import lerobot_dataset, shared_dataset
from safetensors.torch import load_file
from script_loader import load_script

from vla.data.dataset import AugmentConfig, ChunkDataset, split_episodes
from vla.errors import ConfigError, DataError
from vla.policies.checkpoint import load_policy, load_train_state, unaveraged_checkpoint
from vla.train.bc import NonFiniteLoss, train
from vla.train.config import TrainConfig
from vla.train.logging import WandbConfig

ROOT = Path(__file__).resolve().parents[1]


VLA = str(ROOT / ".venv" / "bin" / "vla") if (ROOT / ".venv" / "bin" / "vla").exists() else "vla"
K = 6
LENGTHS = [16, 20, 12]

# Small versions of the three policies (the CPU configs shrunk so that a test trains in seconds).
_SMALL = dict(
    chunk_size=K,
    dim_model=64,
    n_heads=4,
    dim_feedforward=128,
    n_encoder_layers=2,
    n_decoder_layers=1,
    small_cnn_channels=[16, 32, 32],
    hash_buckets=256,
    dropout=0.0,
)
POLICIES = {
    "act": dict(name="act", latent_dim=8, n_vae_encoder_layers=1, **_SMALL),
    "token": dict(name="token", **_SMALL),
    "tiny": dict(
        name="tiny", chunk_size=K, channels=[8, 16, 16], keypoints=8, hidden_dim=128, hash_buckets=256
    ),
}
# Overfitting two episodes (the training split of the 3-episode dataset: 32 frames; batch 16, lr 2e-3):
# (updates, final train loss below, mean |predicted - demonstrated| action over the unpadded chunk
# steps of the training frames below, radians; the actions span 0.68 rad per joint on average).
# Losses: act = L1 on [-1, 1]-normalized actions + 10 KL (starts near 4); token = cross-entropy over
# 256 bins (starts at ln 256 = 5.5); tiny = normalized L1 (starts near 0.4). Measured here: act 0.09 /
# 0.025 rad, token 1.8 / 0.015 rad, tiny 0.10 / 0.03 rad.
OVERFIT = {"act": (100, 0.25, 0.06), "token": (150, 2.5, 0.06), "tiny": (120, 0.15, 0.06)}


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    return shared_dataset(tmp_path_factory, frames=LENGTHS, size=24)


def make_cfg(dataset: Path, out: Path, policy: str | dict = "tiny", **kw) -> TrainConfig:
    base = dict(
        policy=dict(POLICIES[policy] if isinstance(policy, str) else policy),
        dataset=str(dataset),
        out=str(out),
        steps=8,
        batch_size=8,
        seed=0,
        lr=2e-3,
        warmup_steps=5,
        chunk_size=K,
        val_episodes=1,
        val_every=4,
        save_every=4,
        log_every=1,
        amp="off",
        device="cpu",
        threads=1,  # tiny models: one thread is fastest, and robust when other processes share the CPU
        progress=False,
        wandb=WandbConfig(mode="disabled"),
        augment=AugmentConfig(enabled=False),
    )
    base.update(kw)
    return TrainConfig(**base)


def metrics(out: Path) -> tuple[list[float], dict[int, float]]:
    """(train loss of every logged update, {update: validation loss}) from ``<out>/metrics.jsonl``."""
    rows = [json.loads(line) for line in (out / "metrics.jsonl").read_text().splitlines()]
    return [r["loss"] for r in rows if "loss" in r], {
        r["step"]: r["val_loss"] for r in rows if "val_loss" in r
    }


@pytest.mark.parametrize("policy", ["act", "token", "tiny"])
def test_each_policy_overfits_two_episodes(dataset, tmp_path, policy):

    steps, max_loss, max_err = OVERFIT[policy]
    cfg = make_cfg(
        dataset,
        tmp_path / policy,
        policy,
        steps=steps,
        batch_size=16,
        val_every=0,
        save_every=0,
        log_every=10,
    )
    result = train(cfg)
    assert result.step == steps and len(result.losses) == steps
    assert result.train_loss < max_loss, (policy, result.losses[::10])
    assert result.train_loss < 0.5 * np.mean(result.losses[:5])
    assert result.val_loss is not None and np.isfinite(result.val_loss)
    model = load_policy(tmp_path / policy)
    ds = ChunkDataset(dataset, chunk_size=K, progress=False)
    train_eps, _ = split_episodes(ds.num_episodes, 1, seed=0)
    batch = ds.get_batch(ds.frames_of(train_eps))
    err = (model.predict_chunk(batch) - batch["action"]).abs()[~batch["action_is_pad"]].mean()
    print(policy, "prediction error", float(err), "rad")
    assert float(err) < max_err, (policy, float(err))
    # scripts/probe_action_error.py measures the same error, per joint, on the run's held-out episode
    probe = load_script("probe_action_error")
    per_step, per_step_hold, _, _ = probe.slot_errors(model, ds, ds.frames_of(train_eps), batch=7)
    assert per_step.shape[1] == 31 and abs(float(per_step.mean()) - float(err)) < 1e-5
    out = tmp_path / f"{policy}_probe.json"
    argv = ["--dataset", str(dataset), "--checkpoint", str(tmp_path / policy), "--val-episodes", "1"]
    assert probe.main([*argv, "--stride", "1", "--threads", "1", "--out", str(out)]) == 0
    (row,) = json.loads(out.read_text())
    assert len(row["joints_rad"]) == 31 and row["chunk_steps"] > 0 and np.isfinite(row["mean_rad"])
    assert abs(np.mean(list(row["joints_rad"].values())) - row["mean_rad"]) < 1e-6
    assert np.asarray(row["slot_rad"]).shape == np.asarray(row["hold_slot_rad"]).shape == (K, 31)
    # the baseline that holds the current state: its error is the demonstrated motion, and it is not 0
    held = (batch["observation.state"][:, None, :] - batch["action"]).abs()[~batch["action_is_pad"]]
    assert row["hold_mean_rad"] > 0 and abs(float(per_step_hold.mean()) - float(held.mean())) < 1e-5
    assert 0 <= row["slots_worse_than_2x_hold"] <= row["moving_slots"] <= K * 31
    assert probe.main([*argv, "--out", str(out)]) == 2  # an existing output is kept


def test_delta_action_bounds_come_from_the_training_chunks(dataset, tmp_path):
    """policy.action_frame=delta: the checkpoint's delta bounds are the min/max of a_k - s over the
    training episodes' unpadded chunk steps (widened to range_floor), and the loaded policy acts."""
    from vla.policies.normalize import Normalization

    policy = dict(POLICIES["tiny"], head="tokens", action_frame="delta")
    train(make_cfg(dataset, tmp_path / "run", policy, steps=4, val_every=0, save_every=0))
    norm = Normalization.from_json((tmp_path / "run/checkpoints/last/normalization.json").read_text())
    ds = ChunkDataset(dataset, chunk_size=K, progress=False)
    train_eps, val_eps = split_episodes(ds.num_episodes, 1, seed=0)

    def bounds(episodes):
        rows = ds.frames_of(episodes)
        action_rows, is_pad = ds.chunk_indices(rows)
        delta = ds.actions[action_rows] - ds.states[rows][:, None, :]
        low = np.where(is_pad[..., None], np.inf, delta).min(0)
        high = np.where(is_pad[..., None], -np.inf, delta).max(0)
        half = np.maximum(high - low, 1e-2) / 2
        return (low + high) / 2 - half, (low + high) / 2 + half

    low, high = bounds(train_eps)
    assert norm.delta_low.shape == (K, 31)
    np.testing.assert_allclose(norm.delta_low, low, atol=1e-6)
    np.testing.assert_allclose(norm.delta_high, high, atol=1e-6)
    assert not np.allclose(bounds(np.arange(ds.num_episodes))[0], low)  # the held-out episode is not used
    model = load_policy(tmp_path / "run")
    batch = ds.get_batch(ds.frames_of(val_eps))
    chunk = model.predict_chunk(batch)
    assert chunk.shape == (len(batch["task"]), K, 31)
    assert torch.all(chunk >= model.action_low) and torch.all(chunk <= model.action_high)


def test_resume_follows_the_uninterrupted_run_exactly(dataset, tmp_path):
    # ACT with dropout, the CVAE's noise, augmentation and EMA: every random stream must resume exactly.
    policy = dict(POLICIES["act"], dropout=0.1)
    kw = dict(steps=8, save_every=3, ema=True, ema_decay=0.9, augment=AugmentConfig(shift=2, brightness=0.2))
    full = train(make_cfg(dataset, tmp_path / "full", policy, **kw))
    first = train(make_cfg(dataset, tmp_path / "split", policy, stop_after=5, **kw))
    assert first.step == 5 and (tmp_path / "split/checkpoints/000005").is_dir()
    second = train(make_cfg(dataset, tmp_path / "split", policy, resume=True, **kw))
    assert second.start_step == 5 and second.step == 8
    assert first.losses + second.losses == full.losses
    (loss_a, val_a), (loss_b, val_b) = metrics(tmp_path / "full"), metrics(tmp_path / "split")
    assert loss_a == loss_b and sorted(val_a) == [4, 8] and sorted(val_b) == [4, 5, 8]  # + the stop at 5
    assert val_a[4] == val_b[4] and val_a[8] == val_b[8]
    for name in ("model.safetensors", "train_state.safetensors"):
        a = load_file(tmp_path / "full/checkpoints/last" / name)
        b = load_file(tmp_path / "split/checkpoints/last" / name)
        assert a.keys() == b.keys()
        for key in a:
            assert torch.equal(a[key], b[key]), (name, key)
    # the optimizer's (unaveraged) weights of the EMA run as a checkpoint of their own, for an EMA ablation
    raw_dir = unaveraged_checkpoint(tmp_path / "full", tmp_path / "raw")
    assert raw_dir == tmp_path / "raw" / "000008" and not (tmp_path / "raw" / "last").exists()
    raw, averaged = load_policy(raw_dir).state_dict(), load_policy(tmp_path / "full").state_dict()
    kept = load_train_state(tmp_path / "full")["model"]
    assert raw.keys() == kept.keys() and all(torch.equal(raw[k], kept[k]) for k in raw)
    assert any(not torch.equal(raw[k], averaged[k]) for k in raw if raw[k].is_floating_point())
    meta = json.loads((raw_dir / "meta.json").read_text())
    assert meta["ema"] is False and meta["unaveraged_from"] == str(tmp_path / "full/checkpoints/000008")
    assert meta["step"] == 8 and not (raw_dir / "train_state.safetensors").exists()
    bare = tmp_path / "bare" / "000008"  # an EMA checkpoint handed on without its train state
    shutil.copytree(tmp_path / "full/checkpoints/000008", bare)
    for name in ("train_state.safetensors", "train_state.json"):
        (bare / name).unlink()
    with pytest.raises(DataError, match="no train state with the raw weights"):
        unaveraged_checkpoint(bare, tmp_path / "raw2")
    with pytest.raises(DataError, match="000008 exists"):  # what it wrote is not replaced unless asked
        unaveraged_checkpoint(tmp_path / "full", tmp_path / "raw")
    # the script refuses to overwrite what it wrote, and replaces it when asked
    script, before = load_script("unaveraged"), (raw_dir / "model.safetensors").read_bytes()
    assert script.main([str(tmp_path / "full"), str(tmp_path / "raw")]) == 2
    assert (raw_dir / "model.safetensors").read_bytes() == before
    assert script.main([str(tmp_path / "full"), str(tmp_path / "raw"), "--overwrite"]) == 0
    again = load_policy(raw_dir).state_dict()  # the same raw weights again
    assert again.keys() == raw.keys() and all(torch.equal(again[k], raw[k]) for k in raw)


def test_resume_with_more_steps_trains_the_difference(dataset, tmp_path):
    out = tmp_path / "run"
    train(make_cfg(dataset, out, steps=6, save_every=0))
    with pytest.raises(DataError, match="trained without EMA"):
        unaveraged_checkpoint(out, tmp_path / "raw")
    # another batch stream is not the run continued: a changed seed or batch size is refused in one
    # line that names what differs, and the run is left as it was
    for change, was in (({"batch_size": 4}, "batch_size=8"), ({"seed": 1}, "seed=0")):
        with pytest.raises(ConfigError, match=f"trained with {was} but this run has") as info:
            train(make_cfg(dataset, out, steps=10, save_every=0, resume=True, **change))
        assert "\n" not in str(info.value) and f"resume with {was} to continue" in str(info.value)
    assert json.loads((out / "checkpoints/last/meta.json").read_text())["step"] == 6
    more = train(make_cfg(dataset, out, steps=10, save_every=0, resume=True))
    assert (more.start_step, more.step, len(more.losses)) == (6, 10, 4)
    assert json.loads((out / "checkpoints/last/meta.json").read_text())["step"] == 10
    assert len(metrics(out)[0]) == 10
    again = train(make_cfg(dataset, out, steps=10, resume=True))
    assert again.losses == [] and again.step == 10


def test_checkpoint_layout_config_and_wandb(dataset, tmp_path):
    from vla.policies.normalize import Normalization

    out = tmp_path / "run"
    result = train(make_cfg(dataset, out, steps=4, save_every=2, wandb=WandbConfig(mode="offline")))
    ckpts = out / "checkpoints"
    assert sorted(p.name for p in ckpts.iterdir()) == ["000002", "000004", "last"]
    assert (ckpts / "last").resolve() == (ckpts / "000004").resolve() == result.checkpoint
    files = sorted(p.name for p in (ckpts / "000004").iterdir())
    assert files == sorted(
        [
            "config.yaml",
            "meta.json",
            "model.safetensors",
            "normalization.json",
            "train_state.json",
            "train_state.safetensors",
        ]
    )
    meta = json.loads((ckpts / "000004/meta.json").read_text())
    assert meta["step"] == 4 and meta["policy"] == "tiny" and meta["features"]["image_size"] == [24, 24]
    norm = Normalization.from_json((ckpts / "000004/normalization.json").read_text())
    stats = json.loads((dataset / "meta/stats.json").read_text())
    np.testing.assert_allclose(norm.action_low, stats["action"]["min"], atol=1e-6)
    np.testing.assert_allclose(norm.state_mean, stats["observation.state"]["mean"], atol=1e-6)
    state = json.loads((ckpts / "000004/train_state.json").read_text())
    assert {"optimizer", "scheduler", "rng", "sampler"} <= set(state)
    model = load_policy(out)
    assert model.normalization.action_norm == "minmax"
    saved = (out / "config.yaml").read_text()
    assert "name: tiny" in saved and "steps: 4" in saved
    summary = json.loads((out / "summary.json").read_text())
    assert summary["step"] == 4 and summary["samples_per_s"] > 0 and summary["val_loss"] is not None
    assert list((out / "wandb").glob("offline-run-*")), "wandb offline run missing under <out>/wandb"


def test_existing_run_is_refused_unless_resume_or_overwrite(dataset, tmp_path):
    out = tmp_path / "run"
    train(make_cfg(dataset, out, steps=4, save_every=2))
    with pytest.raises(DataError, match="already holds a training run.*resume=true.*overwrite=true"):
        train(make_cfg(dataset, out, steps=4))
    assert (out / "checkpoints/000002").is_dir()  # nothing lost
    train(make_cfg(dataset, out, steps=3, save_every=0, overwrite=True))
    assert sorted(p.name for p in (out / "checkpoints").iterdir()) == ["000003", "last"]


def test_nan_loss_stops_and_keeps_the_last_good_checkpoint(dataset, tmp_path):

    out = tmp_path / "run"
    # A learning rate of 1e30 (no warmup, no clipping) makes the first update blow the weights up to
    # ~1e30; the forward pass of update 2 then overflows to NaN.
    cfg = make_cfg(dataset, out, steps=6, save_every=1, lr=1e30, warmup_steps=0, grad_clip=0.0)
    with pytest.raises(NonFiniteLoss) as info:
        train(cfg)
    msg = str(info.value)
    assert "\n" not in msg and "at update 2" in msg and "000001" in msg
    assert (out / "checkpoints/last").resolve().name == "000001"
    assert not (out / "checkpoints/000002").exists()
    model = load_policy(out)
    assert all(torch.isfinite(p).all() for p in model.parameters())


def test_bf16_autocast_trains_on_cpu(dataset, tmp_path):
    result = train(make_cfg(dataset, tmp_path / "bf16", steps=6, amp="bf16", save_every=0))
    assert all(np.isfinite(result.losses)) and result.losses[-1] < result.losses[0]
    assert json.loads((tmp_path / "bf16/summary.json").read_text())["amp"] == "bf16"


def _cli(*args: str, timeout: float = 240, env: dict | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [VLA, "train", *args], capture_output=True, text=True, timeout=timeout, cwd=ROOT, env=env
    )


@pytest.mark.parametrize(
    "kind, needle",
    [
        ("cameras", "cameras ['head', 'wrist'] vs ['front']"),
        ("dims", "state_dim 31 vs 7; action_dim 31 vs 5"),
    ],
)
def test_mismatched_dataset_is_refused_with_one_line(tmp_path, kind, needle):
    if kind == "cameras":
        root = lerobot_dataset(tmp_path / "odd", cameras=("front",), episodes=1, frames=3)
    else:
        root = lerobot_dataset(tmp_path / "odd", state_dim=7, action_dim=5, episodes=1, frames=3)
    res = _cli("policy=tiny", f"dataset={root}", f"out={tmp_path / 'run'}", "steps=2", "wandb.mode=disabled")
    assert res.returncode == 2, res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: policy=tiny does not fit dataset"), res.stderr
    assert needle in lines[0] and "(policy vs dataset)" in lines[0]
    assert not (tmp_path / "run").exists()


def test_cli_config_errors_and_composed_config(tmp_path):
    res = _cli("policy=token", "dataset=/x", "out=/y", "chunk_size=4", "--cfg", "job")
    assert res.returncode == 0, res.stderr
    assert "name: token" in res.stdout and "chunk_size: 4" in res.stdout
    for bad, needle in (
        ("amp=fp8", "amp='fp8' is invalid"),
        ("driven_chunk=last", "driven_chunk='last' is invalid: expected first | all"),
        ("policy.chunk_size=5", "policy.chunk_size=5 disagrees with chunk_size=10"),
        ("wandb.mode=loud", "wandb.mode='loud'"),
        ("policy=nope", "policy"),
    ):
        res = _cli("dataset=/x", f"out={tmp_path}", bad)
        assert res.returncode == 2, (bad, res.stderr)
        lines = res.stderr.strip().splitlines()
        assert len(lines) == 1 and needle in lines[0], (bad, res.stderr)


def test_ddp_with_two_cpu_processes(dataset, tmp_path):

    out = tmp_path / "ddp"
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    cmd = [
        sys.executable, "-m", "torch.distributed.run", "--standalone", "--nproc_per_node=2", "-m", "vla.cli",
        "train", "policy=tiny", f"dataset={dataset}", f"out={out}", "steps=6", "batch_size=4", "save_every=3",
        "val_episodes=1", "val_every=3", "log_every=1", "device=cpu", "amp=off", "progress=false",
        "wandb.mode=disabled",
        f"chunk_size={K}", "policy.channels=[8,16]", "policy.hidden_dim=64", "augment.enabled=true",
    ]  # fmt: skip
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=400, cwd=ROOT, env=env)
    assert res.returncode == 0, res.stderr[-3000:]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["world_size"] == 2 and summary["effective_batch"] == 8 and summary["step"] == 6
    assert summary["ddp_max_param_divergence"] == 0.0  # both ranks hold bitwise-equal parameters
    assert sorted(p.name for p in (out / "checkpoints").iterdir()) == ["000003", "000006", "last"]
    model = load_policy(out)
    assert (
        model.name == "tiny"
        and json.loads((out / "checkpoints/last/meta.json").read_text())["train"]["world_size"] == 2
    )
    assert len(metrics(out)[0]) == 6


def test_resume_on_a_dataset_of_another_image_size_is_refused(dataset, tmp_path):
    out = tmp_path / "run"
    train(make_cfg(dataset, out, steps=2, save_every=0))
    other = lerobot_dataset(tmp_path / "big", episodes=2, frames=4, size=32)
    with pytest.raises(DataError, match=r"image size \[24, 24\] vs \[32, 32\]") as info:
        train(make_cfg(other, out, steps=4, resume=True))
    assert "\n" not in str(info.value)


def test_init_from_fine_tunes_a_checkpoint_and_keeps_its_bounds(tmp_path):
    """``init_from``: the run starts from the checkpoint's weights and keeps its action/state bounds (what
    its outputs mean) on a dataset with other statistics; another policy config is refused in one line."""
    base = tmp_path / "base"
    first = lerobot_dataset(tmp_path / "first", episodes=2, frames=8, size=32)
    train(make_cfg(first, base, steps=4, save_every=0, val_episodes=0))
    other = lerobot_dataset(tmp_path / "other", episodes=3, frames=12, size=32)  # other statistics
    fine = tmp_path / "fine"
    train(make_cfg(other, fine, steps=1, save_every=0, val_episodes=0, lr=1e-12, init_from=str(base)))
    fresh = tmp_path / "fresh"
    train(make_cfg(other, fresh, steps=1, save_every=0, val_episodes=0, lr=1e-12))
    norm = {
        r: json.loads((r / "checkpoints/last/normalization.json").read_text()) for r in (base, fine, fresh)
    }
    assert norm[fine] == norm[base] and norm[fresh] != norm[base]
    w = {r: load_file(str(r / "checkpoints/last/model.safetensors")) for r in (base, fine, fresh)}
    for k, v in w[base].items():
        torch.testing.assert_close(w[fine][k], v, atol=1e-6, rtol=0)
    assert any(not torch.allclose(w[fresh][k], v) for k, v in w[base].items() if v.is_floating_point())
    assert json.loads((fine / "checkpoints/last/meta.json").read_text())["step"] == 1  # updates start afresh
    # a start and its fine-tune are one policy, so their weights mix (WiSE-FT); a fresh run's are not
    from vla.policies import average_checkpoints

    mixed = average_checkpoints(
        [base / "checkpoints/last", fine / "checkpoints/last"], tmp_path / "wise", step=1, weights=[0.5, 0.5]
    )
    assert json.loads((mixed / "normalization.json").read_text()) == norm[base]
    with pytest.raises(DataError, match="their normalization differs"):
        average_checkpoints([fresh / "checkpoints/last", base / "checkpoints/last"], tmp_path / "w2", step=2)
    wide = dict(POLICIES["tiny"], hidden_dim=64)
    with pytest.raises(ConfigError, match=r"init_from: policy.hidden_dim=64 here but 128 in") as info:
        train(make_cfg(other, tmp_path / "wide", policy=wide, steps=1, init_from=str(base)))
    assert "\n" not in str(info.value)
    with pytest.raises(ConfigError, match="init_from=.*does not exist"):
        make_cfg(other, tmp_path / "none", init_from=str(tmp_path / "missing"))


def test_trains_on_several_datasets_as_one(dataset, tmp_path, capsys):
    """``dataset=[a, b]`` (a DAgger round beside the expert demos): one episode split and batch stream over
    both, bounds from their aggregate statistics, both named in the checkpoint; a dataset listed twice,
    datasets of different scenes, or ``repo_id`` with several, are refused in one line (exit 2) through
    the CLI before anything is written."""
    import dataclasses

    from bc_data import converted_dataset

    more = converted_dataset(tmp_path / "more", episodes=2, frames=[10, 8], size=24, seed=5, driven=[4, 0])
    out = tmp_path / "run"
    cfg = dataclasses.replace(
        make_cfg(dataset, out, steps=4, save_every=0), dataset=[str(dataset), str(more)]
    )
    train(cfg)
    one = ChunkDataset(dataset, chunk_size=K, progress=False)
    two = ChunkDataset(more, chunk_size=K, progress=False)
    norm = json.loads((out / "checkpoints/last/normalization.json").read_text())
    actions = np.concatenate([one.actions, two.actions])
    np.testing.assert_allclose(norm["action_low"], actions.min(0), atol=1e-6)
    np.testing.assert_allclose(norm["action_high"], actions.max(0), atol=1e-6)
    meta = json.loads((out / "checkpoints/last/meta.json").read_text())
    assert meta["dataset"] == str(dataset.resolve()) and meta["datasets"] == [
        str(dataset.resolve()),
        str(more.resolve()),
    ]
    _, val = split_episodes(5, 1, 0)
    frames = sum(LENGTHS + [10, 8]) - (LENGTHS + [10, 8])[val[0]]
    assert f"on dataset + dataset: 4 train / 1 val episodes, {frames} frames;" in capsys.readouterr().out
    small = converted_dataset(tmp_path / "small", episodes=1, frames=6, size=16)
    for bad, needle in (
        (f"dataset=[{dataset},{dataset}]", "lists a dataset twice"),
        (f"dataset=[{dataset},{small}]", "differ in image size ((24, 24) vs (16, 16)); train on"),
        (f"dataset=[{dataset},{more}] repo_id=local/x", "repo_id= names a single dataset"),
    ):
        res = _cli("policy=tiny", *bad.split(), f"out={tmp_path / 'bad'}", "wandb.mode=disabled")
        assert res.returncode == 2, (bad, res.stderr)
        lines = res.stderr.strip().splitlines()
        assert len(lines) == 1 and needle in lines[0], (bad, res.stderr)
    assert not (tmp_path / "bad").exists()


def test_task_balance_draws_each_task_equally(dataset, tmp_path, capsys):
    """``task_balance=true`` groups the training frames by task: the run says so, with each task's frame
    count, and draws another batch stream than the frame-weighted run (the losses differ)."""
    plain = train(make_cfg(dataset, tmp_path / "plain", steps=4, save_every=0, val_episodes=1))
    capsys.readouterr()
    balanced = train(
        make_cfg(dataset, tmp_path / "balanced", steps=4, save_every=0, val_episodes=1, task_balance=True)
    )
    train_eps, _ = split_episodes(len(LENGTHS), 1, 0)
    counts = sorted(LENGTHS[e] for e in train_eps)  # one task per episode in this dataset
    out = capsys.readouterr().out
    assert f"drawn task-balanced (2 tasks: {', '.join(map(str, counts))} frames)" in out or (
        f"drawn task-balanced (2 tasks: {', '.join(map(str, counts[::-1]))} frames)" in out
    ), out
    assert plain.losses != balanced.losses
    assert "task_balance: true" in (tmp_path / "balanced" / "config.yaml").read_text()
    # a resume must keep the batch stream: toggling the option is refused in one line
    for out, balance in (("balanced", False), ("plain", True)):
        cfg = make_cfg(
            dataset, tmp_path / out, steps=6, save_every=0, val_episodes=1, task_balance=balance, resume=True
        )
        with pytest.raises(ConfigError, match=f"resume with task_balance={str(not balance).lower()}") as info:
            train(cfg)
        assert "\n" not in str(info.value)


def test_background_batch_threads_give_the_same_run(dataset, tmp_path):
    inline = train(make_cfg(dataset, tmp_path / "inline", steps=5, save_every=0, val_episodes=0))
    threaded = train(
        make_cfg(dataset, tmp_path / "threads", steps=5, save_every=0, val_episodes=0, num_workers=2)
    )
    assert inline.losses == threaded.losses


def test_schedule_ema_and_weight_decay_groups():
    from torch import nn

    from vla.train.optim import EMA, build_optimizer, scaled_lr, warmup_cosine_factor

    f = [warmup_cosine_factor(s, warmup_steps=4, total_steps=14, min_lr_ratio=0.1) for s in range(16)]
    assert f[:4] == [0.25, 0.5, 0.75, 1.0]
    assert f[4] == 1.0 and abs(f[9] - 0.55) < 1e-12 and f[14] == f[15] == pytest.approx(0.1)
    assert all(a >= b for a, b in zip(f[4:], f[5:]))
    assert scaled_lr(1e-3, 4, "linear") == 4e-3 and scaled_lr(1e-3, 4, "sqrt") == 2e-3
    model = nn.Sequential(nn.Embedding(5, 3), nn.Linear(3, 2), nn.LayerNorm(2))
    opt = build_optimizer(model, lr=1e-3, weight_decay=0.1)
    decayed = {id(p) for g in opt.param_groups if g["weight_decay"] > 0 for p in g["params"]}
    assert decayed == {id(model[1].weight)}  # not the embedding, biases or the norm
    lin = nn.Linear(1, 1, bias=False)
    with torch.no_grad():
        lin.weight.fill_(0.0)
    ema = EMA(lin, decay=0.5)
    with torch.no_grad():
        lin.weight.fill_(1.0)
    ema.update(lin)  # decay min(0.5, 2/11) = 2/11
    assert ema.module.weight.item() == pytest.approx(9 / 11)
    ema.update(lin)  # decay min(0.5, 3/12) = 0.25
    assert ema.module.weight.item() == pytest.approx(1 - 0.25 * 2 / 11)
