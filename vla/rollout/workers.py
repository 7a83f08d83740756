"""Parallel rollouts: episode jobs over W worker processes, results streamed back as they finish.

Each worker process (``multiprocessing`` spawn context) builds its own environment, renderer, policy and
executor once from a picklable :class:`RolloutSpec` (config dataclasses and strings) and reuses them
for every episode it is given; W = 1 runs the same code in the calling process. Jobs are handed out one
at a time, so a slow episode never holds up the others, and results come back in completion order.

The policy is named, not hard-coded (:class:`PolicySpec`): ``expert`` (the analytic expert), a
checkpoint directory (``vla.policies.checkpoint.load_policy`` + ``LearnedPolicy``) or a factory
``vla.<module>:<function>`` called as ``function(env, **options)`` (e.g. GRPO's sampling token policy).
A job may carry its own PolicySpec (GRPO: the weights of the current iteration); a worker rebuilds its
policy only when the spec changes. An optional in-worker handler ``vla.<module>:<function>`` gets every
:class:`EpisodeResult` before it is sent back (collect writes the HDF5 file there and sends back the
result without its frames).

Errors: an exception in a worker stops the pool and is raised in the caller as one line
(:class:`RolloutError`, a ``VLAError``, naming the episode, the worker and the innermost frame). Ctrl-C
stops the workers cleanly (they finish nothing and delete their temporary files), and a worker whose
parent dies (``kill -9``) is terminated by the kernel (Linux ``PR_SET_PDEATHSIG``).
"""

from __future__ import annotations

import importlib
import multiprocessing as mp
import os
import signal
import sys
import time
import traceback
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from multiprocessing.connection import Connection, wait
from typing import Any

from vla.errors import ConfigError, VLAError
from vla.proc import die_with_parent
from vla.rollout.driver import DriverConfig, PolicyDriver
from vla.rollout.executor import ExecutorConfig, Policy, make_executor
from vla.rollout.noise import ActionNoise, ActionNoiseConfig
from vla.rollout.runner import EpisodeResult, run_episode
from vla.sim.config import ConditionConfig, RobotConfig, SimConfig, TaskConfig

EXPERT = "expert"


class RolloutError(VLAError):
    """A worker failed (its one-line description); ``traceback`` holds the worker's full traceback."""

    def __init__(self, message: str, traceback_text: str = "") -> None:
        super().__init__(message)
        self.traceback = traceback_text


@dataclass
class PolicySpec:
    """Which policy a worker builds.

    source: ``expert``, a checkpoint directory, or ``vla.<module>:<function>``. options: keyword
    arguments (picklable) for the builder: the expert's ``cfg`` (an ``ExpertConfig``); for a checkpoint
    ``device`` (default cpu) and ``num_threads``; for a factory whatever it takes.
    """

    source: str = EXPERT
    options: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not isinstance(self.source, str) or not self.source:
            raise ConfigError(
                "policy source must be 'expert', a checkpoint directory or 'vla.<module>:<function>'"
            )


@dataclass
class RolloutSpec:
    """Everything a worker needs to build its environment, policy and executor (picklable).

    sim / robot / task / condition: the env configs (``task`` may be ``kind: multi``; jobs name their
    own task). policy: the default :class:`PolicySpec`. executor: the chunk executor. record: keep the
    frames (actions, states, images) in each result. record_chunks / keep_observations: the executor's
    per-call records (with the observations they were predicted from) in each result (GRPO).
    render: build the renderer (False: physics only, no images). handler / handler_options: an in-worker
    ``vla.<module>:<function>(result, job, **options) -> EpisodeResult``. torch_threads: intra-op
    threads per worker for a torch policy (1 keeps W workers from oversubscribing W cores).
    noise: DART action noise (:class:`vla.rollout.noise.ActionNoiseConfig`) for the episodes it
    applies to (by job index); None or std 0: none. driver: a trained policy that drives while
    ``policy`` (the expert) labels (:class:`vla.rollout.driver.DriverConfig`, DAgger) for the episodes
    it applies to; driver_policy: how the worker builds that policy (a :class:`PolicySpec`).
    """

    sim: SimConfig = field(default_factory=SimConfig)
    robot: RobotConfig = field(default_factory=RobotConfig)
    task: TaskConfig = field(default_factory=TaskConfig)
    condition: ConditionConfig = field(default_factory=ConditionConfig)
    policy: PolicySpec = field(default_factory=PolicySpec)
    executor: ExecutorConfig = field(default_factory=ExecutorConfig)
    record: bool = False
    record_chunks: bool = False
    keep_observations: bool = False
    render: bool = True
    handler: str = ""
    handler_options: dict[str, Any] = field(default_factory=dict)
    torch_threads: int = 1
    noise: ActionNoiseConfig | None = None
    driver: DriverConfig | None = None
    driver_policy: PolicySpec | None = None

    def __post_init__(self) -> None:
        if self.handler:
            _check_ref(self.handler, "rollout handler")
        if int(self.torch_threads) < 1:
            raise ConfigError(f"torch_threads must be >= 1, got {self.torch_threads}")


