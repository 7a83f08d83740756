"""``run_episode``: the one episode loop of the code base (collect, eval, grpo, benchmarks).

An environment (``vla.sim.env.G1TableEnv`` or anything with its ``reset``/``step`` API), a policy (the
:class:`vla.rollout.executor.Policy` protocol: the expert, a checkpoint, a sampling token policy) and a
chunk executor. The loop: ``env.reset(seed, task)``, ``policy.reset(...)``, ``executor.reset()``, then
``action = executor.act(obs, policy)``, ``env.step(action)`` until terminated or truncated.

The cameras are rendered only for the observations the policy reads: with an env whose ``step`` takes
``render`` (``G1TableEnv``), a step after which the executor will not query the policy
(``executor.queries_next()`` is False, e.g. inside a receding chunk) returns the state alone, unless the
episode records its frames. Physics and the policy's inputs are the same either way.

Frame t of a recorded episode holds the observation at control step t and the action commanded from it
(what ``vla.data.episodes.Episode`` stores).
"""

from __future__ import annotations

import functools
import inspect
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from vla.keys import ACTION_DIM, OBS_HEAD, OBS_STATE, OBS_WRIST, TASK
from vla.rollout.executor import ChunkExecutor, ChunkRecord, Policy

IMAGE_KEY_TO_CAMERA = {OBS_HEAD: "head", OBS_WRIST: "wrist"}
TIMING_KEYS = ("physics", "render", "env", "policy", "ik", "total", "cpu")
"""Per-episode wall-clock seconds: ``physics`` and ``render`` when the env counts them itself (an
``env.timings`` dict of cumulative seconds), else their sum as ``env`` (time inside ``reset``/``step``);
``policy`` = time inside the executor and the policy (the expert's IK and planning, a network's
inference), of which ``ik`` is the expert's IK (its ``ik_seconds``, when the policy has one);
``total`` = the whole episode; ``cpu`` = this process's CPU seconds over the episode (what a free
core would need, whatever else shares the machine). A handler may add ``write`` (collect: the HDF5 file)."""


@dataclass
class EpisodeResult:
    """The outcome of one episode.

    task: the task name; seed; instruction: the sentence the policy was given; success; steps: control
    steps taken; failure_mode: None on success, else one of ``vla.sim.tasks.FAILURE_MODES``; events:
    what happened to the other objects (object -> events); randomization: what the env sampled at reset
    (JSON); timings: seconds by ``TIMING_KEYS``; policy_calls: chunks predicted; call_seconds: the
    wall-clock seconds of each policy call (inference latency); episode_stats: the
    env's end-of-episode object statistics (JSON); policy_stats: the policy's ``stats()`` when it has
    one (the expert: IK time, grasp attempts). With ``record=True``: actions (T, 31) and states (T, 31)
    float32 radians, images camera -> (T, H, W, 3) uint8; executed_actions (T, 31) the actions actually
    sent to the env when noise was injected or a driver acted (``actions`` then hold the policy's labels).
    driven_steps: the leading control steps a driver (DAgger) acted in. chunks: the executor's per-call
    records when it keeps them (GRPO). index: the job's episode index
    (set by the worker pool); extra: whatever an in-worker episode handler adds (e.g. the written
    file's path).
    """

    task: str
    seed: int
    instruction: str
    success: bool
    steps: int
    failure_mode: str | None
    events: dict[str, Any] = field(default_factory=dict)
    randomization: dict[str, Any] = field(default_factory=dict)
    timings: dict[str, float] = field(default_factory=dict)
    policy_calls: int = 0
    call_seconds: list[float] = field(default_factory=list)
    episode_stats: dict[str, Any] = field(default_factory=dict)
    policy_stats: dict[str, Any] = field(default_factory=dict)
    actions: np.ndarray | None = None
    executed_actions: np.ndarray | None = None
    states: np.ndarray | None = None
    images: dict[str, np.ndarray] = field(default_factory=dict)
    chunks: list[ChunkRecord] = field(default_factory=list)
    driven_steps: int = 0
    index: int = -1
    extra: dict[str, Any] = field(default_factory=dict)

    def row(self) -> dict[str, Any]:
        """The JSON-serializable summary (no arrays): one line of an ``episodes.jsonl``."""
        return {
            "index": self.index,
            "task": self.task,
            "seed": self.seed,
            "instruction": self.instruction,
            "success": self.success,
            "steps": self.steps,
            "failure_mode": self.failure_mode,
            "policy_calls": self.policy_calls,
            "timings": dict(self.timings),
            "events": self.events,
        }

    def without_arrays(self) -> EpisodeResult:
        """A copy without the recorded frames (cheap to send between processes); chunks are kept."""
        import dataclasses

        return dataclasses.replace(self, actions=None, executed_actions=None, states=None, images={})


