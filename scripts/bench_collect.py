"""Benchmark ``vla collect``: expert episodes/min with 1 and 2 workers, the 1 -> 2 scaling, the time split.

    .venv/bin/python scripts/bench_collect.py [--episodes 20] [--size 128] [--out bench/collect.json]

Runs the real collect stage (``vla.stages.collect.run``: the expert, both cameras at ``--size``, HDF5
writing) twice on the same episodes (task=all, seeds 0..N-1) into scratch directories, once with one
worker and once with two. Reports wall-clock episodes/min (worker start-up included), the scaling ratio,
per-episode seconds spent in the simulator (physics + rendering), the expert's IK, its planning and
HDF5 writing, and the CPU seconds per episode (what a free core needs: other jobs may share the CPU, so
the wall-clock numbers are a lower bound on an idle machine). Physics and rendering are split by
replaying one collected episode's actions with rendering off and on (the env has no counters of its own).
Writes ``--out`` (JSON) and the same name with ``.md`` (a markdown table).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import tempfile
import time
from pathlib import Path

from _benchenv import ROOT, setup  # noqa: E402

setup()


def compose(overrides: list[str]):
    from vla.config import compose_stage

    return compose_stage("collect", overrides)


def collect_once(
    work: Path, name: str, episodes: int, size: int, workers: int, extra: tuple[str, ...] = ()
) -> dict:
    """One collect run into the scratch directory ``work/name``; ``extra``: further collect overrides."""
    from vla.stages import collect

    out = work / name
    cfg = compose(
        [
            f"episodes={episodes}",
            f"sim.image_size={size}",
            f"workers={workers}",
            f"out={out}",
            "task=all",
            "seed=0",
            *extra,
        ]
    )
    report = collect.run(cfg)
    n = report["new"]
    s = report["time_split"]
    return {
        "workers": workers,
        "overrides": list(extra),
        "episodes": n,
        "successes": sum(t["successes"] for t in report["tasks"].values()),
        "wall_s": report["wall_seconds"],
        "episodes_per_min": report["episodes_per_min"],
        "steps_per_s": report["steps_per_second"],
        "per_episode_s": {
            "sim (physics+render)": s["env"] / n,
            "ik": s["ik"] / n,
            "planning": max(s["policy"] - s["ik"], 0.0) / n,
            "write": s["write"] / n,
            "total": (s["total"] + s["write"]) / n,
            "cpu": s["cpu"] / n,
        },
        "cpu_bound_episodes_per_min": 60.0 * workers / (s["cpu"] / n) if s["cpu"] else 0.0,
        "out": str(out),
    }


def physics_render_split(episode_file: Path, size: int) -> dict:
    """Replay one episode's actions with rendering off, then on: wall and CPU seconds per step of each."""
    import numpy as np

    from vla.data.episodes import read_episode
    from vla.sim.config import SimConfig
    from vla.sim.env import G1TableEnv
    from vla.sim.tasks import load_task

    ep = read_episode(episode_file, images=False)
    env = G1TableEnv(SimConfig(image_size=size), task=load_task(ep.task))
    try:
        wall, cpu = {}, {}
        for render in (False, True):
            env.reset(ep.seed, task=load_task(ep.task))
            t, c = time.perf_counter(), time.process_time()
            for a in ep.action:
                env.step(np.asarray(a), render=render)
            wall[render] = (time.perf_counter() - t) / len(ep.action)
            cpu[render] = (time.process_time() - c) / len(ep.action)
        return {
            "physics_s_per_step": wall[False],
            "render_s_per_step": max(wall[True] - wall[False], 0.0),
            "physics_cpu_s_per_step": cpu[False],
            "render_cpu_s_per_step": max(cpu[True] - cpu[False], 0.0),
        }
    finally:
        env.close()


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--episodes", type=int, default=20, help="episodes per run (task=all, seeds 0..N-1)")
    ap.add_argument("--size", type=int, default=128, help="image side (pixels), both cameras")
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--out", type=Path, default=ROOT / "bench" / "collect.json")
    ap.add_argument("--keep", action="store_true", help="keep the scratch episode directories")
    ap.add_argument(
        "--also",
        action="append",
        default=[],
        help="one more run with the last worker count and this collect override (side-by-side baseline), "
        "e.g. --also robot.collisions=model",
    )
    args = ap.parse_args()

    work = Path(tempfile.mkdtemp(prefix="vla_bench_collect_"))
    try:
        runs = [collect_once(work, f"w{w}", args.episodes, args.size, w) for w in args.workers]
        runs += [
            collect_once(work, f"also{i}", args.episodes, args.size, args.workers[-1], (o,))
            for i, o in enumerate(args.also)
        ]
        split = physics_render_split(Path(runs[0]["out"]) / "episode_000000.hdf5", args.size)
    finally:
        if not args.keep:
            shutil.rmtree(work, ignore_errors=True)
    base = runs[0]["episodes_per_min"]
    for r in runs:
        r["scaling_vs_first"] = r["episodes_per_min"] / base if base else 0.0
        r.pop("out")
    result = {
        "machine": {
            "cpu_count": os.cpu_count(),
            "platform": platform.platform(),
            "processor": platform.processor(),
            "load_avg_1min_at_end": os.getloadavg()[0],
        },
        "config": {
            "episodes": args.episodes,
            "image_size": args.size,
            "cameras": ["head", "wrist"],
            "task": "all",
        },
        "runs": runs,
        "physics_render_split": split,
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    tmp = args.out.with_name(f".{args.out.name}.tmp")
    tmp.write_text(json.dumps(result, indent=2) + "\n")
    tmp.replace(args.out)
    md = [
        f"# vla collect throughput ({args.episodes} episodes, task=all, "
        f"2 cameras at {args.size}x{args.size})",
        "",
        "| workers | episodes/min | scaling | successes | sim s/ep | IK s/ep | planning s/ep | write s/ep "
        "| CPU s/ep |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in runs:
        p = r["per_episode_s"]
        label = f"{r['workers']}" + "".join(f", `{o}`" for o in r["overrides"])
        md.append(
            f"| {label} | {r['episodes_per_min']:.1f} | {r['scaling_vs_first']:.2f}x | {r['successes']} | "
            f"{p['sim (physics+render)']:.2f} | {p['ik']:.2f} | {p['planning']:.2f} | "
            f"{p['write']:.2f} | {p['cpu']:.2f} |"
        )
    md += [
        "",
        f"Replay split per control step: physics {1000 * split['physics_s_per_step']:.2f} ms wall "
        f"({1000 * split['physics_cpu_s_per_step']:.2f} ms CPU), rendering (2 cameras) "
        f"{1000 * split['render_s_per_step']:.2f} ms wall "
        f"({1000 * split['render_cpu_s_per_step']:.2f} ms CPU).",
        "CPU-bound rate (workers x 60 / CPU s per episode; what free cores would give): "
        + ", ".join(f"{r['workers']} worker(s) {r['cpu_bound_episodes_per_min']:.1f}/min" for r in runs)
        + ".",
        f"Machine: {os.cpu_count()} cores, 1-min load average "
        f"{result['machine']['load_avg_1min_at_end']:.1f} at the end "
        "(other jobs share the CPU; wall-clock rates are lower bounds).",
    ]
    args.out.with_suffix(".md").write_text("\n".join(md) + "\n")
    print("\n".join(md))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
