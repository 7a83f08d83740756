"""GRPO's must-show experiment: token BC checkpoint -> ``vla grpo`` -> greedy ``vla eval`` on disjoint seeds.

    .venv/bin/python scripts/bench_grpo.py --checkpoint runs/token_cup --task pick_red_cup \\
        --minutes 90 --iterations 60 --groups 8 --group-size 8 --workers 2 --episodes 100 --eval-every 10

Steps (each a real CLI run, so the numbers are what a user gets):

1. ``vla eval`` of the BC checkpoint, greedy (the token argmax), ``--episodes`` episodes from seed
   ``--eval-seed`` (default 100000: eval's default; GRPO's env seeds are all >= 1,000,000, see
   ``vla.train.grpo.group_seed``, so no evaluated scene is ever a training rollout). The experiment
   wants this baseline between 20% and 80% (a warning otherwise).
2. ``vla grpo`` from it for at most ``--iterations`` iterations and at most ``--minutes`` of wall time (the
   run is stopped with SIGINT at the limit). The last iteration finished when the limit struck is the
   run's last (``summary.json: iterations_done``): an iteration that completes during the stop is
   outside the budget and is neither evaluated nor selected (``iterations_after_limit`` counts them).
3. ``vla eval`` (same seeds, greedy) of every ``--eval-every``-th iteration's checkpoint and the last one
   (an eval already finished in ``<out>`` for the same checkpoint and seeds is reused, the baseline's
   and the validation evals' too).
4. With ``--val-seed V``: the BC checkpoint and every checkpoint of step 3 are also evaluated on the
   validation seeds V.. (``--val-episodes`` of them, default ``--episodes``; ``<out>/val_*``; disjoint
   from the test seeds and GRPO's), and the checkpoint
   with the best validation success is selected (early stopping, ties to the earliest iteration): its
   test success is the reported result (``summary.json: selected``). With ``--test selected`` only the
   selected checkpoint and the last one are evaluated on the test seeds (the selection reads validation
   alone, so this changes no result, only the time the evals take). ``--eval-only`` runs steps 1, 3 and 4
   over the finished run in ``--out`` without training (again with ``--test all``, it fills in the rest).
5. With ``--average K``: for every checkpoint of step 3 (iteration i), the uniform average of the weights
   of iterations max(1, i - K + 1)..i (``vla.policies.average_checkpoints``, written to
   ``<out>/averaged<K>/<i>``) is a candidate too. With ``--val-seed`` it is evaluated on the validation
   seeds and joins the selection (ties: the earliest iteration, the plain checkpoint before the
   average); an average is evaluated on the test seeds only when it is selected. Without ``--val-seed``
   every average is evaluated on the test seeds.

``--resume`` continues the GRPO run of an earlier call into the same ``--out`` (``vla grpo resume=true``:
its optimizer, RNG and last checkpoint) with ``--minutes`` as the budget of all segments together: the
earlier segments' wall time, read from ``<out>/summary.json``, is subtracted from the limit, and the
summary reports the total and each segment.

Writes ``<out>/summary.json`` (baseline and final success with Wilson 95% CIs, the gain in points, GRPO
wall time, commands), ``<out>/report.md`` and ``<out>/success_per_iteration.png`` (the sampled rollouts'
success per iteration from ``metrics.jsonl`` and the greedy eval points with their CIs). Extra
``--set key=value`` overrides go to both grpo and eval (e.g. ``--set sim.image_size=64``).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from _benchenv import ROOT, VLA, run, setup, usage_error  # noqa: E402

setup()

from rich.console import Console  # noqa: E402
from rich.table import Table  # noqa: E402

console = Console()


def _episodes(args: argparse.Namespace, seed: int | None) -> int:
    """Episodes of an eval on seeds ``seed``..: ``--val-episodes`` on the validation seeds, else
    ``--episodes``."""
    if seed is not None and seed == args.val_seed and args.val_episodes is not None:
        return args.val_episodes
    return args.episodes


def evaluate(ckpt: Path, out: Path, args: argparse.Namespace, seed: int | None = None) -> dict:
    """Greedy ``vla eval`` of ``ckpt`` into ``out`` on seeds ``seed``.. (default ``--eval-seed``)."""
    episodes = _episodes(args, seed)
    seed = args.eval_seed if seed is None else seed
    cmd = [
        *VLA,
        "eval",
        f"checkpoint={ckpt}",
        f"task={args.task}",
        f"episodes={episodes}",
        f"seed={seed}",
        f"workers={args.workers}",
        f"out={out}",
        "overwrite=true",
        *args.set,
    ]
    rc, _ = run(cmd)
    if rc != 0:
        raise SystemExit(f"eval of {ckpt} failed (exit {rc})")
    return _summary(ckpt, json.loads((out / "metrics.json").read_text()), args, " ".join(cmd))


def _rows(metrics: Path) -> list[dict]:
    """The complete lines of a GRPO ``metrics.jsonl``: each ends in a newline, so a line still being
    written (or cut by a kill) is left out."""
    text = metrics.read_text() if metrics.exists() else ""
    return [json.loads(line) for line in text.split("\n")[:-1] if line]


def _last_row(metrics: Path) -> int:
    """The iteration of the last complete line of a GRPO ``metrics.jsonl`` (0 when it has none yet). The
    run writes an iteration's line after its checkpoint, so that checkpoint is complete."""
    rows = _rows(metrics)
    return int(rows[-1]["iteration"]) if rows else 0


