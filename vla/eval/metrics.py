"""Evaluation metrics: Wilson confidence intervals, per-episode records, aggregation and shard merging.

An eval run writes one :class:`EpisodeRecord` per episode to ``episodes.jsonl`` and the aggregate of
all of them to ``metrics.json`` (:func:`aggregate`). Shards of one run (``shard=i shards=n``) hold
disjoint episode indices; :func:`merge_records` joins them and the aggregate of the union is exactly the
aggregate of the unsharded run (every number is recomputed from the episode lines, including the
inference-latency percentiles, whose per-call samples each line carries).

Units: ``steps`` are control steps (``1 / fps`` s each), ``seconds`` wall-clock seconds, ``inference_ms``
wall-clock milliseconds per policy call.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from vla.errors import DataError

Z95 = 1.959963984540054
"""The two-sided 95% standard-normal quantile."""

METRICS_FILE = "metrics.json"
EPISODES_FILE = "episodes.jsonl"


def wilson_interval(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval (lo, hi) for ``successes`` out of ``n`` Bernoulli trials.

    ``z`` is the normal quantile (1.96 for 95%). ``n == 0`` gives the uninformative (0.0, 1.0). The bounds
    are exact at the edges: 0 successes give lo = 0, n successes give hi = 1.
    """
    successes, n = int(successes), int(n)
    if n < 0 or successes < 0 or successes > n:
        raise ValueError(f"wilson_interval needs 0 <= successes <= n, got {successes}/{n}")
    if n == 0:
        return 0.0, 1.0
    p = successes / n
    z2 = z * z
    denom = 1.0 + z2 / n
    center = (p + z2 / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / denom
    lo = 0.0 if successes == 0 else max(0.0, center - half)
    hi = 1.0 if successes == n else min(1.0, center + half)
    return lo, hi


@dataclass
class EpisodeRecord:
    """One evaluated episode (a line of ``episodes.jsonl``).

    index: the episode's index i in the run (its seed is ``seed0 + i``); task: the single task's name;
    seed: the episode seed; instruction: the text the policy was given; success; steps: control steps
    run; failure_mode: why it failed (None on success; names from ``vla.sim.tasks.FAILURE_MODES``);
    policy_calls: chunks predicted; inference_ms: wall-clock ms of each policy call; seconds: wall-clock
    seconds of the whole episode; video: path of its video relative to the run directory, or None;
    events: what happened to the other objects (object -> events); stats: the simulator's end-of-episode
    object statistics (metres, degrees); digest: SHA-1 of every predicted chunk's float32 bytes in call order
    (equal digests = bit-identical actions, the reproducibility check).
    """

    index: int
    task: str
    seed: int
    instruction: str
    success: bool
    steps: int
    failure_mode: str | None
    policy_calls: int = 0
    inference_ms: list[float] = field(default_factory=list)
    seconds: float = 0.0
    video: str | None = None
    events: dict[str, Any] = field(default_factory=dict)
    stats: dict[str, Any] = field(default_factory=dict)
    digest: str = ""

    def to_json(self) -> str:
        d = asdict(self)
        d["inference_ms"] = [round(float(v), 4) for v in self.inference_ms]
        d["seconds"] = round(float(self.seconds), 4)
        return json.dumps(d, sort_keys=False)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], source: str = EPISODES_FILE) -> EpisodeRecord:
        try:
            return cls(
                index=int(d["index"]),
                task=str(d["task"]),
                seed=int(d["seed"]),
                instruction=str(d["instruction"]),
                success=bool(d["success"]),
                steps=int(d["steps"]),
                failure_mode=None if d.get("failure_mode") is None else str(d["failure_mode"]),
                policy_calls=int(d.get("policy_calls", 0)),
                inference_ms=[float(v) for v in d.get("inference_ms", [])],
                seconds=float(d.get("seconds", 0.0)),
                video=d.get("video"),
                events=dict(d.get("events") or {}),
                stats=dict(d.get("stats") or {}),
                digest=str(d.get("digest", "")),
            )
        except (KeyError, TypeError, ValueError) as e:
            raise DataError(f"{source}: malformed episode line ({type(e).__name__}: {e})") from None


def percentile(values: Sequence[float], q: float) -> float | None:
    """The q-th percentile (0..100, linear interpolation) of ``values``, or None when empty."""
    if len(values) == 0:
        return None
    return float(np.percentile(np.asarray(values, dtype=np.float64), q))


def _rate(k: int, n: int) -> float:
    return k / n if n else 0.0


def _task_order(records: Sequence[EpisodeRecord], tasks: Sequence[str] | None) -> list[str]:
    order = list(tasks or [])
    for r in sorted(records, key=lambda r: r.index):
        if r.task not in order:
            order.append(r.task)
    return order