@dataclass
class EpisodeJob:
    """One episode to run: ``index`` (its episode number in the run), ``seed`` (the env's), the single
    ``task`` (None: the env's), an ``instruction`` override, a ``max_steps`` cap, a ``policy`` override,
    ``policy_seed`` (the seed a seeded policy's ``reset`` gets; default ``seed``) and ``record`` (keep this
    episode's frames; None: the spec's ``record``)."""

    index: int
    seed: int
    task: TaskConfig | None = None
    instruction: str | None = None
    max_steps: int | None = None
    policy: PolicySpec | None = None
    policy_seed: int | None = None
    record: bool | None = None

    def describe(self) -> str:
        task = f"task {self.task.name}, " if self.task is not None else ""
        return f"episode {self.index} ({task}seed {self.seed})"


# ----------------------------------------------------------------------------------------------------
# building blocks (used in the worker processes and, for W = 1, in the caller)


def _check_ref(ref: str, what: str) -> None:
    if not isinstance(ref, str) or ":" not in ref or not ref.startswith("vla."):
        raise ConfigError(f"{what} {ref!r} must be 'vla.<module>:<function>' (only vla code may be loaded)")


def resolve_ref(ref: str, what: str = "factory") -> Callable[..., Any]:
    """The function ``vla.<module>:<name>`` names (ConfigError if it is outside vla or missing)."""
    _check_ref(ref, what)
    module_name, _, attr = ref.partition(":")
    try:
        fn = getattr(importlib.import_module(module_name), attr)
    except (ImportError, AttributeError) as ex:
        raise ConfigError(f"{what} {ref!r} not found ({type(ex).__name__}: {ex})") from None
    if not callable(fn):
        raise ConfigError(f"{what} {ref!r} is not callable")
    return fn


def build_policy(spec: PolicySpec, env: Any) -> Policy:
    """The policy ``spec`` names, for ``env`` (the expert reads the env's state directly)."""
    if spec.source == EXPERT:
        from vla.expert.policy import ExpertPolicy

        return ExpertPolicy(env, **spec.options)
    if ":" in spec.source and not os.path.exists(spec.source):
        return resolve_ref(spec.source, "policy factory")(env, **spec.options)
    return checkpoint_policy(env, spec.source, **spec.options)


def checkpoint_policy(env: Any, path: str, device: str = "cpu", num_threads: int | None = None) -> Policy:
    """A trained checkpoint (``vla.policies.checkpoint.load_policy``) wrapped as a runner policy."""
    from vla.policies.base import LearnedPolicy
    from vla.policies.checkpoint import load_policy

    return LearnedPolicy(load_policy(path, device=device), device=device, num_threads=num_threads)


def make_env(spec: RolloutSpec) -> Any:
    """The environment of a rollout spec (``G1TableEnv``)."""
    from vla.sim.env import G1TableEnv

    return G1TableEnv(spec.sim, spec.robot, spec.task, spec.condition, render=spec.render)


class Rollouts:
    """One worker's environment, executor and (cached) policy; :meth:`run` plays one job."""

    def __init__(self, spec: RolloutSpec) -> None:
        self.spec = spec
        self.env = make_env(spec)
        self.executor = make_executor(
            spec.executor, record=spec.record_chunks, keep_observations=spec.keep_observations
        )
        self.handler = resolve_ref(spec.handler, "rollout handler") if spec.handler else None
        self._policy_spec: PolicySpec | None = None
        self.policy: Policy | None = None
        noise = spec.noise
        self.noise = ActionNoise(noise, self.env.control_dt) if noise is not None and noise.enabled else None
        self.driver: PolicyDriver | None = None
        if spec.driver is not None and spec.driver.enabled:
            if spec.driver_policy is None:
                raise ConfigError("a rollout with a driver needs driver_policy (how to build it)")
            policy = build_policy(spec.driver_policy, self.env)
            self.driver = PolicyDriver(spec.driver, policy, self.env.control_dt)

    def policy_for(self, pspec: PolicySpec) -> Policy:
        if self.policy is None or pspec != self._policy_spec:
            self.policy = build_policy(pspec, self.env)
            self._policy_spec = pspec
        return self.policy

    def run(self, job: EpisodeJob) -> EpisodeResult:
        policy = self.policy_for(job.policy or self.spec.policy)
        noisy = self.noise is not None and self.noise.cfg.applies_to(job.index)
        driven = self.driver is not None and self.driver.cfg.applies_to(job.index)
        result = run_episode(
            self.env,
            policy,
            self.executor,
            job.seed,
            task=job.task,
            record=self.spec.record if job.record is None else job.record,
            instruction=job.instruction,
            max_steps=job.max_steps,
            policy_seed=job.policy_seed,
            action_noise=self.noise if noisy else None,
            driver=self.driver if driven else None,
        )
        result.index = job.index
        if self.handler is not None:
            result = self.handler(result, job, **self.spec.handler_options)
        return result

    def close(self) -> None:
        close = getattr(self.env, "close", None)
        if callable(close):
            close()


