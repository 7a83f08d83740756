"""Parameter counts and batch-1 CPU inference latency of each policy at its CPU config, fp32 and int8.

    .venv/bin/python scripts/bench_policies.py                      # all policies, 64x64 and 128x128 images
    .venv/bin/python scripts/bench_policies.py --sizes 64 --iters 300 --threads 1 2 --out bench/policies.json
    .venv/bin/python scripts/bench_policies.py --train-compare      # + ACT train step vs lerobot's ACTPolicy
    .venv/bin/python scripts/bench_policies.py --checkpoint runs/token --threads 1   # a trained checkpoint
    .venv/bin/python scripts/bench_policies.py --policies token --sizes 64 --loop 10   # + inside the loop

Latency is wall time of ``LearnedPolicy.predict_chunk`` (numpy observation in, (k, 31) radians out: the call
eval and grpo make every re-plan), by default through the traced and frozen graph ``vla eval`` runs
(``--jit eager``: plain PyTorch; ``--jit both``: the two side by side), on random images, after warm-up;
the variants take turns in blocks. With ``--loop K`` also inside a closed
loop of the real env (K steps between calls, the cameras rendered on the last: what eval does with
``executor.replan_interval=K``), where the rendering between calls slows every call. The policies are
untrained (latency does not depend on the weights) unless ``--checkpoint`` names trained ones, timed at
their own image size.
``--train-compare`` times one AdamW training step (forward, backward, step) of our ACT against lerobot's
ACTPolicy with the same backbone, width, layers, chunk size, image size and batch size on the same
synthetic batch (model only: no data loading), reported as samples/s.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import torch
import yaml
from _benchenv import ROOT, machine, setup, usage_error  # noqa: E402

setup()

from vla.errors import VLAError  # noqa: E402
from vla.keys import ACTION, OBS_HEAD, OBS_STATE, OBS_WRIST, TASK  # noqa: E402
from vla.policies import LearnedPolicy, Normalization, PolicyFeatures, make_policy, quantize_dynamic_int8  # noqa: E402

POLICIES = {"act": {}, "token": {}, "tiny": {}, "tiny_tokens": {"head": "tokens"}}


def cpu_config(name: str) -> dict:
    base = "tiny" if name.startswith("tiny") else name
    cfg = yaml.safe_load((ROOT / "configs" / "policy" / f"{base}.yaml").read_text())
    cfg.update(POLICIES[name])
    return cfg


def unit_normalization(dim: int = 31) -> Normalization:
    return Normalization(np.zeros(dim), np.ones(dim), -np.ones(dim), np.ones(dim))


def observation(size: int, rng: np.random.Generator) -> dict:
    return {
        OBS_HEAD: rng.integers(0, 255, (size, size, 3), dtype=np.uint8),
        OBS_WRIST: rng.integers(0, 255, (size, size, 3), dtype=np.uint8),
        OBS_STATE: rng.normal(size=31).astype(np.float32),
        TASK: "pick up the red cup",
    }


def _percentiles(ms: list[float]) -> dict[str, float]:
    """p50 and p95 (nearest rank) of a list of milliseconds."""
    ms = sorted(ms)
    return {"p50": statistics.median(ms), "p95": ms[min(len(ms) - 1, int(0.95 * len(ms)))]}


def timed_in_turns(
    policies: dict[str, LearnedPolicy],
    observe: Callable[[int], dict],
    iters: int,
    warmup: int,
    blocks: int = 4,
) -> dict[str, dict[str, float]]:
    """Wall-clock p50/p95 and process-CPU-time p50 (ms) of each policy's predict_chunk call, by label.

    Call i gets ``observe(i)`` (made outside the timing). The policies take turns in ``blocks`` blocks of
    ``iters / blocks`` calls, after ``warmup`` calls each, so a change in the shared machine's speed hits
    them alike. CPU time excludes the time the process waits for a core (with one thread it equals the wall
    time of an unloaded core).
    """
    for policy in policies.values():
        for i in range(warmup):
            policy.predict_chunk(observe(i))
    wall: dict[str, list[float]] = {label: [] for label in policies}
    cpu: dict[str, list[float]] = {label: [] for label in policies}
    for _ in range(blocks):
        for label, policy in policies.items():
            for i in range(max(1, iters // blocks)):
                obs = observe(i)
                c, t = time.process_time(), time.perf_counter()
                policy.predict_chunk(obs)
                wall[label].append((time.perf_counter() - t) * 1e3)
                cpu[label].append((time.process_time() - c) * 1e3)
    return {
        label: {**_percentiles(wall[label]), "cpu_p50": statistics.median(cpu[label])} for label in policies
    }


def latency_ms(
    policies: dict[str, LearnedPolicy], size: int, iters: int, warmup: int, blocks: int = 4
) -> dict[str, dict[str, float]]:
    """:func:`timed_in_turns` on 8 random observations (``size`` px images) taken in turn."""
    rng = np.random.default_rng(0)
    obs = [observation(size, rng) for _ in range(8)]
    return timed_in_turns(policies, lambda i: obs[i % 8], iters, warmup, blocks)


def loop_latency_ms(
    policies: dict[str, LearnedPolicy], env, steps: int, iters: int, warmup: int, blocks: int = 4
) -> dict:
    """:func:`timed_in_turns` inside a closed loop, by label.

    Before each call the real env (``G1TableEnv``) takes ``steps`` control steps with the home posture,
    its cameras rendered only on the last one: what ``run_episode`` does for a receding executor with
    r = ``steps``. The call gets the env's own observation.
    """
    state = {"obs": env.reset(0)}
    home = env.home_posture

    def observe(_i: int) -> dict:
        for i in range(steps):
            obs, _r, done, trunc, _info = env.step(home, render=i == steps - 1)
            state["obs"] = env.reset(0) if done or trunc else obs
        return state["obs"]

    return timed_in_turns(policies, observe, iters, warmup, blocks)


def _loop_env(size: int, cameras: tuple[str, ...]):
    from vla.sim.config import SimConfig
    from vla.sim.env import G1TableEnv

    return G1TableEnv(SimConfig(image_size=size, cameras=list(cameras)))


def _models(args):
    """(label, image size, fp32 model) for each policy config x size, or the ``--checkpoint`` models at
    their own image size."""
    if args.checkpoint:
        from vla.policies.checkpoint import load_policy

        for ck in args.checkpoint:
            try:
                model = load_policy(str(ck)).eval()
            except VLAError as ex:
                usage_error(" ".join(str(ex).split()))
            yield f"{model.name}:{Path(ck).name}", int(model.features.image_size[0]), model
        return
    for size in args.sizes:
        feats = PolicyFeatures(cameras=("head", "wrist"), image_size=(size, size))
        for name in args.policies:
            torch.manual_seed(0)
            yield name, size, make_policy(cpu_config(name), unit_normalization(), feats).eval()


def _variants(model, args) -> list[tuple[str, object, bool]]:
    """(label, model, jit) to time: fp32 and int8 as ``--jit`` runs them (the plain labels), and with
    ``--jit both`` also eagerly (labels ``fp32_eager``, ``int8_eager``)."""
    models = [("fp32", model)] + ([] if args.no_int8 else [("int8", quantize_dynamic_int8(model))])
    if args.jit == "both":
        return [(label, m, True) for label, m in models] + [
            (f"{label}_eager", m, False) for label, m in models
        ]
    return [(label, m, args.jit == "traced") for label, m in models]


def _ratios(res: dict, suffix: str = "") -> dict[str, float]:
    """Speed-ups from per-label percentiles: int8 over fp32 (each way the calls ran) and traced over eager."""
    out = {}
    for a, b, key in (
        ("fp32", "int8", "int8_speedup"),
        ("fp32_eager", "int8_eager", "int8_eager_speedup"),
        ("fp32_eager", "fp32", "jit_speedup_fp32"),
        ("int8_eager", "int8", "jit_speedup_int8"),
    ):
        if a in res and b in res:
            for stat in ("p50", "cpu_p50") if not suffix else ("p50",):
                out[f"{key}{suffix}_{stat}"] = res[a][stat] / res[b][stat]
    return out


def bench_latency(args) -> list[dict]:
    rows = []
    envs: dict = {}  # --loop: one env per image size and cameras
    for name, size, model in _models(args):
        variants = _variants(model, args)
        for threads in args.threads:
            pols = {label: LearnedPolicy(m, num_threads=threads, jit=jit) for label, m, jit in variants}
            res = latency_ms(pols, size, args.iters, args.warmup)
            row = {
                "policy": name,
                "image_size": size,
                "threads": threads,
                "params": model.num_params(),
                "jit": args.jit,
            }
            for label, r in res.items():
                row.update(
                    {
                        f"{label}_p50_ms": r["p50"],
                        f"{label}_p95_ms": r["p95"],
                        f"{label}_cpu_p50_ms": r["cpu_p50"],
                    }
                )
            row.update(_ratios(res))
            if args.loop:
                key = (size, tuple(model.features.cameras))
                env = envs[key] if key in envs else envs.setdefault(key, _loop_env(*key))
                loop = loop_latency_ms(pols, env, args.loop, args.iters, args.warmup)
                row["loop_steps"] = args.loop
                for label, r in loop.items():
                    row.update({f"{label}_loop_p50_ms": r["p50"], f"{label}_loop_p95_ms": r["p95"]})
                row.update(_ratios(loop, "_loop"))
            rows.append(row)
            print(json.dumps(row), flush=True)
    for env in envs.values():
        env.close()
    return rows


def latency_table(title: str, rows: list[dict], columns: list[tuple[str, str | Callable[[dict], str]]]):
    """A rich table of ``bench_latency`` rows: policy, image size and threads, then one column per
    (header, row key) with the value at 2 decimals (nan where the row has none; a callable formats the
    row itself)."""
    from rich.table import Table

    t = Table(title=title)
    for c in ("policy", "image", "thr", *(h for h, _ in columns)):
        t.add_column(c, justify="right")
    for r in rows:
        cells = [k(r) if callable(k) else f"{r.get(k, float('nan')):.2f}" for _, k in columns]
        t.add_row(r["policy"], str(r["image_size"]), str(r["threads"]), *cells)
    return t


def synthetic_batch(b: int, k: int, size: int) -> dict:
    g = torch.Generator().manual_seed(0)
    return {
        OBS_HEAD: torch.randint(0, 255, (b, 3, size, size), dtype=torch.uint8, generator=g),
        OBS_WRIST: torch.randint(0, 255, (b, 3, size, size), dtype=torch.uint8, generator=g),
        OBS_STATE: torch.randn(b, 31, generator=g),
        ACTION: torch.rand(b, k, 31, generator=g) * 2 - 1,
        "action_is_pad": torch.zeros(b, k, dtype=torch.bool),
        TASK: ["pick up the red cup"] * b,
    }


def lerobot_act(cfg: dict, size: int, k: int):
    """lerobot's ACTPolicy with our config's architecture (two cameras, 31-D state and action)."""
    from lerobot.configs.types import FeatureType, NormalizationMode, PolicyFeature
    from lerobot.policies.act.configuration_act import ACTConfig
    from lerobot.policies.act.modeling_act import ACTPolicy

    feats = {
        OBS_HEAD: PolicyFeature(type=FeatureType.VISUAL, shape=(3, size, size)),
        OBS_WRIST: PolicyFeature(type=FeatureType.VISUAL, shape=(3, size, size)),
        OBS_STATE: PolicyFeature(type=FeatureType.STATE, shape=(31,)),
    }
    lcfg = ACTConfig(
        input_features=feats,
        output_features={ACTION: PolicyFeature(type=FeatureType.ACTION, shape=(31,))},
        chunk_size=k,
        n_action_steps=k,
        vision_backbone="resnet18",
        pretrained_backbone_weights=None,
        dim_model=cfg["dim_model"],
        n_heads=cfg["n_heads"],
        dim_feedforward=cfg["dim_feedforward"],
        n_encoder_layers=cfg["n_encoder_layers"],
        n_decoder_layers=cfg["n_decoder_layers"],
        n_vae_encoder_layers=cfg["n_vae_encoder_layers"],
        latent_dim=cfg["latent_dim"],
        dropout=cfg["dropout"],
        kl_weight=cfg["kl_weight"],
        use_vae=True,
        device="cpu",
        normalization_mapping={
            "VISUAL": NormalizationMode.IDENTITY,
            "STATE": NormalizationMode.IDENTITY,
            "ACTION": NormalizationMode.IDENTITY,
        },
    )
    return ACTPolicy(lcfg)


def bench_lerobot_latency(args) -> dict:
    """Batch-1 latency of a matched ACT (resnet18 backbone, the CPU config's width and layers): ours fp32 and
    int8 (``predict_chunk``: numpy in, radians out) against lerobot's ACTPolicy (``predict_action_chunk`` on
    a ready tensor batch, and ``select_action`` as a 30 Hz loop calls it: one chunk per
    ``n_action_steps``)."""
    size = args.sizes[0]
    threads = args.threads[0]
    torch.set_num_threads(threads)
    cfg = cpu_config("act")
    cfg.update(backbone="resnet18")
    k = cfg["chunk_size"]
    torch.manual_seed(0)
    ours = make_policy(cfg, unit_normalization(), PolicyFeatures(("head", "wrist"), (size, size))).eval()
    theirs = lerobot_act(cfg, size, k).eval()
    res = {
        "image_size": size,
        "threads": threads,
        "chunk_size": k,
        "params_ours": ours.num_params(),
        "params_lerobot": sum(p.numel() for p in theirs.parameters()),
    }
    pols = {
        f"ours_{label}": LearnedPolicy(m, num_threads=threads, jit=jit)
        for label, m, jit in _variants(ours, args)
    }
    res.update(latency_ms(pols, size, args.iters, args.warmup))
    res["jit"] = args.jit
    g = torch.Generator().manual_seed(0)
    batch = {
        OBS_HEAD: torch.rand(1, 3, size, size, generator=g),
        OBS_WRIST: torch.rand(1, 3, size, size, generator=g),
        OBS_STATE: torch.randn(1, 31, generator=g),
    }
    with torch.inference_mode():
        for _ in range(args.warmup):
            theirs.predict_action_chunk(batch)
        wall = []
        for _ in range(args.iters):
            t = time.perf_counter()
            theirs.predict_action_chunk(batch)
            wall.append((time.perf_counter() - t) * 1e3)
        res["lerobot_predict_action_chunk"] = _percentiles(wall)
        theirs.reset()
        wall = []
        for _ in range(args.iters * k // 2):
            t = time.perf_counter()
            theirs.select_action(batch)
            wall.append((time.perf_counter() - t) * 1e3)
        sel = _percentiles(wall)
        sel["mean"] = statistics.fmean(wall)
        sel["per_chunk_call_p50"] = statistics.median(sorted(wall)[-len(wall) // k :])
        res["lerobot_select_action"] = sel
    res["ratio_lerobot_over_ours_fp32_p50"] = (
        res["lerobot_predict_action_chunk"]["p50"] / res["ours_fp32"]["p50"]
    )
    if "ours_int8" in res:
        res["ratio_lerobot_over_ours_int8_p50"] = (
            res["lerobot_predict_action_chunk"]["p50"] / res["ours_int8"]["p50"]
        )
    print(json.dumps(res), flush=True)
    return res


def bench_train(args) -> list[dict]:
    """Train-step samples/s: our ACT (resnet18) vs lerobot's ACTPolicy, matched, on one synthetic batch."""
    rows = []
    torch.set_num_threads(args.train_threads)
    size, b = args.train_size, args.train_batch
    cfg = cpu_config("act")
    cfg.update(backbone="resnet18", dim_model=args.train_dim, dim_feedforward=args.train_ff)
    k = cfg["chunk_size"]
    batch = synthetic_batch(b, k, size)
    lb = {
        key: (v.float() / 255.0 if v.dtype == torch.uint8 else v) for key, v in batch.items() if key != TASK
    }
    lb[TASK] = batch[TASK]
    torch.manual_seed(0)
    ours = make_policy(cfg, unit_normalization(), PolicyFeatures(("head", "wrist"), (size, size))).train()
    theirs = lerobot_act(cfg, size, k).train()
    # lerobot's preset optimizer is torch's default AdamW (foreach); ours also with the fused CPU kernel.
    # The runs are interleaved step by step so that a change in machine load hits all of them alike.
    runs = []
    for label, model, data, fused in (
        ("ours", ours, batch, False),
        ("ours", ours, batch, True),
        ("lerobot", theirs, lb, False),
    ):
        for autocast in args.train_autocast:
            params = [p for p in model.parameters() if p.requires_grad]
            opt = torch.optim.AdamW(params, lr=1e-5, fused=fused or None)
            runs.append(
                {
                    "label": label,
                    "model": model,
                    "data": data,
                    "fused": fused,
                    "autocast": autocast,
                    "opt": opt,
                    "wall": [],
                    "cpu": [],
                }
            )
    for i in range(args.train_warmup + args.train_iters):
        for r in runs:
            c, t = time.process_time(), time.perf_counter()
            with torch.autocast("cpu", dtype=torch.bfloat16, enabled=r["autocast"]):
                out = r["model"](r["data"])
            loss = out["loss"] if isinstance(out, dict) else out[0]
            r["opt"].zero_grad(set_to_none=True)
            loss.backward()
            r["opt"].step()
            if i >= args.train_warmup:
                r["wall"].append(time.perf_counter() - t)
                r["cpu"].append(time.process_time() - c)
    for r in runs:
        wall, cpu = statistics.median(r["wall"]), statistics.median(r["cpu"])
        row = {
            "model": r["label"],
            "fused_adamw": r["fused"],
            "bf16_autocast": r["autocast"],
            "params": sum(p.numel() for p in r["model"].parameters()),
            "step_s": wall,
            "step_cpu_s": cpu,
            "samples_per_s": b / wall,
            "samples_per_cpu_s": b / cpu,
            "batch": b,
            "image_size": size,
            "dim_model": args.train_dim,
            "threads": args.train_threads,
        }
        rows.append(row)
        print(json.dumps(row), flush=True)
    return rows


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--policies", nargs="+", default=list(POLICIES), choices=list(POLICIES))
    p.add_argument("--sizes", nargs="+", type=int, default=[64, 128])
    p.add_argument("--threads", nargs="+", type=int, default=[1, 2])
    p.add_argument("--iters", type=int, default=200)
    p.add_argument("--warmup", type=int, default=20)
    p.add_argument("--no-int8", action="store_true")
    p.add_argument(
        "--jit",
        choices=["traced", "eager", "both"],
        default="traced",
        help="traced: LearnedPolicy(jit=True), the frozen TorchScript graph vla eval runs (default); eager: "
        "plain PyTorch; both: the two side by side (eager labels end in _eager)",
    )
    p.add_argument(
        "--checkpoint",
        nargs="+",
        type=Path,
        default=[],
        help="time these trained checkpoints (run or step dirs) instead of untrained --policies x --sizes",
    )
    p.add_argument(
        "--loop",
        type=int,
        default=0,
        metavar="K",
        help="also time the calls inside a closed loop: K env steps between calls, the last one rendered "
        "(run_episode with a receding executor, r = K)",
    )
    p.add_argument("--no-latency", action="store_true")
    p.add_argument("--train-compare", action="store_true")
    p.add_argument(
        "--lerobot-latency",
        action="store_true",
        help="matched ACT latency: ours fp32/int8 vs lerobot's ACTPolicy",
    )
    p.add_argument("--train-size", type=int, default=64)
    p.add_argument("--train-batch", type=int, default=8)
    p.add_argument("--train-dim", type=int, default=512)
    p.add_argument("--train-ff", type=int, default=3200)
    p.add_argument("--train-iters", type=int, default=10)
    p.add_argument("--train-warmup", type=int, default=3)
    p.add_argument("--train-threads", type=int, default=os.cpu_count() or 1)
    p.add_argument(
        "--train-autocast", nargs="+", type=int, default=[0, 1], help="0 = fp32, 1 = bf16 autocast"
    )
    p.add_argument("--out", type=Path, default=None, help="write the results as JSON here")
    args = p.parse_args()
    args.train_autocast = [bool(a) for a in args.train_autocast]
    torch.set_flush_denormal(True)

    from rich.console import Console
    from rich.table import Table

    result = {
        "machine": machine(),
    }
    console = Console()
    if not args.no_latency:
        rows = result["latency"] = bench_latency(args)
        columns = [
            ("params", lambda r: f"{r['params'] / 1e6:.2f}M"),
            ("fp32 p50", "fp32_p50_ms"),
            ("fp32 p95", "fp32_p95_ms"),
            ("fp32 cpu p50", "fp32_cpu_p50_ms"),
            ("int8 p50", "int8_p50_ms"),
            ("int8 p95", "int8_p95_ms"),
            ("int8 cpu p50", "int8_cpu_p50_ms"),
            ("int8 x (wall)", "int8_speedup_p50"),
            ("int8 x (cpu)", "int8_speedup_cpu_p50"),
        ]
        if args.jit == "both":  # p50s only, or the table would not fit a terminal
            columns = [
                columns[0],
                ("fp32 p50", "fp32_p50_ms"),
                ("int8 p50", "int8_p50_ms"),
                ("int8 x", "int8_speedup_p50"),
                ("fp32 eager p50", "fp32_eager_p50_ms"),
                ("int8 eager p50", "int8_eager_p50_ms"),
                ("int8 x eager", "int8_eager_speedup_p50"),
                ("jit x fp32", "jit_speedup_fp32_p50"),
                ("jit x int8", "jit_speedup_int8_p50"),
            ]
        console.print(
            latency_table("Batch-1 CPU inference latency, ms (LearnedPolicy.predict_chunk)", rows, columns)
        )
        if args.loop:
            columns = [
                ("fp32 p50", "fp32_loop_p50_ms"),
                ("fp32 p95", "fp32_loop_p95_ms"),
                ("int8 p50", "int8_loop_p50_ms"),
                ("int8 p95", "int8_loop_p95_ms"),
                ("int8 x", "int8_speedup_loop_p50"),
            ]
            if args.jit == "both":
                columns = [c for c in columns if "p95" not in c[0]] + [
                    ("fp32 eager p50", "fp32_eager_loop_p50_ms"),
                    ("int8 eager p50", "int8_eager_loop_p50_ms"),
                    ("int8 x eager", "int8_eager_speedup_loop_p50"),
                ]
            title = f"In the loop ({args.loop} env steps between calls, the last rendered), ms"
            console.print(latency_table(title, rows, columns))
    if args.lerobot_latency:
        r = result["lerobot_latency"] = bench_lerobot_latency(args)
        t = Table(
            title=f"Matched ACT (resnet18) batch-1 latency, ms, {r['image_size']}px, {r['threads']} thread(s)"
        )
        for c in ("call", "p50", "p95"):
            t.add_column(c, justify="right")
        for label, key in (
            ("ours fp32 predict_chunk", "ours_fp32"),
            ("ours int8 predict_chunk", "ours_int8"),
            ("lerobot predict_action_chunk", "lerobot_predict_action_chunk"),
            ("lerobot select_action", "lerobot_select_action"),
        ):
            if key in r:
                t.add_row(label, f"{r[key]['p50']:.2f}", f"{r[key]['p95']:.2f}")
        console.print(t)
    if args.train_compare:
        rows = result["train"] = bench_train(args)
        t = Table(title="ACT train step (forward+backward+AdamW), model only, matched architecture")
        for c in (
            "model",
            "fused AdamW",
            "bf16",
            "params",
            "step s",
            "cpu s",
            "samples/s",
            "x lerobot",
            "x (cpu)",
        ):
            t.add_column(c, justify="right")
        base = next((r for r in rows if r["model"] == "lerobot" and not r["bf16_autocast"]), None)
        for r in rows:
            t.add_row(
                r["model"],
                str(r["fused_adamw"]),
                str(r["bf16_autocast"]),
                f"{r['params'] / 1e6:.1f}M",
                f"{r['step_s']:.3f}",
                f"{r['step_cpu_s']:.3f}",
                f"{r['samples_per_s']:.1f}",
                f"{r['samples_per_s'] / base['samples_per_s']:.2f}" if base else "-",
                f"{r['samples_per_cpu_s'] / base['samples_per_cpu_s']:.2f}" if base else "-",
            )
        console.print(t)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        tmp = args.out.with_name(args.out.name + ".tmp")
        tmp.write_text(json.dumps(result, indent=1))
        tmp.replace(args.out)


if __name__ == "__main__":
    main()
