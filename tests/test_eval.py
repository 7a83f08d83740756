"""``vla eval``: Wilson intervals, aggregation, shard merging, videos, reports, the lerobot adapter, and the
whole stage end to end through the CLI (real MuJoCo, real expert, real torch/lerobot checkpoints).

Small images (32 px) and short tasks (``task.max_seconds=1`` for untrained checkpoints) keep it quick.
"""

from __future__ import annotations

import json
import math
import subprocess
from pathlib import Path

import numpy as np
import pytest
from cli_helpers import ok, one_error_line, vla
from policy_helpers import save_tiny_checkpoint
from script_loader import load_script

from vla.errors import DataError
from vla.eval.harness import merge_runs, video_indices, write_run_files
from vla.eval.metrics import EpisodeRecord, aggregate, merge_records, read_episodes, wilson_interval
from vla.eval.policies import LoadedPolicy, TimedPolicy, check_fits
from vla.eval.report import markdown, summary_table, write_report
from vla.eval.video import compose_frames, read_video, write_episode_video

Z2 = 1.959963984540054**2


def vla_eval(*args: str, timeout: float = 600) -> subprocess.CompletedProcess:
    return vla("eval", *args, "progress=false", timeout=timeout)


# ---------------------------------------------------------------------------------------------- Wilson


def test_wilson_matches_hand_computed_values():
    lo, hi = wilson_interval(8, 10)
    # p = 0.8, z^2/n = 0.38415: centre (0.8 + 0.19207) / 1.38415 = 0.71678, half 0.22662
    assert lo == pytest.approx(0.4902, abs=5e-4) and hi == pytest.approx(0.9433, abs=5e-4)
    lo, hi = wilson_interval(50, 100)
    assert lo == pytest.approx(0.4038, abs=5e-4) and hi == pytest.approx(0.5962, abs=5e-4)


@pytest.mark.parametrize("n", [1, 10, 100])
def test_wilson_edges_are_exact(n):
    lo, hi = wilson_interval(0, n)
    assert lo == 0.0 and hi == pytest.approx(Z2 / (n + Z2))  # closed form at p = 0
    lo, hi = wilson_interval(n, n)
    assert hi == 1.0 and lo == pytest.approx(n / (n + Z2))
    assert wilson_interval(0, 0) == (0.0, 1.0)


def test_wilson_rejects_impossible_counts():
    for k, n in ((3, 2), (-1, 5), (1, -1)):
        with pytest.raises(ValueError):
            wilson_interval(k, n)


# ---------------------------------------------------------------------------------------------- aggregation


def _records(n: int, tasks=("pick_red_cup", "move_cup_left"), seed0: int = 100, rng_seed: int = 0):
    rng = np.random.default_rng(rng_seed)
    out = []
    for i in range(n):
        success = bool(rng.random() < 0.6)
        out.append(
            EpisodeRecord(
                index=i,
                task=tasks[i % len(tasks)],
                seed=seed0 + i,
                instruction="do it",
                success=success,
                steps=int(rng.integers(50, 400)),
                failure_mode=None if success else str(rng.choice(["no_grasp", "wrong_object", "dropped"])),
                policy_calls=int(rng.integers(5, 40)),
                inference_ms=list(rng.uniform(1, 20, size=int(rng.integers(1, 6)))),
                seconds=float(rng.uniform(1, 3)),
            )
        )
    return out