@functools.lru_cache(maxsize=64)
def _takes_keyword(cls: type, method: str, name: str) -> bool:
    """Whether ``cls.<method>`` accepts the keyword argument ``name`` (by name or ``**kwargs``)."""
    try:
        params = inspect.signature(getattr(cls, method)).parameters
    except (AttributeError, TypeError, ValueError):
        return False
    return name in params or any(p.kind is inspect.Parameter.VAR_KEYWORD for p in params.values())


def reset_policy(policy: Policy, seed: int) -> None:
    """``policy.reset(seed=seed)`` if its ``reset`` takes a seed (the expert), else ``policy.reset()``."""
    if _takes_keyword(type(policy), "reset", "seed"):
        policy.reset(seed=seed)
    else:
        policy.reset()


class _Frames:
    """Preallocated per-episode arrays, filled one control step at a time."""

    def __init__(self, capacity: int) -> None:
        self.capacity = max(int(capacity), 1)
        self.n = 0
        self.actions: np.ndarray | None = None
        self.executed: np.ndarray | None = None
        self.states: np.ndarray | None = None
        self.images: dict[str, np.ndarray] = {}

    def _grow(self) -> None:
        self.capacity *= 2
        self.actions = np.resize(self.actions, (self.capacity, ACTION_DIM))
        if self.executed is not None:
            self.executed = np.resize(self.executed, (self.capacity, ACTION_DIM))
        self.states = np.resize(self.states, (self.capacity, self.states.shape[1]))
        self.images = {c: np.resize(a, (self.capacity, *a.shape[1:])) for c, a in self.images.items()}

    def add(self, obs: dict[str, Any], action: np.ndarray, executed: np.ndarray | None = None) -> None:
        state = np.asarray(obs[OBS_STATE], dtype=np.float32)
        if self.actions is None:
            self.actions = np.empty((self.capacity, ACTION_DIM), np.float32)
            if executed is not None:
                self.executed = np.empty((self.capacity, ACTION_DIM), np.float32)
            self.states = np.empty((self.capacity, state.shape[0]), np.float32)
            for key, cam in IMAGE_KEY_TO_CAMERA.items():
                if key in obs:
                    img = obs[key]
                    self.images[cam] = np.empty((self.capacity, *img.shape), np.uint8)
        if self.n >= self.capacity:
            self._grow()
        t = self.n
        self.actions[t] = action
        if self.executed is not None:
            self.executed[t] = executed
        self.states[t] = state
        for key, cam in IMAGE_KEY_TO_CAMERA.items():
            if cam in self.images:
                self.images[cam][t] = obs[key]
        self.n += 1

    def arrays(self) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
        n = self.n
        if self.actions is None:
            return np.zeros((0, ACTION_DIM), np.float32), np.zeros((0, ACTION_DIM), np.float32), {}
        return self.actions[:n], self.states[:n], {c: a[:n] for c, a in self.images.items()}


def _env_timings(env: Any) -> dict[str, float] | None:
    t = getattr(env, "timings", None)
    if isinstance(t, dict) and "physics" in t and "render" in t:
        return {"physics": float(t["physics"]), "render": float(t["render"])}
    return None


