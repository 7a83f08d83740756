"""``vla collect task=<name|all> episodes=<N> seed=<S> out=<dir> workers=<W>``: expert demonstrations.

Episode i (0 <= i < N) uses seed S + i and, with ``task=all``, the (i mod 5)-th task of
``configs/task/all.yaml``. It is written to ``<out>/episode_<i:06d>.hdf5`` (``vla.data.episodes``; under
a temporary name, renamed when complete). Failed episodes are kept with ``success=false``.

Run directory:
- ``collect.json``: the hash of the episode-determining config (task(s), robot, condition, sim, seed,
  episodes, expert; not workers, shards, out, overwrite or compression) and that config itself;
  ``config.yaml``: the composed config of the run that created it. Every episode file stores the hash
  too (``config_hash`` attribute).
- ``summary.json`` = {"tasks": {task: {"episodes": n, "successes": k}}} over the run's files present,
  written atomically (under a lock, so concurrent shards never clobber it).

Resuming: rerunning the same command after an interruption (``kill -9`` included) keeps every episode
file that is complete (metadata check) and carries the run's hash, deletes stale temporaries and
redoes the rest, ending with exactly N files. A different config in an existing ``out`` is refused
(one line, exit 2) unless ``overwrite=true``, which re-collects this shard's episodes.

Shards: ``shard=s shards=n`` collects the episodes with i % n == s into the same ``out`` (e.g.
``vla collect -m shard=0,1 shards=2 ...``). Shards share the hash, so the union of all n shards is
exactly the unsharded run's N files, and any mix of sharded and unsharded runs resumes each other.
"""

from __future__ import annotations

import contextlib
import dataclasses
import fcntl
import hashlib
import json
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from vla.config.scene import SceneStageConfig
from vla.errors import ConfigError
from vla.expert.policy import ExpertConfig
from vla.keys import CAMERAS
from vla.rollout.driver import DriverConfig
from vla.rollout.noise import ActionNoiseConfig

HELP = "collect expert demonstrations as HDF5 episodes (resumable, parallel, shardable)"

META_NAME = "collect.json"
CONFIG_NAME = "config.yaml"
LOCK_NAME = ".collect.lock"


@dataclass
class CollectConfig(SceneStageConfig):
    """episodes: N (episode i uses seed ``seed + i``). out: the run directory. workers: processes
    (1 = in-process). overwrite: replace a run with a different config (and re-collect this shard).
    shard / shards: collect only the episodes with i % shards == shard. compression: image compression
    (``vla.data.episodes.COMPRESSIONS``). expert: the analytic expert's knobs. noise: DART noise on the
    executed action (:class:`vla.rollout.noise.ActionNoiseConfig`; ``noise.std=0`` is off, the default):
    the file's ``action`` stays the expert's label and ``executed_action`` records what ran.
    driver: a trained policy that drives each episode until a handover time while the expert labels
    every step (:class:`vla.rollout.driver.DriverConfig`, DAgger; ``driver.checkpoint`` empty is off,
    the default); the file's ``driven_steps`` counts the frames it drove. progress: show the bar."""

    episodes: int = 10
    out: str = "data/episodes"
    workers: int = 1
    overwrite: bool = False
    shard: int = 0
    shards: int = 1
    compression: str = "lzf"
    expert: ExpertConfig = field(default_factory=ExpertConfig)
    noise: ActionNoiseConfig = field(default_factory=ActionNoiseConfig)
    driver: DriverConfig = field(default_factory=DriverConfig)
    progress: bool = True

    def __post_init__(self) -> None:
        from vla.data.episodes import COMPRESSIONS

        self.check_run_fields()
        if not str(self.out).strip():
            raise ConfigError("out must name a directory, e.g. out=data/episodes")
        if self.compression not in COMPRESSIONS:
            raise ConfigError(f"compression must be one of {sorted(COMPRESSIONS)}, got {self.compression!r}")
        missing = [c for c in CAMERAS if c not in self.sim.cameras]
        if missing:
            raise ConfigError(f"collect records both cameras: sim.cameras must include {missing}")


SCHEMA = CollectConfig


# ----------------------------------------------------------------------------------------------------
# the run's identity