def test_aggregate_counts_rates_cis_modes_and_latency():
    recs = _records(20)
    m = aggregate(
        recs, ["pick_red_cup", "pick_blue_box", "move_cup_left"], ["no_grasp", "timeout"], params=123
    )
    assert list(m["tasks"]) == ["pick_red_cup", "move_cup_left"]  # no episodes of pick_blue_box: left out
    for name, t in m["tasks"].items():
        rs = [r for r in recs if r.task == name]
        k = sum(r.success for r in rs)
        assert (t["episodes"], t["successes"]) == (len(rs), k)
        assert t["success_rate"] == pytest.approx(k / len(rs))
        assert t["ci95"] == pytest.approx(list(wilson_interval(k, len(rs))))
        assert t["mean_steps"] == pytest.approx(np.mean([r.steps for r in rs]))
        assert t["failure_modes"]["timeout"] == 0  # listed modes are always present
        for mode in ("no_grasp", "wrong_object", "dropped"):
            assert t["failure_modes"].get(mode, 0) == sum(1 for r in rs if r.failure_mode == mode)
        assert sum(t["failure_modes"].values()) == len(rs) - k
    o = m["overall"]
    k = sum(r.success for r in recs)
    assert (o["episodes"], o["successes"], o["success_rate"]) == (20, k, k / 20)
    assert o["wrong_object_rate"] == pytest.approx(sum(r.failure_mode == "wrong_object" for r in recs) / 20)
    calls = [ms for r in recs for ms in r.inference_ms]
    p = m["policy"]
    assert p["params"] == 123
    assert p["inference_ms_p50"] == pytest.approx(np.percentile(calls, 50))
    assert p["inference_ms_p95"] == pytest.approx(np.percentile(calls, 95))
    assert p["calls_per_episode"] == pytest.approx(np.mean([r.policy_calls for r in recs]))


def test_episode_record_json_roundtrip(tmp_path):
    recs = _records(5)
    recs[0].events = {"box": ["moved"]}
    recs[0].stats = {"max_height": 0.01}
    recs[0].digest = "abc"
    path = tmp_path / "episodes.jsonl"
    path.write_text("".join(r.to_json() + "\n" for r in recs))
    back = read_episodes(path)
    assert [b.index for b in back] == [r.index for r in recs]
    assert back[0].events == {"box": ["moved"]} and back[0].digest == "abc"
    assert back[3].inference_ms == pytest.approx(recs[3].inference_ms, abs=1e-4)
    path.write_text('{"index": 0}\n')
    with pytest.raises(DataError, match="malformed"):
        read_episodes(path)


def _shard_dir(root: Path, name: str, recs, config: dict) -> Path:
    d = root / name
    d.mkdir()
    m = aggregate(recs, ["pick_red_cup", "move_cup_left"], ["no_grasp"], params=7)
    m["config"] = config
    write_run_files(d, m, recs)
    return d


def test_merge_of_shards_equals_unsharded_aggregate(tmp_path):
    recs = _records(9)
    base = {"checkpoint": "ck", "episodes": 9, "seed": 100, "task": {"name": "all"}, "workers": 1}
    s0 = _shard_dir(tmp_path, "s0", [r for r in recs if r.index % 2 == 0], {**base, "shard": 0, "shards": 2})
    s1 = _shard_dir(
        tmp_path, "s1", [r for r in recs if r.index % 2 == 1], {**base, "shard": 1, "shards": 2, "workers": 2}
    )
    merged = merge_runs([str(s0), str(s1)], str(tmp_path / "m"))
    whole = aggregate(recs, ["pick_red_cup", "move_cup_left"], ["no_grasp"], params=7)
    assert merged["overall"] == whole["overall"] and merged["tasks"] == whole["tasks"]
    for key in ("inference_ms_p50", "inference_ms_p95", "calls_per_episode"):
        assert merged["policy"][key] == pytest.approx(whole["policy"][key], abs=1e-3)
    on_disk = json.loads((tmp_path / "m" / "metrics.json").read_text())
    assert on_disk["overall"] == whole["overall"] and on_disk["shards"] == [str(s0), str(s1)]
    assert [r.index for r in read_episodes(tmp_path / "m" / "episodes.jsonl")] == list(range(9))
    assert (tmp_path / "m" / "report.md").is_file()
    with pytest.raises(DataError, match="already exists"):
        merge_runs([str(s0), str(s1)], str(tmp_path / "m"))
    (tmp_path / "m" / "stale.txt").write_text("old")
    merge_runs([str(s0), str(s1)], str(tmp_path / "m"), overwrite=True)  # replaced as a whole
    assert not (tmp_path / "m" / "stale.txt").exists() and (tmp_path / "m" / "metrics.json").is_file()
    globbed = merge_runs([str(tmp_path / "s*")], str(tmp_path / "m_glob"))  # shard dirs by pattern
    assert globbed["overall"] == whole["overall"] and globbed["shards"] == [str(s0), str(s1)]