def averaged_checkpoint(run_dir: Path, it: int, window: int, out: Path) -> Path | None:
    """``<out>/averaged<window>/<it:06d>``: the weight average of the run's checkpoints of iterations
    max(1, it - window + 1)..it (those present; None when none is), reused when it already averages
    exactly those."""
    from vla.policies import average_checkpoints, read_meta
    from vla.policies.checkpoint import step_dir_name

    members = [run_dir / "checkpoints" / step_dir_name(i) for i in range(max(1, it - window + 1), it + 1)]
    members = [m.resolve() for m in members if m.exists()]
    if not members:
        return None
    dest = out / f"averaged{window}" / step_dir_name(it)
    if dest.exists() and read_meta(dest).get("averaged_from") == [str(m) for m in members]:
        return dest
    # an average of other members (a run that went on) is replaced
    return average_checkpoints(members, out / f"averaged{window}", step=it, overwrite=True)


def read_eval(ckpt: Path, done: Path, args: argparse.Namespace) -> dict:
    """The finished eval in ``done`` of the same checkpoint, seeds and episodes (checked against its
    config), summarized as ``evaluate`` does."""
    m = json.loads((done / "metrics.json").read_text())
    if not _same_eval(m, ckpt, args):
        cfg = m.get("config", {})
        raise SystemExit(
            f"--baseline-eval {done} evaluated {cfg.get('checkpoint')} with seed={cfg.get('seed')} "
            f"episodes={cfg.get('episodes')}, not {ckpt} with seed={args.eval_seed} episodes={args.episodes}"
        )
    return _reused(ckpt, done, m, args)


def _reused(ckpt: Path, done: Path, m: dict, args: argparse.Namespace) -> dict:
    console.print(f"[bold]reusing {done / 'metrics.json'}")
    return _summary(ckpt, m, args, f"(reused {done})")


def _same_eval(m: dict, ckpt: Path, args: argparse.Namespace, seed: int | None = None) -> bool:
    """Whether eval metrics ``m`` are of ``ckpt`` on seeds ``seed``.. (default ``--eval-seed``) and this
    run's episode count for those seeds."""
    cfg = m.get("config", {})
    return (
        cfg.get("seed") == (args.eval_seed if seed is None else seed)
        and cfg.get("episodes") == _episodes(args, seed)
        and Path(ROOT, str(cfg.get("checkpoint"))).resolve() == Path(ROOT, ckpt).resolve()
    )


def eval_once(ckpt: Path, out: Path, args: argparse.Namespace, seed: int | None = None) -> dict:
    """The finished eval in ``out`` when it is of this checkpoint on these seeds, else ``evaluate``."""
    done = out / "metrics.json"
    if done.exists():
        m = json.loads(done.read_text())
        if _same_eval(m, ckpt, args, seed):
            return _reused(ckpt, out, m, args)
    return evaluate(ckpt, out, args, seed)


