"""Benchmark the simulation: physics, per-camera rendering, and full environment steps (1 and 2 processes).

    .venv/bin/python scripts/bench_sim.py [--out bench/sim.json] [--steps 600] [--size 128] [--overwrite]

Writes ``<out>`` (JSON) and ``<out>`` with ``.md`` (a markdown table). Reports wall-clock rates and,
because other jobs may share the CPU, the process CPU-time rates too (what one free core would give).
Every environment step is 16 physics substeps of 1/480 s (30 Hz control) with both cameras rendered.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

from _benchenv import setup  # noqa: E402

setup()

import numpy as np  # noqa: E402

from vla.sim.config import SimConfig  # noqa: E402


def _pin(core: int | None) -> None:
    """Pin this process to the CPU with id ``core`` (an absolute id from the parent's affinity set)."""
    if core is not None and hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {core})


def _cores() -> list[int]:
    return (
        sorted(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else list(range(os.cpu_count()))
    )


def _actions(env, n: int) -> np.ndarray:
    """A smooth reach-like trajectory of the right arm and hand (rad), so contacts and the view change."""
    t = np.arange(n) * env.control_dt
    base = env.home_posture
    acts = np.repeat(base[None], n, axis=0)
    acts[:, 17] = base[17] - 0.6 * (1 - np.cos(0.5 * t))  # right shoulder pitch: raise forward
    acts[:, 20] = base[20] + 0.3 * np.sin(0.7 * t)  # right elbow
    acts[:, 24:31] = 0.4 * (1 - np.cos(0.9 * t))[:, None]  # fingers open and close
    return np.clip(acts, env.joint_low, env.joint_high)


def _robot(collisions: str):
    """The default robot (``g1_fixed``) with ``robot.collisions`` set (validated)."""
    import dataclasses

    from vla.sim.robots import load_robot

    return dataclasses.replace(load_robot("g1_fixed"), collisions=collisions)


def bench_physics(steps: int, core: int | None, collisions: str = "model") -> dict:
    """Physics alone (no cameras); ``collisions``: ``robot.collisions`` (``model``, the default: every
    contact pair of the menagerie model; ``limbs``: none inside one arm and hand)."""
    from vla.sim.env import G1TableEnv

    _pin(core)
    env = G1TableEnv(SimConfig(cameras=[]), _robot(collisions))
    env.reset(0)
    acts = _actions(env, steps)
    for a in acts[:30]:
        env.step(a)
    w, c = time.perf_counter(), time.process_time()
    for a in acts:
        env.step(a)
    w, c = time.perf_counter() - w, time.process_time() - c
    env.close()
    return {
        "env_steps_per_s_wall": steps / w,
        "env_steps_per_s_cpu": steps / c,
        "physics_ms_per_env_step_cpu": 1e3 * c / steps,
        "substeps": env.sim.substeps,
    }


def _sim(size: int, variant: str) -> SimConfig:
    """``fast``: the default CPU settings; ``fast_full_meshes``: the same without mesh decimation;
    ``full``: the full look (original meshes, shadows, reflections, skybox)."""
    if variant == "fast_full_meshes":
        return SimConfig(image_size=size, render_quality="fast", decimate_ratio=1.0)
    return SimConfig(image_size=size, render_quality=variant)


def bench_render(variant: str, size: int, frames: int, core: int | None) -> dict:
    from vla.sim.env import G1TableEnv

    _pin(core)
    env = G1TableEnv(_sim(size, variant))
    env.reset(0)
    acts = _actions(env, 60)
    for a in acts:
        env.step(a, render=False)  # a pose with the hand raised
    r = env.renderer
    out = {"visual_faces": env.scene_info.visual_faces}
    for cam in env.cameras:
        for _ in range(min(5, frames)):
            r.render(env.data, cam)
        w, c = time.perf_counter(), time.process_time()
        for _ in range(frames):
            r.render(env.data, cam)
        w, c = time.perf_counter() - w, time.process_time() - c
        out[cam] = {"fps_wall": frames / w, "fps_cpu": frames / c, "ms_cpu": 1e3 * c / frames}
    env.close()
    return out


def bench_env(
    steps: int, size: int, core: int | None, variant: str = "fast", collisions: str = "model"
) -> dict:
    """Full env steps with both cameras; breakdown from the renderer's timers and a physics-only run."""
    import mujoco

    from vla.sim.env import G1TableEnv

    _pin(core)
    env = G1TableEnv(_sim(size, variant), _robot(collisions))
    env.reset(0)
    acts = _actions(env, steps)
    for a in acts[:30]:
        env.step(a)
    env.reset(0)
    env.renderer.reset_timings()
    phys = 0.0
    w, c = time.perf_counter(), time.process_time()
    orig_step = mujoco.mj_step

    def timed_step(m, d, nstep=1):
        nonlocal phys
        t = time.perf_counter()
        orig_step(m, d, nstep=nstep)
        phys += time.perf_counter() - t

    mujoco.mj_step = timed_step
    try:
        for a in acts:
            env.step(a)
    finally:
        mujoco.mj_step = orig_step
    w, c = time.perf_counter() - w, time.process_time() - c
    tm = dict(env.renderer.timings)
    env.close()
    per = 1e3 / steps
    breakdown = {
        "physics_ms": phys * per,
        "head_render_ms": tm.get("head", 0.0) * per,
        "wrist_render_ms": tm.get("wrist", 0.0) * per,
        "readback_ms": tm["readback"] * per,
    }
    breakdown["other_ms"] = w * per - sum(breakdown.values())
    return {
        "steps": steps,
        "wall_s": w,
        "cpu_s": c,
        "env_steps_per_s_wall": steps / w,
        "env_steps_per_s_cpu": steps / c,
        "breakdown_wall_ms": breakdown,
    }


def _worker(args) -> dict:
    steps, size, core = args
    return bench_env(steps, size, core)


def bench_two_processes(steps: int, size: int, cores: list[int]) -> dict:
    """Two spawned processes, each pinned to its own core (``cores`` holds the ids to use)."""
    ctx = mp.get_context("spawn")
    with ctx.Pool(2) as pool:
        w = time.perf_counter()
        res = pool.map(_worker, [(steps, size, cores[0]), (steps, size, cores[1 % len(cores)])])
        w = time.perf_counter() - w
    # the rate while both ran: each worker's own measured loop (setup excluded)
    total = sum(r["env_steps_per_s_wall"] for r in res)
    return {
        "processes": 2,
        "per_process_steps_per_s_wall": [r["env_steps_per_s_wall"] for r in res],
        "total_steps_per_s_wall": total,
        "total_steps_per_s_cpu": sum(r["env_steps_per_s_cpu"] for r in res),
        "pool_wall_s": w,
    }


def _atomic_write(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name + ".", suffix=".tmp")
    with os.fdopen(fd, "w") as f:
        f.write(text)
    os.replace(tmp, path)


VARIANTS = {
    "fast": "fast (decimated)",
    "fast_full_meshes": "fast settings, full meshes",
    "full": "full look",
}


def _markdown(res: dict) -> str:
    p, e1, e2, ef = res["physics"], res["env_1proc"], res["env_2proc"], res["env_1proc_full_meshes"]
    pm, em = res["physics_collisions_limbs"], res["env_1proc_collisions_limbs"]
    lines = [
        "# Simulation benchmark",
        "",
        f"`{res['command']}` on {res['machine']['cpu_count']} CPUs ({res['machine']['platform']}), "
        f"mujoco {res['machine']['mujoco']}, load average at start {res['machine']['loadavg_start']}, "
        f"at end {res['machine']['loadavg_end']}.",
        "Other jobs shared the CPU: wall-clock rates are what we got; CPU-time rates are per busy core.",
        "",
        "| Measurement | wall | per CPU-second |",
        "|---|---|---|",
        f"| physics only, env steps/s (16 x 1/480 s) | {p['env_steps_per_s_wall']:.0f} "
        f"| {p['env_steps_per_s_cpu']:.0f} |",
        f"| physics only, `robot.collisions=limbs` (no contacts inside one arm and hand) "
        f"| {pm['env_steps_per_s_wall']:.0f} | {pm['env_steps_per_s_cpu']:.0f} |",
        f"| physics ratio limbs / model | {res['ratio_physics_limbs_wall']:.2f} "
        f"| {res['ratio_physics_limbs_cpu']:.2f} |",
    ]
    for q in VARIANTS:
        r = res[f"render_{q}"]
        for cam in ("head", "wrist"):
            lines.append(
                f"| render fps, {cam} {res['size']}x{res['size']}, {VARIANTS[q]} ({r['visual_faces']} faces) "
                f"| {r[cam]['fps_wall']:.1f} | {r[cam]['fps_cpu']:.1f} |"
            )
    lines += [
        f"| env steps/s, both cameras, 1 process (1 core) | {e1['env_steps_per_s_wall']:.0f} "
        f"| {e1['env_steps_per_s_cpu']:.0f} |",
        f"| env steps/s, both cameras, 1 process, `robot.collisions=limbs` "
        f"| {em['env_steps_per_s_wall']:.0f} | {em['env_steps_per_s_cpu']:.0f} |",
        f"| env steps/s, both cameras, 2 processes total | {e2['total_steps_per_s_wall']:.0f} "
        f"| {e2['total_steps_per_s_cpu']:.0f} |",
        f"| 2-process / 1-process ratio | {res['ratio_2proc_wall']:.2f} | {res['ratio_2proc_cpu']:.2f} |",
        f"| env steps/s, both cameras, 1 process, full meshes | {ef['env_steps_per_s_wall']:.1f} "
        f"| {ef['env_steps_per_s_cpu']:.1f} |",
        "",
        "Breakdown of one env step (1 process, wall ms):",
        "",
        "| physics | head render | wrist render | readback | other (detectors, obs) |",
        "|---|---|---|---|---|",
        "| "
        + " | ".join(
            f"{e1['breakdown_wall_ms'][k]:.2f}"
            for k in ("physics_ms", "head_render_ms", "wrist_render_ms", "readback_ms", "other_ms")
        )
        + " |",
        "",
        "Render ms is scene update + draw call submission; llvmpipe rasterizes when the pixels are read,",
        "so most drawing cost lands in readback.",
        "",
        f"Target: >= 200 env steps/s on one core, 2 processes >= 1.9x. "
        f"Met (wall): {e1['env_steps_per_s_wall'] >= 200} / {res['ratio_2proc_wall'] >= 1.9}.",
    ]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="bench/sim.json", help="JSON output; markdown goes beside it (.md)")
    ap.add_argument("--steps", type=int, default=600, help="env steps per timed loop")
    ap.add_argument("--frames", type=int, default=300, help="frames per camera in the render benchmark")
    ap.add_argument("--size", type=int, default=128, help="image side (px)")
    ap.add_argument("--full-frames", type=int, default=2, help="frames per camera with the full look (slow)")
    ap.add_argument("--overwrite", action="store_true", help="replace an existing output")
    args = ap.parse_args(argv)
    out = Path(args.out)
    if out.suffix != ".json":
        print(f"error: --out must end in .json, got {out}", file=sys.stderr)
        return 2
    md = out.with_suffix(".md")
    if (out.exists() or md.exists()) and not args.overwrite:
        print(f"error: {out} exists; pass --overwrite to replace it", file=sys.stderr)
        return 2
    if args.steps < 10 or args.frames < 10:
        print("error: --steps and --frames must be >= 10", file=sys.stderr)
        return 2

    import mujoco
    from rich.console import Console
    from rich.progress import Progress
    from rich.table import Table

    from vla.sim.env import G1TableEnv

    G1TableEnv(SimConfig(cameras=[])).close()  # warm the decimated-mesh cache before timing anything

    res: dict = {
        "command": "python scripts/bench_sim.py " + " ".join(argv if argv is not None else sys.argv[1:]),
        "size": args.size,
        "machine": {
            "cpu_count": os.cpu_count(),
            "platform": platform.platform(),
            "mujoco": mujoco.__version__,
            "loadavg_start": [round(v, 2) for v in os.getloadavg()],
        },
    }
    cores = _cores()  # before any pinning: the single-process runs pin this process to cores[0]
    with Progress() as progress:
        job = progress.add_task("benchmarking", total=9)
        res["physics"] = bench_physics(args.steps, cores[0])
        progress.advance(job)
        res["physics_collisions_limbs"] = bench_physics(args.steps, cores[0], "limbs")
        progress.advance(job)
        res["render_fast"] = bench_render("fast", args.size, args.frames, cores[0])
        progress.advance(job)
        res["render_fast_full_meshes"] = bench_render(
            "fast_full_meshes", args.size, max(10, args.frames // 10), cores[0]
        )
        progress.advance(job)
        res["render_full"] = bench_render("full", args.size, max(1, args.full_frames), cores[0])
        progress.advance(job)
        res["env_1proc"] = bench_env(args.steps, args.size, cores[0])
        progress.advance(job)
        res["env_1proc_collisions_limbs"] = bench_env(args.steps, args.size, cores[0], collisions="limbs")
        progress.advance(job)
        res["env_2proc"] = bench_two_processes(args.steps, args.size, cores)
        progress.advance(job)
        res["env_1proc_full_meshes"] = bench_env(
            max(10, args.steps // 10), args.size, cores[0], "fast_full_meshes"
        )
        progress.advance(job)
    res["ratio_2proc_wall"] = (
        res["env_2proc"]["total_steps_per_s_wall"] / res["env_1proc"]["env_steps_per_s_wall"]
    )
    res["ratio_2proc_cpu"] = (
        res["env_2proc"]["total_steps_per_s_cpu"] / res["env_1proc"]["env_steps_per_s_cpu"]
    )
    for k in ("wall", "cpu"):
        res[f"ratio_physics_limbs_{k}"] = (
            res["physics_collisions_limbs"][f"env_steps_per_s_{k}"] / res["physics"][f"env_steps_per_s_{k}"]
        )
    res["machine"]["loadavg_end"] = [round(v, 2) for v in os.getloadavg()]
    _atomic_write(out, json.dumps(res, indent=2) + "\n")
    _atomic_write(md, _markdown(res))

    table = Table(title="vla.sim benchmark")
    table.add_column("measurement")
    table.add_column("wall", justify="right")
    table.add_column("per CPU-s", justify="right")
    table.add_row(
        "physics env steps/s",
        f"{res['physics']['env_steps_per_s_wall']:.0f}",
        f"{res['physics']['env_steps_per_s_cpu']:.0f}",
    )
    table.add_row(
        "physics env steps/s, collisions=limbs",
        f"{res['physics_collisions_limbs']['env_steps_per_s_wall']:.0f}",
        f"{res['physics_collisions_limbs']['env_steps_per_s_cpu']:.0f}",
    )
    for q in VARIANTS:
        for cam in ("head", "wrist"):
            r = res[f"render_{q}"][cam]
            table.add_row(f"render fps {cam}, {VARIANTS[q]}", f"{r['fps_wall']:.1f}", f"{r['fps_cpu']:.1f}")
    table.add_row(
        "env steps/s 1 proc",
        f"{res['env_1proc']['env_steps_per_s_wall']:.0f}",
        f"{res['env_1proc']['env_steps_per_s_cpu']:.0f}",
    )
    table.add_row(
        "env steps/s 2 procs",
        f"{res['env_2proc']['total_steps_per_s_wall']:.0f}",
        f"{res['env_2proc']['total_steps_per_s_cpu']:.0f}",
    )
    table.add_row("ratio 2/1", f"{res['ratio_2proc_wall']:.2f}", f"{res['ratio_2proc_cpu']:.2f}")
    table.add_row(
        "env steps/s 1 proc, full meshes",
        f"{res['env_1proc_full_meshes']['env_steps_per_s_wall']:.1f}",
        f"{res['env_1proc_full_meshes']['env_steps_per_s_cpu']:.1f}",
    )
    Console().print(table)
    Console().print(
        f"load average {res['machine']['loadavg_start']} -> {res['machine']['loadavg_end']}; "
        f"wrote {out}, {md}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