def test_merge_refuses_overlap_foreign_shards_and_gaps(tmp_path):
    recs = _records(6)
    base = {"checkpoint": "ck", "episodes": 6, "seed": 100}
    a = _shard_dir(tmp_path, "a", recs[:4], {**base, "shard": 0, "shards": 2})
    b = _shard_dir(tmp_path, "b", recs[3:], {**base, "shard": 1, "shards": 2})
    with pytest.raises(DataError, match="episode 3 is in both"):
        merge_runs([str(a), str(b)], str(tmp_path / "m1"))
    c = _shard_dir(tmp_path, "c", recs[4:], {**base, "checkpoint": "other", "shard": 1, "shards": 2})
    with pytest.raises(DataError, match=r"not shards of one run.*checkpoint"):
        merge_runs([str(a), str(c)], str(tmp_path / "m2"))
    with pytest.raises(DataError, match="cover 4 of 6 episodes"):
        merge_runs([str(a)], str(tmp_path / "m3"))
    with pytest.raises(DataError, match="not an eval output directory"):
        merge_runs([str(tmp_path / "nothing")], str(tmp_path / "m4"))
    with pytest.raises(DataError, match="at least one"):
        merge_records([])
    assert not any((tmp_path / f"m{i}").exists() for i in range(1, 5))


def test_video_indices_are_the_first_k_of_each_task():
    tasks = ["a", "b", "c", "a", "b", "c", "a"]
    assert video_indices(tasks, 1) == [0, 1, 2]
    assert video_indices(tasks, 2) == [0, 1, 2, 3, 4, 5]
    assert video_indices(tasks, 0) == []


# ---------------------------------------------------------------------------------------------- video, report


def _smooth_frames(t: int, h: int = 32, w: int = 32, phase: float = 0.0) -> np.ndarray:
    y, x = np.mgrid[0:h, 0:w]
    frames = []
    for i in range(t):
        r = 127 + 100 * np.sin(x / 6 + i / 5 + phase)
        g = 127 + 100 * np.cos(y / 7 + phase)
        b = np.full_like(r, 60 + 4 * i)
        frames.append(np.stack([r, g, b], -1))
    return np.clip(frames, 0, 255).astype(np.uint8)


def test_video_side_by_side_with_banner_roundtrips(tmp_path):
    head, wrist = _smooth_frames(12), _smooth_frames(12, phase=2.0)
    path = write_episode_video(
        tmp_path / "v" / "ep.mp4", head, wrist, "pick up the red cup", False, "no_grasp"
    )
    video = read_video(path)
    composed = compose_frames(head, wrist, "pick up the red cup", "fail: no_grasp", False)
    assert video.shape == composed.shape and video.shape[0] == 12
    assert video.shape[1] % 2 == 0 and video.shape[2] % 2 == 0
    s = 6  # 32 px upscaled to at least 192 px
    banner = composed.shape[1] - s * 32
    assert composed.shape[2] == 2 * s * 32
    # the body is head | wrist upscaled (lossy codec: compare loosely)
    body = video[:, banner:].astype(np.float32)
    ref = np.concatenate([head.repeat(s, 1).repeat(s, 2), wrist.repeat(s, 1).repeat(s, 2)], axis=2).astype(
        np.float32
    )
    assert np.abs(body - ref).mean() < 8.0
    # the banner carries text: red outcome pixels on failure, green on success
    red = composed[:, :banner, :, 0].astype(int) - composed[:, :banner, :, 1]
    assert (red > 100).any()
    green = compose_frames(head, None, "x", "success", True)
    assert green.shape[2] == s * 32  # one camera
    g = green[:, : green.shape[1] - s * 32]
    assert ((g[..., 1].astype(int) - g[..., 0]) > 100).any()
    assert sorted(p.name for p in path.parent.iterdir()) == ["ep.mp4"]  # no temporaries left


def test_video_rejects_bad_frames(tmp_path):
    with pytest.raises(DataError):
        compose_frames(np.zeros((3, 8, 8), np.uint8), None, "x", "y", True)
    with pytest.raises(DataError):
        compose_frames(np.zeros((3, 8, 8, 3), np.uint8), np.zeros((2, 8, 8, 3), np.uint8), "x", "y", True)


