"""CPU dropout: torch's ``F.dropout`` against ``vla.policies.transformer.dropout``, alone and in ACT updates.

    .venv/bin/python scripts/bench_dropout.py                         # chunks 10, 30, 50; 2 threads
    .venv/bin/python scripts/bench_dropout.py --chunks 50 --iters 20 --threads 1 --json out.json

On CPU ``F.dropout`` draws one random number per element (``bernoulli_``); ours draws 64-bit words and
uses four 15-bit slices of each. Two measurements, each with the two implementations taking turns so that
a change in machine load hits both alike (medians of wall time after warm-up):

- the op: forward and backward at the multi-task ACT recipe's activation shapes (batch 64, dim 128,
  feed-forward 512, 4 heads: the feed-forward hidden layer of the decoder, B x k x 512, and the decoder's
  self-attention weights, B x 4 x k x k);
- a whole training update (forward, backward, AdamW) of that recipe's ACT (the policy of
  ``configs/experiment/act_film_multi300_chunk50.yaml``'s train stage: small_cnn [16, 32, 64, 64], FiLM,
  dim 128, 2 encoder / 1 decoder / 2 CVAE layers; the hash instruction encoder in place of MiniLM, which
  is frozen and the same either way, and no auxiliary target head) on one synthetic batch of 64 at
  64 x 64, where "torch" puts ``F.dropout`` back in every dropout of the transformer layers (the
  attention weights included, as SDPA's CPU math path does).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))  # scripts/: _benchenv
from _benchenv import ROOT, machine, setup, usage_error  # noqa: E402

setup()

import numpy as np  # noqa: E402
import torch  # noqa: E402
import torch.nn.functional as F  # noqa: E402
import yaml  # noqa: E402
from bench_policies import synthetic_batch  # noqa: E402
from rich.console import Console  # noqa: E402
from rich.table import Table  # noqa: E402

import vla.policies.transformer as transformer  # noqa: E402
from vla.policies import Normalization, PolicyFeatures, make_policy  # noqa: E402

OURS = transformer.dropout
IMPLS = {"torch": F.dropout, "ours": OURS}
EXPERIMENT = ROOT / "configs" / "experiment" / "act_film_multi300_chunk50.yaml"


def recipe() -> dict:
    """The policy of the experiment's train stage (its ``policy.*`` overrides), with the hash encoder and
    without the auxiliary target head (the synthetic batch has no target label; the head is a small MLP
    outside the transformer)."""
    train = next(st["train"] for st in yaml.safe_load(EXPERIMENT.read_text())["stages"] if "train" in st)
    cfg = {key.removeprefix("policy."): v for key, v in train.items() if key.startswith("policy.")}
    return {**cfg, "name": train["policy"], "language": "hash", "aux_target_weight": 0.0}


def in_turns(fns: dict, warmup: int, iters: int) -> dict[str, float]:
    """Median wall seconds of each callable, the callables taking turns every iteration."""
    times: dict[str, list[float]] = {k: [] for k in fns}
    for i in range(warmup + iters):
        for k, fn in fns.items():
            t = time.perf_counter()
            fn()
            if i >= warmup:
                times[k].append(time.perf_counter() - t)
    return {k: statistics.median(v) for k, v in times.items()}


def bench_op(k: int, warmup: int, iters: int) -> list[dict]:
    rows = []
    for what, shape in (
        ("feed-forward B x k x 512", (64, k, 512)),
        ("attention B x 4 x k x k", (64, 4, k, k)),
    ):
        x = torch.randn(*shape, requires_grad=True)

        def step(impl, x=x):
            IMPLS[impl](x, 0.1, True).sum().backward()

        med = in_turns({impl: (lambda impl=impl: step(impl)) for impl in IMPLS}, warmup, iters)
        rows.append({"what": what, "chunk": k, **{f"{impl}_ms": 1e3 * s for impl, s in med.items()}})
    return rows


def bench_update(k: int, warmup: int, iters: int) -> dict:
    norm = Normalization(np.zeros(31), np.ones(31), -np.ones(31), np.ones(31))
    torch.manual_seed(0)
    model = make_policy(
        {**recipe(), "chunk_size": k}, norm, PolicyFeatures(("head", "wrist"), (64, 64))
    ).train()
    opt = torch.optim.AdamW([p for p in model.parameters() if p.requires_grad], lr=1e-5, fused=True)
    batch = synthetic_batch(64, k, 64)

    def update(impl: str) -> None:
        transformer.dropout = IMPLS[impl]
        try:
            loss = model(batch)["loss"]
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()
        finally:
            transformer.dropout = OURS

    med = in_turns({impl: (lambda impl=impl: update(impl)) for impl in IMPLS}, warmup, iters)
    return {"what": "ACT update, batch 64", "chunk": k, **{f"{impl}_ms": 1e3 * s for impl, s in med.items()}}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--chunks", type=int, nargs="+", default=[10, 30, 50])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--warmup", type=int, default=3)
    ap.add_argument("--iters", type=int, default=15)
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()
    if min(args.chunks + [args.threads, args.iters]) < 1 or args.warmup < 0:
        usage_error("--chunks, --threads and --iters must be >= 1 and --warmup >= 0")
    torch.set_num_threads(args.threads)
    torch.set_flush_denormal(True)
    rows = []
    for k in args.chunks:
        rows += bench_op(k, args.warmup, 4 * args.iters)
        rows.append(bench_update(k, args.warmup, args.iters))
    table = Table(title=f"CPU dropout, {args.threads} threads (median ms, forward + backward)")
    for col in ("what", "chunk k", "F.dropout ms", "ours ms", "speed-up"):
        table.add_column(col, justify="left" if col == "what" else "right")
    for r in rows:
        table.add_row(
            r["what"],
            str(r["chunk"]),
            f"{r['torch_ms']:.2f}",
            f"{r['ours_ms']:.2f}",
            f"{r['torch_ms'] / r['ours_ms']:.2f}x",
        )
    Console().print(table)
    if args.json:
        args.json.write_text(
            json.dumps({"machine": machine(), "threads": args.threads, "rows": rows}, indent=1)
        )


if __name__ == "__main__":
    main()