def aggregate(
    records: Iterable[EpisodeRecord],
    tasks: Sequence[str] | None = None,
    failure_modes: Sequence[str] = (),
    params: int | None = None,
) -> dict[str, Any]:
    """Aggregate episode records into the ``overall``, ``tasks`` and ``policy`` sections of metrics.json.

    tasks: the task names in report order (tasks without episodes are left out; tasks seen in the records
    but not listed are appended). failure_modes: names always present in each task's
    ``failure_modes`` counts (0 when unseen; others seen are added). params: the policy's parameter count.
    Rates are fractions in [0, 1]; ``ci95`` is the Wilson 95% interval; ``mean_steps`` is in control steps.
    """
    records = sorted(records, key=lambda r: r.index)
    order = _task_order(records, tasks)
    per_task: dict[str, Any] = {}
    all_modes: dict[str, int] = {m: 0 for m in failure_modes}
    for name in order:
        rs = [r for r in records if r.task == name]
        if not rs:
            continue
        k = sum(r.success for r in rs)
        modes = {m: 0 for m in failure_modes}
        for r in rs:
            if not r.success:
                mode = r.failure_mode or "unknown"
                modes[mode] = modes.get(mode, 0) + 1
                all_modes[mode] = all_modes.get(mode, 0) + 1
        lo, hi = wilson_interval(k, len(rs))
        per_task[name] = {
            "episodes": len(rs),
            "successes": k,
            "success_rate": _rate(k, len(rs)),
            "ci95": [lo, hi],
            "mean_steps": float(np.mean([r.steps for r in rs])),
            "failure_modes": modes,
        }
    n = len(records)
    k = sum(r.success for r in records)
    lo, hi = wilson_interval(k, n)
    rates = [t["success_rate"] for t in per_task.values()]
    overall = {
        "episodes": n,
        "successes": k,
        "success_rate": _rate(k, n),
        "ci95": [lo, hi],
        "mean_task_success_rate": float(np.mean(rates)) if rates else 0.0,
        "failure_modes": all_modes,
        "wrong_object_rate": _rate(all_modes.get("wrong_object", 0), n),
    }
    calls = [ms for r in records for ms in r.inference_ms]
    policy = {
        "params": params,
        "inference_ms_p50": percentile(calls, 50),
        "inference_ms_p95": percentile(calls, 95),
        "inference_ms_mean": float(np.mean(calls)) if calls else None,
        "calls_per_episode": float(np.mean([r.policy_calls for r in records])) if records else 0.0,
        "policy_calls": int(sum(r.policy_calls for r in records)),
        "episode_seconds_mean": float(np.mean([r.seconds for r in records])) if records else 0.0,
    }
    return {"overall": overall, "tasks": per_task, "policy": policy}


# ----------------------------------------------------------------------------------------------------
# Reading runs and merging shards


def read_episodes(path: Path | str) -> list[EpisodeRecord]:
    """The records of an ``episodes.jsonl`` file, in file order."""
    path = Path(path)
    if not path.is_file():
        raise DataError(f"{path} not found: is this an eval output directory?")
    out = []
    for i, line in enumerate(path.read_text().splitlines()):
        if not line.strip():
            continue
        try:
            d = json.loads(line)
        except json.JSONDecodeError as e:
            raise DataError(f"{path}:{i + 1}: not valid JSON ({e.msg})") from None
        out.append(EpisodeRecord.from_dict(d, f"{path}:{i + 1}"))
    return out


def episodes_jsonl(records: Iterable[EpisodeRecord]) -> str:
    """The text of an ``episodes.jsonl`` file (one JSON object per line, sorted by episode index)."""
    return "".join(r.to_json() + "\n" for r in sorted(records, key=lambda r: r.index))


def read_run(run_dir: Path | str) -> tuple[dict[str, Any], list[EpisodeRecord]]:
    """(metrics.json, episode records) of an eval output directory."""
    run_dir = Path(run_dir)
    mpath = run_dir / METRICS_FILE
    if not mpath.is_file():
        raise DataError(f"{mpath} not found: {run_dir} is not an eval output directory")
    try:
        metrics = json.loads(mpath.read_text())
    except json.JSONDecodeError as e:
        raise DataError(f"{mpath}: not valid JSON ({e.msg})") from None
    return metrics, read_episodes(run_dir / EPISODES_FILE)


SHARD_KEYS = (
    "shard",
    "shards",
    "out",
    "overwrite",
    "workers",
    "merge",
    "video",
    "video_episodes",
    "progress",
)
"""Config keys allowed to differ between the shards of one run (they do not change any episode)."""


def _comparable(config: Mapping[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in config.items() if k not in SHARD_KEYS}


def merge_records(
    runs: Sequence[tuple[str, Mapping[str, Any], Sequence[EpisodeRecord]]],
) -> list[EpisodeRecord]:
    """Join the episodes of several shards of one run: ``runs`` = [(name, metrics dict, records), ...].

    Refuses (DataError naming both) shards whose configs differ in anything but the shard/output keys
    (:data:`SHARD_KEYS`), and shards that share an episode index. Returns the records sorted by index.
    """
    if not runs:
        raise DataError("merge needs at least one eval output directory: merge=[dir1,dir2,...]")
    name0, m0, _ = runs[0]
    c0 = _comparable(m0.get("config", {}))
    seen: dict[int, str] = {}
    out: list[EpisodeRecord] = []
    for name, metrics, records in runs:
        c = _comparable(metrics.get("config", {}))
        if c != c0:
            diff = sorted(k for k in set(c) | set(c0) if c.get(k) != c0.get(k))
            raise DataError(f"{name} and {name0} are not shards of one run: their configs differ in {diff}")
        for r in records:
            if r.index in seen:
                raise DataError(
                    f"episode {r.index} is in both {seen[r.index]} and {name}: shards must not overlap"
                )
            seen[r.index] = name
            out.append(r)
    return sorted(out, key=lambda r: r.index)


def missing_indices(records: Sequence[EpisodeRecord], episodes: int) -> list[int]:
    """Episode indices in 0..episodes-1 that no record covers."""
    have = {r.index for r in records}
    return [i for i in range(int(episodes)) if i not in have]
