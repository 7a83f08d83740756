"""Benchmarks for the data layer (issues 3 and 4).

  python scripts/bench_convert.py --hdf5          # HDF5 image compression: write/read time and size
  python scripts/bench_convert.py                 # vla convert frames/s, images=video and images=png
  python scripts/bench_convert.py --lerobot-act   # lerobot's own ACT trains 100 steps on the converted set
  python scripts/bench_convert.py --columns <lerobot dir>   # verify's column reads: arrow against row by row

Raw episodes are rendered by the real environment (``vla.sim.env.G1TableEnv``, both cameras) while the
arms follow smooth scripted joint targets around the home posture (radians); default 10 episodes x 300
frames at 128x128, as a real collect run at its default size. They are made once under ``--work`` and
reused. Everything runs offline on the CPU.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from _benchenv import setup  # noqa: E402

setup()

from rich.console import Console  # noqa: E402
from rich.table import Table  # noqa: E402

console = Console(width=150)


def make_raw(raw: Path, episodes: int, frames: int, size: int) -> list[Path]:
    """Render ``episodes`` episodes of ``frames`` control steps into ``raw`` (kept if already complete)."""
    from rich.progress import Progress

    from vla.data.episodes import (
        Episode,
        episode_path,
        is_complete,
        list_episodes,
        read_episode,
        write_episode,
    )
    from vla.keys import OBS_HEAD, OBS_STATE, OBS_WRIST
    from vla.sim.config import SimConfig
    from vla.sim.env import G1TableEnv

    have = [p for p in list_episodes(raw) if is_complete(p)]
    if len(have) >= episodes:
        meta = read_episode(have[0], images=False)
        if meta.num_frames == frames and meta.image_shapes["head"][0] == size:
            return have[:episodes]
    shutil.rmtree(raw, ignore_errors=True)
    raw.mkdir(parents=True)
    env = G1TableEnv(SimConfig(image_size=size))
    home = env.home_posture.astype(np.float64)
    lo, hi = env.joint_low, env.joint_high
    paths = []
    with Progress(console=console) as bar:
        task = bar.add_task("render raw episodes", total=episodes * frames)
        for i in range(episodes):
            rng = np.random.default_rng(i)
            obs = env.reset(seed=i)
            amp = rng.uniform(0.05, 0.35, 31)
            freq = rng.uniform(0.1, 0.5, 31)  # Hz
            phase = rng.uniform(0, 2 * np.pi, 31)
            acts, states = np.empty((frames, 31), np.float32), np.empty((frames, 31), np.float32)
            imgs = {
                "head": np.empty((frames, size, size, 3), np.uint8),
                "wrist": np.empty((frames, size, size, 3), np.uint8),
            }
            for t in range(frames):
                s = t / env.fps
                target = np.clip(home + amp * np.sin(2 * np.pi * freq * s + phase) * (1 - np.exp(-s)), lo, hi)
                states[t] = obs[OBS_STATE]
                imgs["head"][t], imgs["wrist"][t] = obs[OBS_HEAD], obs[OBS_WRIST]
                acts[t] = target
                obs, *_ = env.step(target)
                bar.advance(task)
            ep = Episode(
                task=env.task.name,
                instruction=env.instruction,
                success=True,
                seed=i,
                fps=env.fps,
                robot="g1_fixed",
                action=acts,
                state=states,
                images=imgs,
                randomization=env.randomization,
                episode_index=i,
            )
            paths.append(write_episode(episode_path(raw, i), ep))
    env.close()
    return paths


def bench_hdf5(raw: Path, reps: int) -> None:
    """Write/read one raw episode with every compression (wall and CPU time, file size)."""
    from vla.data.episodes import COMPRESSIONS, read_episode, write_episode

    ep = read_episode(sorted(raw.glob("episode_*.hdf5"))[0])
    work = raw.parent / "hdf5_bench"
    work.mkdir(exist_ok=True)
    table = Table(title=f"HDF5 episode: {ep.num_frames} frames x 2 cameras at {ep.image_shapes['head'][:2]}")
    for col in ("compression", "write s", "write CPU s", "read s", "read CPU s", "MB"):
        table.add_column(col, justify="right")
    for name in COMPRESSIONS:
        w, wc, r, rc = [], [], [], []
        for _ in range(reps):
            path = work / "episode_000000.hdf5"
            t0, c0 = time.perf_counter(), time.process_time()
            write_episode(path, ep, compression=name)
            t1, c1 = time.perf_counter(), time.process_time()
            read_episode(path)
            t2, c2 = time.perf_counter(), time.process_time()
            w.append(t1 - t0), wc.append(c1 - c0), r.append(t2 - t1), rc.append(c2 - c1)
        size = path.stat().st_size / 1e6
        table.add_row(
            name, f"{min(w):.3f}", f"{min(wc):.3f}", f"{min(r):.3f}", f"{min(rc):.3f}", f"{size:.1f}"
        )
    shutil.rmtree(work)
    console.print(table)


def bench_convert(raw: Path, work: Path, modes: list[str]) -> dict[str, dict]:
    from vla.data.lerobot import convert, lerobot_dataset_class

    lerobot_dataset_class()  # import lerobot before the CPU clock starts
    results = {}
    for mode in modes:
        out = work / f"dataset_{mode}"
        c0 = _cpu()
        report = convert(raw, out, repo_id=f"local/bench_{mode}", images=mode, overwrite=True)
        cpu = _cpu() - c0
        size = sum(p.stat().st_size for p in out.rglob("*") if p.is_file()) / 1e6
        results[mode] = {
            "episodes": report.episodes_written,
            "frames": report.frames,
            "seconds": round(report.seconds, 2),
            "frames_per_s": round(report.frames_per_s, 1),
            "cpu_seconds": round(cpu, 2),
            "dataset_mb": round(size, 1),
            "vcodec": report.vcodec,
            "timings_s": {k: round(v, 2) for k, v in report.timings.items()},
        }
    table = Table(title="vla convert (2 cameras per frame, verification included)")
    phases = ("read", "write", "finalize", "verify")
    for col in (
        "images",
        "episodes",
        "frames",
        "seconds",
        "frames/s",
        "CPU s",
        "MB",
        *[f"{p} s" for p in phases],
    ):
        table.add_column(col, justify="right")
    for mode, r in results.items():
        label = f"video ({r['vcodec']})" if mode == "video" else mode
        table.add_row(
            label,
            str(r["episodes"]),
            str(r["frames"]),
            f"{r['seconds']:.1f}",
            f"{r['frames_per_s']:.1f}",
            f"{r['cpu_seconds']:.1f}",
            f"{r['dataset_mb']:.1f}",
            *[f"{r['timings_s'].get(p, 0.0):.1f}" for p in phases],
        )
    console.print(table)
    return results


def _cpu() -> float:
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


def lerobot_act(dataset: Path, repo_id: str, work: Path, steps: int, batch_size: int) -> dict:
    """Train lerobot's ACTPolicy with ``lerobot-train`` (offline, CPU, small dims) on ``dataset``."""
    out = work / "lerobot_act"
    shutil.rmtree(out, ignore_errors=True)
    exe = Path(sys.executable).parent / "lerobot-train"
    cmd = [
        str(exe),
        f"--dataset.repo_id={repo_id}",
        f"--dataset.root={dataset}",
        "--dataset.video_backend=pyav",
        "--policy.type=act",
        "--policy.device=cpu",
        "--policy.push_to_hub=false",
        "--policy.pretrained_backbone_weights=null",
        "--policy.chunk_size=10",
        "--policy.n_action_steps=10",
        "--policy.dim_model=128",
        "--policy.dim_feedforward=512",
        f"--output_dir={out}",
        f"--steps={steps}",
        f"--batch_size={batch_size}",
        "--num_workers=0",
        "--log_freq=10",
        f"--save_freq={steps}",
        "--wandb.enable=false",
    ]
    env = dict(os.environ, HF_HUB_OFFLINE="1", HF_DATASETS_OFFLINE="1")
    console.print("[bold]" + " ".join(cmd))
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    log = proc.stdout + proc.stderr
    (work / "lerobot_act.log").write_text(log)
    losses = [(int(s), float(v)) for s, v in re.findall(r"step:(\d+)\S* .*?loss:([0-9.]+)", log)]
    ckpt = out / "checkpoints" / "last" / "pretrained_model"
    params = re.search(r"num_learnable_params=(\d+)", log)
    result = {
        "returncode": proc.returncode,
        "wall_s": round(wall, 1),
        "steps": steps,
        "batch_size": batch_size,
        "losses": losses,
        "checkpoint": str(ckpt) if ckpt.is_dir() else None,
        "learnable_params": int(params.group(1)) if params else None,
    }
    table = Table(title=f"lerobot ACTPolicy on {dataset}")
    table.add_column("item")
    table.add_column("value", justify="right")
    table.add_row("exit code", str(proc.returncode))
    table.add_row("steps x batch", f"{steps} x {batch_size}")
    table.add_row("learnable params", str(result["learnable_params"]))
    table.add_row("wall s (incl. startup)", f"{wall:.1f}")
    if losses:
        table.add_row(
            "loss first -> last",
            f"{losses[0][1]:.3f} (step {losses[0][0]}) -> {losses[-1][1]:.3f} (step {losses[-1][0]})",
        )
    table.add_row("checkpoint", str(result["checkpoint"]))
    console.print(table)
    if proc.returncode != 0:
        console.print(log[-4000:])
    return result


