"""Eval wiring shared by ``vla eval`` and its shard merge: the in-worker episode handler (videos, latency
samples), episode records from rollout results, writing a run directory and merging shard directories.

Run directory (written under a temporary name and renamed into place when complete):
``metrics.json``, ``episodes.jsonl``, ``report.md``, ``success_rate.png``,
``videos/<task>_ep<i>_seed<s>.mp4``.
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from vla.data.atomic import atomic_dir, atomic_write_json, atomic_write_text
from vla.errors import DataError
from vla.eval.metrics import (
    EPISODES_FILE,
    METRICS_FILE,
    EpisodeRecord,
    aggregate,
    episodes_jsonl,
    merge_records,
    missing_indices,
    read_run,
)
from vla.eval.report import write_report

VIDEO_DIR = "videos"


def video_name(task: str, index: int, seed: int) -> str:
    """``videos/<task>_ep<index:06d>_seed<seed>.mp4`` (relative to the run directory)."""
    return f"{VIDEO_DIR}/{task}_ep{index:06d}_seed{seed}.mp4"


def video_indices(tasks_by_index: Sequence[str], per_task: int) -> list[int]:
    """The first ``per_task`` episode indices of each task (``tasks_by_index[i]`` = episode i's task)."""
    count: dict[str, int] = {}
    out = []
    for i, t in enumerate(tasks_by_index):
        if count.get(t, 0) < per_task:
            count[t] = count.get(t, 0) + 1
            out.append(i)
    return out


def chunk_digest(chunks: Iterable[Any]) -> str:
    """SHA-1 (hex) of the float32 bytes of every chunk, in order; equal digests = identical bits."""
    import hashlib

    import numpy as np

    h = hashlib.sha1()
    for c in chunks:
        h.update(np.ascontiguousarray(c, dtype=np.float32).tobytes())
    return h.hexdigest()


def finish_episode(result: Any, job: Any, run_dir: str, videos: Sequence[int] = (), fps: float = 30.0) -> Any:
    """In-worker handler (``vla.eval.harness:finish_episode``): write the episode's video when its index is
    in ``videos`` (into ``<run_dir>/videos/``), move the per-call latencies recorded by
    :class:`vla.eval.policies.TimedPolicy` into ``extra["inference_ms"]`` and return the result without
    frames or chunk records (cheap to send back); ``extra["digest"]`` = :func:`chunk_digest` of its chunks."""
    from vla.eval.video import write_episode_video

    ms = [c.info.get("inference_ms") for c in result.chunks]
    slim = result.without_arrays()
    slim.chunks = []
    slim.extra["inference_ms"] = [float(v) for v in ms if v is not None]
    slim.extra["digest"] = chunk_digest(c.chunk for c in result.chunks)
    if result.index in set(videos) and result.images.get("head") is not None and len(result.images["head"]):
        rel = video_name(result.task, result.index, result.seed)
        write_episode_video(
            Path(run_dir) / rel,
            result.images["head"],
            result.images.get("wrist"),
            result.instruction,
            result.success,
            result.failure_mode,
            fps=fps,
        )
        slim.extra["video"] = rel
    return slim


def record_from_result(result: Any) -> EpisodeRecord:
    """The :class:`EpisodeRecord` of a rollout ``EpisodeResult`` (after :func:`finish_episode`)."""
    return EpisodeRecord(
        index=int(result.index),
        task=str(result.task),
        seed=int(result.seed),
        instruction=str(result.instruction),
        success=bool(result.success),
        steps=int(result.steps),
        failure_mode=None if result.success else (result.failure_mode or "timeout"),
        policy_calls=int(result.policy_calls),
        inference_ms=list(result.extra.get("inference_ms", [])),
        seconds=float(result.timings.get("total", 0.0)),
        video=result.extra.get("video"),
        events=dict(result.events or {}),
        stats=dict(result.episode_stats or {}),
        digest=str(result.extra.get("digest", "")),
    )


def build_metrics(
    records: Iterable[EpisodeRecord],
    tasks: Sequence[str],
    config: Mapping[str, Any],
    policy_info: Mapping[str, Any],
    failure_modes: Sequence[str] = (),
    extra: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """metrics.json: :func:`~vla.eval.metrics.aggregate` with ``policy_info`` in ``policy`` and ``config``."""
    m = aggregate(records, tasks, failure_modes, params=policy_info.get("params"))
    m["policy"].update({k: v for k, v in policy_info.items() if k != "params"})
    m["config"] = dict(config)
    if extra:
        m.update(extra)
    return m


def write_run_files(run_dir: Path, metrics: Mapping[str, Any], records: Sequence[EpisodeRecord]) -> None:
    """Write metrics.json, episodes.jsonl, report.md and the chart into ``run_dir`` (each atomically)."""
    atomic_write_text(run_dir / EPISODES_FILE, episodes_jsonl(records))
    atomic_write_json(run_dir / METRICS_FILE, metrics)
    videos = [r.video for r in sorted(records, key=lambda r: r.index) if r.video]
    write_report(run_dir, metrics, videos)


def expand_dirs(patterns: Sequence[str]) -> list[str]:
    """Shard directories from ``patterns``: each entry as is, or its sorted glob matches when it holds
    ``*``, ``?`` or ``[`` (DataError when a pattern matches nothing)."""
    import glob

    out: list[str] = []
    for p in patterns:
        if any(ch in str(p) for ch in "*?["):
            hits = sorted(h for h in glob.glob(str(p)) if Path(h).is_dir())
            if not hits:
                raise DataError(f"merge pattern {p!r} matches no directory")
            out += hits
        else:
            out.append(str(p))
    return out


def merge_runs(dirs: Sequence[str], out: str, overwrite: bool = False) -> dict[str, Any]:
    """Merge eval shard directories (or glob patterns of them) into one run directory ``out``: the episode
    lines joined, every metric recomputed from them (so it equals the unsharded run's), the videos copied.
    Refuses shards of different runs, overlapping shards and shards that do not cover all of the run's
    episodes (DataError)."""
    dirs = expand_dirs(dirs)
    runs = []
    for d in dirs:
        metrics, records = read_run(d)
        runs.append((str(d), metrics, records))
    records = merge_records(runs)
    _, m0, _ = runs[0]
    config = dict(m0.get("config", {}))
    episodes = int(config.get("episodes", len(records)))
    missing = missing_indices(records, episodes)
    if missing:
        head = ", ".join(map(str, missing[:5])) + (" ..." if len(missing) > 5 else "")
        raise DataError(
            f"the shards {list(map(str, dirs))} cover {episodes - len(missing)} of {episodes} episodes "
            f"(missing {head}): pass every shard's directory"
        )
    config.update(shard=0, shards=1, out=str(out), merge=[str(d) for d in dirs])
    tasks = list(m0.get("tasks", {}))
    # the modes every task lists (the always-present ones; observed modes are added back by aggregate)
    mode_sets = [set(t.get("failure_modes", {})) for _, m, _ in runs for t in m.get("tasks", {}).values()]
    modes = sorted(set.intersection(*mode_sets)) if mode_sets else []
    policy_info = {k: v for k, v in m0.get("policy", {}).items() if k in ("params", "kind", "source")}
    metrics = build_metrics(
        records, tasks, config, policy_info, modes, extra={"shards": [str(d) for d in dirs]}
    )
    with atomic_dir(Path(out), overwrite=overwrite) as tmp:
        tmp.mkdir(parents=True)
        for d, _, recs in runs:
            for r in recs:
                if r.video and (Path(d) / r.video).is_file():
                    (tmp / r.video).parent.mkdir(parents=True, exist_ok=True)
                    shutil.copy2(Path(d) / r.video, tmp / r.video)
                elif r.video:
                    r.video = None
        write_run_files(tmp, metrics, records)
    return metrics


def load_metrics(run_dir: Path | str) -> dict[str, Any]:
    """``<run_dir>/metrics.json`` as a dict."""
    p = Path(run_dir) / METRICS_FILE
    try:
        return json.loads(p.read_text())
    except FileNotFoundError:
        raise DataError(f"{p} not found: not an eval output directory") from None
