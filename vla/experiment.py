"""Experiments: an ordered list of stage runs (collect, convert, train, grpo, eval) in one YAML file.

An experiment (``configs/experiment/<name>.yaml``) names a ``root`` directory and ``stages``, each a
one-key mapping ``<stage>: {key: value, ...}`` of that stage's Hydra overrides. ``vla pipeline
experiment=<name>`` runs them in order, each as its own ``vla <stage>`` process, so the stages still pass
their artefacts through files on disk exactly as when a user types the commands. A rerun reuses what is
done:

- collect reruns (it is resumable: complete episodes are kept, so a finished collect only re-checks them);
- convert is skipped when its ``out`` holds a finished dataset (``meta/vla_convert.yaml``);
- train and grpo are skipped when ``out/checkpoints/last`` is at the requested ``steps`` / ``iterations``
  and resumed (``resume=true``) when it is behind;
- average is skipped when ``out`` holds its result (``out/average.yaml`` and ``out/last``);
- eval is skipped when ``out/metrics.json`` exists.

A train entry may also name ``nproc: N`` (N >= 2), a launch option rather than an override: the pipeline
then runs that stage under ``torchrun --standalone --nproc_per_node=N`` (PyTorch DDP, ``gloo`` on CPU),
so ``batch_size`` is per process and the effective batch is ``batch_size x N`` (``docs/scaling.md``).

Stage entries that share settings may write them once: a YAML anchor on the first (``- collect:
&collect``) and a merge key in the others (``<<: *collect``, then only the keys that differ); the stage
runs are the same as with every entry written out.

An experiment may list ``needs``: other experiments (``- experiment: <name>``, optionally ``only: [collect,
convert]``) whose outputs its stages read, such as their datasets or a start checkpoint. ``vla pipeline``
runs each as ``vla pipeline experiment=<name> only=[...]`` before its own stages (done stages are reused,
and a need's own needs run in turn; ``run_needs=false`` skips them), so one command rebuilds an experiment
from a bare checkout. A loop of needs is refused.

Every stage entry states its ``seed``; the pipeline's own ``seed`` is added to each, so ``seed=1`` gives
a whole independent replicate with the seeds of every stage shifted alike (collect and eval stay disjoint).
"""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from vla.errors import ConfigError, DataError
from vla.proc import die_with_parent

RUNNABLE = ("collect", "convert", "train", "grpo", "average", "eval")
"""Stages an experiment may contain, in the order a pipeline normally runs them."""

LAUNCHABLE = ("train",)
"""Stages whose entry may name ``nproc`` (data-parallel processes under torchrun)."""

_PLAIN = re.compile(r"^[\w./:@+\-]+$")


