"""How far dynamic int8 moves a trained policy's greedy output, by which of its Linears stay float32.

    .venv/bin/python scripts/bench_int8_agreement.py --checkpoint data/experiments/int8_token/token \
        --task pick_red_cup --episodes 4 --seed 300000 --out bench/int8_agreement.json

The observations are those the float32 policy re-planned from in ``--episodes`` closed-loop episodes
(seeds ``seed + i``, receding chunks; keep them away from the eval seeds). On every observation each
variant's greedy output is compared with float32's: for token heads the fraction of (step, joint) argmax
tokens that equal float32's, and for continuous heads the mean and max |difference| in radians. The
variants: the policy's own int8 (``int8_float_modules`` kept float32, what ``quantize=int8`` runs), every
Linear in int8, and every Linear but one group in int8, for each group (the Linears under one parent
module: an attention block, a feed-forward block, a projection). Each variant's batch-1 latency on one
thread (the traced graph ``vla eval`` runs, p50; the variants take turns on the same observations) comes
with it. This is how the token policy's float32 set was chosen: the groups whose float32 copy moves the
fewest tokens.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import torch
from _benchenv import machine, setup, usage_error  # noqa: E402

setup()

from bench_policies import timed_in_turns  # noqa: E402
from torch import nn  # noqa: E402

from vla.data.atomic import atomic_write_json  # noqa: E402
from vla.errors import VLAError  # noqa: E402
from vla.policies import LearnedPolicy, quantize_dynamic_int8  # noqa: E402
from vla.policies.checkpoint import load_policy  # noqa: E402
from vla.sim.tasks import load_task  # noqa: E402


def observations(model, task, episodes: int, seed: int) -> list[dict]:
    """The observations float32 ``model`` re-planned from in ``episodes`` closed-loop episodes."""
    from vla.rollout.executor import ExecutorConfig, make_executor
    from vla.rollout.runner import run_episode
    from vla.sim.config import SimConfig
    from vla.sim.env import G1TableEnv

    size = int(model.features.image_size[0])
    env = G1TableEnv(SimConfig(image_size=size, cameras=list(model.config.cameras)), task=task)
    policy = LearnedPolicy(model, num_threads=1, jit=True)
    executor = make_executor(ExecutorConfig(), keep_observations=True)
    obs = []
    try:
        for i in range(episodes):
            run_episode(env, policy, executor, seed + i)
            obs += [r.observation for r in executor.records]
    finally:
        env.close()
    return obs


def outputs(model, obs: list[dict]) -> torch.Tensor:
    """Greedy outputs on every observation: argmax tokens (N, k, A) or chunks (N, k, A) radians."""
    pol = LearnedPolicy(model, num_threads=1)
    with torch.inference_mode():
        if model.has_token_head:
            return torch.stack([model.token_logits(pol.to_batch(o)).argmax(-1)[0].clone() for o in obs])
        return torch.stack([torch.from_numpy(pol.predict_chunk(o)) for o in obs])


def groups(model) -> dict[str, list[str]]:
    """Linear names by parent module (a top-level Linear is a group of its own)."""
    out: dict[str, list[str]] = {}
    for name, mod in model.named_modules():
        if isinstance(mod, nn.Linear):
            out.setdefault(name.rsplit(".", 1)[0] if "." in name else name, []).append(name)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--checkpoint", required=True, help="a vla checkpoint (run dir or step dir)")
    ap.add_argument("--task", default="pick_red_cup")
    ap.add_argument("--episodes", type=int, default=4)
    ap.add_argument("--seed", type=int, default=300000, help="episode i uses seed + i (not eval's 100000+i)")
    ap.add_argument("--out", type=Path, default=None, help="write the results as JSON here")
    args = ap.parse_args()
    if args.episodes < 1:
        usage_error(f"--episodes {args.episodes}: need at least one episode")
    torch.set_num_threads(1)
    try:
        model = load_policy(args.checkpoint).eval()
        task = load_task(args.task)
    except VLAError as ex:
        usage_error(" ".join(str(ex).split()))
    obs = observations(model, task, args.episodes, args.seed)
    ref = outputs(model, obs)
    own = tuple(model.int8_float_modules)
    variants = {f"default int8 ({len(own)} Linears float32)": own, "every Linear int8": ()}
    variants |= {f"{g} float32": tuple(names) for g, names in groups(model).items()}
    models = {"float32": model}
    rows = [{"variant": "float32"}]
    for label, keep in variants.items():
        q = models[label] = quantize_dynamic_int8(model, keep)
        out = outputs(q, obs)
        row = {"variant": label, "float32_linears": list(keep)}
        if model.has_token_head:
            row["tokens_equal"] = float((out == ref).float().mean())
            row["tokens_off_by_more_than_1"] = float(((out - ref).abs() > 1).float().mean())
        else:
            d = (out - ref).abs()
            row["mean_abs_diff_rad"], row["max_abs_diff_rad"] = float(d.mean()), float(d.max())
        rows.append(row)
        print(json.dumps(row), flush=True)
    # the variants' latencies side by side: every variant takes turns on the same observations
    policies = {label: LearnedPolicy(m, num_threads=1, jit=True) for label, m in models.items()}
    lat = timed_in_turns(policies, lambda i: obs[i % len(obs)], iters=3 * len(obs), warmup=10)
    for row in rows:
        row["latency_p50_ms"] = lat[row["variant"]]["p50"]

    from rich.console import Console
    from rich.table import Table

    key = "tokens_equal" if model.has_token_head else "mean_abs_diff_rad"
    t = Table(
        title=f"int8 against float32 on {len(obs)} observations of {args.episodes} episodes ({args.task})"
    )
    for c in ("variant", key, "p50 ms"):
        t.add_column(c, justify="right")
    for r in rows:
        t.add_row(r["variant"], f"{r[key]:.4f}" if key in r else "-", f"{r['latency_p50_ms']:.2f}")
    Console().print(t)
    if args.out:
        result = {
            "checkpoint": args.checkpoint,
            "task": args.task,
            "seeds": f"{args.seed}..{args.seed + args.episodes - 1}",
            "observations": len(obs),
            "machine": machine(),
            "rows": rows,
        }
        atomic_write_json(args.out, result)


if __name__ == "__main__":
    main()