def test_report_markdown_chart_and_terminal_table(tmp_path):
    from rich.console import Console

    recs = _records(10)
    m = aggregate(recs, ["pick_red_cup", "move_cup_left"], ["no_grasp"], params=99)
    m["config"] = {
        "checkpoint": "runs/act",
        "seed": 100,
        "episodes": 10,
        "task": {"name": "all"},
        "condition": {"name": "randomized"},
        "executor": {"name": "ensemble", "m": 0.1},
    }
    path = write_report(tmp_path, m, ["videos/a.mp4"])
    text = path.read_text()
    assert text == markdown(m, "success_rate.png", ["videos/a.mp4"])
    t = m["tasks"]["pick_red_cup"]
    assert f"| pick_red_cup | {100 * t['success_rate']:.1f}% |" in text
    assert f"{t['successes']}/{t['episodes']}" in text and "randomized" in text and "ensemble" in text
    assert "![success rate per task](success_rate.png)" in text and "videos/a.mp4" in text
    import imageio.v3 as iio

    png = iio.imread(tmp_path / "success_rate.png")
    assert png.ndim == 3 and png.shape[0] > 100 and png.shape[1] > 100
    console = Console(record=True, width=140)
    console.print(summary_table(m))
    out = console.export_text()
    assert "pick_red_cup" in out and "move_cup_left" in out and "overall" in out


# ---------------------------------------------------------------------------------------------- policies


class _SeededPolicy:
    chunk_size = 3

    def __init__(self):
        self.seeds = []

    def reset(self, seed):
        self.seeds.append(seed)

    def predict_chunk(self, obs):
        return np.zeros((3, 31), np.float32)


def test_timed_policy_forwards_seed_and_times_calls():
    from vla.rollout.runner import reset_policy

    inner = _SeededPolicy()
    p = TimedPolicy(inner)
    reset_policy(p, 42)  # what the runner does
    assert inner.seeds == [42] and p.chunk_size == 3
    for _ in range(4):
        p.predict_chunk({})
    assert len(p.call_ms) == 4 and all(ms >= 0 for ms in p.call_ms)
    assert p.chunk_info()["inference_ms"] == p.call_ms[-1]
    reset_policy(p, 43)
    assert p.call_ms == [] and inner.seeds == [42, 43]


def test_check_fits_names_both_sides():
    from vla.policies.base import PolicyFeatures

    loaded = LoadedPolicy(
        None,
        kind="vla",
        features=PolicyFeatures(("head", "wrist"), (64, 64)),
        robot="g1_fixed",
        fps=30.0,
        source="ck",
    )
    check_fits(loaded, ["head", "wrist"], 64, "g1_fixed", 30.0)
    with pytest.raises(DataError) as e:
        check_fits(loaded, ["head"], 32, "g1_standing", 25.0)
    msg = str(e.value)
    assert "\n" not in msg
    for needle in (
        "missing ['wrist']",
        "[64, 64] (checkpoint) vs sim.image_size=32",
        "robot g1_fixed",
        "robot=g1_standing",
        "30 Hz",
        "25 Hz",
    ):
        assert needle in msg


# ---------------------------------------------------------------------------------------------- checkpoints


def make_tiny_checkpoint(root: Path, image_size: int) -> Path:
    """A real (untrained) tiny policy saved with the policy engineer's ``save_checkpoint``."""
    return save_tiny_checkpoint(root, image_size)


ACTION_MEAN, ACTION_STD = 0.3, 2.0