def episode_config(cfg: CollectConfig) -> dict[str, Any]:
    """The fields that determine the episodes' contents (JSON): what the config hash covers."""
    from vla.data.episodes import SCHEMA_VERSION
    from vla.sim.tasks import expand_tasks

    def plain(obj: Any) -> Any:
        return json.loads(json.dumps(dataclasses.asdict(obj), sort_keys=True))

    def task_fields(t: Any) -> dict[str, Any]:
        d = plain(t)
        d.pop("paraphrases", None)  # training-time phrasings: they do not change a demonstration
        return d

    sim = plain(cfg.sim)
    sim.pop("cache_dir", None)
    robot = plain(cfg.robot)
    if robot.get("collisions") == "model":
        robot.pop("collisions")  # the default: runs collected before the option existed keep their hash
    return {
        "schema_version": SCHEMA_VERSION,
        "episodes": int(cfg.episodes),
        "seed": int(cfg.seed),
        "task": cfg.task.name,
        "tasks": [task_fields(t) for t in expand_tasks(cfg.task)],
        "robot": robot,
        "condition": plain(cfg.condition),
        "sim": sim,
        "expert": plain(cfg.expert),
        # only when on, so that runs collected before noise existed keep their hash
        **({"noise": plain(cfg.noise)} if cfg.noise.enabled else {}),
        **({"driver": driver_fields(cfg)} if cfg.driver.enabled else {}),
    }


def driver_loader(cfg: CollectConfig) -> Any:
    """The :class:`vla.eval.policies.PolicyLoader` of ``driver.checkpoint`` (one torch thread per worker)."""
    from vla.eval.policies import PolicyLoader

    return PolicyLoader(
        checkpoint=cfg.driver.checkpoint, policy_format=cfg.driver.policy_format, num_threads=1
    )


def driver_fields(cfg: CollectConfig) -> dict[str, Any]:
    """The driver's part of the episode config: its settings and a digest of its checkpoint's files (new
    weights at the same path are a different run). Loads ``driver.checkpoint`` once and refuses it (one
    line) unless it fits the scene's cameras, image size, dims, robot and control rate."""
    d = cfg.driver
    fps = 1.0 / cfg.sim.control_dt
    loaded = driver_loader(cfg).load_fitting(list(cfg.sim.cameras), cfg.sim.image_size, cfg.robot.name, fps)
    source = Path(loaded.source)
    digest = hashlib.sha256()
    for f in sorted(p for p in source.iterdir() if p.is_file() and not p.name.startswith("train_state")):
        digest.update(f.name.encode())
        digest.update(f.read_bytes())
    return {
        "checkpoint_sha256": digest.hexdigest()[:16],
        "policy_format": d.policy_format,
        "executor": json.loads(json.dumps(dataclasses.asdict(d.executor), sort_keys=True)),
        "handover": list(d.handover),
        "episodes_fraction": d.episodes_fraction,
    }


def config_hash(fields: dict[str, Any]) -> str:
    """sha256 (first 16 hex digits) of the canonical JSON of ``fields``."""
    return hashlib.sha256(json.dumps(fields, sort_keys=True).encode("utf-8")).hexdigest()[:16]


def _flatten(d: Any, prefix: str = "") -> dict[str, Any]:
    if isinstance(d, dict):
        out: dict[str, Any] = {}
        for k, v in d.items():
            out.update(_flatten(v, f"{prefix}{k}."))
        return out
    if isinstance(d, list) and d and all(isinstance(v, dict) for v in d):
        out = {}
        for i, v in enumerate(d):
            out.update(_flatten(v, f"{prefix}{i}."))
        return out
    return {prefix[:-1]: d}


def describe_difference(old: dict[str, Any], new: dict[str, Any], limit: int = 3) -> str:
    """``key old -> new`` for the first ``limit`` differing leaves."""
    a, b = _flatten(old), _flatten(new)
    diffs = [
        f"{k} {a.get(k, '(none)')!r} -> {b.get(k, '(none)')!r}"
        for k in sorted(set(a) | set(b))
        if a.get(k) != b.get(k)
    ]
    more = f" (+{len(diffs) - limit} more)" if len(diffs) > limit else ""
    return ", ".join(diffs[:limit]) + more if diffs else "unknown difference"