def _summary(ckpt: Path, m: dict, args: argparse.Namespace, command: str) -> dict:
    t = m["tasks"][args.task] if args.task in m["tasks"] else m["overall"]
    return {
        "checkpoint": str(ckpt),
        "episodes": t["episodes"],
        "successes": t["successes"],
        "success_rate": t["success_rate"],
        "ci95": t.get("ci95"),
        "command": command,
    }


def plot(
    rows: list[dict],
    evals: dict[int, dict],
    path: Path,
    vals: dict[int, dict] | None = None,
    averaged: dict[int, dict] | None = None,
    window: int = 0,
) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    if rows:
        ax.plot(
            [r["iteration"] for r in rows],
            [r["success_rate"] for r in rows],
            ".-",
            alpha=0.6,
            label="sampled rollouts (T>0), per iteration",
        )
    its = sorted(evals)
    if its:
        sr = [evals[i]["success_rate"] for i in its]
        lo = [evals[i]["success_rate"] - (evals[i]["ci95"] or [0, 0])[0] for i in its]
        hi = [(evals[i]["ci95"] or [0, 0])[1] - evals[i]["success_rate"] for i in its]
        ax.errorbar(
            its, sr, yerr=[lo, hi], fmt="o-", capsize=3, label="greedy eval, test seeds (Wilson 95% CI)"
        )
    if vals:
        vi = sorted(vals)
        vr = [vals[i]["success_rate"] for i in vi]
        ax.plot(vi, vr, "s--", alpha=0.7, label="greedy eval, validation seeds")
    if averaged:
        ai = sorted(averaged)
        seeds = "validation" if vals else "test"
        ax.plot(
            ai,
            [averaged[i]["success_rate"] for i in ai],
            "^:",
            alpha=0.7,
            label=f"average of the last {window} iterations' weights, {seeds} seeds",
        )
    ax.set_xlabel("GRPO iteration")
    ax.set_ylabel("success rate")
    ax.set_ylim(-0.02, 1.02)
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--checkpoint", required=True, help="token BC checkpoint (run dir or step dir)")
    ap.add_argument("--task", default="pick_red_cup")
    ap.add_argument("--out", default="bench/grpo")
    ap.add_argument("--minutes", type=float, default=90.0, help="GRPO wall-clock limit")
    ap.add_argument("--iterations", type=int, default=60)
    ap.add_argument("--groups", type=int, default=8)
    ap.add_argument("--group-size", type=int, default=8)
    ap.add_argument("--temperature", type=float, default=1.0)
    ap.add_argument("--lr", type=float, default=2e-5)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--episodes", type=int, default=100, help="greedy eval episodes per checkpoint")
    ap.add_argument("--eval-seed", type=int, default=100000)
    ap.add_argument("--eval-every", type=int, default=0, help="also eval every K-th iteration (0: last only)")
    ap.add_argument(
        "--val-seed",
        type=int,
        default=None,
        help="also eval the BC and every evaluated checkpoint on --episodes validation seeds from this one "
        "(e.g. 200000) and select the checkpoint with the best validation success (ties: the earliest); "
        "the selected checkpoint's --eval-seed success is the reported result",
    )
    ap.add_argument(
        "--val-episodes",
        type=int,
        default=None,
        help="validation episodes per checkpoint (default: --episodes); more make the selection less noisy",
    )
    ap.add_argument(
        "--test",
        choices=("all", "selected"),
        default="all",
        help="which evaluated checkpoints also get the test-seed eval: all, or (with --val-seed) only the "
        "validation-selected one and the last",
    )
    ap.add_argument(
        "--last-iteration",
        type=int,
        default=None,
        help="the run's last iteration that counts (default: the last finished within --minutes, as "
        "recorded in summary.json); later checkpoints are neither evaluated nor selected",
    )
    ap.add_argument(
        "--eval-only",
        action="store_true",
        help="run no GRPO: evaluate the finished run in --out (its summary.json) again, e.g. with --val-seed",
    )
    ap.add_argument(
        "--average",
        type=int,
        default=0,
        metavar="K",
        help="also evaluate, at every evaluated iteration i, the average of the weights of iterations "
        "i-K+1..i (a candidate in the validation selection; 0: none)",
    )
    ap.add_argument("--set", action="append", default=[], help="extra override for grpo and eval")
    ap.add_argument("--grpo-set", action="append", default=[], help="extra override for grpo only")
    ap.add_argument(
        "--baseline-eval", type=Path, default=None, help="a finished eval dir of --checkpoint to reuse"
    )
    ap.add_argument(
        "--resume",
        action="store_true",
        help="continue the GRPO run in --out; --minutes then bounds all its segments together",
    )
    args = ap.parse_args()

    out = (ROOT / args.out).resolve() if not Path(args.out).is_absolute() else Path(args.out)
    run_dir = out / "grpo_run"
    segments: list[float] = []
    commands: list[str] = []
    earlier_evals: dict[int, dict] = {}
    if args.average < 0:
        usage_error(f"--average must be >= 0 (0: no averaged checkpoints), got {args.average}")
    if args.test == "selected" and args.val_seed is None:
        usage_error("--test selected needs --val-seed: without validation seeds nothing is selected")
    if args.resume and args.eval_only:
        usage_error("--resume and --eval-only exclude each other: pick one")
    if args.val_seed is not None:
        n_val = _episodes(args, args.val_seed)
        lo, hi = sorted([(args.eval_seed, args.episodes), (args.val_seed, n_val)])
        if lo[0] + lo[1] > hi[0]:
            usage_error(
                f"--val-seed {args.val_seed} (--val-episodes {n_val}) overlaps the test seeds "
                f"{args.eval_seed}..{args.eval_seed + args.episodes - 1}: pick validation seeds apart"
            )
    if args.resume or args.eval_only:
        flag = "--resume" if args.resume else "--eval-only"
        prev = out / "summary.json"
        if not prev.exists():
            usage_error(f"{flag}: {prev} does not exist; run once without {flag} first")
        old = json.loads(prev.read_text())
        segments = [float(x) for x in old.get("grpo_segments_seconds", [old["grpo_seconds"]])]
        commands = list(old.get("grpo_commands", [old["grpo_command"]]))
        earlier_evals = {int(k): v for k, v in old.get("evals", {}).items()}
    limit_s = 60.0 * args.minutes - sum(segments)
    if limit_s <= 0 and not args.eval_only:
        used = sum(segments) / 60
        usage_error(f"--resume: earlier segments used {used:.1f} of {args.minutes} minutes")

    out.mkdir(parents=True, exist_ok=True)
    console.rule("1. baseline: greedy eval of the BC checkpoint")
    ckpt = Path(args.checkpoint)
    if args.baseline_eval is not None:
        base = read_eval(ckpt, args.baseline_eval, args)
    else:
        base = eval_once(ckpt, out / "eval_bc", args)
    if not 0.2 <= base["success_rate"] <= 0.8:
        console.print(f"[yellow]baseline success {base['success_rate']:.2f} is outside [0.2, 0.8]")

    vals: dict[int, dict] = {}
    if args.val_seed is not None:
        vals[0] = eval_once(ckpt, out / "val_bc", args, args.val_seed)

    console.rule("2. GRPO" + (" (--eval-only: the finished run)" if args.eval_only else ""))
    grpo_cmd = [
        *VLA,
        "grpo",
        f"checkpoint={args.checkpoint}",
        f"task={args.task}",
        f"out={run_dir}",
        f"iterations={args.iterations}",
        f"groups={args.groups}",
        f"group_size={args.group_size}",
        f"temperature={args.temperature}",
        f"lr={args.lr}",
        f"seed={args.seed}",
        f"workers={args.workers}",
        "resume=true" if args.resume else "overwrite=true",
        *args.set,
        *args.grpo_set,
    ]
    metrics = run_dir / "metrics.jsonl"
    in_budget: list[int] = []  # the last iteration finished when the time limit struck
    if args.eval_only:
        rc = int(old.get("grpo_exit", 0))
        if "iterations_done" in old and "iterations_after_limit" in old:
            in_budget.append(int(old["iterations_done"]))
    else:
        rc, seg_s = run(grpo_cmd, limit_s=limit_s, on_limit=lambda: in_budget.append(_last_row(metrics)))
        segments.append(seg_s)
        commands.append(" ".join(grpo_cmd))
    grpo_s = sum(segments)
    rows = _rows(metrics)
    if not rows:
        raise SystemExit(f"GRPO finished no iteration (exit {rc})")
    last_it = rows[-1]["iteration"]
    if args.last_iteration is not None:
        if not 1 <= args.last_iteration <= last_it:
            usage_error(
                f"--last-iteration {args.last_iteration} is not among the run's iterations 1..{last_it}"
            )
        last_it = args.last_iteration
    elif in_budget:
        last_it = in_budget[0]
        if last_it < 1:
            raise SystemExit(f"GRPO finished no iteration within {args.minutes} minutes (exit {rc})")
    after_limit = sum(1 for r in rows if r["iteration"] > last_it)
    if after_limit:
        console.print(
            f"[yellow]{after_limit} iteration(s) after iteration {last_it} finished past the limit: ignored"
        )
    rows = [r for r in rows if r["iteration"] <= last_it]

    console.rule("3. greedy eval of GRPO checkpoints (same seeds)")
    from vla.policies.checkpoint import step_dir_name

    wanted = {last_it} | {it for it in earlier_evals if 0 < it <= last_it}  # and earlier segments' last
    if args.eval_every > 0:
        wanted |= {i for i in range(args.eval_every, last_it + 1, args.eval_every)}
    evals: dict[int, dict] = {0: base}
    for it in sorted(wanted):
        ck = run_dir / "checkpoints" / step_dir_name(it)
        if ck.exists():
            if args.test == "all" or it == last_it:
                evals[it] = eval_once(ck, out / f"eval_it{it:03d}", args)
            if args.val_seed is not None:
                vals[it] = eval_once(ck, out / f"val_it{it:03d}", args, args.val_seed)
    for it, e in earlier_evals.items():  # an earlier eval whose checkpoint is gone
        if it <= last_it:
            evals.setdefault(it, e)
    final = evals[last_it]
    gain = 100.0 * (final["success_rate"] - base["success_rate"])

    K = args.average
    avg_ckpts: dict[int, Path] = {}
    avg_vals: dict[int, dict] = {}
    avg_evals: dict[int, dict] = {}
    if K > 0:
        console.rule(f"4. averages of the last {K} iterations' weights")
        for it in sorted(i for i in evals if i > 0):
            ck = averaged_checkpoint(run_dir, it, K, out)
            if ck is None:
                continue
            avg_ckpts[it] = ck
            if args.val_seed is not None:
                avg_vals[it] = eval_once(ck, out / f"val_avg{K}_it{it:03d}", args, args.val_seed)
            else:
                avg_evals[it] = eval_once(ck, out / f"eval_avg{K}_it{it:03d}", args)

    selected = None
    if vals:
        # candidates (successes, -iteration, plain before averaged): ties go to the earliest, plain first
        pool = [(vals[i]["successes"], -i, 1, i) for i in vals]
        pool += [(avg_vals[i]["successes"], -i, 0, i) for i in avg_vals]
        _, _, plain, best = max(pool)
        n_val = _episodes(args, args.val_seed)
        if plain:
            if best not in evals:  # --test selected: its test eval comes only now
                ck = run_dir / "checkpoints" / step_dir_name(best)
                evals[best] = eval_once(ck, out / f"eval_it{best:03d}", args)
            val_best, test_best, name = vals[best], evals[best], f"iteration {best}"
        else:
            val_best = avg_vals[best]
            avg_evals[best] = eval_once(avg_ckpts[best], out / f"eval_avg{K}_it{best:03d}", args)
            test_best, name = avg_evals[best], f"the average of iterations {max(1, best - K + 1)}..{best}"
        selected = {
            "iteration": best,
            "averaged": not plain,
            "candidate": name,
            "rule": f"best validation success on seeds {args.val_seed}..{args.val_seed + n_val - 1} "
            "among the evaluated checkpoints and the BC start"
            + (f" and the averages of each one's last {K} iterations" if K > 0 else "")
            + " (ties: the earliest, a checkpoint before an average)",
            "validation": val_best,
            "test": test_best,
            "gain_points": 100.0 * (test_best["success_rate"] - base["success_rate"]),
        }
    summary = {
        "task": args.task,
        "baseline": base,
        "final": final,
        "gain_points": gain,
        "iterations_done": last_it,
        "iterations_after_limit": after_limit,
        "grpo_seconds": grpo_s,
        "grpo_segments_seconds": segments,
        "grpo_exit": rc,
        "grpo_command": commands[-1],
        "grpo_commands": commands,
        "evals": {str(k): v for k, v in evals.items()},
        "eval_seeds": f"{args.eval_seed}..{args.eval_seed + args.episodes - 1} (GRPO's are >= 1000000)",
    }
    if K > 0:
        summary["averaged"] = {
            "window": K,
            "checkpoints": {str(k): str(v) for k, v in avg_ckpts.items()},
            "validation": {str(k): v for k, v in avg_vals.items()},
            "evals": {str(k): v for k, v in avg_evals.items()},
        }
    if selected is not None:
        summary["validation"] = {str(k): v for k, v in vals.items()}
        summary["selected"] = selected
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    plot(rows, evals, out / "success_per_iteration.png", vals, avg_vals or avg_evals, K)
    lines = [
        f"# GRPO on {args.task}",
        "",
        f"- baseline (BC, greedy): {base['successes']}/{base['episodes']} = {base['success_rate']:.2f} "
        f"CI95 {base['ci95']}",
        f"- after {last_it} GRPO iterations ({grpo_s / 60:.1f} min"
        + (f" in {len(segments)} segments" if len(segments) > 1 else "")
        + (f"; {after_limit} later iteration(s) finished past the limit, ignored" if after_limit else "")
        + "): "
        f"{final['successes']}/{final['episodes']} = "
        f"{final['success_rate']:.2f} CI95 {final['ci95']}",
        f"- gain: {gain:+.1f} points",
        *(
            [
                f"- selected on validation: {selected['candidate']} ({selected['rule']}): "
                f"validation {selected['validation']['successes']}/{selected['validation']['episodes']}, "
                f"test {selected['test']['successes']}/{selected['test']['episodes']} "
                f"CI95 {selected['test']['ci95']}, gain {selected['gain_points']:+.1f} points"
            ]
            if selected
            else []
        ),
        "",
        "![success per iteration](success_per_iteration.png)",
        "",
        *(f"`{c}`" for c in commands),
    ]
    (out / "report.md").write_text("\n".join(lines) + "\n")

    table = Table(title=f"GRPO on {args.task} (greedy eval, seeds {summary['eval_seeds']})")
    avg_cols = [f"avg {K} validation"] if avg_vals else [f"avg {K} test"] if avg_evals else []
    for c in ("iteration", "success", "CI95", *(["validation"] if vals else []), *avg_cols):
        table.add_column(c, justify="right")
    for it in sorted(set(evals) | set(vals)):
        e, v = evals.get(it), vals.get(it)
        ci = (e and e["ci95"]) or [float("nan")] * 2
        table.add_row(
            str(it),
            f"{e['successes']}/{e['episodes']} = {e['success_rate']:.2f}" if e else "-",
            f"[{ci[0]:.2f}, {ci[1]:.2f}]" if e else "-",
            *([f"{v['successes']}/{v['episodes']}" if v else "-"] if vals else []),
            *(
                [f"{a['successes']}/{a['episodes']}" if (a := (avg_vals or avg_evals).get(it)) else "-"]
                if avg_cols
                else []
            ),
        )
    console.print(table)
    console.print(f"gain {gain:+.1f} points in {grpo_s / 60:.1f} min of GRPO; wrote {out / 'summary.json'}")
    if selected is not None:
        console.print(
            f"selected on validation: {selected['candidate']}, test gain "
            f"{selected['gain_points']:+.1f} points"
        )


if __name__ == "__main__":
    main()
