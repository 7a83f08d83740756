"""The benchmark scripts' process helpers (``scripts/_benchenv.py``, ``scripts/bench_grpo.py``): a time
limit stops a child even when the benchmark was launched with SIGINT ignored (a shell's background job),
the GRPO benchmark reads the last complete iteration of a run being written, and the update benchmarks'
synthetic batch is one that the policies train on."""

import json
import signal
import sys

from script_loader import load_script


def test_run_stops_a_child_launched_with_sigint_ignored(tmp_path):
    benchenv = load_script("_benchenv")
    noted = []
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)  # what `cmd &` in a script does
    try:
        rc, seconds = benchenv.run(
            [sys.executable, "-c", "import time; time.sleep(60)"],
            limit_s=1.0,
            on_limit=lambda: noted.append(True),
            grace_s=30.0,
        )
    finally:
        signal.signal(signal.SIGINT, previous)
    assert noted == [True]
    assert rc == -signal.SIGINT  # stopped by its KeyboardInterrupt, not killed after the grace
    assert seconds < 20.0


def test_run_within_its_limit_returns_the_exit_code():
    benchenv = load_script("_benchenv")
    noted = []
    rc, _ = benchenv.run(
        [sys.executable, "-c", "raise SystemExit(3)"], limit_s=60.0, on_limit=lambda: noted.append(1)
    )
    assert rc == 3 and noted == []


def test_last_row_skips_a_line_being_written(tmp_path):
    bench_grpo = load_script("bench_grpo")
    metrics = tmp_path / "metrics.jsonl"
    assert bench_grpo._last_row(metrics) == 0
    metrics.write_text(json.dumps({"iteration": 1}) + "\n" + json.dumps({"iteration": 2}) + "\n")
    assert bench_grpo._last_row(metrics) == 2
    metrics.write_text(metrics.read_text() + '{"iteration": 3, "succ')
    assert bench_grpo._last_row(metrics) == 2


def test_synthetic_update_batch_is_one_that_the_timed_policies_train_on():
    """The update benchmarks' batch (``bench_tiny_update``, ``bench_token_head``) has the canonical keys and
    shapes, is the same for the same seed, and every timed policy takes a finite loss and gradients on it."""
    import torch

    from vla.keys import ACTION, OBS_HEAD, OBS_STATE, TASK
    from vla.policies.base import ACTION_IS_PAD, PolicyFeatures
    from vla.policies.factory import make_policy

    benchenv = load_script("_benchenv")
    batch = benchenv.synthetic_update_batch(3, 5, seed=1)
    assert batch[OBS_HEAD].shape == (3, 3, 64, 64) and batch[OBS_HEAD].dtype == torch.uint8
    assert batch[OBS_STATE].shape == (3, 31) and batch[ACTION].shape == (3, 5, 31)
    assert not batch[ACTION_IS_PAD].any() and len(batch[TASK]) == 3 and len(set(batch[TASK])) == 3
    assert torch.equal(benchenv.synthetic_update_batch(3, 5, seed=1)[ACTION], batch[ACTION])
    assert not torch.equal(benchenv.synthetic_update_batch(3, 5, seed=2)[ACTION], batch[ACTION])
    assert batch[ACTION].abs().max() < 2.0  # inside the synthetic normalization's [-2, 2] rad
    small = dict(chunk_size=5, aux_target_weight=1.0, film=True, language="hash", hash_buckets=64)
    transformer = dict(small, dim_model=32, n_heads=2, dim_feedforward=64, n_encoder_layers=1)
    features = PolicyFeatures(cameras=("head", "wrist"), image_size=(64, 64))
    for cfg in (
        dict(name="tiny", head="tokens", channels=[8, 8], **small),
        dict(name="token", token_dim=8, **transformer),
        dict(name="act", latent_dim=4, n_vae_encoder_layers=1, **transformer),
    ):
        policy = make_policy(cfg, benchenv.synthetic_normalization(), features)
        out = policy(batch)
        assert torch.isfinite(out["loss"]) and "aux_target" in out, cfg["name"]
        out["loss"].backward()
        assert all(p.grad is not None for p in policy.parameters() if p.requires_grad), cfg["name"]