def format_value(v: Any) -> str:
    """A Python value as a Hydra override value: ``true``, ``null``, ``[a,b]``, quoted strings when needed."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if v is None:
        return "null"
    if isinstance(v, int | float):
        return repr(v)
    if isinstance(v, list | tuple):
        return "[" + ",".join(format_value(x) for x in v) + "]"
    if isinstance(v, dict):
        raise ConfigError(f"a dict value {v!r} cannot be one override: write its keys as key.sub: value")
    s = str(v)
    if _PLAIN.match(s) and s not in ("true", "false", "null"):
        return s
    return "'" + s.replace("\\", "\\\\").replace("'", "\\'") + "'"


def to_overrides(args: dict[str, Any], prefix: str = "") -> list[str]:
    """``{"task": "all", "sim": {"image_size": 64}}`` -> ``["task=all", "sim.image_size=64"]``, in order."""
    out: list[str] = []
    for k, v in args.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out += to_overrides(v, prefix=key + ".")
        else:
            out.append(f"{key}={format_value(v)}")
    return out


@dataclass
class StageRun:
    """One entry of an experiment: the stage name, its overrides (as a mapping) and its index."""

    index: int
    stage: str
    args: dict[str, Any]
    nproc: int = 1

    @property
    def label(self) -> str:
        return f"{self.index + 1}:{self.stage}"

    def get(self, key: str, default: Any = None) -> Any:
        return self.args.get(key, default)


def parse_stages(stages: Any, seed_offset: int = 0) -> list[StageRun]:
    """Validate an experiment's ``stages`` list; shift every stage's ``seed`` by ``seed_offset``."""
    if not isinstance(stages, list) or not stages:
        raise ConfigError("experiment.stages must be a non-empty list of `- <stage>: {overrides}` entries")
    runs = []
    for i, entry in enumerate(stages):
        if not isinstance(entry, dict) or len(entry) != 1:
            raise ConfigError(
                f"experiment stage {i + 1} must be one `<stage>: {{key: value}}` mapping, got {entry!r}"
            )
        ((stage, args),) = entry.items()
        if stage not in RUNNABLE:
            raise ConfigError(
                f"experiment stage {i + 1}: unknown stage {stage!r}; choose one of {', '.join(RUNNABLE)}"
            )
        args = dict(args or {})
        if "out" not in args:
            raise ConfigError(
                f"experiment stage {i + 1} ({stage}) has no out: every stage must name its output dir"
            )
        if "seed" not in args:
            raise ConfigError(
                f"experiment stage {i + 1} ({stage}) has no seed: "
                "state each stage's seed so runs are reproducible"
            )
        args["seed"] = int(args["seed"]) + int(seed_offset)
        nproc = _nproc(args.pop("nproc", 1), i, stage)
        runs.append(StageRun(i, stage, args, nproc))
    return runs


@dataclass
class Need:
    """An experiment this one needs first (its datasets, a start checkpoint): run as ``vla pipeline
    experiment=<experiment> only=[...]``, which reuses whatever of it is done. ``only`` empty: all of it."""

    experiment: str
    only: list[str]

    def argv(self, seed: int, dry_run: bool) -> list[str]:
        """The ``vla`` arguments of the pipeline run that provides it."""
        argv = ["pipeline", f"experiment={self.experiment}", f"seed={seed}"]
        if self.only:
            argv.append(f"only={format_value(self.only)}")
        return argv + (["dry_run=true"] if dry_run else [])


NEEDS_CHAIN_ENV = "VLA_PIPELINE_CHAIN"
"""The experiments whose needs are being run, outermost first (comma-separated), to refuse a loop."""

NEEDS_DONE_ENV = "VLA_PIPELINE_NEEDS_DONE"
"""A file, shared by one tree of pipelines, of the needs already run (``<experiment> <stage,...|*>`` per
line), so a need that two experiments share runs once per command."""


def need_done(done_file: str | Path, need: Need) -> bool:
    """Whether ``done_file`` records ``need`` (or the same experiment with all of its ``only``)."""
    try:
        lines = Path(done_file).read_text().splitlines()
    except FileNotFoundError:
        return False
    for line in lines:
        name, _, stages = line.partition(" ")
        if name == need.experiment and (
            stages == "*" or (need.only and set(need.only) <= set(stages.split(",")))
        ):
            return True
    return False


def record_need(done_file: str | Path, need: Need) -> None:
    """Append ``need`` to ``done_file`` (see :data:`NEEDS_DONE_ENV`)."""
    with open(done_file, "a", encoding="utf-8") as f:
        f.write(f"{need.experiment} {','.join(need.only) or '*'}\n")


def parse_needs(needs: Any, name: str, experiments: list[str]) -> list[Need]:
    """Validate an experiment's ``needs`` list (``- experiment: <name>`` with an optional ``only``)."""
    if needs is None:
        return []
    if not isinstance(needs, list):
        raise ConfigError(f"experiment {name}: needs must be a list of `- experiment: <name>` entries")
    out = []
    for i, entry in enumerate(needs):
        if not isinstance(entry, dict) or set(entry) - {"experiment", "only"} or "experiment" not in entry:
            raise ConfigError(
                f"experiment {name}: need {i + 1} must be `{{experiment: <name>, only: [stage, ...]}}`, "
                f"got {entry!r}"
            )
        other, only = str(entry["experiment"]), list(entry.get("only") or [])
        if other not in experiments:
            raise ConfigError(
                f"experiment {name}: need {i + 1} names unknown experiment {other!r}; "
                "it must be a file of configs/experiment/"
            )
        if other == name:
            raise ConfigError(f"experiment {name}: need {i + 1} names the experiment itself; remove it")
        for stage in only:
            if stage not in RUNNABLE:
                raise ConfigError(
                    f"experiment {name}: need {i + 1} ({other}) only={stage!r}: "
                    f"choose among {', '.join(RUNNABLE)}"
                )
        out.append(Need(other, only))
    return out


def _nproc(value: Any, i: int, stage: str) -> int:
    """A stage entry's ``nproc``: an int >= 1, and above 1 only for the stages in ``LAUNCHABLE``."""
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ConfigError(
            f"experiment stage {i + 1} ({stage}): nproc={value!r} is invalid: give a whole number >= 1"
        )
    if value > 1 and stage not in LAUNCHABLE:
        raise ConfigError(
            f"experiment stage {i + 1} ({stage}): nproc={value} is only for {', '.join(LAUNCHABLE)} "
            "stages (data-parallel training); remove it"
        )
    return value


