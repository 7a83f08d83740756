"""GRPO: advantages, dynamic filtering and the clipped loss against hand-computed values; a tiny real run
(real MuJoCo, real torch, the real CLI) that updates the weights, writes a checkpoint eval loads, and
resumes exactly; a checkpoint without a token head refused with one line (exit 2)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import torch
from cli_helpers import ok, one_error_line, vla
from policy_helpers import save_tiny_checkpoint

from vla.errors import ConfigError
from vla.train.grpo import (
    GROUP_SEED_BASE,
    KL_TOKEN_CLAMP,
    chunk_batch,
    clipped_loss,
    group_advantages,
    group_seed,
    informative_groups,
    learning_rate,
    rollout_seed,
)

# ---------------------------------------------------------------------------------------------- maths


def test_group_advantages_match_hand_values():
    rewards = np.array([[1, 0, 0, 0], [1, 1, 0, 0], [1, 1, 1, 1]], dtype=float)
    adv = group_advantages(rewards, eps=1e-6)
    # group 0: mean 0.25, population std sqrt(0.1875) = 0.4330127
    s0 = math.sqrt(0.1875)
    np.testing.assert_allclose(adv[0], [0.75 / (s0 + 1e-6)] + [-0.25 / (s0 + 1e-6)] * 3, rtol=1e-12)
    # group 1: mean 0.5, std 0.5 -> +-1 (up to eps)
    np.testing.assert_allclose(adv[1], np.array([1, 1, -1, -1]) * 0.5 / (0.5 + 1e-6), rtol=1e-12)
    # all equal: std 0 -> advantage 0 (these groups are filtered anyway)
    np.testing.assert_allclose(adv[2], 0.0)
    np.testing.assert_allclose(adv.sum(axis=1), 0.0, atol=1e-12)  # zero-mean per group
    with pytest.raises(Exception, match="group_size"):
        group_advantages(np.array([[1.0], [0.0]]))


def test_dynamic_filtering_keeps_only_groups_with_different_rewards():
    rewards = np.array([[0, 0, 0], [1, 1, 1], [0, 1, 0], [1, 0, 1]], dtype=float)
    assert informative_groups(rewards).tolist() == [False, False, True, True]


def test_clipped_loss_matches_hand_computation():
    # one chunk of 2 steps x 2 DOF; step 1 was not executed (masked out)
    logp_old = torch.log(torch.tensor([[[0.5, 0.5], [0.5, 0.5]]]))
    new_p = torch.tensor([[[0.8, 0.3], [0.9, 0.1]]])
    logp = torch.log(new_p).requires_grad_(True)
    mask = torch.tensor([[True, False]])
    # ratios of the executed tokens: 1.6 and 0.6
    for adv, expected_terms, clipped in (
        # A > 0: min(1.6A, 1.28A) = 1.28A (clipped, upper 1 + 0.28); min(0.6A, 0.8A) = 0.6A (unclipped)
        (2.0, [-(1.28 * 2.0), -(0.6 * 2.0)], 1),
        # A < 0: min(-1.6, -1.28) = -1.6 (unclipped); min(-0.6, -0.8) = -0.8 (clipped, lower 1 - 0.2)
        (-1.0, [1.6, 0.8], 1),
    ):
        loss, st = clipped_loss(logp, logp_old, torch.tensor([adv]), mask, 0.2, 0.28)
        assert float(loss.detach()) == pytest.approx(sum(expected_terms) / 2, rel=1e-6)
        assert st.clip_fraction == pytest.approx(clipped / 2)
        assert st.kl == 0.0
    # gradient: only the unclipped executed token contributes, d(-ratio A)/d logp = -ratio A / 2 tokens
    loss, _ = clipped_loss(logp, logp_old, torch.tensor([2.0]), mask, 0.2, 0.28)
    (g,) = torch.autograd.grad(loss, logp)
    expect = torch.zeros_like(g)
    expect[0, 0, 1] = -0.6 * 2.0 / 2
    torch.testing.assert_close(g, expect)
    # asymmetric clip: with clip_high = 0.7 the 1.6 ratio is no longer clipped
    loss, st = clipped_loss(logp, logp_old, torch.tensor([2.0]), mask, 0.2, 0.7)
    assert (
        float(loss.detach()) == pytest.approx(-(1.6 * 2 + 0.6 * 2) / 2, rel=1e-6) and st.clip_fraction == 0.0
    )
    # KL penalty (k3): ref = old; per token r - log r - 1 with r = p_ref / p_new
    ref = logp_old
    loss, st = clipped_loss(logp, logp_old, torch.tensor([2.0]), mask, 0.2, 0.28, kl_coef=0.5, logp_ref=ref)
    k3 = [(0.5 / p) - math.log(0.5 / p) - 1 for p in (0.8, 0.3)]
    assert st.kl == pytest.approx(sum(k3) / 2, rel=1e-6)
    assert float(loss.detach()) == pytest.approx(-(1.28 * 2 + 0.6 * 2) / 2 + 0.5 * sum(k3) / 2, rel=1e-6)
    # a token the current policy all but rules out (ref far above it) counts at most KL_TOKEN_CLAMP nats
    far = torch.log(torch.tensor([[[0.8, 1e-12]]]))
    ref = torch.log(torch.tensor([[[0.8, 0.9]]]))
    _, st = clipped_loss(far, far, torch.tensor([1.0]), torch.tensor([[True]]), logp_ref=ref)
    assert st.kl == pytest.approx((0.0 + KL_TOKEN_CLAMP) / 2)
    # at ratio 1 (the first minibatch of an iteration) the loss is -mean(A) and nothing is clipped
    loss, st = clipped_loss(logp_old.clone(), logp_old, torch.tensor([3.0]), mask)
    assert float(loss.detach()) == pytest.approx(-3.0) and st.clip_fraction == 0.0


def test_learning_rate_schedule_is_linear_to_the_floor_then_held():
    assert learning_rate(1e-4, 1, None) == 1e-4 and learning_rate(1e-4, 500, None) == 1e-4
    # decay over 4 iterations to 0.2 lr: 1.0, 0.8, 0.6, 0.4 lr at iterations 1..4, 0.2 lr from 5 on
    got = [learning_rate(1e-4, it, 4, 0.2) for it in range(1, 8)]
    want = [1e-4, 0.8e-4, 0.6e-4, 0.4e-4, 0.2e-4, 0.2e-4, 0.2e-4]
    assert np.allclose(got, want, rtol=0, atol=1e-12), got
    assert learning_rate(1e-4, 3, 2) == 0.0  # min_ratio 0: decayed to zero


def test_seeds_are_deterministic_and_disjoint_from_eval_defaults():
    seeds = {group_seed(0, it, q) for it in range(20) for q in range(24)}
    assert len(seeds) == 20 * 24 and min(seeds) >= GROUP_SEED_BASE  # eval: 100000 + i, collect: 0 + i
    assert group_seed(3, 1, 2) == group_seed(3, 1, 2) != group_seed(4, 1, 2)
    assert len({rollout_seed(0, 0, 0, m) for m in range(8)}) == 8


def test_chunk_batch_takes_executed_chunks_with_their_rollout_advantage():
    from vla.rollout.executor import ChunkRecord
    from vla.rollout.runner import EpisodeResult

    def rec(call, executed):
        return ChunkRecord(
            call=call,
            step=call * 2,
            chunk=np.zeros((3, 31), np.float32),
            executed=executed,
            weights=[1.0] * len(executed),
            observation={"observation.state": np.full(31, call, np.float32)},
            info={"tokens": np.full((3, 31), call, np.int64), "logprobs": np.full((3, 31), -1.0, np.float32)},
        )

    a = EpisodeResult("t", 0, "x", True, 4, None, chunks=[rec(0, [0, 1]), rec(1, [0, 1])])
    b = EpisodeResult("t", 0, "x", False, 2, None, chunks=[rec(0, [0, 1]), rec(1, [])])
    batch = chunk_batch([a, b], [1.0, -1.0])
    assert len(batch) == 3  # b's second chunk was never executed
    assert batch.advantages.tolist() == [1.0, 1.0, -1.0]
    assert batch.mask.tolist() == [[True, True, False]] * 3
    assert batch.tokens[:, 0, 0].tolist() == [0, 1, 0]
    assert batch.rollout_rows.tolist() == [4, 4, 2]  # executed control steps of each chunk's rollout
    assert batch.weights("token").tolist() == [1.0, 1.0, 1.0]
    assert batch.weights("rollout").tolist() == [0.25, 0.25, 0.5]
    with pytest.raises(ConfigError, match="unknown loss_agg"):
        batch.weights("sequence")


def test_rollout_aggregation_weighs_each_rollout_once_whatever_its_length():
    # rollout a (A = +1) runs 1 chunk of 2 steps, rollout b (A = -1) 3 chunks of 2 steps; ratio 1 everywhere
    logp = torch.zeros(4, 2, 1, requires_grad=True)
    adv = torch.tensor([1.0, -1.0, -1.0, -1.0])
    mask = torch.ones(4, 2, dtype=torch.bool)
    # token level: 2 tokens at -1 x (+1) and 6 at -1 x (-1): mean +0.5, the failure outweighs the success
    loss, _ = clipped_loss(logp, logp.detach(), adv, mask)
    assert float(loss) == pytest.approx((-2 + 6) / 8)
    # per rollout: mean(-1) for a and mean(+1) for b, averaged: 0, whatever the lengths
    w = torch.tensor([1 / 2, 1 / 6, 1 / 6, 1 / 6])
    loss, _ = clipped_loss(logp, logp.detach(), adv, mask, weights=w)
    assert float(loss) == pytest.approx(0.0, abs=1e-7)
    (g,) = torch.autograd.grad(loss, logp)
    assert g[0].sum() == pytest.approx(-0.5) and g[1:].sum() == pytest.approx(0.5)  # equal and opposite


# ---------------------------------------------------------------------------------------------- end to end


def make_token_checkpoint(root: Path, image_size: int = 32, head: str = "tokens") -> Path:
    """A real untrained tiny policy (token head by default) with normalization from the G1's joint limits."""
    from vla.sim.config import SimConfig
    from vla.sim.env import G1TableEnv

    env = G1TableEnv(SimConfig(image_size=16, cameras=[]), render=False)
    try:
        lo = np.asarray(env.joint_low, np.float32)
        hi = np.asarray(env.joint_high, np.float32)
        home = np.asarray(env.home_posture() if callable(env.home_posture) else env.home_posture, np.float32)
    finally:
        env.close()
    st = {
        "mean": home.tolist(),
        "std": ((hi - lo) / 4).tolist(),
        "min": lo.tolist(),
        "max": hi.tolist(),
        "q01": lo.tolist(),
        "q99": hi.tolist(),
    }
    return save_tiny_checkpoint(root, image_size, st, seed=0, head=head, token_dim=4)


