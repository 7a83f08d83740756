"""``vla pipeline experiment=<name> [seed=<S>] [only=[stage,...]] [dry_run=true]``: run an experiment.

An experiment (``configs/experiment/<name>.yaml``, see :mod:`vla.experiment`) is an ordered list of stage
runs; each runs as its own ``vla <stage>`` process and a rerun reuses the stages already done.
``make demo`` is ``vla pipeline experiment=demo``. Writes ``<root>/pipeline.json`` (what ran, how long,
the eval results) and ends with one success table over every eval stage.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from vla.errors import ConfigError

HELP = "run an experiment (configs/experiment/): collect -> convert -> train -> eval, reusing finished stages"


@dataclass
class PipelineConfig:
    """name: the experiment's name; root: its output folder; stages: the ordered stage runs (each
    ``<stage>: {override: value}``); seed: added to every stage's seed (a replicate); only: run just these
    stage names (e.g. ``only=[eval]``); dry_run: print the commands without running them; needs: the
    experiments to run first (``- experiment: <name>``, optional ``only``; :mod:`vla.experiment`);
    run_needs: false skips them (``only`` selects this experiment's own stages, not its needs)."""

    name: str = "experiment"
    root: str = "data/experiments/experiment"
    stages: list[Any] = field(default_factory=list)
    needs: list[Any] = field(default_factory=list)
    seed: int = 0
    only: list[str] = field(default_factory=list)
    dry_run: bool = False
    run_needs: bool = True

    def __post_init__(self) -> None:
        from vla.experiment import RUNNABLE, parse_needs, parse_stages
        from vla.sim.config import group_names

        for s in self.only:
            if s not in RUNNABLE:
                raise ConfigError(f"only={s!r}: choose among {', '.join(RUNNABLE)}")
        parse_stages(self.stages, self.seed)  # validates
        parse_needs(self.needs, self.name, group_names("experiment"))


SCHEMA = PipelineConfig


def _table(rows: list[dict[str, Any]], title: str):
    from rich.table import Table

    t = Table(title=title)
    for col, just in (
        ("eval", "left"),
        ("task", "left"),
        ("episodes", "right"),
        ("successes", "right"),
        ("success", "right"),
        ("95% CI", "right"),
    ):
        t.add_column(col, justify=just)
    for r in rows:
        ci = r.get("ci95")
        rate = r.get("success_rate")
        t.add_row(
            r["eval"],
            r["task"],
            str(r.get("episodes")),
            str(r.get("successes")),
            "-" if rate is None else f"{100 * rate:.1f}%",
            "-" if not ci else f"[{100 * ci[0]:.0f}, {100 * ci[1]:.0f}]",
        )
    return t


def _run_needs(cfg: PipelineConfig, console: Any) -> list[dict[str, Any]]:
    """Run each needed experiment's pipeline (``vla pipeline experiment=<need> only=[...]``) in order."""
    import os
    import shlex
    import tempfile

    from vla.experiment import (
        NEEDS_CHAIN_ENV,
        NEEDS_DONE_ENV,
        need_done,
        parse_needs,
        record_need,
        run_stage_process,
        shown_command,
    )
    from vla.sim.config import group_names

    chain = [c for c in os.environ.get(NEEDS_CHAIN_ENV, "").split(",") if c]
    if cfg.name in chain:
        raise ConfigError(
            f"experiment needs loop: {' -> '.join([*chain, cfg.name])}; remove one of the needs"
        )
    needs = parse_needs(cfg.needs, cfg.name, group_names("experiment"))
    done_file = os.environ.get(NEEDS_DONE_ENV)
    owner = done_file is None  # the outermost pipeline keeps the record of needs run
    if owner:
        fd, done_file = tempfile.mkstemp(prefix="vla-needs-", suffix=".txt")
        os.close(fd)
    outcomes = []
    saved = {k: os.environ.get(k) for k in (NEEDS_CHAIN_ENV, NEEDS_DONE_ENV)}
    os.environ[NEEDS_CHAIN_ENV] = ",".join([*chain, cfg.name])
    os.environ[NEEDS_DONE_ENV] = done_file
    try:
        for need in needs:
            argv = need.argv(cfg.seed, cfg.dry_run)
            shown = shlex.join(shown_command(argv))
            console.rule(f"[bold]need {need.experiment}[/]")
            outcome = {
                "stage": f"need:{need.experiment}",
                "action": "reuse",
                "seconds": 0.0,
                "command": shown,
            }
            outcomes.append(outcome)
            if need_done(done_file, need) and not cfg.dry_run:
                console.print(f"{need.experiment}: run already by this command", highlight=False)
                continue
            console.print(shown, markup=False, highlight=False, soft_wrap=True)
            t0 = time.perf_counter()
            rc = run_stage_process(argv)
            outcome.update(action="dry_run" if cfg.dry_run else "run", exit_code=rc)
            outcome["seconds"] = round(time.perf_counter() - t0, 1)
            if rc != 0:
                console.print(
                    f"[red]error: the needed experiment {need.experiment} exited with code {rc}; fix it and "
                    f"rerun `vla pipeline experiment={cfg.name}` (finished stages are reused)[/]"
                )
                raise SystemExit(rc)
            record_need(done_file, need)
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
        if owner:
            Path(done_file).unlink(missing_ok=True)
    return outcomes


def run(cfg: PipelineConfig) -> dict[str, Any]:
    import shlex

    from rich.console import Console

    from vla.data.atomic import atomic_write_json
    from vla.experiment import eval_rows, parse_stages, plan, run_stage_process, shown_command, stage_argv

    console = Console()
    runs = parse_stages(cfg.stages, cfg.seed)
    selected = [r for r in runs if not cfg.only or r.stage in cfg.only]
    outcomes = []
    t_all = time.perf_counter()
    if cfg.run_needs and cfg.needs:
        outcomes += _run_needs(cfg, console)
    console.print(f"pipeline {cfg.name}: {len(selected)} of {len(runs)} stages -> {cfg.root}")
    for r in selected:
        action, extra = plan(r)
        argv = stage_argv(r, extra)
        shown = shlex.join(shown_command(argv, r.nproc))
        console.rule(f"[bold]{r.label}[/] {action}")
        console.print(shown, markup=False, highlight=False, soft_wrap=True)
        outcome = {
            "stage": r.label,
            "action": "dry_run" if cfg.dry_run else action,
            "seconds": 0.0,
            "command": shown,
        }
        outcomes.append(outcome)
        if cfg.dry_run or action == "reuse":
            continue
        t0 = time.perf_counter()
        rc = run_stage_process(argv, r.nproc)
        outcome.update(seconds=round(time.perf_counter() - t0, 1), exit_code=rc)
        if rc != 0:
            console.print(
                f"[red]error: stage {r.label} exited with code {rc}; fix it and rerun "
                f"`vla pipeline experiment={cfg.name}` (finished stages are reused)[/]"
            )
            raise SystemExit(rc)
    total = time.perf_counter() - t_all
    rows = eval_rows(runs)
    summary = {
        "name": cfg.name,
        "root": cfg.root,
        "seed": cfg.seed,
        "seconds": round(total, 1),
        "stages": outcomes,
        "eval": rows,
    }
    if not cfg.dry_run:
        Path(cfg.root).mkdir(parents=True, exist_ok=True)
        atomic_write_json(Path(cfg.root) / "pipeline.json", summary)
    from rich.table import Table

    st = Table(title=f"pipeline {cfg.name}: {total / 60:.1f} min")
    st.add_column("stage")
    st.add_column("action")
    st.add_column("seconds", justify="right")
    for o in outcomes:
        st.add_row(o["stage"], o["action"], f"{o['seconds']:.0f}")
    console.print(st)
    if rows:
        console.print(_table(rows, f"{cfg.name}: success"))
    return summary
