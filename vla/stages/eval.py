"""``vla eval checkpoint=<dir|expert> task=<name|all> episodes=<N> seed=<S> out=<dir>``: closed-loop success.

Episode i (0 <= i < N) uses seed S + i and, with ``task=all``, the (i mod 5)-th task of
``configs/task/all.yaml`` (as in collect), so the expert and every checkpoint meet the same scenes. Each
episode runs the shared loop (``vla.rollout.runner.run_episode``) with the chosen chunk executor over
``workers`` processes (``vla.rollout.workers``).

Options: ``condition=nominal|randomized``; ``instruction="<text>"`` replaces every episode's instruction
(paraphrase tests); ``instructions=<name|file.yaml>`` gives each task its own held-out sentences
(``configs/paraphrases/<name>.yaml``: task -> list; episode i of a task uses entry (i // n_tasks) mod
len); ``executor=receding|ensemble`` with ``executor.replan_interval`` / ``executor.m``;
``video=true`` (+ ``video_episodes=K``: the first K episodes of each task); ``quantize=none|int8``;
``policy_format=vla|lerobot`` (a lerobot-trained ACT ``pretrained_model`` dir or lerobot-train output dir);
``shard=s shards=n`` evaluates only the episodes with i % n == s; ``merge=[dir1,dir2,...] out=<dir>`` joins
shard directories into one (every metric recomputed from the episode lines); ``overwrite=true`` replaces
an existing ``out``. ``threads`` = torch threads per worker (fixed so results do not depend on workers).

Outputs in ``out`` (written under a temporary name, renamed when complete): ``metrics.json``
(overall / tasks with Wilson 95% CIs and failure modes / policy latency / config), ``episodes.jsonl``,
``report.md`` + ``success_rate.png``, ``videos/*.mp4``; and a summary table in the terminal.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from vla.config.scene import SceneStageConfig
from vla.errors import ConfigError, DataError
from vla.expert.policy import ExpertConfig
from vla.rollout.executor import ExecutorConfig

HELP = (
    "closed-loop evaluation of a checkpoint or the expert: success with CIs, failure modes, latency, videos"
)


@dataclass
class EvalConfig(SceneStageConfig):
    """checkpoint: ``expert`` or a checkpoint dir. policy_format: ``vla`` (ours) or ``lerobot``.
    episodes: N (episode i: seed ``seed + i``). out: the run directory. overwrite: replace it.
    instruction: replace every episode's instruction (None: the task's own). instructions: a name in
    ``configs/paraphrases/`` or a YAML file mapping each task to sentences used instead of its own
    (episode i takes entry (i // n_tasks) mod len). executor: the chunk executor.
    workers: rollout processes (1 = in-process). threads: torch intra-op threads per worker. device:
    torch device. video / video_episodes: write mp4s of the first K episodes of each task. quantize:
    ``none`` or ``int8``. jit: run our checkpoints as a traced and frozen graph (the same chunks, faster
    per call; false: eager PyTorch). shard / shards: run only the episodes with i % shards == shard.
    merge: shard directories to join into ``out`` instead of evaluating. expert: the analytic expert's
    knobs (with ``checkpoint=expert``). progress: show the progress bar."""

    checkpoint: str = "expert"
    policy_format: str = "vla"
    episodes: int = 10
    out: str = "runs/eval"
    overwrite: bool = False
    instruction: str | None = None
    instructions: str = ""
    executor: ExecutorConfig = field(default_factory=ExecutorConfig)
    workers: int = 1
    threads: int = 1
    device: str = "cpu"
    video: bool = False
    video_episodes: int = 1
    quantize: str = "none"
    jit: bool = True
    shard: int = 0
    shards: int = 1
    merge: list[str] = field(default_factory=list)
    expert: ExpertConfig = field(default_factory=ExpertConfig)
    progress: bool = True

    def __post_init__(self) -> None:
        from vla.eval.policies import POLICY_FORMATS, QUANTIZE

        if not str(self.out).strip():
            raise ConfigError("out must name a directory, e.g. out=runs/eval/act")
        self.merge = [str(m) for m in self.merge]
        if self.merge:
            return  # a merge reads everything else from the shards
        self.check_run_fields()
        if int(self.threads) < 1:
            raise ConfigError(f"threads must be >= 1, got {self.threads}")
        if int(self.video_episodes) < 0:
            raise ConfigError(f"video_episodes must be >= 0, got {self.video_episodes}")
        if self.video and "head" not in self.sim.cameras:
            raise ConfigError("video=true needs the head camera: add head to sim.cameras")
        if self.policy_format not in POLICY_FORMATS:
            raise ConfigError(
                f"policy_format must be one of {list(POLICY_FORMATS)}, got {self.policy_format!r}"
            )
        if self.quantize not in QUANTIZE:
            raise ConfigError(f"quantize must be one of {list(QUANTIZE)}, got {self.quantize!r}")
        if self.checkpoint == "expert" and self.quantize != "none":
            raise ConfigError("checkpoint=expert has no network to quantize: drop quantize=int8")
        if self.instruction is not None and not str(self.instruction).strip():
            raise ConfigError('instruction must not be empty: drop it or pass instruction="<text>"')
        if self.instructions:
            if self.instruction is not None:
                raise ConfigError("pass instruction= or instructions=, not both")
            self.instruction_sets()  # fail early on a missing file or task
        if self.checkpoint != "expert" and not Path(self.checkpoint).expanduser().exists():
            raise DataError(
                f"checkpoint {self.checkpoint} does not exist: pass a checkpoint dir or checkpoint=expert"
            )

    def instruction_sets(self) -> dict[str, list[str]]:
        """``instructions`` loaded: task name -> sentences ({} when unset). ConfigError on a bad file."""
        if not self.instructions:
            return {}
        import yaml

        from vla.sim.config import configs_dir
        from vla.sim.tasks import expand_tasks

        path = Path(self.instructions).expanduser()
        if not path.suffix:
            path = configs_dir() / "paraphrases" / f"{self.instructions}.yaml"
        try:
            data = yaml.safe_load(path.read_text())
        except FileNotFoundError:
            raise ConfigError(f"instructions={self.instructions}: {path} not found") from None
        except yaml.YAMLError as e:
            first = str(e).splitlines()[0] if str(e) else type(e).__name__
            raise ConfigError(
                f"instructions={self.instructions}: {path} is not valid YAML ({first})"
            ) from None
        if not isinstance(data, dict) or not all(
            isinstance(v, list) and v and all(isinstance(x, str) and x.strip() for x in v)
            for v in data.values()
        ):
            raise ConfigError(f"{path}: expected a mapping of task name -> non-empty list of sentences")
        missing = [t.name for t in expand_tasks(self.task) if t.name not in data]
        if missing:
            raise ConfigError(f"{path} has no sentences for task(s) {missing}")
        return {str(k): [str(x) for x in v] for k, v in data.items()}


SCHEMA = EvalConfig


def episode_instruction(cfg: EvalConfig, index: int, task: str, sets: dict[str, list[str]], n_tasks: int):
    """The instruction override of episode ``index`` (None: the task's own sentence)."""
    if cfg.instruction is not None:
        return cfg.instruction
    if sets:
        sentences = sets[task]
        return sentences[(index // n_tasks) % len(sentences)]
    return None


def config_dict(cfg: EvalConfig) -> dict[str, Any]:
    """The composed config as plain JSON (what metrics.json stores under ``config``)."""
    import json

    return json.loads(json.dumps(dataclasses.asdict(cfg), default=str))


def run(cfg: EvalConfig) -> dict[str, Any]:
    from vla.eval.harness import merge_runs

    if cfg.merge:
        metrics = merge_runs(cfg.merge, cfg.out, overwrite=cfg.overwrite)
        _finish(metrics, cfg.out, f"merged {len(metrics['shards'])} shard(s)")
        return metrics
    return evaluate(cfg)


def evaluate(cfg: EvalConfig) -> dict[str, Any]:
    """Run the evaluation ``cfg`` describes and write its run directory; returns metrics.json's dict."""
    from vla.data.atomic import atomic_dir
    from vla.eval.harness import build_metrics, record_from_result, video_indices, write_run_files
    from vla.eval.policies import PolicyLoader
    from vla.rollout.workers import EpisodeJob, PolicySpec, RolloutSpec, run_jobs
    from vla.sim.tasks import FAILURE_MODES, expand_tasks, task_for_episode
    from vla.stages.collect import shard_indices

    out = Path(cfg.out)
    if (out.exists() or out.is_symlink()) and not cfg.overwrite:
        raise DataError(f"{out} already exists; pass overwrite=true to replace it (or choose another out)")
    fps = 1.0 / cfg.sim.control_dt
    loader = PolicyLoader(
        checkpoint=cfg.checkpoint,
        policy_format=cfg.policy_format,
        quantize=cfg.quantize,
        device=cfg.device,
        num_threads=cfg.threads,
        expert=cfg.expert,
        jit=cfg.jit,
    )
    params, kind, source = None, "expert", "expert"
    if cfg.checkpoint != "expert":
        # fail fast, in this process, on a checkpoint that does not fit (its features are all the check
        # reads: the traced graph is built, and checked, where the episodes run)
        loaded = loader.load_fitting(list(cfg.sim.cameras), cfg.sim.image_size, cfg.robot.name, fps)
        params, kind, source = loaded.params, loaded.kind, loaded.source
        del loaded
    tasks_by_index = [task_for_episode(cfg.task, i) for i in range(cfg.episodes)]
    indices = shard_indices(cfg.episodes, cfg.shard, cfg.shards)
    videos = video_indices([t.name for t in tasks_by_index], cfg.video_episodes) if cfg.video else []
    mine_videos = sorted(set(videos) & set(indices))
    sets, n_tasks = cfg.instruction_sets(), len(expand_tasks(cfg.task))
    jobs = [
        EpisodeJob(
            index=i,
            seed=cfg.seed + i,
            task=tasks_by_index[i],
            instruction=episode_instruction(cfg, i, tasks_by_index[i].name, sets, n_tasks),
            record=i in mine_videos,  # frames (every step rendered) only for the video episodes
        )
        for i in indices
    ]
    shard_note = f" shard {cfg.shard}/{cfg.shards}" if cfg.shards > 1 else ""
    print(
        f"eval{shard_note}: {kind} {source} on {cfg.task.name} ({cfg.condition.name}), {len(jobs)} episodes, "
        f"seeds {cfg.seed}+i, executor {cfg.executor.name}, {cfg.workers} worker(s) -> {out}"
    )
    t0 = time.perf_counter()
    with atomic_dir(out, overwrite=cfg.overwrite) as tmp:
        tmp.mkdir(parents=True)
        spec = RolloutSpec(
            sim=cfg.sim,
            robot=cfg.robot,
            task=cfg.task,
            condition=cfg.condition,
            policy=PolicySpec(
                "vla.eval.policies:timed_policy", dataclasses.asdict(loader) | {"expert": cfg.expert}
            ),
            executor=cfg.executor,
            record_chunks=True,
            handler="vla.eval.harness:finish_episode",
            handler_options={"run_dir": str(tmp), "videos": mine_videos, "fps": fps},
            torch_threads=cfg.threads,
        )
        results = run_jobs(spec, jobs, workers=cfg.workers, progress=cfg.progress, description="eval")
        wall = time.perf_counter() - t0
        records = [record_from_result(r) for r in results]
        policy_info = {
            "params": params,
            "kind": kind,
            "source": source,
            "wall_seconds": wall,
            "workers": cfg.workers,
            "episodes_per_min": 60.0 * len(records) / wall if wall > 0 else 0.0,
        }
        metrics = build_metrics(
            records,
            [t.name for t in expand_tasks(cfg.task)],
            config_dict(cfg),
            policy_info,
            FAILURE_MODES,
            extra={"shard": {"shard": cfg.shard, "shards": cfg.shards, "indices": len(indices)}}
            if cfg.shards > 1
            else None,
        )
        write_run_files(tmp, metrics, records)
    _finish(metrics, out, f"{len(records)} episodes in {wall:.1f} s")
    return metrics


def _finish(metrics: dict[str, Any], out: Path | str, note: str) -> None:
    from rich.console import Console

    from vla.eval.report import print_summary

    console = Console()
    print_summary(metrics, console)
    console.print(f"{note}; wrote {Path(out) / 'metrics.json'}, episodes.jsonl, report.md")