def _last_step(out: Path) -> int | None:
    meta = out / "checkpoints" / "last" / "meta.json"
    if not meta.is_file():
        return None
    try:
        return int(json.loads(meta.read_text())["step"])
    except (ValueError, KeyError, json.JSONDecodeError) as ex:
        raise DataError(
            f"{meta} is unreadable ({ex}); delete {out} or pass overwrite=true to that stage"
        ) from None


def plan(run: StageRun) -> tuple[str, list[str]]:
    """What to do for one stage: ``("run" | "resume" | "reuse", extra overrides)``."""
    out = Path(str(run.args["out"]))
    if run.stage == "convert":
        return ("reuse", []) if (out / "meta" / "vla_convert.yaml").is_file() else ("run", [])
    if run.stage == "eval":
        return ("reuse", []) if (out / "metrics.json").is_file() else ("run", [])
    if run.stage == "average":
        return ("reuse", []) if (out / "average.yaml").is_file() and (out / "last").exists() else ("run", [])
    if run.stage in ("train", "grpo"):
        step = _last_step(out)
        if step is None:
            return "run", []
        want_key = "steps" if run.stage == "train" else "iterations"
        want = run.get(want_key)
        if want is not None and step >= int(want):
            return "reuse", []
        return "resume", ["resume=true"]
    return "run", []  # collect: resumable by itself


def stage_argv(run: StageRun, extra: list[str]) -> list[str]:
    """The ``vla`` arguments of one stage run: ``[stage, key=value, ..., *extra]``."""
    return [run.stage, *to_overrides(run.args), *extra]


def torchrun_args(nproc: int) -> list[str]:
    """Interpreter arguments that run what follows as ``nproc`` processes under ``torch.distributed.run``
    (torchrun, one node); none for one process."""
    if nproc <= 1:
        return []
    return ["-m", "torch.distributed.run", "--standalone", f"--nproc_per_node={nproc}"]


def launch_prefix(nproc: int) -> list[str]:
    """The command before ``<stage> key=value ...``: ``-m vla.cli`` for one process, under torchrun
    (:func:`torchrun_args`) for ``nproc`` > 1; run with this interpreter."""
    return [*torchrun_args(nproc), "-m", "vla.cli"]


def shown_command(argv: list[str], nproc: int = 1) -> list[str]:
    """The stage's command as a user types it: ``vla <argv>``, or ``torchrun ... -m vla.cli <argv>``."""
    if nproc <= 1:
        return ["vla", *argv]
    return ["torchrun", *launch_prefix(nproc)[2:], *argv]


def run_stage_process(argv: list[str], nproc: int = 1) -> int:
    """``vla <argv>`` as its own process (this interpreter; under torchrun with ``nproc`` > 1); its exit
    code.

    The stage dies with the pipeline: SIGTERM to the pipeline is passed on to it (and waited for), and
    a pipeline killed outright takes it down too (``vla.proc.die_with_parent``), so no orphaned stage
    goes on using the machine or writing into the experiment.
    """
    parent = os.getpid()
    proc = subprocess.Popen(
        [sys.executable, *launch_prefix(nproc), *argv], preexec_fn=lambda: die_with_parent(parent)
    )

    received: list[int] = []

    def forward(signum: int, frame: Any) -> None:
        received.append(signum)
        proc.send_signal(signum)

    previous = signal.signal(signal.SIGTERM, forward)
    try:
        rc = proc.wait()
        if received:  # the pipeline itself was told to stop: stop after the stage has
            raise SystemExit(128 + received[0])
        return rc
    finally:
        signal.signal(signal.SIGTERM, previous)
        if proc.poll() is None:  # e.g. Ctrl-C in the pipeline: the stage got it too; give it a moment
            try:
                proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()


def eval_rows(runs: list[StageRun]) -> list[dict[str, Any]]:
    """One row per (eval stage, task) from each eval's ``metrics.json``."""
    rows = []
    for r in runs:
        if r.stage != "eval":
            continue
        path = Path(str(r.args["out"])) / "metrics.json"
        if not path.is_file():
            continue
        m = json.loads(path.read_text())
        results = [*m.get("tasks", {}).items(), ("overall", m.get("overall", {}))]
        for task, t in results:
            rows.append(
                {
                    "eval": str(r.args["out"]),
                    "task": task,
                    **{k: t.get(k) for k in ("episodes", "successes", "success_rate", "ci95")},
                }
            )
    return rows