def make_lerobot_checkpoint(root: Path, image_size: int) -> Path:
    """A real (untrained) lerobot ACTPolicy + its processors, saved the way lerobot-train saves them."""
    import torch
    from lerobot.configs.types import FeatureType, PolicyFeature
    from lerobot.policies.act.configuration_act import ACTConfig
    from lerobot.policies.act.modeling_act import ACTPolicy
    from lerobot.policies.factory import make_pre_post_processors

    torch.manual_seed(0)
    img = PolicyFeature(FeatureType.VISUAL, (3, image_size, image_size))
    cfg = ACTConfig(
        input_features={
            "observation.images.head": img,
            "observation.images.wrist": img,
            "observation.state": PolicyFeature(FeatureType.STATE, (31,)),
        },
        output_features={"action": PolicyFeature(FeatureType.ACTION, (31,))},
        device="cpu",
        chunk_size=10,
        n_action_steps=10,
        dim_model=32,
        n_heads=2,
        dim_feedforward=64,
        n_encoder_layers=1,
        n_decoder_layers=1,
        pretrained_backbone_weights=None,
        push_to_hub=False,
    )
    policy = ACTPolicy(cfg)
    ones = torch.ones(31)
    stats = {
        "observation.state": {"mean": 0 * ones, "std": ones, "min": -ones, "max": ones},
        "action": {"mean": ACTION_MEAN * ones, "std": ACTION_STD * ones, "min": -ones, "max": ones},
    }
    for key in ("observation.images.head", "observation.images.wrist"):
        stats[key] = {"mean": torch.full((3, 1, 1), 0.5), "std": torch.full((3, 1, 1), 0.25)}
    pre, post = make_pre_post_processors(cfg, dataset_stats=stats)
    out = root / "checkpoints" / "last" / "pretrained_model"
    for thing in (policy, pre, post):
        thing.save_pretrained(out)
    return root


@pytest.fixture(scope="module")
def lerobot_ckpt(tmp_path_factory) -> Path:
    return make_lerobot_checkpoint(tmp_path_factory.mktemp("lerobot") / "train_out", 32)


def test_lerobot_adapter_matches_lerobot_select_action(lerobot_ckpt):
    import torch

    from vla.eval.lerobot_policy import LeRobotPolicy

    p = LeRobotPolicy(
        lerobot_ckpt
    )  # a lerobot-train output dir resolves to checkpoints/last/pretrained_model
    assert (
        p.chunk_size == 10 and p.features.cameras == ("head", "wrist") and p.features.image_size == (32, 32)
    )
    rng = np.random.default_rng(0)
    obs = {
        "observation.images.head": rng.integers(0, 255, (32, 32, 3), dtype=np.uint8),
        "observation.images.wrist": rng.integers(0, 255, (32, 32, 3), dtype=np.uint8),
        "observation.state": rng.normal(size=31).astype(np.float32),
        "task": "pick up the red cup",
    }
    p.reset()
    chunk = p.predict_chunk(obs)
    assert chunk.shape == (10, 31) and chunk.dtype == np.float32
    with torch.inference_mode():  # the saved postprocessor un-normalizes with the saved action stats
        raw = p.policy.predict_action_chunk(p._batch(obs))[0].numpy()
    np.testing.assert_allclose(chunk, raw * ACTION_STD + ACTION_MEAN, rtol=1e-5, atol=1e-5)
    p.reset()
    steps = np.stack([p.lerobot_select_action(obs) for _ in range(10)])  # lerobot's own queue
    np.testing.assert_allclose(steps, chunk, rtol=1e-5, atol=1e-5)


# ---------------------------------------------------------------------------------------------- end to end


@pytest.mark.slow
def test_eval_expert_end_to_end_with_video(tmp_path):
    out = tmp_path / "expert"
    args = [
        "checkpoint=expert",
        "task=pick_red_cup",
        "episodes=2",
        "seed=7",
        "sim.image_size=32",
        "video=true",
    ]
    proc = ok(vla_eval(*args, f"out={out}"))
    assert "pick_red_cup" in proc.stdout and "overall" in proc.stdout  # the rich summary table
    m = json.loads((out / "metrics.json").read_text())
    assert set(m) >= {"overall", "tasks", "policy", "config"}
    assert set(m["overall"]) >= {"episodes", "successes", "success_rate"}
    t = m["tasks"]["pick_red_cup"]
    assert set(t) >= {"episodes", "successes", "success_rate", "ci95", "mean_steps", "failure_modes"}
    assert set(m["policy"]) >= {"params", "inference_ms_p50", "inference_ms_p95", "calls_per_episode"}
    assert m["config"]["checkpoint"] == "expert" and m["config"]["seed"] == 7
    lines = [json.loads(ln) for ln in (out / "episodes.jsonl").read_text().splitlines()]
    assert [(d["index"], d["seed"], d["task"]) for d in lines] == [
        (0, 7, "pick_red_cup"),
        (1, 8, "pick_red_cup"),
    ]
    for d in lines:
        assert set(d) >= {"task", "seed", "instruction", "success", "steps", "failure_mode"}
        assert d["instruction"] == "pick up the red cup"
        assert (d["failure_mode"] is None) == d["success"]
        assert d["policy_calls"] == d["steps"] == len(d["inference_ms"])  # the expert plans every step
    k = sum(d["success"] for d in lines)
    assert (t["episodes"], t["successes"], m["overall"]["successes"]) == (2, k, k)
    assert t["ci95"] == pytest.approx(list(wilson_interval(k, 2)))
    assert k >= 1, "the expert should lift the cup"
    assert t["mean_steps"] == pytest.approx(np.mean([d["steps"] for d in lines]))
    # K = 1 video per task: episode 0 only, one frame per control step
    assert lines[0]["video"] and lines[1]["video"] is None
    video = read_video(out / lines[0]["video"])
    assert video.shape[0] == lines[0]["steps"] and video.shape[2] == 2 * 6 * 32
    report = (out / "report.md").read_text()
    assert "| pick_red_cup |" in report and lines[0]["video"] in report
    assert (out / "success_rate.png").stat().st_size > 1000
    assert not [p.name for p in tmp_path.iterdir() if p.name != "expert"]  # no temporaries left
    # an existing out is refused and left untouched
    before = (out / "metrics.json").read_bytes()
    line = one_error_line(vla_eval(*args, f"out={out}"))
    assert "already exists" in line and "overwrite=true" in line
    assert (out / "metrics.json").read_bytes() == before


