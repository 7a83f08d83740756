"""Training throughput: ``vla train policy=act`` against lerobot's ``lerobot-train --policy.type=act``.

    .venv/bin/python scripts/bench_train.py                          # build the dataset once, then measure
    .venv/bin/python scripts/bench_train.py --dataset <lerobot dir> --steps 30 --rounds 2 --json out.json

Both sides train on the same LeRobot dataset, each through its normal data path, with a matched ACT:
ResNet-18 backbone without pretrained weights (frozen batch norm in both), the same ``dim_model``,
heads, feed-forward width, encoder/decoder layers, CVAE (latent 32, 4 layers, KL weight 10), chunk
size, image size and batch size:

- ours: ``vla train policy=act policy.backbone=resnet18 ...`` (uint8 frame cache decoded once, numpy
  batches, default augmentation, ``amp=auto`` = bf16 autocast on CPUs with AMX-BF16; also ``amp=off``);
- lerobot: ``lerobot-train --policy.type=act ...`` (``LeRobotDataset`` + ``DataLoader`` decoding video
  per sample, as lerobot-train does), with ``--num_workers`` from ``--lerobot-workers`` (best is kept).

Samples/s are steady state: ours from the wall time between the per-update rows of ``metrics.jsonl``
after ``--warmup`` updates; lerobot's from its own ``updt_s + data_s`` averages over the log windows
after ``--warmup`` (its logging and bookkeeping between steps are not counted, in its favour). Because
a shared CPU makes wall time noisy, CPU seconds per update are reported too (ours: process CPU time
between the same rows; lerobot: CPU of its whole process tree, DataLoader workers included, of the
long run minus a ``--warmup``-step run, divided by ``--steps``). Rounds
alternate the two sides so that a changing machine load hits both; both use the same torch threads
(library defaults, or ``--threads N`` for both: on a CPU shared with other jobs, 1 thread per process
avoids the oversubscription stalls that 2 spinning OpenMP threads suffer). The dataset is ``--dataset`` or,
by default, rendered by the real environment (``scripts/bench_convert.py``'s scripted episodes) and
converted once with ``vla convert``'s ``convert``. Finally our act / token / tiny train at their CPU
configs (``configs/policy/*.yaml``) on the same dataset.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))  # scripts/: _benchenv, bench_convert
from _benchenv import ROOT, machine, setup  # noqa: E402

setup()

from rich.console import Console  # noqa: E402
from rich.table import Table  # noqa: E402

console = Console()
BIN = Path(sys.executable).parent


def ensure_dataset(args) -> Path:
    if args.dataset:
        return Path(args.dataset).resolve()
    out = args.work / f"dataset_{args.episodes}x{args.frames}_{args.size}"
    if (out / "meta" / "info.json").is_file():
        return out
    from bench_convert import make_raw

    from vla.data.lerobot import convert

    raw = args.work / f"raw_{args.episodes}x{args.frames}_{args.size}"
    make_raw(raw, args.episodes, args.frames, args.size)
    convert(raw, out, repo_id="local/bench_train", progress=True)
    return out


def arch_overrides(args) -> dict[str, object]:
    return {
        "dim_model": args.dim,
        "n_heads": args.heads,
        "dim_feedforward": args.ff,
        "n_encoder_layers": args.enc,
        "n_decoder_layers": 1,
        "latent_dim": 32,
        "n_vae_encoder_layers": 4,
        "kl_weight": 10.0,
        "dropout": 0.1,
    }


def run_ours(
    dataset: Path, out: Path, policy: str, overrides: list[str], steps: int, warmup: int, batch: int
) -> dict:
    """``vla train`` for ``steps`` updates; samples/s over updates (warmup, steps]."""
    shutil.rmtree(out, ignore_errors=True)
    cmd = [
        str(BIN / "vla"), "train", f"policy={policy}", f"dataset={dataset}", f"out={out}", f"steps={steps}",
        f"batch_size={batch}", "log_every=1", "save_every=0", "val_episodes=0", "wandb.mode=disabled",
        "progress=false", *overrides,
    ]  # fmt: skip
    if os.environ.get("OMP_NUM_THREADS"):
        cmd.append(f"threads={os.environ['OMP_NUM_THREADS']}")
    console.print("[bold]" + " ".join(cmd))
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        console.print(proc.stdout[-2000:] + proc.stderr[-3000:])
        raise SystemExit(f"vla train failed ({proc.returncode})")
    rows = [json.loads(x) for x in (out / "metrics.jsonl").read_text().splitlines()]
    times = {r["step"]: r["time_s"] for r in rows if "time_s" in r}
    cpu = {r["step"]: r["cpu_s"] for r in rows if "cpu_s" in r}
    summary = json.loads((out / "summary.json").read_text())
    rate = batch * (steps - warmup) / (times[steps] - times[warmup])
    cpu_step = (cpu[steps] - cpu[warmup]) / (steps - warmup)
    return {
        "samples_per_s": rate,
        "step_s": batch / rate,
        "cpu_s_per_step": cpu_step,
        "samples_per_cpu_s": batch / cpu_step,
        "wall_s": wall,
        "setup_s": summary["setup_seconds"],
        "amp": summary["amp"],
        "num_params": summary["num_params"],
        "final_loss": summary["train_loss"],
    }


def _children_cpu() -> float:
    """CPU seconds (user + system) of finished child processes and their waited-for descendants."""
    import resource

    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run_lerobot(dataset: Path, out: Path, args, workers: int, cpu_slope: bool = True) -> dict:
    """``lerobot-train --policy.type=act`` with the matched architecture; samples/s from its log.

    With ``cpu_slope`` a second, ``--warmup``-step run gives the CPU seconds per update (DataLoader
    workers included) as (CPU of the long run - CPU of the short run) / ``--steps``.
    """
    long = _lerobot_once(dataset, out, args, workers, args.warmup + args.steps)
    if cpu_slope:
        short = _lerobot_once(dataset, out.with_name(out.name + "_short"), args, workers, args.warmup)
        long["cpu_s_per_step"] = (long["cpu_s"] - short["cpu_s"]) / args.steps
        long["samples_per_cpu_s"] = args.batch / long["cpu_s_per_step"]
    return long


def _lerobot_once(dataset: Path, out: Path, args, workers: int, steps: int) -> dict:
    shutil.rmtree(out, ignore_errors=True)
    a = arch_overrides(args)
    repo_id = "local/bench_train"
    try:
        repo_id = json.loads((dataset / "meta" / "vla_sources.json").read_text())["repo_id"]
    except (OSError, KeyError, ValueError):
        pass
    cmd = [
        str(BIN / "lerobot-train"), f"--dataset.repo_id={repo_id}", f"--dataset.root={dataset}",
        "--dataset.video_backend=pyav", "--policy.type=act", "--policy.device=cpu",
        "--policy.push_to_hub=false",
        "--policy.vision_backbone=resnet18", "--policy.pretrained_backbone_weights=null",
        f"--policy.chunk_size={args.chunk}", f"--policy.n_action_steps={args.chunk}",
        f"--policy.dim_model={a['dim_model']}", f"--policy.n_heads={a['n_heads']}",
        f"--policy.dim_feedforward={a['dim_feedforward']}",
        f"--policy.n_encoder_layers={a['n_encoder_layers']}",
        f"--policy.n_decoder_layers={a['n_decoder_layers']}", f"--policy.latent_dim={a['latent_dim']}",
        f"--policy.n_vae_encoder_layers={a['n_vae_encoder_layers']}", f"--policy.kl_weight={a['kl_weight']}",
        f"--policy.dropout={a['dropout']}", f"--output_dir={out}", f"--steps={steps}",
        f"--batch_size={args.batch}", f"--num_workers={workers}", f"--log_freq={args.warmup}",
        "--save_checkpoint=false", "--wandb.enable=false",
    ]  # fmt: skip
    console.print("[bold]" + " ".join(cmd))
    env = dict(os.environ, HF_HUB_OFFLINE="1", HF_DATASETS_OFFLINE="1")
    t0, c0 = time.perf_counter(), _children_cpu()
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=ROOT)
    wall, cpu = time.perf_counter() - t0, _children_cpu() - c0
    log = proc.stdout + proc.stderr
    out.mkdir(parents=True, exist_ok=True)
    (out / "train.log").write_text(log)
    if proc.returncode != 0:
        console.print(log[-4000:])
        raise SystemExit(f"lerobot-train failed ({proc.returncode})")
    windows = [
        (int(s), float(u), float(d))
        for s, u, d in re.findall(r"step:(\d+)\S*\s.*?updt_s:([0-9.]+)\s+data_s:([0-9.]+)", log)
    ]
    params = re.search(r"num_learnable_params=(\d+)", log)
    if steps <= args.warmup:
        return {"cpu_s": cpu, "wall_s": wall}
    steady = [(u, d) for s, u, d in windows if s > args.warmup]
    if not steady:
        raise SystemExit(f"no lerobot log windows after step {args.warmup} in {out / 'train.log'}")
    updt = statistics.mean(u for u, _ in steady)
    data = statistics.mean(d for _, d in steady)
    return {
        "samples_per_s": args.batch / (updt + data),
        "step_s": updt + data,
        "update_s": updt,
        "data_s": data,
        "num_workers": workers,
        "wall_s": wall,
        "cpu_s": cpu,
        "num_params": int(params.group(1)) if params else None,
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dataset", help="a LeRobot dataset folder (default: render + convert one under --work)")
    ap.add_argument("--work", type=Path, default=Path("/tmp/vla_bench_train"))
    ap.add_argument("--episodes", type=int, default=4)
    ap.add_argument("--frames", type=int, default=150)
    ap.add_argument("--size", type=int, default=128, help="image size of the rendered dataset (pixels)")
    ap.add_argument("--steps", type=int, default=25, help="timed updates per run (after --warmup)")
    ap.add_argument("--warmup", type=int, default=5)
    ap.add_argument("--batch", type=int, default=8)
    ap.add_argument("--chunk", type=int, default=10)
    ap.add_argument("--dim", type=int, default=256)
    ap.add_argument("--heads", type=int, default=8)
    ap.add_argument("--ff", type=int, default=1024)
    ap.add_argument("--enc", type=int, default=4)
    ap.add_argument("--rounds", type=int, default=1, help="alternating lerobot/ours rounds")
    ap.add_argument(
        "--threads",
        type=int,
        default=0,
        help="torch CPU threads for both sides (OMP_NUM_THREADS; 0 = defaults)",
    )
    ap.add_argument("--lerobot-workers", type=int, nargs="+", default=[0, 2], help="DataLoader workers tried")
    ap.add_argument(
        "--policies-batch", type=int, default=32, help="batch of the act/token/tiny CPU-config runs"
    )
    ap.add_argument("--skip-policies", action="store_true", help="only the matched ACT comparison")
    ap.add_argument("--json", type=Path, default=ROOT / "bench" / "train.json")
    args = ap.parse_args()
    args.work.mkdir(parents=True, exist_ok=True)
    if args.threads > 0:  # both sides: lerobot-train reads it at startup, vla train gets threads= too
        os.environ["OMP_NUM_THREADS"] = str(args.threads)

    info = machine()
    dataset = ensure_dataset(args)
    meta = json.loads((dataset / "meta" / "info.json").read_text())
    size = meta["features"]["observation.images.head"]["shape"][:2]
    total = args.warmup + args.steps
    arch = arch_overrides(args)
    ours_overrides = [
        "policy.backbone=resnet18",
        "policy.pretrained_backbone=false",
        f"chunk_size={args.chunk}",
    ]
    ours_overrides += [f"policy.{k}={v}" for k, v in arch.items()]
    results: dict = {
        "machine": info,
        "dataset": {"path": str(dataset), "episodes": meta["total_episodes"], "frames": meta["total_frames"]},
        "image_size": size,
        "batch_size": args.batch,
        "architecture": {"backbone": "resnet18 (no pretrained weights)", "chunk_size": args.chunk, **arch},
        "rounds": [],
    }
    console.print(
        f"dataset {dataset}: {meta['total_episodes']} episodes, {meta['total_frames']} frames, {size}"
    )
    # Build our frame cache outside the timed runs (a first run does it once; later runs map it).
    run_ours(dataset, args.work / "ours_cache", "tiny", [f"chunk_size={args.chunk}"], 2, 1, 2)
    for r in range(args.rounds):
        rnd: dict = {"lerobot": {}, "ours": {}}
        for w in args.lerobot_workers:
            rnd["lerobot"][f"workers={w}"] = run_lerobot(dataset, args.work / f"lerobot_r{r}_w{w}", args, w)
        for amp in ("auto", "off"):
            rnd["ours"][f"amp={amp}"] = run_ours(
                dataset, args.work / f"ours_r{r}_{amp}", "act", ours_overrides + [f"amp={amp}"], total,
                args.warmup, args.batch,
            )  # fmt: skip
        best = max(v["samples_per_s"] for v in rnd["lerobot"].values())
        best_cpu = max(v["samples_per_cpu_s"] for v in rnd["lerobot"].values())
        for amp in ("auto", "off"):
            ours = rnd["ours"][f"amp={amp}"]
            rnd[f"ratio_amp_{amp}"] = ours["samples_per_s"] / best
            rnd[f"cpu_ratio_amp_{amp}"] = ours["samples_per_cpu_s"] / best_cpu
        results["rounds"].append(rnd)
    for key in ("ratio_amp_auto", "ratio_amp_off", "cpu_ratio_amp_auto", "cpu_ratio_amp_off"):
        results[key] = statistics.median(r[key] for r in results["rounds"])

    if not args.skip_policies:
        results["policies"] = {}
        for name in ("act", "token", "tiny"):
            results["policies"][name] = run_ours(
                dataset, args.work / f"cpu_{name}", name, [f"chunk_size={args.chunk}"], total, args.warmup,
                args.policies_batch,
            )  # fmt: skip
    results["machine"]["loadavg_end"] = [round(x, 2) for x in os.getloadavg()]

    table = Table(
        title=f"train samples/s, matched ACT (resnet18, dim {args.dim}), {size[0]}x{size[1]} px, "
        f"batch {args.batch}"
    )
    for col in ("round", "side", "samples/s", "s/update", "samples/CPU-s", "notes"):
        table.add_column(col, justify="left" if col in ("round", "side", "notes") else "right")
    for i, rnd in enumerate(results["rounds"]):
        for side, runs in (("lerobot-train", rnd["lerobot"]), ("vla train", rnd["ours"])):
            for k, v in runs.items():
                if side == "lerobot-train":
                    note = f"update {v['update_s']:.3f} s + data {v['data_s']:.3f} s"
                else:
                    note = f"amp {v['amp']}"
                note += f", {v['num_params'] / 1e6:.1f}M params"
                row = [
                    f"{v['samples_per_s']:.2f}",
                    f"{v['step_s']:.3f}",
                    f"{v.get('samples_per_cpu_s', 0):.2f}",
                ]
                table.add_row(str(i), f"{side} ({k})", *row, note)
        table.add_row(
            str(i),
            "ratio ours (amp=auto) / best lerobot",
            f"{rnd['ratio_amp_auto']:.2f}",
            "",
            f"{rnd['cpu_ratio_amp_auto']:.2f}",
            f"amp=off: {rnd['ratio_amp_off']:.2f} wall, {rnd['cpu_ratio_amp_off']:.2f} CPU",
        )
    console.print(table)
    if "policies" in results:
        t2 = Table(title=f"our policies at their CPU configs, batch {args.policies_batch}, amp=auto")
        for col in ("policy", "params", "samples/s", "s/update", "samples/CPU-s"):
            t2.add_column(col, justify="right")
        for name, v in results["policies"].items():
            t2.add_row(
                name,
                f"{v['num_params'] / 1e6:.2f}M",
                f"{v['samples_per_s']:.1f}",
                f"{v['step_s']:.3f}",
                f"{v['samples_per_cpu_s']:.1f}",
            )
        console.print(t2)
    console.print(
        f"median ratio ours/lerobot: {results['ratio_amp_auto']:.2f} samples/s (amp=auto), "
        f"{results['ratio_amp_off']:.2f} (amp=off); per CPU-second {results['cpu_ratio_amp_auto']:.2f} / "
        f"{results['cpu_ratio_amp_off']:.2f}"
    )
    console.print(
        f"machine: {info['cpu']}, {info['cores']} cores, "
        f"load {info['loadavg']} -> {results['machine']['loadavg_end']}"
    )
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(results, indent=2) + "\n")
    console.print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