def describe_exception(ex: BaseException) -> str:
    """One line: a VLAError's own message, else ``Type: message (at file:line in function)``."""
    if isinstance(ex, VLAError):
        return " ".join(str(ex).split())
    msg = " ".join(str(ex).split())[:300] or "(no message)"
    frames = traceback.extract_tb(ex.__traceback__)
    where = ""
    if frames:
        f = frames[-1]
        name = os.path.relpath(f.filename) if f.filename.startswith(os.getcwd()) else f.filename
        where = f" (at {name}:{f.lineno} in {f.name})"
    return f"{type(ex).__name__}: {msg}{where}"


# ----------------------------------------------------------------------------------------------------
# worker process


def _raise_exit(signum: int, frame: Any) -> None:
    raise SystemExit(128 + signum)


def _worker_main(wid: int, spec: RolloutSpec, conn: Connection, parent_pid: int) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent handles Ctrl-C and stops us
    signal.signal(signal.SIGTERM, _raise_exit)  # SystemExit: temporary files are cleaned up
    die_with_parent(parent_pid)
    os.environ.setdefault("OMP_NUM_THREADS", str(spec.torch_threads))
    os.environ.setdefault("MKL_NUM_THREADS", str(spec.torch_threads))
    try:
        rollouts = Rollouts(spec)
    except Exception as ex:
        conn.send(("error", wid, None, describe_exception(ex), traceback.format_exc()))
        return
    if "torch" in sys.modules:
        sys.modules["torch"].set_num_threads(spec.torch_threads)
    try:
        conn.send(("ready", wid))
        while True:
            try:
                msg = conn.recv()
            except EOFError:
                return
            if msg[0] == "stop":
                return
            job: EpisodeJob = msg[1]
            try:
                result = rollouts.run(job)
            except Exception as ex:
                conn.send(("error", wid, job, describe_exception(ex), traceback.format_exc()))
                return
            conn.send(("result", wid, result))
    except (BrokenPipeError, EOFError):
        return
    finally:
        rollouts.close()


# ----------------------------------------------------------------------------------------------------
# the pool