@pytest.mark.slow
def test_eval_refuses_a_checkpoint_that_does_not_fit(tmp_path):
    ck = make_tiny_checkpoint(tmp_path / "ck64", 64)
    line = one_error_line(vla_eval(f"checkpoint={ck}", "sim.image_size=32", f"out={tmp_path / 'o'}"))
    assert "does not fit the environment" in line and "[64, 64] (checkpoint) vs sim.image_size=32" in line
    assert not (tmp_path / "o").exists()


def test_lerobot_checkpoint_that_does_not_fit_is_refused(lerobot_ckpt):
    from vla.eval.policies import PolicyLoader

    loaded = PolicyLoader(checkpoint=str(lerobot_ckpt), policy_format="lerobot").load()
    check_fits(loaded, ["head", "wrist"], 32, "g1_fixed", 30.0)
    with pytest.raises(DataError) as e:
        check_fits(loaded, ["head"], 64, "g1_fixed", 30.0)
    assert "[32, 32] (checkpoint) vs sim.image_size=64" in str(e.value) and "missing ['wrist']" in str(
        e.value
    )


def test_eval_config_validation(tmp_path):
    from vla.errors import ConfigError
    from vla.stages.eval import EvalConfig

    with pytest.raises(DataError, match="does not exist"):
        EvalConfig(checkpoint=str(tmp_path / "none"))
    with pytest.raises(ConfigError, match="expert has no network"):
        EvalConfig(quantize="int8")
    with pytest.raises(ConfigError, match="shard"):
        EvalConfig(shard=2, shards=2)
    with pytest.raises(ConfigError, match="policy_format"):
        EvalConfig(policy_format="onnx")
    with pytest.raises(ConfigError, match="instruction"):
        EvalConfig(instruction="  ")
    assert EvalConfig(merge=["a", "b"], episodes=0).merge == ["a", "b"]  # a merge ignores the run options


