"""``make bench``: every performance number of the project in one run, with the comparisons side by side.

    .venv/bin/python scripts/bench.py            # short mode (make bench): under 15 min on 2 cores
    .venv/bin/python scripts/bench.py --full     # longer timed loops, more episodes
    .venv/bin/python scripts/bench.py --only sim latency

Runs each benchmark script of ``scripts/`` in its own process (one at a time, so none shares the CPU with
another) and the real ``vla eval``; keeps their raw JSON under ``bench/raw/``; writes ``bench/results.json``
and ``bench/results.md``: physics steps/s, render fps per camera, env steps/s 1 and 2 processes, collect
episodes/min (1 and 2 workers), convert frames/s, train samples/s (ours vs lerobot's ACTPolicy, matched),
the CPU dropout against ``F.dropout`` (the op and a multi-task ACT update), batch-1 inference latency
p50/p95 (ours fp32, ours int8, lerobot's ACT), eval episodes/min; each comparison as a ratio measured in
the same run, and a description of the machine.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _benchenv import ROOT, machine, setup

setup()
PY = sys.executable


def sections(raw: Path, full: bool, scratch: Path) -> dict[str, list[str]]:
    """The command of each section (its JSON goes to ``raw/<name>.json``)."""
    s = not full
    return {
        "sim": [
            PY,
            "scripts/bench_sim.py",
            "--out",
            str(raw / "sim.json"),
            "--overwrite",
            *(["--steps", "300", "--frames", "150"] if s else []),
        ],
        "collect": [
            PY,
            "scripts/bench_collect.py",
            "--episodes",
            "10" if s else "40",
            "--out",
            str(raw / "collect.json"),
        ],
        "convert": [
            PY,
            "scripts/bench_convert.py",
            "--episodes",
            "4" if s else "10",
            "--frames",
            "150" if s else "300",
            "--modes",
            "video",
            "--work",
            str(scratch / "convert"),
            "--json",
            str(raw / "convert.json"),
        ],
        "train": [
            PY,
            "scripts/bench_train.py",
            "--work",
            str(scratch / "train"),
            "--steps",
            "8" if s else "25",
            "--warmup",
            "3" if s else "5",
            "--rounds",
            "1" if s else "2",
            "--skip-policies",
            "--lerobot-workers",
            "0",
            *(["--episodes", "2", "--frames", "100"] if s else []),
            "--json",
            str(raw / "train.json"),
        ],
        "dropout": [
            PY,
            "scripts/bench_dropout.py",
            "--chunks",
            *(["10", "50"] if s else ["10", "30", "50"]),
            "--iters",
            "6" if s else "15",
            "--json",
            str(raw / "dropout.json"),
        ],
        "latency": [
            PY,
            "scripts/bench_policies.py",
            "--sizes",
            "64",
            "--threads",
            "1",
            "--iters",
            "100" if s else "300",
            "--lerobot-latency",
            "--out",
            str(raw / "latency.json"),
        ],
        "eval": [
            PY,
            "-m",
            "vla.cli",
            "eval",
            "checkpoint=expert",
            "task=all",
            f"episodes={10 if s else 40}",
            "workers=2",
            "seed=100000",
            "progress=false",
            f"out={scratch / 'eval'}",
            "overwrite=true",
        ],
    }


def headline(name: str, raw: Path, scratch: Path) -> dict:
    """The numbers of one section, from its raw output."""
    if name == "eval":
        m = json.loads((scratch / "eval" / "metrics.json").read_text())
        return {
            "episodes": m["overall"]["episodes"],
            "success_rate": m["overall"]["success_rate"],
            "episodes_per_min": m["policy"]["episodes_per_min"],
        }
    d = json.loads((raw / f"{name}.json").read_text())
    if name == "sim":
        return {
            "physics_env_steps_per_s": d["physics"]["env_steps_per_s_wall"],
            "render_fps_head": d["render_fast"]["head"]["fps_wall"],
            "render_fps_wrist": d["render_fast"]["wrist"]["fps_wall"],
            "render_fps_head_full_meshes": d["render_fast_full_meshes"]["head"]["fps_wall"],
            "render_fps_wrist_full_meshes": d["render_fast_full_meshes"]["wrist"]["fps_wall"],
            "env_steps_per_s_1proc": d["env_1proc"]["env_steps_per_s_wall"],
            "env_steps_per_s_2proc": d["env_2proc"]["total_steps_per_s_wall"],
            "ratio_2proc_over_1proc": d["ratio_2proc_wall"],
            "breakdown_ms": d["env_1proc"]["breakdown_wall_ms"],
            "image_size": d["size"],
        }
    if name == "collect":
        runs = {r["workers"]: r for r in d["runs"]}
        out = {f"episodes_per_min_{w}w": r["episodes_per_min"] for w, r in runs.items()}
        if 1 in runs and 2 in runs:
            out["ratio_2w_over_1w"] = runs[2]["episodes_per_min"] / runs[1]["episodes_per_min"]
        out["per_episode_s_1w"] = runs.get(1, {}).get("per_episode_s")
        out["image_size"] = d["config"]["image_size"]
        return out
    if name == "convert":
        v = d["convert"]["video"]
        return {"frames_per_s": v["frames_per_s"], "frames": v["frames"], "seconds": v["seconds"]}
    if name == "train":
        r = d["rounds"][-1]
        return {
            "ours_samples_per_s": r["ours"]["amp=auto"]["samples_per_s"],
            "lerobot_samples_per_s": max(x["samples_per_s"] for x in r["lerobot"].values()),
            "ratio_ours_over_lerobot": d["ratio_amp_auto"],
            "ratio_ours_fp32_over_lerobot": d["ratio_amp_off"],
            "batch_size": d["batch_size"],
            "image_size": d["image_size"],
        }
    if name == "dropout":
        return {
            "rows": [
                {
                    **{key: r[key] for key in ("what", "chunk", "torch_ms", "ours_ms")},
                    "speedup": r["torch_ms"] / r["ours_ms"],
                }
                for r in d["rows"]
            ]
        }
    if name == "latency":
        lr = d["lerobot_latency"]
        rows = {r["policy"]: r for r in d["latency"]}
        out = {
            "act_resnet18_ours_fp32": lr["ours_fp32"],
            "act_resnet18_ours_int8": lr.get("ours_int8"),
            "act_resnet18_lerobot_predict_action_chunk": lr["lerobot_predict_action_chunk"],
            "act_resnet18_lerobot_select_action": lr["lerobot_select_action"],
            "ratio_lerobot_over_ours_fp32": lr["ratio_lerobot_over_ours_fp32_p50"],
            "image_size": lr["image_size"],
            "jit": lr.get("jit"),
        }
        for p, r in rows.items():
            out[f"{p}_cpu_config"] = {
                "params": r["params"],
                "fp32_p50_ms": r["fp32_p50_ms"],
                "fp32_p95_ms": r["fp32_p95_ms"],
                "int8_p50_ms": r.get("int8_p50_ms"),
                "int8_p95_ms": r.get("int8_p95_ms"),
                "int8_speedup": r.get("int8_speedup_p50"),
                "jit": r.get("jit"),
            }
        return out
    raise KeyError(name)


def markdown(res: dict) -> str:
    m = res["machine"]
    L = [
        "# vla benchmarks",
        "",
        f"`{res['command']}` ({res['mode']} mode, {res['seconds']['total'] / 60:.1f} min) on {m['cpu']}, "
        f"{m['cores']} cores, "
        f"{m['memory_mib']} MiB, {m['platform']}; Python {m['python']}, torch {m['torch']}, "
        f"mujoco {m['mujoco']}; "
        f"load average at start {m['loadavg']}.",
        "",
        "Every ratio compares two things measured in this same run.",
        "",
        "| measurement | value |",
        "|---|---|",
    ]

    def row(label: str, value, fmt: str = "{:.1f}") -> None:
        if value is not None:
            L.append(f"| {label} | {fmt.format(value)} |")

    h = res["results"]
    if "sim" in h:
        s = h["sim"]
        px = f"{s['image_size']} px"
        row("physics, env steps/s (16 substeps)", s["physics_env_steps_per_s"], "{:.0f}")
        row(f"render fps, head {px} (decimated)", s["render_fps_head"], "{:.0f}")
        row(f"render fps, wrist {px} (decimated)", s["render_fps_wrist"], "{:.0f}")
        row(f"render fps, head {px} (full meshes)", s["render_fps_head_full_meshes"], "{:.1f}")
        row(f"render fps, wrist {px} (full meshes)", s["render_fps_wrist_full_meshes"], "{:.1f}")
        row("env steps/s, both cameras, 1 process", s["env_steps_per_s_1proc"], "{:.0f}")
        row("env steps/s, both cameras, 2 processes", s["env_steps_per_s_2proc"], "{:.0f}")
        row("ratio 2 processes / 1", s["ratio_2proc_over_1proc"], "{:.2f}x")
    if "collect" in h:
        c = h["collect"]
        row(f"collect episodes/min, 1 worker ({c['image_size']} px)", c.get("episodes_per_min_1w"))
        row(f"collect episodes/min, 2 workers ({c['image_size']} px)", c.get("episodes_per_min_2w"))
        row("collect ratio 2 workers / 1", c.get("ratio_2w_over_1w"), "{:.2f}x")
    if "convert" in h:
        row("convert frames/s (video, verification included)", h["convert"]["frames_per_s"])
    if "train" in h:
        t = h["train"]
        row("train samples/s, ours (ACT resnet18, bf16 autocast)", t["ours_samples_per_s"], "{:.2f}")
        row("train samples/s, lerobot ACTPolicy (matched)", t["lerobot_samples_per_s"], "{:.2f}")
        row("train ratio ours / lerobot", t["ratio_ours_over_lerobot"], "{:.2f}x")
        row("train ratio ours fp32 / lerobot", t["ratio_ours_fp32_over_lerobot"], "{:.2f}x")
    if "dropout" in h:
        for r in h["dropout"]["rows"]:
            L.append(
                f"| dropout: {r['what']}, chunk {r['chunk']}, F.dropout / ours ms (speed-up) "
                f"| {r['torch_ms']:.1f} / {r['ours_ms']:.1f} ({r['speedup']:.2f}x) |"
            )
    if "latency" in h:
        lt = h["latency"]
        for label, key in (
            ("ours fp32", "act_resnet18_ours_fp32"),
            ("ours int8", "act_resnet18_ours_int8"),
            ("lerobot predict_action_chunk", "act_resnet18_lerobot_predict_action_chunk"),
            ("lerobot select_action", "act_resnet18_lerobot_select_action"),
        ):
            v = lt.get(key)
            if v and label.startswith("ours") and lt.get("jit") == "traced":
                label += " (traced graph)"
            if v:
                L.append(
                    f"| latency ACT-resnet18 {lt['image_size']} px, {label}, p50 / p95 ms "
                    f"| {v['p50']:.2f} / {v['p95']:.2f} |"
                )
        row("latency ratio lerobot / ours fp32 (p50)", lt["ratio_lerobot_over_ours_fp32"], "{:.2f}x")
        for k, v in lt.items():
            if k.endswith("_cpu_config"):
                how = ", traced graph" if v.get("jit") == "traced" else ""
                size = f"{v['params'] / 1e6:.2f}M params{how}"
                L.append(
                    f"| latency {k[:-11]} CPU config ({size}), fp32 p50 / p95 ms "
                    f"| {v['fp32_p50_ms']:.2f} / {v['fp32_p95_ms']:.2f} |"
                )
                if v.get("int8_p50_ms"):
                    L.append(
                        f"| latency {k[:-11]} CPU config, int8 p50 ms (speed-up) "
                        f"| {v['int8_p50_ms']:.2f} ({v['int8_speedup']:.2f}x) |"
                    )
    if "eval" in h:
        row("eval episodes/min (expert, 2 workers, 128 px)", h["eval"]["episodes_per_min"])
    for name, err in res.get("errors", {}).items():
        L.append(f"| {name} | failed: {err} |")
    return "\n".join(L) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--full", action="store_true", help="longer loops and more episodes (about 45 min here)")
    ap.add_argument(
        "--only", nargs="+", choices=["sim", "collect", "convert", "train", "dropout", "latency", "eval"]
    )
    ap.add_argument(
        "--out", type=Path, default=ROOT / "bench", help="results.json, results.md and raw/ go here"
    )
    args = ap.parse_args(argv)
    from rich.console import Console

    from vla.data.atomic import atomic_write_json, atomic_write_text

    console = Console()
    raw = args.out / "raw"
    raw.mkdir(parents=True, exist_ok=True)
    res: dict = {
        "command": "python scripts/bench.py " + " ".join(argv if argv is not None else sys.argv[1:]),
        "mode": "full" if args.full else "short",
        "machine": machine(),
        "results": {},
        "seconds": {},
    }
    env = dict(os.environ)  # with _benchenv's defaults
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    t_all = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="vla_bench_") as tmp:
        scratch = Path(tmp)
        cmds = sections(raw, args.full, scratch)
        for name, cmd in cmds.items():
            if args.only and name not in args.only:
                continue
            console.rule(f"[bold]{name}")
            t0 = time.perf_counter()
            rc = subprocess.call(cmd, cwd=ROOT, env=env)
            res["seconds"][name] = round(time.perf_counter() - t0, 1)
            if rc != 0:
                res.setdefault("errors", {})[name] = f"exit code {rc}: {' '.join(cmd[1:])}"
                continue
            res["results"][name] = headline(name, raw, scratch)
    res["seconds"]["total"] = round(time.perf_counter() - t_all, 1)
    atomic_write_json(args.out / "results.json", res)
    atomic_write_text(args.out / "results.md", markdown(res))
    console.print((args.out / "results.md").read_text())
    return 1 if res.get("errors") else 0


if __name__ == "__main__":
    raise SystemExit(main())