class RolloutPool:
    """W workers (W = 1: in-process) that play :class:`EpisodeJob` s; use as a context manager.

    ``imap(jobs)`` yields each :class:`EpisodeResult` as it finishes (completion order); the pool can
    run several batches of jobs (GRPO iterations) before :meth:`close`.
    """

    def __init__(self, spec: RolloutSpec, workers: int = 1) -> None:
        if int(workers) < 1:
            raise ConfigError(f"workers must be >= 1, got {workers}")
        self.spec = spec
        self.workers = int(workers)
        self._local: Rollouts | None = None
        self._procs: list[mp.process.BaseProcess] = []
        self._conns: list[Connection] = []
        self._started = False

    def __enter__(self) -> RolloutPool:
        self.start()
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        self.close(terminate=exc_type is not None)

    def start(self) -> None:
        if self._started:
            return
        self._started = True
        if self.workers == 1:
            try:
                self._local = Rollouts(self.spec)
            except VLAError:
                raise
            except Exception as ex:
                raise RolloutError(
                    f"building the rollout failed: {describe_exception(ex)}", traceback.format_exc()
                ) from ex
            return
        ctx = mp.get_context("spawn")
        for wid in range(self.workers):
            parent_conn, child_conn = ctx.Pipe(duplex=True)
            p = ctx.Process(
                target=_worker_main,
                args=(wid, self.spec, child_conn, os.getpid()),
                name=f"vla-rollout-{wid}",
                daemon=True,
            )
            p.start()
            child_conn.close()
            self._procs.append(p)
            self._conns.append(parent_conn)

    def imap(self, jobs: Iterable[EpisodeJob]) -> Iterator[EpisodeResult]:
        """Run ``jobs``; yield results as they finish. A worker error raises :class:`RolloutError`."""
        self.start()
        if self._local is not None:
            for job in jobs:
                try:
                    yield self._local.run(job)
                except Exception as ex:
                    raise RolloutError(
                        f"{job.describe()} failed: {describe_exception(ex)}", traceback.format_exc()
                    ) from ex
            return
        pending = deque(jobs)
        busy: dict[int, EpisodeJob] = {}
        clean = False
        try:
            for wid in range(len(self._conns)):
                if pending:
                    busy[wid] = pending.popleft()
                    self._conns[wid].send(("job", busy[wid]))
            while busy:
                ready = wait([self._conns[w] for w in busy], timeout=1.0)
                if not ready:
                    self._check_alive(busy)
                    continue
                for conn in ready:
                    wid = self._conns.index(conn)
                    try:
                        msg = conn.recv()
                    except (EOFError, OSError):
                        self._procs[wid].join(timeout=2.0)
                        raise RolloutError(
                            f"worker {wid} died (exit code {self._procs[wid].exitcode}) while running "
                            f"{busy[wid].describe()}; check memory (rerun with workers=1 for the full error)"
                        ) from None
                    if msg[0] == "ready":
                        continue
                    if msg[0] == "error":
                        _, _, job, desc, tb = msg
                        what = job.describe() if isinstance(job, EpisodeJob) else "building the rollout"
                        raise RolloutError(f"{what} failed in worker {wid}: {desc}", tb)
                    result: EpisodeResult = msg[2]
                    del busy[wid]
                    if pending:
                        busy[wid] = pending.popleft()
                        conn.send(("job", busy[wid]))
                    yield result
            clean = True
        finally:
            if not clean:
                self.close(terminate=True)

    def _check_alive(self, busy: dict[int, EpisodeJob]) -> None:
        for wid, job in busy.items():
            p = self._procs[wid]
            if not p.is_alive() and not self._conns[wid].poll():
                raise RolloutError(
                    f"worker {wid} died (exit code {p.exitcode}) while running {job.describe()}; "
                    "check memory (rerun with workers=1 for the full error)"
                )

    def close(self, terminate: bool = False) -> None:
        """Stop the workers: ask them to finish (or SIGTERM them with ``terminate``), then join."""
        if self._local is not None:
            self._local.close()
            self._local = None
        for conn, p in zip(self._conns, self._procs):
            if terminate:
                if p.is_alive():
                    p.terminate()
            else:
                try:
                    conn.send(("stop",))
                except (BrokenPipeError, OSError):
                    pass
        deadline = time.monotonic() + 10.0
        for p in self._procs:
            p.join(timeout=max(0.1, deadline - time.monotonic()))
            if p.is_alive():
                p.kill()
                p.join(timeout=2.0)
        for conn in self._conns:
            conn.close()
        self._procs, self._conns = [], []
        self._started = False


# ----------------------------------------------------------------------------------------------------
# progress


class RolloutProgress:
    """A rich progress bar: episodes done / total, episodes/s, successes, elapsed and remaining time.

    ``RolloutProgress(total, description, enabled)``; ``advance(result)`` per finished episode; ``stop()``.
    Use it around ``RolloutPool.imap`` (``run_jobs`` does).
    """

    def __init__(self, total: int, description: str, enabled: bool) -> None:
        self.enabled = enabled and total > 0
        self.successes = 0
        self.done = 0
        self.t0 = time.perf_counter()
        if not self.enabled:
            return
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        self.bar = Progress(
            TextColumn("[bold]{task.description}"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("{task.fields[rate]:.2f} ep/s"),
            TextColumn("[green]{task.fields[successes]} ok"),
            TimeElapsedColumn(),
            TimeRemainingColumn(),
            transient=False,
        )
        self.task = self.bar.add_task(description, total=total, rate=0.0, successes=0)
        self.bar.start()

    def advance(self, result: EpisodeResult) -> None:
        self.done += 1
        self.successes += int(result.success)
        if self.enabled:
            rate = self.done / max(time.perf_counter() - self.t0, 1e-9)
            self.bar.update(self.task, advance=1, rate=rate, successes=self.successes)

    def stop(self) -> None:
        if self.enabled:
            self.bar.stop()


def run_jobs(
    spec: RolloutSpec,
    jobs: Iterable[EpisodeJob],
    workers: int = 1,
    progress: bool = True,
    description: str = "episodes",
    on_result: Callable[[EpisodeResult], None] | None = None,
) -> list[EpisodeResult]:
    """Run ``jobs`` over ``min(workers, len(jobs))`` workers with a progress bar; the results sorted
    by episode index. ``on_result`` is called in this process as each result arrives."""
    jobs = list(jobs)
    if not jobs:
        return []
    bar = RolloutProgress(len(jobs), description, progress)
    out: list[EpisodeResult] = []
    try:
        with RolloutPool(spec, workers=min(int(workers), len(jobs))) as pool:
            for result in pool.imap(jobs):
                out.append(result)
                bar.advance(result)
                if on_result is not None:
                    on_result(result)
    finally:
        bar.stop()
    return sorted(out, key=lambda r: r.index)