@pytest.mark.slow
def test_eval_checkpoint_override_int8_shards_merge_and_determinism(tmp_path):
    ck = make_tiny_checkpoint(tmp_path / "ck", 32)
    args = [
        f"checkpoint={ck}",
        "task=pick_blue_box",
        "task.max_seconds=1",
        "episodes=3",
        "seed=3",
        "sim.image_size=32",
        "quantize=int8",
        "executor.replan_interval=2",
        "instruction=grab the blue cube",
    ]
    ok(vla_eval(*args, f"out={tmp_path / 'whole'}", "workers=2"))
    whole = json.loads((tmp_path / "whole" / "metrics.json").read_text())
    lines = read_episodes(tmp_path / "whole" / "episodes.jsonl")
    assert [r.instruction for r in lines] == ["grab the blue cube"] * 3  # the override reached every episode
    assert [r.seed for r in lines] == [3, 4, 5] and all(r.steps == 30 for r in lines)
    assert all(r.policy_calls == 15 == len(r.inference_ms) for r in lines)  # 30 steps, re-plan every 2
    assert whole["config"]["quantize"] == "int8" and whole["policy"]["params"] > 0
    assert whole["policy"]["inference_ms_p50"] > 0 and whole["policy"]["calls_per_episode"] == 15
    # two shards under a Hydra multirun, merged: exactly the unsharded run's episodes, bit for bit
    ok(vla_eval("-m", "shard=0,1", "shards=2", *args, f"out={tmp_path}/s" + "${shard}"))
    from vla.stages.eval import EvalConfig, run

    run(EvalConfig(merge=[str(tmp_path / "s0"), str(tmp_path / "s1")], out=str(tmp_path / "merged")))
    merged = json.loads((tmp_path / "merged" / "metrics.json").read_text())
    assert merged["overall"] == whole["overall"] and merged["tasks"] == whole["tasks"]
    mlines = read_episodes(tmp_path / "merged" / "episodes.jsonl")
    key = [
        (r.index, r.seed, r.success, r.steps, r.failure_mode, r.digest, json.dumps(r.stats)) for r in lines
    ]
    assert [
        (r.index, r.seed, r.success, r.steps, r.failure_mode, r.digest, json.dumps(r.stats)) for r in mlines
    ] == key
    assert len({r.digest for r in lines}) == 3  # different scenes, different actions
    assert math.isfinite(merged["policy"]["inference_ms_p95"])


@pytest.mark.slow
def test_eval_lerobot_checkpoint_through_the_harness(tmp_path):
    lr = make_lerobot_checkpoint(tmp_path / "lr", 32)
    out = tmp_path / "out"
    ok(
        vla_eval(
            f"checkpoint={lr}",
            "policy_format=lerobot",
            "task=move_cup_left",
            "task.max_seconds=1",
            "episodes=1",
            "sim.image_size=32",
            f"out={out}",
        )
    )
    m = json.loads((out / "metrics.json").read_text())
    (rec,) = read_episodes(out / "episodes.jsonl")
    assert (
        rec.task == "move_cup_left" and rec.steps == 30 and rec.policy_calls == 3
    )  # chunks of 10, open loop
    assert m["policy"]["kind"] == "lerobot" and m["policy"]["params"] > 1_000_000
    assert m["policy"]["source"].endswith("pretrained_model")


def test_heldout_instructions_cover_every_task_and_never_appear_in_training():
    from vla.sim.tasks import expand_tasks, load_task
    from vla.stages.eval import EvalConfig, episode_instruction

    cfg = EvalConfig(task=load_task("all"), instructions="heldout")
    sets = cfg.instruction_sets()
    tasks = expand_tasks(cfg.task)
    for t in tasks:
        seen = {t.instruction.lower(), *(p.lower() for p in t.paraphrases)}
        assert sets[t.name] and not seen & {s.lower() for s in sets[t.name]}
    # episode i of task t takes entry (i // n_tasks) mod len
    n = len(tasks)
    got = [episode_instruction(cfg, i, tasks[i % n].name, sets, n) for i in range(2 * n)]
    assert got[:n] == [sets[t.name][0] for t in tasks] and got[n:] == [sets[t.name][1] for t in tasks]
    plain = EvalConfig(task=load_task("all"))
    assert episode_instruction(plain, 3, "pick_red_cup", {}, n) is None
    assert episode_instruction(EvalConfig(instruction="do x"), 3, "pick_red_cup", {}, n) == "do x"


def test_probe_drift_compares_closed_loop_states_with_the_experts(tmp_path):
    """scripts/probe_drift.py: the expert and the checkpoint play the same episodes from the same reset
    state (deviation 0 at step 0), steps past every episode's end have no deviation, the output is kept."""
    probe = load_script("probe_drift")
    ckpt = make_tiny_checkpoint(tmp_path / "tiny", 32)
    out = tmp_path / "drift.json"
    argv = ["--checkpoint", str(ckpt), "--episodes", "2", "--task", "pick_red_cup", "--max-steps", "30"]
    argv += ["--steps", "0,20,40", "--image-size", "32", "--m", "0.1"]
    assert probe.main([*argv, "--out", str(out)]) == 0
    (row,) = json.loads(out.read_text())
    assert row["checkpoint"] == str(ckpt) and row["successes"] == 0
    dev = row["deviation_rad"]
    assert dev["0"] == 0.0 and dev["20"] > 0.0 and dev["40"] is None  # capped at 30 steps
    assert len(row["final_waist_roll_pitch_rad"]) == 2 and 0.0 <= row["share_waist_at_limit"] <= 1.0
    assert probe.main([*argv, "--out", str(out)]) == 2  # an existing output is kept


