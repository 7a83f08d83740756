#!/usr/bin/env python
"""Benchmark the analytic expert: success and falls per task and condition, failure modes, IK cost per tick.

Physics only (no cameras). ``--robot g1_standing`` runs the standing G1: the expert's 31-D actions go
through the whole-body balance layer (``vla.sim.balance``) like any policy's, and falls are counted.
Episode i of a task uses seed ``seed + i``; every task gets the same seeds.
Runs through the shared rollout pool (``vla.rollout.workers.run_jobs``, spawn workers), so it measures
the same loop that ``vla collect`` runs.

    MENAGERIE_ROOT=../shared/menagerie .venv/bin/python scripts/bench_expert.py \
        --episodes 50 --conditions nominal randomized --workers 2 --out bench/expert.json
    .venv/bin/python scripts/bench_expert.py --robot g1_standing --conditions nominal \
        --out bench/standing.json
    # DART noise on every episode (as `vla collect noise.std=0.05`), with the balance layer's ankle strategy
    .venv/bin/python scripts/bench_expert.py --robot g1_standing --conditions nominal \
        --noise std=0.05 --robot-set 'ankle_feedback=[1.5,0.1]'
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from collections import defaultdict
from pathlib import Path

from _benchenv import setup  # noqa: E402

setup()

ALL_TASKS = ["pick_red_cup", "pick_blue_box", "pick_green_bottle", "move_cup_left", "move_box_right"]


def with_overrides(cls, base: dict, pairs: list[str], flag: str, example: str, what: str):
    """``cls`` from ``base`` (a field dict) with ``KEY=VALUE`` overrides (dotted keys for nested fields),
    validated like the stage config groups; a pair without ``=`` is a ConfigError naming ``flag``."""
    from omegaconf import OmegaConf

    from vla.errors import ConfigError
    from vla.sim.config import from_dict

    bad = [x for x in pairs if "=" not in x]
    if bad:
        raise ConfigError(f"{flag} {bad[0]!r}: expected KEY=VALUE, e.g. {example}")
    merged = OmegaConf.merge(OmegaConf.create(base), OmegaConf.from_dotlist(pairs))
    return from_dict(cls, OmegaConf.to_container(merged), what)


def expert_config(pairs: list[str]):
    """An ``ExpertConfig`` from ``KEY=VALUE`` strings (``vla collect expert.KEY=VALUE``)."""
    from vla.expert.policy import ExpertConfig

    return with_overrides(ExpertConfig, {}, pairs, "--expert", "hover_clearance=0.1", "expert")


def robot_config(name: str, pairs: list[str]):
    """``configs/robot/<name>.yaml`` with ``KEY=VALUE`` overrides (``vla collect robot.KEY=VALUE``)."""
    from vla.sim.config import RobotConfig, to_dict
    from vla.sim.robots import load_robot

    base = load_robot(name)
    if not pairs:
        return base
    example = "waist_max_velocity=[2,2,0.5]"
    return with_overrides(RobotConfig, to_dict(base), pairs, "--robot-set", example, f"robot {name}")


def noise_config(pairs: list[str]):
    """An ``ActionNoiseConfig`` from ``KEY=VALUE`` strings (``vla collect noise.KEY=VALUE``), or None."""
    from vla.rollout.noise import ActionNoiseConfig

    if not pairs:
        return None
    return with_overrides(ActionNoiseConfig, {}, pairs, "--noise", "std=0.05", "noise")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--tasks", nargs="+", default=ALL_TASKS)
    p.add_argument("--episodes", type=int, default=50, help="episodes per task and condition")
    p.add_argument("--conditions", nargs="+", default=["nominal", "randomized"])
    p.add_argument("--robot", default="g1_fixed", help="g1_fixed | g1_standing (configs/robot/)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--out", type=Path, default=None, help="write the per-episode rows and summary as JSON")
    p.add_argument("--no-progress", action="store_true")
    p.add_argument(
        "--expert",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="an ExpertConfig field for every episode, as `vla collect expert.KEY=VALUE` sets it",
    )
    p.add_argument(
        "--robot-set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="a RobotConfig field of --robot, as `vla collect robot.KEY=VALUE` sets it",
    )
    p.add_argument(
        "--noise",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="DART action noise on the episodes, as `vla collect noise.KEY=VALUE` sets it (e.g. std=0.05)",
    )
    args = p.parse_args(argv)

    from rich.console import Console
    from rich.table import Table

    from vla.errors import VLAError
    from vla.rollout.workers import EpisodeJob, PolicySpec, RolloutSpec, run_jobs
    from vla.sim.config import SimConfig
    from vla.sim.randomization import load_condition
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
        conditions = {name: load_condition(name) for name in args.conditions}
        robot = robot_config(args.robot, args.robot_set)
        expert_cfg = expert_config(args.expert)
        noise = noise_config(args.noise)
    except VLAError as e:
        console.print(f"error: {e}")
        return 2

    rows: list[dict] = []
    summary: dict = {}
    for cname, cond in conditions.items():
        spec = RolloutSpec(
            sim=SimConfig(cameras=[]),
            robot=robot,
            task=load_task("all"),
            condition=cond,
            policy=PolicySpec("expert", {"cfg": expert_cfg}),
            render=False,
            noise=noise,
        )
        jobs = [
            EpisodeJob(index=k * args.episodes + i, seed=args.seed + i, task=t)
            for k, t in enumerate(tasks.values())
            for i in range(args.episodes)
        ]
        t0 = time.perf_counter()
        results = run_jobs(spec, jobs, workers=args.workers, progress=not args.no_progress, description=cname)
        wall = time.perf_counter() - t0
        per_task: dict[str, list] = defaultdict(list)
        for r in results:
            ps = r.policy_stats
            row = {
                "condition": cname,
                "task": r.task,
                "seed": r.seed,
                "success": r.success,
                "fell": r.failure_mode == "fell",
                "steps": r.steps,
                "failure_mode": r.failure_mode,
                "expert_failure": ps.get("failure"),
                "grasp_attempts": ps.get("grasp_attempts"),
                "retried": ps.get("retried"),
                "close_wait_seconds": ps.get("close_wait_seconds") or 0.0,
                "blocked_descents": ps.get("blocked_descents") or 0,
                "ik_ms_per_tick": ps.get("ik_ms_per_tick") or 0.0,
                "balance_ms_per_tick": ps.get("balance_ms_per_tick") or 0.0,
                "env_ms_per_step": 1000.0 * r.timings.get("env", 0.0) / max(r.steps, 1),
                "events": r.events,
                "arm_yield_steps": r.episode_stats.get("arm_yield_steps"),
            }
            rows.append(row)
            per_task[r.task].append(row)
        table = Table(
            title=f"expert on {args.robot}, condition {cname} "
            f"({args.episodes} episodes per task, {wall:.0f} s wall)"
        )
        for col in (
            "task",
            "success",
            "rate",
            "falls",
            "retried",
            "waited at close",
            "blocked",
            "failures",
            "other objects disturbed",
            "IK ms/tick",
            "balance ms/tick",
        ):
            table.add_column(col)
        summary[cname] = {}
        for name in tasks:
            rs = per_task.get(name, [])
            k = sum(r["success"] for r in rs)
            fails: dict[str, list[int]] = defaultdict(list)
            for r in rs:
                if not r["success"]:
                    label = str(r["failure_mode"]) + (
                        f" ({r['expert_failure']})" if r["expert_failure"] else ""
                    )
                    fails[label].append(r["seed"])
            disturbed = sum(1 for r in rs if any(r["events"].values()))
            retried = sum(1 for r in rs if r["retried"])
            waited = sum(1 for r in rs if r["close_wait_seconds"] > 0)
            blocked = sum(1 for r in rs if r["blocked_descents"] > 0)
            ik = sum(r["ik_ms_per_tick"] for r in rs) / max(len(rs), 1)
            bal = sum(r["balance_ms_per_tick"] for r in rs) / max(len(rs), 1)
            falls = sum(r["fell"] for r in rs)
            fail_seeds = [r["seed"] for r in rs if not r["success"]]
            summary[cname][name] = {
                "episodes": len(rs),
                "successes": k,
                "rate": k / max(len(rs), 1),
                "falls": falls,
                "retried": retried,
                "waited_at_close": waited,
                "mean_close_wait_s": sum(r["close_wait_seconds"] for r in rs) / max(len(rs), 1),
                "blocked_descent_episodes": blocked,
                "failures": {m: len(v) for m, v in fails.items()},
                "failed_seeds": fail_seeds,
                "disturbed_other_objects": disturbed,
                "ik_ms_per_tick": ik,
                "balance_ms_per_tick": bal,
            }
            table.add_row(
                name,
                f"{k}/{len(rs)}",
                f"{100.0 * k / max(len(rs), 1):.0f}%",
                str(falls),
                str(retried),
                str(waited),
                str(blocked),
                "; ".join(f"{m}: seeds {seeds}" for m, seeds in fails.items()) or "-",
                str(disturbed),
                f"{ik:.3f}",
                f"{bal:.3f}",
            )
        all_ik = [r["ik_ms_per_tick"] for r in rows if r["condition"] == cname]
        all_env = [r["env_ms_per_step"] for r in rows if r["condition"] == cname]
        summary[cname]["_timing"] = {
            "wall_s": wall,
            "ik_ms_per_tick_mean": sum(all_ik) / len(all_ik),
            "env_ms_per_step_mean": sum(all_env) / len(all_env),
            "workers": args.workers,
            "robot": args.robot,
            "robot_set": args.robot_set,
            "expert_set": args.expert,
            "noise_set": args.noise,
        }
        console.print(table)
        console.print(
            f"{cname}: IK {summary[cname]['_timing']['ik_ms_per_tick_mean']:.3f} ms/tick, physics "
            f"{summary[cname]['_timing']['env_ms_per_step_mean']:.3f} ms/step (means over episodes; "
            f"{args.workers} workers on {os.cpu_count()} cores, shared machine)"
        )
    if args.out is not None:
        tmp = args.out.with_name(args.out.name + ".tmp")
        tmp.write_text(json.dumps({"summary": summary, "episodes": rows}, indent=1))
        os.replace(tmp, args.out)
        console.print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