@contextlib.contextmanager
def run_lock(out: Path) -> Iterator[None]:
    """An exclusive advisory lock on ``<out>/.collect.lock`` (serializes concurrent shards' setup and
    summary writes)."""
    with open(out / LOCK_NAME, "a+") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


def _read_meta(out: Path) -> dict[str, Any] | None:
    path = out / META_NAME
    if not path.exists():
        return None
    try:
        meta = json.loads(path.read_text(encoding="utf-8"))
        return meta if isinstance(meta, dict) else {}
    except (OSError, json.JSONDecodeError):
        return {}


def prepare_out(cfg: CollectConfig, fields: dict[str, Any], chash: str) -> Path:
    """Create or check ``out``: refuse a different config unless overwrite (ConfigError, one line)."""
    from omegaconf import OmegaConf

    from vla.data.atomic import atomic_write_json, atomic_write_text
    from vla.data.episodes import list_episodes

    out = Path(cfg.out)
    if out.exists() and not out.is_dir():
        raise ConfigError(f"out={out} is a file; choose a directory")
    out.mkdir(parents=True, exist_ok=True)
    with run_lock(out):
        meta = _read_meta(out)
        if meta is None and list_episodes(out) and not cfg.overwrite:
            raise ConfigError(
                f"{out} holds episode files but no {META_NAME}; "
                "pass overwrite=true to replace them or choose another out"
            )
        if meta is not None and meta.get("config_hash") != chash and not cfg.overwrite:
            old = meta.get("episode_config")
            what = describe_difference(old, fields) if isinstance(old, dict) else f"unreadable {META_NAME}"
            raise ConfigError(
                f"{out} holds a collect run with a different config ({what}); "
                "pass overwrite=true to replace it or choose another out"
            )
        if meta is None or meta.get("config_hash") != chash:
            atomic_write_json(out / META_NAME, {"config_hash": chash, "episode_config": fields})
            atomic_write_text(out / CONFIG_NAME, OmegaConf.to_yaml(OmegaConf.structured(cfg)))
    return out


# ----------------------------------------------------------------------------------------------------
# files


def _file_info(path: Path) -> dict[str, Any] | None:
    """Attributes of a complete episode file (metadata only), or None when it is not complete."""
    import h5py

    from vla.data.episodes import ACTION_DS, is_complete

    if not is_complete(path):
        return None
    try:
        with h5py.File(path, "r") as f:
            a = f.attrs

            def s(name: str) -> str:
                v = a.get(name, "")
                return v.decode() if isinstance(v, bytes) else str(v)

            return {
                "task": s("task"),
                "success": bool(a["success"]),
                "config_hash": s("config_hash"),
                "episode_index": int(a.get("episode_index", -1)),
                "steps": int(f[ACTION_DS].shape[0]),
            }
    except Exception:
        return None


def shard_indices(episodes: int, shard: int, shards: int) -> list[int]:
    """The episode indices of shard ``shard`` of ``shards``: i % shards == shard (disjoint; their union
    over all shards is range(episodes))."""
    return [i for i in range(int(episodes)) if i % int(shards) == int(shard)]


def plan_shard(cfg: CollectConfig, out: Path, chash: str) -> tuple[list[int], dict[int, dict[str, Any]]]:
    """Which of this shard's episodes must be (re)collected, and the kept ones' file attributes.

    Deletes this shard's incomplete or foreign files (and, with overwrite, all of them), every episode
    file with an index >= episodes, and temporaries of dead processes.
    """
    from vla.data.atomic import remove_stale_temps
    from vla.data.episodes import episode_index_of, episode_path, list_episodes

    remove_stale_temps(out)
    for p in list_episodes(out):
        if episode_index_of(p) >= cfg.episodes:
            p.unlink(missing_ok=True)
    todo: list[int] = []
    kept: dict[int, dict[str, Any]] = {}
    for i in shard_indices(cfg.episodes, cfg.shard, cfg.shards):
        path = episode_path(out, i)
        info = None if cfg.overwrite else _file_info(path)
        if info is not None and info["config_hash"] == chash and info["episode_index"] == i:
            kept[i] = info
        else:
            path.unlink(missing_ok=True)
            todo.append(i)
    return todo, kept


