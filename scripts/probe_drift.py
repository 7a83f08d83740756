"""Where does a policy leave the expert's path? Closed-loop joint deviation from the expert, step by step.

    .venv/bin/python scripts/probe_drift.py --episodes 10 \\
        --checkpoint data/experiments/tiny_film_multi300_2core/tiny_tokens_film/checkpoints/018000 \\
        --checkpoint data/experiments/tiny_film_multi300_delta/tiny_tokens_film/checkpoints/018000

The analytic expert and each checkpoint play the same episodes (episode i: seed ``--seed`` + i and the
task ``vla eval task=<--task>`` gives it, nominal condition), the checkpoints through the chunk executor
``vla eval`` uses (``--m`` > 0: the temporal ensemble with that coefficient; 0: open loop). Reported per
checkpoint: successes; the mean absolute difference between its joint state and the expert's at the same
control step (radians, the waist and right arm, averaged over the episodes still running on both sides);
and the waist at the end of the episode (mean |roll| and |pitch|, and the share of episodes that end with
either within 0.02 rad of its +-0.52 rad limit). The action-error probe (``probe_action_error.py``)
scores predictions on the demonstrations' own states; this shows what the predictions do when the policy's
own actions choose the states.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from _benchenv import setup
from _probe import checkpoint_table, show_results

setup()

WAIST_LIMIT = 0.52
"""Radians: the G1's waist roll and pitch range is +-0.52 rad."""


def scene(task: str, image_size: int):
    """The ``vla eval`` scene configs (sim, robot, task, condition) for ``task``, composed by Hydra."""
    from vla.config import compose_stage

    cfg = compose_stage("eval", [f"task={task}", f"sim.image_size={image_size}"])
    return cfg.sim, cfg.robot, cfg.task, cfg.condition


def rollouts(source: str, scene_cfgs, executor, jobs) -> list:
    """The recorded episodes of ``source`` (``expert`` or a checkpoint) for ``jobs``."""
    from vla.rollout.workers import PolicySpec, Rollouts, RolloutSpec

    sim, robot, task, condition = scene_cfgs
    spec = RolloutSpec(sim, robot, task, condition, PolicySpec(source=source), executor, record=True)
    worker = Rollouts(spec)
    try:
        return [worker.run(job) for job in jobs]
    finally:
        worker.close()


def deviation(runs: list, expert: list, steps: list[int], joints: list[int]) -> list[float | None]:
    """Mean |state - expert state| (radians, ``joints``) at each of ``steps``, over the episodes where both
    are still running (None where none is)."""
    out = []
    for t in steps:
        pairs = [(r, e) for r, e in zip(runs, expert, strict=True) if t < min(len(r.states), len(e.states))]
        d = [np.abs(r.states[t, joints] - e.states[t, joints]).mean() for r, e in pairs]
        out.append(float(np.mean(d)) if d else None)
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--checkpoint", required=True, action="append", type=Path)
    ap.add_argument("--episodes", type=int, default=10)
    ap.add_argument("--seed", type=int, default=100000)
    ap.add_argument("--task", default="all")
    ap.add_argument("--m", type=float, default=0.1, help="temporal-ensemble coefficient (0: open loop)")
    ap.add_argument("--steps", default="30,60,120,240", help="control steps at which to compare")
    ap.add_argument("--max-steps", type=int, default=None, help="cap every episode at this many steps")
    ap.add_argument("--image-size", type=int, default=64)
    ap.add_argument("--out", type=Path, help="write the results as JSON here")
    args = ap.parse_args(argv)
    import torch

    from vla.errors import VLAError
    from vla.policies.checkpoint import read_meta
    from vla.rollout.executor import ExecutorConfig
    from vla.rollout.workers import EpisodeJob
    from vla.sim.robots import RIGHT_ARM_JOINTS, UPPER_BODY_JOINTS, WAIST_JOINTS
    from vla.sim.tasks import task_for_episode

    torch.set_num_threads(1)
    try:
        if args.out is not None and args.out.exists():
            raise VLAError(f"{args.out} exists: choose another --out or delete it")
        steps = [int(s) for s in args.steps.split(",")]
        for ckpt in args.checkpoint:  # a missing or broken checkpoint is named before the expert plays
            read_meta(ckpt)
        cfgs = scene(args.task, args.image_size)
        jobs = [
            EpisodeJob(i, args.seed + i, task_for_episode(cfgs[2], i), max_steps=args.max_steps)
            for i in range(args.episodes)
        ]
        executor = ExecutorConfig("ensemble", m=args.m) if args.m > 0 else ExecutorConfig()
        expert = rollouts("expert", cfgs, ExecutorConfig(), jobs)
        joints = [UPPER_BODY_JOINTS.index(j) for j in WAIST_JOINTS + RIGHT_ARM_JOINTS]
        roll_pitch = [UPPER_BODY_JOINTS.index(j) for j in WAIST_JOINTS[1:]]
        results = []
        for ckpt in args.checkpoint:
            runs = rollouts(str(ckpt), cfgs, executor, jobs)
            final = np.abs(np.stack([r.states[-1, roll_pitch] for r in runs]))  # (episodes, 2)
            results.append(
                {
                    "checkpoint": str(ckpt),
                    "successes": sum(r.success for r in runs),
                    "deviation_rad": dict(zip(map(str, steps), deviation(runs, expert, steps, joints))),
                    "final_waist_roll_pitch_rad": final.mean(0).tolist(),
                    "share_waist_at_limit": float((final.max(1) > WAIST_LIMIT - 0.02).mean()),
                }
            )
    except (VLAError, ValueError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    title = f"closed loop against the expert, {args.episodes} episodes from seed {args.seed}"
    table = checkpoint_table(title, results)
    table.add_row("expert successes", *[f"{sum(e.success for e in expert)}/{len(jobs)}"] * len(results))
    table.add_row("successes", *[f"{r['successes']}/{len(jobs)}" for r in results])
    for t in map(str, steps):
        cells = ["-" if r["deviation_rad"][t] is None else f"{r['deviation_rad'][t]:.3f}" for r in results]
        table.add_row(f"|state - expert| at step {t}, rad", *cells)
    for j, name in enumerate(("roll", "pitch")):
        table.add_row(
            f"final waist |{name}|, rad", *[f"{r['final_waist_roll_pitch_rad'][j]:.3f}" for r in results]
        )
    table.add_row("waist ends at its limit", *[f"{100 * r['share_waist_at_limit']:.0f}%" for r in results])
    show_results(table, results, args.out, label_width=44)
    return 0


if __name__ == "__main__":
    sys.exit(main())