# A lenient single task so an untrained policy sometimes succeeds: the random full-range arm motions
# knock the box; success = the box 2 mm further left, upright within 89 deg, released, at any instant.
TASK = [
    "task=move_box_right",
    "task.direction=left",
    "task.max_seconds=1.5",
    "task.move_distance=0.002",
    "task.hold_seconds=0",
    "task.max_tilt_deg=89",
]
RUN = [
    *TASK,
    "sim.image_size=32",
    "groups=2",
    "group_size=4",
    "group_budget=8",
    "seed=0",
    "wandb.mode=disabled",
    "progress=false",
]


def _weights(path: Path) -> dict[str, torch.Tensor]:
    from vla.policies.checkpoint import load_policy

    return {k: v.clone() for k, v in load_policy(path).state_dict().items()}


@pytest.mark.slow
def test_grpo_iterations_update_weights_write_loadable_checkpoints_and_resume(tmp_path):
    import shutil

    from vla.policies.checkpoint import load_policy, load_train_state, read_meta

    src = make_token_checkpoint(tmp_path / "tok")
    out = tmp_path / "grpo"
    sched = ["lr=2e-5", "lr_decay_iterations=1", "lr_min_ratio=0.5"]  # 2e-5 at iteration 1, then 1e-5
    proc = ok(vla("grpo", f"checkpoint={src}", f"out={out}", "iterations=2", *sched, *RUN))
    assert "mean_groups_kept" in proc.stdout  # the summary table
    rows = [json.loads(x) for x in (out / "metrics.jsonl").read_text().splitlines()]
    assert [r["iteration"] for r in rows] == [1, 2]
    assert [r["lr"] for r in rows] == pytest.approx([2e-5, 1e-5])
    r = rows[0]
    assert set(r) >= {
        "iteration",
        "success_rate",
        "groups_kept",
        "mean_abs_advantage",
        "clip_fraction",
        "kl",
        "seconds",
        "rollout_seconds",
        "update_seconds",
    }
    assert 0 < r["rollout_seconds"] and 0 < r["update_seconds"]
    assert r["rollout_seconds"] + r["update_seconds"] <= r["seconds"]
    assert r["groups_kept"] >= 1, r  # a group with mixed rewards was found
    assert 0 < r["success_rate"] < 1 and r["rollouts"] == 4 * r["groups_sampled"]
    # n = 4: a kept group with 1 or 3 successes has mean |A| = sqrt(3)/2, with 2 successes exactly 1
    assert math.sqrt(3) / 2 - 1e-4 <= r["mean_abs_advantage"] <= 1.0 + 1e-4
    assert r["updates"] >= 2 and r["chunks"] > 0  # 2 epochs
    assert abs(r["approx_kl_behaviour"]) < 1e-3  # recomputed log-probs match the rollout's

    # the checkpoints: train layout, loadable, token head, weights changed by iteration 1
    ck = out / "checkpoints" / "000001"
    assert (out / "checkpoints" / "last").resolve() == (out / "checkpoints" / "000002").resolve()
    meta = read_meta(ck)
    assert meta["has_token_head"] and meta["step"] == 1 and meta["grpo"]["source"].endswith("000000")
    before, after = _weights(src), _weights(ck)
    assert any(not torch.equal(before[k], after[k]) for k in before), "GRPO did not change the weights"
    assert load_train_state(ck)["iteration"] == 1
    assert load_policy(out).has_token_head

    # vla eval loads it (run dir -> checkpoints/last)
    ev = tmp_path / "eval"
    ok(
        vla(
            "eval",
            f"checkpoint={out}",
            *TASK,
            "sim.image_size=32",
            "episodes=1",
            f"out={ev}",
            "progress=false",
        )
    )
    assert json.loads((ev / "metrics.json").read_text())["overall"]["episodes"] == 1

    # an existing run is refused without resume/overwrite
    line = one_error_line(vla("grpo", f"checkpoint={src}", f"out={out}", "iterations=1", *RUN))
    assert "resume=true" in line

    # interrupted after iteration 1 (checkpoint 2 never written) -> resume gives the same iteration 2
    cut = tmp_path / "cut"
    shutil.copytree(out, cut, symlinks=True)
    shutil.rmtree(cut / "checkpoints" / "000002")
    (cut / "checkpoints" / "last").unlink()
    (cut / "checkpoints" / "last").symlink_to("000001")
    ok(vla("grpo", f"checkpoint={src}", f"out={cut}", "iterations=2", "resume=true", *sched, *RUN))
    a, b = _weights(out / "checkpoints" / "000002"), _weights(cut / "checkpoints" / "000002")
    assert all(torch.equal(a[k], b[k]) for k in a)
    rb = [json.loads(x) for x in (cut / "metrics.jsonl").read_text().splitlines()]
    assert [x["iteration"] for x in rb] == [1, 2]
    timing = {"seconds", "rollout_seconds", "update_seconds"}
    assert [{k: v for k, v in x.items() if k not in timing} for x in rows] == [
        {k: v for k, v in x.items() if k not in timing} for x in rb
    ]