def write_result(
    result: Any, job: Any, out: str, robot: str, fps: float, config_hash: str, compression: str
) -> Any:
    """In-worker handler: write ``result``'s frames as ``<out>/episode_<index>.hdf5`` and return the
    result without them (``timings["write"]`` = seconds spent writing, ``extra["path"]``)."""
    from vla.data.episodes import Episode, episode_path, write_episode

    t0, c0 = time.perf_counter(), time.process_time()
    episode = Episode(
        task=result.task,
        instruction=result.instruction,
        success=result.success,
        seed=result.seed,
        fps=fps,
        robot=robot,
        action=result.actions,
        executed_action=result.executed_actions,
        state=result.states,
        images=result.images,
        randomization=result.randomization,
        episode_index=result.index,
        failure_mode=result.failure_mode or "",
        config_hash=config_hash,
        driven_steps=result.driven_steps,
    )
    path = write_episode(episode_path(out, result.index), episode, compression=compression, overwrite=True)
    slim = result.without_arrays()
    slim.timings["write"] = time.perf_counter() - t0
    slim.timings["cpu"] = slim.timings.get("cpu", 0.0) + time.process_time() - c0
    slim.extra["path"] = str(path)
    return slim


def run_files(out: Path, episodes: int, chash: str) -> dict[int, dict[str, Any]]:
    """index -> attributes of the run's complete files present in ``out`` (any shard)."""
    from vla.data.episodes import episode_index_of, list_episodes

    found = {}
    for p in list_episodes(out):
        i = episode_index_of(p)
        if i >= episodes:
            continue
        info = _file_info(p)
        if info is not None and info["config_hash"] == chash and info["episode_index"] == i:
            found[i] = info
    return found


def write_run_summary(out: Path, episodes: int, chash: str) -> dict[int, dict[str, Any]]:
    """Write ``summary.json`` from the run's files present (under the run lock); returns them."""
    from vla.data.episodes import TaskCounts, write_summary

    with run_lock(out):
        files = run_files(out, episodes, chash)
        counts: dict[str, list[int]] = {}
        for info in files.values():
            c = counts.setdefault(info["task"], [0, 0])
            c[0] += 1
            c[1] += int(info["success"])
        write_summary(out, {t: TaskCounts(n, k) for t, (n, k) in sorted(counts.items())})
    return files


# ----------------------------------------------------------------------------------------------------
# the stage


def run(cfg: CollectConfig) -> dict[str, Any]:
    from vla.rollout.executor import ExecutorConfig
    from vla.rollout.workers import EpisodeJob, PolicySpec, RolloutSpec, run_jobs
    from vla.sim.tasks import expand_tasks

    fields = episode_config(cfg)
    chash = config_hash(fields)
    out = prepare_out(cfg, fields, chash)
    todo, kept = plan_shard(cfg, out, chash)
    fps = 1.0 / cfg.sim.control_dt
    spec = RolloutSpec(
        sim=cfg.sim,
        robot=cfg.robot,
        task=cfg.task,
        condition=cfg.condition,
        policy=PolicySpec("expert", {"cfg": cfg.expert}),
        executor=ExecutorConfig(name="receding", replan_interval=None),  # the expert plans every step
        record=True,
        noise=cfg.noise,
        driver=cfg.driver if cfg.driver.enabled else None,
        driver_policy=(
            PolicySpec("vla.eval.policies:timed_policy", dataclasses.asdict(driver_loader(cfg)))
            if cfg.driver.enabled
            else None
        ),
        handler="vla.stages.collect:write_result",
        handler_options={
            "out": str(out),
            "robot": cfg.robot.name,
            "fps": fps,
            "config_hash": chash,
            "compression": cfg.compression,
        },
    )
    tasks = expand_tasks(cfg.task)  # episode i: tasks[i mod n] (= vla.sim.tasks.task_for_episode)
    jobs = [EpisodeJob(index=i, seed=cfg.seed + i, task=tasks[i % len(tasks)]) for i in todo]
    shard_note = f" shard {cfg.shard}/{cfg.shards}" if cfg.shards > 1 else ""
    print(
        f"collect{shard_note}: {len(jobs)} to run, {len(kept)} kept of {len(todo) + len(kept)} "
        f"({cfg.task.name}, {cfg.condition.name}, seed {cfg.seed}) -> {out}"
    )
    t0 = time.perf_counter()
    results = run_jobs(spec, jobs, workers=cfg.workers, progress=cfg.progress, description="collect")
    wall = time.perf_counter() - t0
    files = write_run_summary(out, cfg.episodes, chash)
    mine = {i: files[i] for i in shard_indices(cfg.episodes, cfg.shard, cfg.shards) if i in files}
    report = summarize_run(mine, results, wall, max(1, min(cfg.workers, len(jobs))))
    report.update(out=str(out), config_hash=chash, files=len(files), kept=len(kept))
    print_report(report, shard_note)
    return report