def bench_columns(dataset: Path, names: list[str]) -> dict:
    """Seconds to read whole columns of a converted dataset, as ``verify`` does, both ways side by side:
    ``vla.data.lerobot.table_column`` on the arrow table against the ``hf_dataset.with_format("numpy")[name]``
    read that ``verify`` used before session 22 (row by row inside ``datasets``); the arrays must agree."""
    from vla.data.lerobot import load_dataset, table_column

    if not (dataset / "meta" / "info.json").is_file():
        print(f"error: --columns {dataset} is not a LeRobot dataset (no meta/info.json); run `vla convert`")
        raise SystemExit(2)
    t0 = time.perf_counter()
    info = json.loads((dataset / "meta" / "info.json").read_text())
    ds = load_dataset(dataset, f"local/{dataset.name}")
    load_s = time.perf_counter() - t0
    hf = ds.hf_dataset.with_format("numpy")
    table = Table(title=f"column reads of {dataset} ({info['total_frames']} frames; load {load_s:.1f} s)")
    for col in ("column", "arrow s", "row by row s", "ratio"):
        table.add_column(col, justify="right")
    out: dict = {"frames": info["total_frames"], "load_s": round(load_s, 2), "columns": {}}
    for name in names:
        t0 = time.perf_counter()
        fast = table_column(ds.hf_dataset.data, name)
        t_fast = time.perf_counter() - t0
        t0 = time.perf_counter()
        slow = np.asarray(hf[name]) if fast.ndim == 1 else np.stack(hf[name])
        t_slow = time.perf_counter() - t0
        if not np.array_equal(fast, slow.reshape(fast.shape)):
            raise SystemExit(f"column {name}: the two reads disagree")
        out["columns"][name] = {"arrow_s": round(t_fast, 4), "row_by_row_s": round(t_slow, 2)}
        table.add_row(name, f"{t_fast:.3f}", f"{t_slow:.1f}", f"{t_slow / max(t_fast, 1e-9):.0f}x")
    console.print(table)
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--work", type=Path, default=Path("/tmp/vla_bench_convert"), help="scratch directory")
    ap.add_argument("--episodes", type=int, default=10)
    ap.add_argument("--frames", type=int, default=300)
    ap.add_argument("--size", type=int, default=128)
    ap.add_argument("--modes", nargs="+", default=["video", "png"], choices=["video", "png"])
    ap.add_argument("--hdf5", action="store_true", help="benchmark HDF5 compression instead of convert")
    ap.add_argument("--reps", type=int, default=3, help="repetitions for --hdf5 (best is reported)")
    ap.add_argument("--lerobot-act", action="store_true", help="train lerobot's ACT on the video dataset")
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--batch-size", type=int, default=8)
    ap.add_argument("--columns", type=Path, help="time verify's column reads on this converted dataset")
    ap.add_argument("--json", type=Path, help="also write the results here")
    args = ap.parse_args()
    if args.columns:
        results = bench_columns(args.columns.resolve(), ["episode_index", "observation.state"])
        if args.json:
            args.json.write_text(json.dumps(results, indent=2) + "\n")
        return 0

    args.work.mkdir(parents=True, exist_ok=True)
    raw = args.work / f"raw_{args.episodes}x{args.frames}_{args.size}"
    make_raw(raw, args.episodes, args.frames, args.size)
    results: dict = {"episodes": args.episodes, "frames": args.frames, "size": args.size}
    if args.hdf5:
        bench_hdf5(raw, args.reps)
        return 0
    if args.lerobot_act:
        dataset = args.work / "dataset_video"
        if not (dataset / "meta" / "info.json").is_file():
            bench_convert(raw, args.work, ["video"])
        results["lerobot_act"] = lerobot_act(
            dataset, "local/bench_video", args.work, args.steps, args.batch_size
        )
        ok = results["lerobot_act"]["returncode"] == 0 and results["lerobot_act"]["checkpoint"]
    else:
        results["convert"] = bench_convert(raw, args.work, args.modes)
        ok = True
    if args.json:
        args.json.write_text(json.dumps(results, indent=2) + "\n")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