@pytest.mark.slow
def test_grpo_refuses_a_checkpoint_without_token_head(tmp_path):
    src = make_token_checkpoint(tmp_path / "cont", head="continuous")
    out = tmp_path / "grpo"
    line = one_error_line(vla("grpo", f"checkpoint={src}", f"out={out}", "iterations=1", *RUN))
    assert "token head" in line
    assert not out.exists()


def test_grpo_config_errors_are_one_line(tmp_path):
    src = tmp_path / "missing"
    assert "does not exist" in one_error_line(vla("grpo", f"checkpoint={src}", f"out={tmp_path / 'o'}"))
    assert "required" in one_error_line(vla("grpo", f"out={tmp_path / 'o'}"))
    tmp_path.joinpath("x").mkdir()
    line = one_error_line(
        vla("grpo", f"checkpoint={tmp_path / 'x'}", "group_size=1", f"out={tmp_path / 'o'}")
    )
    assert "group_size" in line
    line = one_error_line(
        vla("grpo", f"checkpoint={tmp_path / 'x'}", "loss_agg=sequence", f"out={tmp_path / 'o'}")
    )
    assert "unknown loss_agg 'sequence'" in line and "rollout" in line
    line = one_error_line(
        vla("grpo", f"checkpoint={tmp_path / 'x'}", "lr_decay_iterations=0", f"out={tmp_path / 'o'}")
    )
    assert "lr_decay_iterations must be >= 1" in line
    line = one_error_line(
        vla("grpo", f"checkpoint={tmp_path / 'x'}", "lr_min_ratio=2", f"out={tmp_path / 'o'}")
    )
    assert "lr_min_ratio must be in [0, 1]" in line
