"""int8 against float32 inside ``vla eval``, measured side by side: latency and success on the same episodes.

    .venv/bin/python scripts/bench_int8_eval.py --checkpoint runs/token --task pick_red_cup \
        --episodes 100 --blocks 4 --set sim.image_size=64 --out bench/int8_eval

Two evals run one after the other are not a side-by-side measurement: on a shared 2-core machine the
speed of the CPU drifts by several percent over minutes, and the second run pays for it alone. So the
episodes are split into ``--blocks`` eval shards (``shard=b shards=B``: episode i in block i % B), and the
two precisions take turns shard by shard (``none, int8, int8, none, none, int8, ...``: each precision
goes first in half of the blocks). Every shard is a real ``vla eval`` process (1 worker, ``--threads``
torch threads, greedy), and each precision's shards are joined with ``vla eval merge=[...]``, which gives
exactly the metrics of the unsharded run: the same episodes, the same successes.

Writes ``<out>/{none,int8}/`` (the merged evals), ``<out>/shards/`` and ``<out>/results.json`` +
``results.md``: per precision the success (Wilson 95% CI) and the p50/p95 of every policy call (ms,
wall clock, batch 1), per block the p50 of each precision, and the ratios fp32 / int8 of p50 and p95
and the success difference in points. An ``--out`` that already holds results is refused (exit 2) unless
``--overwrite``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from _benchenv import ROOT, VLA, machine, run, setup, usage_error  # noqa: E402

setup()

from rich.console import Console  # noqa: E402
from rich.table import Table  # noqa: E402

console = Console()
PRECISIONS = ("none", "int8")


def run_ok(cmd: list[str]) -> float:
    """:func:`_benchenv.run` ``cmd``; exit with a one-line error when it fails. Returns seconds."""
    rc, seconds = run(cmd)
    if rc != 0:
        raise SystemExit(f"command failed (exit {rc}): {' '.join(cmd)}")
    return seconds


def order(block: int) -> tuple[str, str]:
    """The two precisions in block ``block``: fp32 first in even blocks, int8 first in odd ones."""
    return PRECISIONS if block % 2 == 0 else PRECISIONS[::-1]


def block_p50(shard_dir: Path) -> float | None:
    m = json.loads((shard_dir / "metrics.json").read_text())
    return m["policy"].get("inference_ms_p50")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--checkpoint", required=True, help="a vla checkpoint (run dir or step dir)")
    ap.add_argument("--task", default="pick_red_cup")
    ap.add_argument("--episodes", type=int, default=100)
    ap.add_argument("--seed", type=int, default=100000, help="episode i uses seed + i (eval's default)")
    ap.add_argument("--blocks", type=int, default=4, help="eval shards per precision, taking turns")
    ap.add_argument("--threads", type=int, default=1, help="torch threads of each eval")
    ap.add_argument("--out", default="bench/int8_eval")
    ap.add_argument("--set", action="append", default=[], help="extra eval override, e.g. sim.image_size=64")
    ap.add_argument("--overwrite", action="store_true", help="replace the results of an earlier run in --out")
    args = ap.parse_args()
    if args.blocks < 2 or args.blocks % 2:
        usage_error(f"--blocks {args.blocks}: use an even number >= 2, so each precision leads equally")
    if args.episodes < args.blocks:
        usage_error(f"--episodes {args.episodes} < --blocks {args.blocks}: every block needs an episode")

    out = Path(args.out) if Path(args.out).is_absolute() else ROOT / args.out
    if out.exists() and any(out.iterdir()) and not args.overwrite:
        usage_error(f"--out {out} already holds results: pass --overwrite to replace them, or pick another")
    shards = out / "shards"
    shards.mkdir(parents=True, exist_ok=True)
    common = [
        f"checkpoint={args.checkpoint}",
        f"task={args.task}",
        f"episodes={args.episodes}",
        f"seed={args.seed}",
        "workers=1",
        f"threads={args.threads}",
        "video=false",
        "overwrite=true",
        *args.set,
    ]
    seconds = {p: 0.0 for p in PRECISIONS}
    per_block: list[dict] = []
    for b in range(args.blocks):
        row = {"block": b, "order": list(order(b))}
        for p in order(b):
            d = shards / f"{p}_b{b}"
            seconds[p] += run_ok(
                [*VLA, "eval", *common, f"quantize={p}", f"shard={b}", f"shards={args.blocks}", f"out={d}"]
            )
            row[f"{p}_p50_ms"] = block_p50(d)
        per_block.append(row)

    merged = {}
    for p in PRECISIONS:
        dirs = ",".join(str(shards / f"{p}_b{b}") for b in range(args.blocks))
        run_ok([*VLA, "eval", f"merge=[{dirs}]", f"out={out / p}", "overwrite=true"])
        merged[p] = json.loads((out / p / "metrics.json").read_text())

    def summary(m: dict) -> dict:
        t = m["tasks"][args.task] if args.task in m["tasks"] else m["overall"]
        return {
            "episodes": t["episodes"],
            "successes": t["successes"],
            "success_rate": t["success_rate"],
            "ci95": t.get("ci95"),
            "inference_ms_p50": m["policy"]["inference_ms_p50"],
            "inference_ms_p95": m["policy"]["inference_ms_p95"],
            "calls_per_episode": m["policy"].get("calls_per_episode"),
        }

    res = {p: summary(merged[p]) for p in PRECISIONS}
    fp, q = res["none"], res["int8"]
    result = {
        "checkpoint": args.checkpoint,
        "task": args.task,
        "seeds": f"{args.seed}..{args.seed + args.episodes - 1}",
        "blocks": args.blocks,
        "threads": args.threads,
        "overrides": args.set,
        "jit": merged["none"]["config"].get("jit"),  # the traced graph (vla eval's default) or eager
        "machine": machine(),
        "fp32": fp,
        "int8": q,
        "speedup_p50": fp["inference_ms_p50"] / q["inference_ms_p50"],
        "speedup_p95": fp["inference_ms_p95"] / q["inference_ms_p95"],
        "success_diff_points": 100.0 * (q["success_rate"] - fp["success_rate"]),
        "per_block": per_block,
        "eval_seconds": seconds,
    }
    (out / "results.json").write_text(json.dumps(result, indent=2) + "\n")

    table = Table(
        title=f"int8 vs fp32 inside vla eval: {args.task}, {args.episodes} episodes, {args.blocks} blocks"
    )
    for col in (
        "precision",
        "success",
        "95% CI",
        "p50 ms",
        "p95 ms",
        *[f"block {b} p50" for b in range(args.blocks)],
    ):
        table.add_column(col, justify="right")
    lines = [
        f"# int8 vs fp32 inside `vla eval` ({args.checkpoint}, {args.task}, seeds {result['seeds']}, "
        f"{'traced graph' if result['jit'] else 'eager'})",
        "",
        "| precision | success | 95% CI | p50 ms | p95 ms | "
        + " | ".join(f"block {b} p50" for b in range(args.blocks))
        + " |",
        "|---" * (5 + args.blocks) + "|",
    ]
    for p, r in (("fp32", fp), ("int8", q)):
        key = "none" if p == "fp32" else "int8"
        ci = r["ci95"] or [float("nan")] * 2
        cells = [
            p,
            f"{r['successes']}/{r['episodes']}",
            f"[{100 * ci[0]:.0f}, {100 * ci[1]:.0f}]",
            f"{r['inference_ms_p50']:.2f}",
            f"{r['inference_ms_p95']:.2f}",
            *[f"{row[f'{key}_p50_ms']:.2f}" for row in per_block],
        ]
        table.add_row(*cells)
        lines.append("| " + " | ".join(cells) + " |")
    lines += [
        "",
        f"int8 speed-up: {result['speedup_p50']:.2f}x at p50, {result['speedup_p95']:.2f}x at p95; "
        f"success int8 - fp32: {result['success_diff_points']:+.0f} points.",
        "",
    ]
    (out / "results.md").write_text("\n".join(lines))
    console.print(table)
    console.print(lines[-2])
    console.print(f"wrote {out / 'results.json'}, {out / 'results.md'}")


if __name__ == "__main__":
    main()