def test_compare_evals_pairs_runs_by_seed_and_splits_the_band(tmp_path, capsys):
    """``scripts/compare_evals.py``: won/lost/McNemar on the shared (task, seed) episodes, the inner square
    and the band from the scenes drawn again, bit-identical episodes counted; other conditions, runs with
    no shared episode and missing runs exit 2 with one line."""
    from vla.eval.compare import mcnemar, scene, target_offset
    from vla.sim.config import to_dict
    from vla.sim.randomization import load_condition

    rand = load_condition("randomized")
    a = _records(60, rng_seed=1)
    b = _records(60, rng_seed=2)[:50]  # the other run holds the first 50 episodes only
    for r in (*a, *b):
        r.stats = {"target": "cup"}  # both tasks move the cup
        r.digest = f"{r.seed}-{r.success}"  # equal digests where both runs did the same
    run_a = _shard_dir(tmp_path, "a", a, {"condition": to_dict(rand)})
    run_b = _shard_dir(tmp_path, "b", b, {"condition": to_dict(rand)})
    script = load_script("compare_evals")
    assert script.main([str(run_a), str(run_b)]) == 0
    out = capsys.readouterr().out
    pairs = list(zip(a[:50], b, strict=True))
    won = sum(x.success and not y.success for x, y in pairs)
    lost = sum(y.success and not x.success for x, y in pairs)
    chi2, p = mcnemar(won, lost)
    assert won + lost > 0
    far = {x.seed for x, _ in pairs if target_offset(scene(x, rand), "cup") >= 0.10}
    assert 0 < len(far) < 50  # randomized's +-15 cm draws both sides of 10 cm
    band_won = sum(x.success and not y.success for x, y in pairs if x.seed in far)
    same = sum(x.success == y.success for x, y in pairs)

    def row(label):
        return next(line for line in out.splitlines() if line.rstrip(" │").endswith(label)).split("│")[1:-1]

    a_ok, b_ok = sum(x.success for x, _ in pairs), sum(y.success for _, y in pairs)
    assert [c.strip() for c in row("all")] == [
        "50", str(a_ok), str(b_ok), str(won), str(lost), f"{chi2:.1f}", f"{p:.3g}", str(same), "all",
    ]  # fmt: skip
    assert row("band (>= 0.1 m)")[0].strip() == str(len(far)) and row("band (>= 0.1 m)")[3].strip() == str(
        band_won
    )
    assert row("inner (< 0.1 m)")[0].strip() == str(50 - len(far))
    assert row("pick_red_cup")[0].strip() == "25"
    assert mcnemar(0, 0) == (0.0, 1.0) and mcnemar(10, 0)[1] == pytest.approx(2 / 2**10)
    # nominal's +-10 cm never reaches the band: no split
    nominal = _shard_dir(tmp_path, "n", a, {"condition": to_dict(load_condition("nominal"))})
    nominal_b = _shard_dir(tmp_path, "nb", b, {"condition": to_dict(load_condition("nominal"))})
    assert script.main([str(nominal), str(nominal_b)]) == 0
    assert "band" not in capsys.readouterr().out
    elsewhere = _shard_dir(tmp_path, "c", _records(5, seed0=900), {"condition": to_dict(rand)})
    for argv, message in (
        ([str(run_a), str(nominal)], "ran under condition nominal but"),
        ([str(run_a), str(elsewhere)], "share no episode (task, seed)"),
        ([str(run_a), str(tmp_path / "missing")], "not an eval output directory"),
        ([str(run_a)], "usage: scripts/compare_evals.py"),
    ):
        with pytest.raises(SystemExit) as info:
            script.main(argv)
        err = capsys.readouterr().err.strip()
        assert info.value.code == 2 and message in err and len(err.splitlines()) == 1, err
