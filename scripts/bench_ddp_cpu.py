"""One training update of the CPU ACT recipe (``act_film_multi300_novae``: k = 50, no CVAE) three ways on
the same global batch: one process with ``--procs`` threads, one process with one thread, and ``--procs``
DDP processes (torchrun, gloo) of one thread each, every rank on its slice of the batch.

    .venv/bin/python scripts/bench_ddp_cpu.py                      # 3 rounds of 8 updates per case
    .venv/bin/python scripts/bench_ddp_cpu.py --json out.json

Every round of every case is a fresh process (torch's thread pool is not resized inside one, and a
resized pool timed slower here), with 3 untimed updates first; rounds alternate the cases, so that a
changing machine load hits each, and the ratios are of the medians over rounds. An update is forward,
backward (with DDP's gradient all-reduce) and an AdamW step, as ``vla train`` runs it, without the data
loading. The batch is ``synthetic_update_batch`` (two random uint8 64 x 64 cameras, 31-d state and
actions, the training instructions, frozen MiniLM when installed).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _benchenv import (  # noqa: E402
    ROOT,
    frozen_language,
    machine,
    report,
    rounds_table,
    setup,
    synthetic_normalization,
    synthetic_update_batch,
    train_update,
    usage_error,
)

setup()

from bench_token_head import POLICIES, RECIPE  # noqa: E402

POLICY = dict(RECIPE, **POLICIES["act without the CVAE (use_vae=false)"])
"""``act_film_multi300_novae``'s policy."""

MARK = "BENCH_DDP_CPU "
"""Prefix of the one result line a worker prints (rank 0)."""


def worker(threads: int, batch_size: int, updates: int) -> None:
    """Time ``updates`` updates in this process (one rank when launched by torchrun); rank 0 prints the
    mean milliseconds per update after a line prefix ``MARK``."""
    import torch

    torch.set_num_threads(threads)
    torch.set_flush_denormal(True)
    world = int(os.environ.get("WORLD_SIZE", "1"))
    rank = int(os.environ.get("RANK", "0"))
    if world > 1:
        import torch.distributed as dist

        dist.init_process_group("gloo")
    from vla.policies.base import PolicyFeatures
    from vla.policies.factory import make_policy

    full = synthetic_update_batch(batch_size, POLICY["chunk_size"])
    per = batch_size // world
    batch = {k: v[rank * per : (rank + 1) * per] for k, v in full.items()}
    torch.manual_seed(0)
    features = PolicyFeatures(cameras=("head", "wrist"), image_size=(64, 64))
    policy = make_policy(dict(POLICY, language=frozen_language()), synthetic_normalization(), features)
    policy.train()
    opt = torch.optim.AdamW(policy.parameters(), lr=3e-4)
    module = policy
    if world > 1:
        from torch.nn.parallel import DistributedDataParallel

        module = DistributedDataParallel(policy)
    for _ in range(3):
        train_update(module, opt, batch)
    t0 = time.perf_counter()
    for _ in range(updates):
        train_update(module, opt, batch)
    ms = (time.perf_counter() - t0) / updates * 1e3
    if rank == 0:
        print(MARK + json.dumps({"ms": ms, "world_size": world, "threads": threads}), flush=True)
    if world > 1:
        dist.destroy_process_group()


def _time_case(procs: int, threads: int, batch_size: int, updates: int) -> float:
    """One fresh launch of the worker: its milliseconds per update."""
    me = [str(Path(__file__).resolve()), "--worker", f"--threads={threads}"]
    me += [f"--batch-size={batch_size}", f"--updates={updates}"]
    from vla.experiment import torchrun_args

    cmd = [sys.executable, *torchrun_args(procs)]
    env = {**os.environ, "OMP_NUM_THREADS": str(threads)}
    res = subprocess.run(cmd + me, cwd=ROOT, env=env, capture_output=True, text=True)
    lines = [x for x in res.stdout.splitlines() if x.startswith(MARK)]
    if res.returncode != 0 or not lines:
        raise SystemExit(f"error: a timed case failed ({' '.join(cmd + me)}): {res.stderr[-2000:]}")
    return float(json.loads(lines[-1][len(MARK) :])["ms"])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--procs", type=int, default=os.cpu_count() or 2, help="processes (and threads)")
    ap.add_argument("--rounds", type=int, default=3, help="rounds per case (alternating)")
    ap.add_argument("--updates", type=int, default=8, help="timed updates per round")
    ap.add_argument("--batch-size", type=int, default=64, help="the global batch")
    ap.add_argument("--threads", type=int, default=1, help=argparse.SUPPRESS)
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--json", type=Path, help="write the results here")
    args = ap.parse_args()
    if min(args.procs, args.rounds, args.updates, args.batch_size, args.threads) < 1:
        usage_error("--procs, --rounds, --updates and --batch-size must be >= 1")
    if args.worker:
        worker(args.threads, args.batch_size, args.updates)
        return
    if args.procs < 2 or args.batch_size % args.procs:
        usage_error(f"--procs={args.procs} must be >= 2 and divide --batch-size={args.batch_size}")
    p = args.procs
    cases = {
        f"1 process, {p} threads": (1, p),
        "1 process, 1 thread": (1, 1),
        f"{p} DDP processes, 1 thread each": (p, 1),
    }
    ms: dict[str, list[float]] = {label: [] for label in cases}
    for r in range(args.rounds):
        for label, (procs, threads) in cases.items():
            ms[label].append(_time_case(procs, threads, args.batch_size, args.updates))
            print(f"round {r + 1}: {label}: {ms[label][-1]:.0f} ms", flush=True)
    med = {label: statistics.median(v) for label, v in ms.items()}
    threaded, single, ddp = (med[label] for label in cases)
    result = {
        "machine": machine(),
        "policy": POLICY,
        "batch_size": args.batch_size,
        "procs": p,
        "ms_per_update": ms,
        "median_ms": med,
        "speedup_threads_over_one": single / threaded,
        "speedup_ddp_over_threads": threaded / ddp,
    }
    title = f"one ACT update (k = 50, no CVAE), global batch {args.batch_size}"
    table = rounds_table(title, "case", ms)
    summary = (
        f"{p} threads over 1: {result['speedup_threads_over_one']:.2f}x; "
        f"{p} DDP processes over {p} threads: {result['speedup_ddp_over_threads']:.2f}x"
    )
    report(table, summary, result, args.json)


if __name__ == "__main__":
    main()
