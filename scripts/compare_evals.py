"""Compare eval runs on the same seeds, episode by episode (McNemar), overall, per task and by band.

    .venv/bin/python scripts/compare_evals.py \
        data/experiments/act_film_multi300_more_wise_target_edge/eval/randomized_ensemble0.1 \
        data/experiments/act_film_multi300_more/eval/randomized_ensemble0.1 [more runs ...] [--band 0.10]

The first run is compared with each of the others on the episodes both hold (the same task and seed,
so the same scene: ``vla.eval.compare``). For each pair: both runs' successes, ``won`` (the first run
succeeded where the other failed), ``lost``, McNemar's chi2 (continuity-corrected) and its exact two-sided
p, and how many episodes predicted bit-identical chunks in both (equal ``digest``: a rerun of the same
checkpoint shows all of them). When the condition draws targets beyond ``--band`` (metres, default 0.10;
``randomized``'s +-15 cm does, ``nominal``'s +-10 cm does not) the same counts are split by the target's
start offset from its nominal spot (max(|dx|, |dy|), world frame): the inner square below it, the band at
or beyond it. Per task rows follow. Runs of different conditions are refused (exit 2, one
line): the same seeds draw other scenes.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from _benchenv import setup, usage_error

setup()

from rich.console import Console  # noqa: E402
from rich.table import Table  # noqa: E402

from vla.errors import ConfigError, DataError  # noqa: E402
from vla.eval.compare import Pairing, load_runs, pair, scene, target_offset  # noqa: E402


def rows(a_name: str, b_name: str, pairs: list, offsets: dict, band: float) -> list[tuple[str, Pairing]]:
    """(label, Pairing) for all pairs, the inner square, the band and each task."""
    groups = {"all": pairs}
    if offsets:
        groups[f"inner (< {band:g} m)"] = [p for p in pairs if offsets[(p[0].task, p[0].seed)] < band]
        groups[f"band (>= {band:g} m)"] = [p for p in pairs if offsets[(p[0].task, p[0].seed)] >= band]
    for task in dict.fromkeys(p[0].task for p in pairs):
        groups[task] = [p for p in pairs if p[0].task == task]
    out = []
    for label, group in groups.items():
        if group:
            a, b = zip(*group, strict=True)
            out.append((label, pair(list(a), list(b), (a_name, b_name))[0]))
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument(
        "runs", type=Path, nargs="+", help="eval output directories (metrics.json, episodes.jsonl)"
    )
    p.add_argument("--band", type=float, default=0.10, help="band threshold (m) on the target's offset")
    args = p.parse_args(argv)
    if len(args.runs) < 2:
        usage_error("usage: scripts/compare_evals.py <run> <other run> [more runs] [--band 0.10]")
    if not args.band > 0:
        usage_error(f"--band must be > 0 metres, got {args.band}")
    try:
        runs = load_runs(args.runs)
        (a_name, condition, a_records), others = runs[0], runs[1:]
        offsets = {}
        if max(condition.position_jitter) > args.band:  # the condition draws targets in the band
            offsets = {
                (r.task, r.seed): target_offset(scene(r, condition), r.stats["target"]) for r in a_records
            }
        tables = []
        for b_name, _, b_records in others:
            _, pairs = pair(a_records, b_records, (a_name, b_name))
            tables.append((b_name, rows(a_name, b_name, pairs, offsets, args.band)))
    except (DataError, ConfigError, KeyError) as e:
        usage_error(str(e) if not isinstance(e, KeyError) else f"an episode record lacks {e}: rerun vla eval")
    console = Console(width=160)
    for b_name, table_rows in tables:
        t = Table(title=f"{a_name}\nagainst {b_name} ({condition.name})")
        for col in ("episodes", "this run", "other", "won", "lost", "chi2", "p", "identical"):
            t.add_column(col, justify="right")
        t.add_column("", justify="left")
        for label, s in table_rows:
            t.add_row(
                str(s.episodes), str(s.a_successes), str(s.b_successes), str(s.won), str(s.lost),
                f"{s.chi2:.1f}", f"{s.p:.3g}", str(s.identical), label,
            )  # fmt: skip
        console.print(t)
    return 0


if __name__ == "__main__":
    sys.exit(main())
