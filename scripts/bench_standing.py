#!/usr/bin/env python
"""Benchmark the expert on the standing G1 (``robot=g1_standing``): success and falls per task.

Physics only (no cameras). The expert's 31-D actions go through the whole-body balance layer
(``vla.sim.balance``) like any policy's. Episode i of a task uses seed ``seed + i``; every task gets the
same seeds. Runs through the shared rollout pool (``vla.rollout.workers.run_jobs``), the loop that
``vla collect`` runs. ``--robot g1_fixed`` gives the fixed-pelvis baseline on the same seeds.

    MENAGERIE_ROOT=../shared/menagerie .venv/bin/python scripts/bench_standing.py \
        --episodes 50 --workers 2 --out bench_standing.json
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from collections import defaultdict
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("LP_NUM_THREADS", "0")

ALL_TASKS = ["pick_red_cup", "pick_blue_box", "pick_green_bottle", "move_cup_left", "move_box_right"]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--tasks", nargs="+", default=ALL_TASKS)
    p.add_argument("--episodes", type=int, default=50, help="episodes per task")
    p.add_argument("--condition", default="nominal")
    p.add_argument("--robot", default="g1_standing")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--out", type=Path, default=None, help="write the per-episode rows and summary as JSON")
    p.add_argument("--no-progress", action="store_true")
    args = p.parse_args(argv)

    from rich.console import Console
    from rich.table import Table

    from vla.errors import VLAError
    from vla.rollout.workers import EpisodeJob, PolicySpec, RolloutSpec, run_jobs
    from vla.sim.config import SimConfig
    from vla.sim.randomization import load_condition
    from vla.sim.robots import load_robot
    from vla.sim.tasks import load_task

    console = Console()
    if args.episodes < 1 or args.workers < 1:
        console.print("error: --episodes and --workers must be >= 1")
        return 2
    if args.out is not None and args.out.exists():
        console.print(f"error: {args.out} exists; choose another --out or delete it")
        return 2
    try:
        tasks = {name: load_task(name) for name in args.tasks}
        condition = load_condition(args.condition)
        robot = load_robot(args.robot)
    except VLAError as e:
        console.print(f"error: {e}")
        return 2

    spec = RolloutSpec(
        sim=SimConfig(cameras=[]),
        robot=robot,
        task=load_task("all"),
        condition=condition,
        policy=PolicySpec("expert"),
        render=False,
    )
    jobs = [
        EpisodeJob(index=k * args.episodes + i, seed=args.seed + i, task=t)
        for k, t in enumerate(tasks.values())
        for i in range(args.episodes)
    ]
    t0 = time.perf_counter()
    results = run_jobs(
        spec, jobs, workers=args.workers, progress=not args.no_progress, description=args.robot
    )
    wall = time.perf_counter() - t0

    rows: list[dict] = []
    per_task: dict[str, list] = defaultdict(list)
    for r in results:
        ps = r.policy_stats
        row = {
            "task": r.task,
            "seed": r.seed,
            "success": r.success,
            "fell": r.failure_mode == "fell",
            "steps": r.steps,
            "failure_mode": r.failure_mode,
            "expert_failure": ps.get("failure"),
            "ik_ms_per_tick": ps.get("ik_ms_per_tick", 0.0),
            "balance_ms_per_tick": ps.get("balance_ms_per_tick", 0.0),
        }
        rows.append(row)
        per_task[r.task].append(row)

    table = Table(
        title=f"expert on {args.robot}, {args.condition} ({args.episodes} episodes/task, {wall:.0f} s)"
    )
    for col in ("task", "success", "rate", "falls", "failures (seeds)", "IK ms/tick", "balance ms/tick"):
        table.add_column(col)
    summary: dict = {}
    for name in tasks:
        rs = per_task.get(name, [])
        n = max(len(rs), 1)
        k = sum(r["success"] for r in rs)
        falls = sum(r["fell"] for r in rs)
        fails: dict[str, list[int]] = defaultdict(list)
        for r in rs:
            if not r["success"]:
                fails[str(r["failure_mode"])].append(r["seed"])
        ik = sum(r["ik_ms_per_tick"] for r in rs) / n
        bal = sum(r["balance_ms_per_tick"] for r in rs) / n
        summary[name] = {
            "episodes": len(rs),
            "successes": k,
            "rate": k / n,
            "falls": falls,
            "failures": {m: len(v) for m, v in fails.items()},
            "failed_seeds": [r["seed"] for r in rs if not r["success"]],
            "ik_ms_per_tick": ik,
            "balance_ms_per_tick": bal,
        }
        table.add_row(
            name,
            f"{k}/{len(rs)}",
            f"{100.0 * k / n:.0f}%",
            str(falls),
            "; ".join(f"{m}: {s}" for m, s in fails.items()) or "-",
            f"{ik:.3f}",
            f"{bal:.3f}",
        )
    summary["_run"] = {
        "robot": args.robot,
        "condition": args.condition,
        "wall_s": wall,
        "workers": args.workers,
    }
    console.print(table)
    if args.out is not None:
        tmp = args.out.with_name(args.out.name + ".tmp")
        tmp.write_text(json.dumps({"summary": summary, "episodes": rows}, indent=1))
        os.replace(tmp, args.out)
        console.print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