def summarize_run(
    files: dict[int, dict[str, Any]], results: list[Any], wall: float, workers: int
) -> dict[str, Any]:
    """Per-task totals over this shard's files and the time split of the newly collected episodes."""
    new = {r.index: r for r in results}
    tasks: dict[str, dict[str, Any]] = {}
    for i, info in sorted(files.items()):
        t = tasks.setdefault(
            info["task"], {"episodes": 0, "successes": 0, "steps": 0, "new": 0, "seconds": 0.0}
        )
        t["episodes"] += 1
        t["successes"] += int(info["success"])
        t["steps"] += info["steps"]
        if i in new:
            t["new"] += 1
            t["seconds"] += new[i].timings.get("total", 0.0) + new[i].timings.get("write", 0.0)
    for t in tasks.values():
        t["success_rate"] = t["successes"] / t["episodes"]
        t["mean_steps"] = t.pop("steps") / t["episodes"]
    split = {
        k: sum(r.timings.get(k, 0.0) for r in results)
        for k in ("env", "physics", "render", "policy", "ik", "write", "total", "cpu")
    }
    steps = sum(r.steps for r in results)
    return {
        "tasks": tasks,
        "new": len(results),
        "wall_seconds": wall,
        "workers": workers,
        "episodes_per_min": 60.0 * len(results) / wall if results and wall > 0 else 0.0,
        "steps_per_second": steps / wall if results and wall > 0 else 0.0,
        "time_split": split,
    }


def print_report(report: dict[str, Any], shard_note: str = "") -> None:
    from rich.console import Console
    from rich.table import Table

    table = Table(title=f"vla collect{shard_note}: {report['out']}")
    table.add_column("task", no_wrap=True, min_width=17)
    for col in ("episodes", "successes", "rate", "mean steps", "new", "seconds"):
        table.add_column(col, justify="right")
    total = {"episodes": 0, "successes": 0, "new": 0, "seconds": 0.0}
    for name, t in report["tasks"].items():
        table.add_row(
            name,
            str(t["episodes"]),
            str(t["successes"]),
            f"{100 * t['success_rate']:.1f}%",
            f"{t['mean_steps']:.0f}",
            str(t["new"]),
            f"{t['seconds']:.1f}",
        )
        for k in total:
            total[k] += t[k]
    if len(report["tasks"]) > 1 and total["episodes"]:
        table.add_row(
            "all",
            str(total["episodes"]),
            str(total["successes"]),
            f"{100 * total['successes'] / total['episodes']:.1f}%",
            "",
            str(total["new"]),
            f"{total['seconds']:.1f}",
            style="bold",
        )
    console = Console()
    console.print(table)
    n = report["new"]
    if n:
        s = report["time_split"]
        if s["physics"] or s["render"]:
            sim = f"physics {s['physics'] / n:.2f} s, rendering {s['render'] / n:.2f} s"
        else:
            sim = f"physics+rendering {s['env'] / n:.2f} s"
        other = max(s["policy"] - s["ik"], 0.0)
        console.print(
            f"{n} episodes in {report['wall_seconds']:.1f} s with {report['workers']} worker(s): "
            f"{report['episodes_per_min']:.1f} episodes/min, "
            f"{report['steps_per_second']:.0f} control steps/s; per episode {sim}, "
            f"IK {s['ik'] / n:.2f} s, planning {other / n:.2f} s, writing {s['write'] / n:.2f} s"
        )
    else:
        console.print("nothing to collect: every episode was already complete")