def run_episode(
    env: Any,
    policy: Policy,
    executor: ChunkExecutor,
    seed: int,
    task: Any = None,
    record: bool = False,
    instruction: str | None = None,
    max_steps: int | None = None,
    policy_seed: int | None = None,
    action_noise: Any = None,
    driver: Any = None,
) -> EpisodeResult:
    """Run one episode from ``env.reset(seed, task)`` until it terminates, is truncated, or the policy
    gives up (``policy.done`` with a ``policy.failure`` set, as the expert does after a failed retry).

    task: a ``TaskConfig`` to switch to (None keeps the env's task). instruction: overrides the task's
    sentence for this episode (paraphrase tests); None uses the task's own. max_steps: stop (truncate)
    after this many control steps even if the env would go on (None: the env's limit). record: keep the
    per-step observations and actions (:class:`EpisodeResult` arrays). policy_seed: the seed given to a
    policy whose ``reset`` takes one (default ``seed``; GRPO gives each rollout of a group its own, so
    sampling differs from the same initial state). action_noise: a :class:`vla.rollout.noise.ActionNoise`
    (DART collection): the env executes ``action_noise(action, policy.phase)`` while the recorded label
    stays ``action``; reset with the episode seed. driver: a :class:`vla.rollout.driver.PolicyDriver`
    (DAgger collection): until its handover step the env executes the driver's action (then noised, if
    ``action_noise`` is given), the recorded label staying ``action``; reset with the episode seed.
    """
    t_start, cpu_start = time.perf_counter(), time.process_time()
    t_env = t_policy = 0.0
    if hasattr(env, "instruction"):
        env.instruction = instruction  # None clears an earlier override (it survives resets)
    before = _env_timings(env)
    t0 = time.perf_counter()
    obs = env.reset(seed=seed, task=task)
    if isinstance(obs, tuple):  # gymnasium-style (obs, info)
        obs = obs[0]
    t_env += time.perf_counter() - t0
    text = instruction if instruction is not None else getattr(env, "instruction", obs.get(TASK, ""))
    limit = env.max_steps if max_steps is None else min(int(max_steps), int(env.max_steps))

    t0 = time.perf_counter()
    reset_policy(policy, seed if policy_seed is None else int(policy_seed))
    executor.reset()
    if action_noise is not None:
        action_noise.reset(seed)
    if driver is not None:
        driver.reset(seed)
    relabel = action_noise is not None or driver is not None
    t_policy += time.perf_counter() - t0

    frames = _Frames(limit) if record else None
    lazy_render = _takes_keyword(type(env), "step", "render")
    info: dict[str, Any] = {}
    steps = 0
    success = False
    while True:
        if instruction is not None:
            obs[TASK] = instruction
        t0 = time.perf_counter()
        action = executor.act(obs, policy)
        driven = driver(obs) if driver is not None else None
        executed = action if driven is None else driven
        if action_noise is not None:
            executed = action_noise(executed, getattr(policy, "phase", None))
        t1 = time.perf_counter()
        if frames is not None:
            frames.add(obs, action, executed if relabel else None)
        if lazy_render:  # images only where the policy will read them (or frames are recorded)
            step = env.step(executed, render=record or executor.queries_next())
        else:
            step = env.step(executed)
        obs, _reward, terminated, truncated, info = step
        t_env += time.perf_counter() - t1
        t_policy += t1 - t0
        steps += 1
        success = bool(info.get("success", False))
        if terminated or truncated or steps >= limit:
            break
        if getattr(policy, "done", False) and getattr(policy, "failure", None):
            break  # the policy gave up (the expert after a failed grasp retry): nothing more will happen

    failure = None if success else info.get("failure_mode") or "timeout"
    timings = {"env": t_env, "policy": t_policy}
    ik = getattr(policy, "ik_seconds", None)  # the expert's IK share of the policy time
    if isinstance(ik, (int, float)):
        timings["ik"] = float(ik)
    after = _env_timings(env)
    if before is not None and after is not None:
        timings["physics"] = after["physics"] - before["physics"]
        timings["render"] = after["render"] - before["render"]
    stats_fn = getattr(env, "episode_stats", None)
    pstats_fn = getattr(policy, "stats", None)
    task_cfg = getattr(env, "task", None)
    result = EpisodeResult(
        task=str(getattr(task_cfg, "name", task_cfg)),
        seed=int(seed),
        instruction=str(text),
        success=success,
        steps=steps,
        failure_mode=failure,
        events=dict(info.get("events", {})),
        randomization=dict(getattr(env, "randomization", {}) or {}),
        policy_calls=executor.policy_calls,
        call_seconds=list(executor.call_seconds),
        episode_stats=stats_fn() if callable(stats_fn) else {},
        policy_stats=pstats_fn() if callable(pstats_fn) else {},
        chunks=list(executor.records) if executor.record else [],
        driven_steps=min(driver.handover_step, steps) if driver is not None else 0,
    )
    if frames is not None:
        result.actions, result.states, result.images = frames.arrays()
        if frames.executed is not None:
            result.executed_actions = frames.executed[: frames.n]
    timings["total"] = time.perf_counter() - t_start
    timings["cpu"] = time.process_time() - cpu_start
    result.timings = timings
    return result
