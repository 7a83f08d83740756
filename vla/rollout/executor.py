"""Chunked execution: turn a policy's action chunks (k, 31) into one action per control step.

One module for every closed-loop rollout (collect, eval, grpo). A policy predicts a chunk of k future
joint position targets (radians, order ``vla.sim.robots.UPPER_BODY_JOINTS``) from one observation;
chunk row i is meant for control step ``t0 + i`` where t0 is the step the chunk was predicted at
(one control step = ``env.control_dt`` seconds).

- :class:`RecedingExecutor` (``executor=receding``, ``replan_interval`` r): execute the first r actions
  of a chunk, then re-plan. r = k runs chunks open loop, r = 1 re-plans every step, values between are
  a receding horizon. ``replan_interval: null`` means r = k.
- :class:`EnsembleExecutor` (``executor=ensemble``, coefficient m): query the policy every step and
  execute the weighted mean of all predictions that cover the current step, weights ``exp(-m * i)``
  with i = 0 for the oldest prediction (ACT's temporal ensembling; m = 0 is a plain mean, larger m
  trusts older predictions more).

Both re-plan on :meth:`reset`, count policy calls (``policy_calls``) and, with ``record=True``, keep a
:class:`ChunkRecord` per policy call saying which rows of that chunk were executed (GRPO recovers the
log-probs of executed chunks from these, together with ``policy.chunk_info()`` extras such as tokens
and their log-probs, and optionally the observation each chunk was predicted from).
"""

from __future__ import annotations

import math
import time
from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np

from vla.errors import ConfigError, VLAError
from vla.keys import ACTION_DIM

EXECUTORS = ("receding", "ensemble")


@runtime_checkable
class Policy(Protocol):
    """What a rollout drives: the expert, a trained checkpoint or a sampling token policy.

    ``reset()`` starts an episode (a policy whose ``reset`` takes a ``seed`` argument gets the episode
    seed, e.g. the expert, which also reads the freshly reset environment). ``predict_chunk(obs)``
    returns a (k, 31) array of joint position targets in radians, row i for control step t + i.
    ``chunk_size`` is k. Optional: ``chunk_info() -> dict`` with extras of the last prediction (for a
    token policy: ``tokens`` and ``logprobs`` (k, 31)); executors record them per chunk.
    """

    chunk_size: int

    def reset(self) -> None: ...

    def predict_chunk(self, observation: Mapping[str, Any]) -> np.ndarray: ...


@dataclass
class ExecutorConfig:
    """Hydra group ``executor/`` (``receding.yaml``, ``ensemble.yaml``).

    name: ``receding`` or ``ensemble``. replan_interval (receding): r, control steps executed from each
    chunk before re-planning; null = the policy's chunk size (open loop); must be in 1..k. m (ensemble):
    the temporal-ensemble coefficient (>= 0, per prediction age rank), weights exp(-m * i), i = 0 oldest.
    """

    name: str = "receding"
    replan_interval: int | None = None
    m: float = 0.01

    def __post_init__(self) -> None:
        if self.name not in EXECUTORS:
            raise ConfigError(f"executor must be one of {list(EXECUTORS)}, got {self.name!r}")
        if self.replan_interval is not None and int(self.replan_interval) < 1:
            raise ConfigError(
                f"executor.replan_interval must be >= 1 (or null = chunk size), got {self.replan_interval}"
            )
        if not (math.isfinite(self.m) and self.m >= 0):
            raise ConfigError(f"executor.m must be a finite number >= 0, got {self.m}")


@dataclass
class ChunkRecord:
    """One policy call of an episode.

    call: its index in the episode (0-based). step: the control step it was predicted at (row 0 of
    ``chunk`` targets this step). chunk: (k, 31) float32 radians as predicted. executed: the rows of
    ``chunk`` that went into executed actions, in execution order; weights: each such row's normalized
    weight in its executed action (1.0 for receding; the ensemble weight otherwise). observation: the
    observation it was predicted from (copied; only with ``keep_observations``). info: the policy's
    ``chunk_info()`` for this call (e.g. tokens, logprobs), or {}.
    """

    call: int
    step: int
    chunk: np.ndarray
    executed: list[int] = field(default_factory=list)
    weights: list[float] = field(default_factory=list)
    observation: dict[str, Any] | None = None
    info: dict[str, Any] = field(default_factory=dict)

    @property
    def executed_mask(self) -> np.ndarray:
        """(k,) bool: True for rows of the chunk that were executed (with any weight > 0)."""
        mask = np.zeros(len(self.chunk), dtype=bool)
        for i, w in zip(self.executed, self.weights):
            if w > 0:
                mask[i] = True
        return mask


def _copy_observation(obs: Mapping[str, Any]) -> dict[str, Any]:
    return {k: (np.array(v, copy=True) if isinstance(v, np.ndarray) else v) for k, v in obs.items()}


class ChunkExecutor:
    """Base class: counters, records and the policy call. Subclasses implement :meth:`act`.

    record: keep a :class:`ChunkRecord` per policy call (``records``); keep_observations: also copy the
    observation each chunk was predicted from into its record. ``call_seconds``: wall-clock seconds of
    each ``predict_chunk`` call this episode (inference latency).
    """

    name = "base"

    def __init__(self, record: bool = False, keep_observations: bool = False) -> None:
        self.record = bool(record or keep_observations)
        self.keep_observations = bool(keep_observations)
        self.policy_calls = 0
        self.call_seconds: list[float] = []
        self.step = 0
        self.records: list[ChunkRecord] = []

    def reset(self) -> None:
        """Start an episode: forget any pending chunk (the next :meth:`act` re-plans) and the records."""
        self.policy_calls = 0
        self.call_seconds = []
        self.step = 0
        self.records = []

    def _query(self, obs: Mapping[str, Any], policy: Policy) -> tuple[np.ndarray, ChunkRecord | None]:
        t0 = time.perf_counter()
        chunk = np.asarray(policy.predict_chunk(obs), dtype=np.float32)
        self.call_seconds.append(time.perf_counter() - t0)
        if chunk.ndim == 1:
            chunk = chunk[None]
        if chunk.ndim != 2 or chunk.shape[0] < 1 or chunk.shape[1] != ACTION_DIM:
            raise VLAError(
                f"policy {type(policy).__name__}.predict_chunk returned shape {chunk.shape}; "
                f"expected (k, {ACTION_DIM})"
            )
        if not np.isfinite(chunk).all():
            raise VLAError(
                f"policy {type(policy).__name__} predicted a non-finite action at step {self.step}"
            )
        rec = None
        if self.record:
            info_fn = getattr(policy, "chunk_info", None)
            info = dict(info_fn()) if callable(info_fn) else {}
            rec = ChunkRecord(
                call=self.policy_calls,
                step=self.step,
                chunk=chunk.copy(),
                observation=_copy_observation(obs) if self.keep_observations else None,
                info=info,
            )
            self.records.append(rec)
        self.policy_calls += 1
        return chunk, rec

    def act(self, obs: Mapping[str, Any], policy: Policy) -> np.ndarray:
        """The (31,) float32 action (radians) for the current control step; advances the step counter."""
        raise NotImplementedError

    def queries_next(self) -> bool:
        """Whether the next :meth:`act` calls the policy, so its observation must be complete (images
        included). The episode loop renders the cameras only for such steps unless it records frames."""
        return True


class RecedingExecutor(ChunkExecutor):
    """Execute the first r rows of each chunk, then re-plan (r = None: the whole chunk)."""

    name = "receding"

    def __init__(
        self, replan_interval: int | None = None, record: bool = False, keep_observations: bool = False
    ):
        super().__init__(record=record, keep_observations=keep_observations)
        if replan_interval is not None and int(replan_interval) < 1:
            raise ConfigError(f"replan_interval must be >= 1, got {replan_interval}")
        self.replan_interval = None if replan_interval is None else int(replan_interval)
        self._chunk: np.ndarray | None = None
        self._rec: ChunkRecord | None = None
        self._offset = 0
        self._r = 0

    def reset(self) -> None:
        super().reset()
        self._chunk, self._rec, self._offset, self._r = None, None, 0, 0

    def act(self, obs: Mapping[str, Any], policy: Policy) -> np.ndarray:
        if self._chunk is None or self._offset >= self._r:
            chunk, rec = self._query(obs, policy)
            k = len(chunk)
            r = k if self.replan_interval is None else self.replan_interval
            if r > k:
                raise ConfigError(
                    f"executor.replan_interval={r} exceeds the policy's chunk size {k}: "
                    f"choose 1..{k} (or null)"
                )
            self._chunk, self._rec, self._offset, self._r = chunk, rec, 0, r
        action = self._chunk[self._offset].copy()
        if self._rec is not None:
            self._rec.executed.append(self._offset)
            self._rec.weights.append(1.0)
        self._offset += 1
        self.step += 1
        return action

    def queries_next(self) -> bool:
        return self._chunk is None or self._offset >= self._r


class EnsembleExecutor(ChunkExecutor):
    """Query every step; execute sum_i w_i a_i / sum_i w_i over the predictions covering this step,
    ordered oldest first, w_i = exp(-m * i)."""

    name = "ensemble"

    def __init__(self, m: float = 0.01, record: bool = False, keep_observations: bool = False):
        super().__init__(record=record, keep_observations=keep_observations)
        if not (math.isfinite(m) and m >= 0):
            raise ConfigError(f"ensemble coefficient m must be a finite number >= 0, got {m}")
        self.m = float(m)
        self._live: deque[tuple[int, np.ndarray, ChunkRecord | None]] = deque()

    def reset(self) -> None:
        super().reset()
        self._live.clear()

    def act(self, obs: Mapping[str, Any], policy: Policy) -> np.ndarray:
        t = self.step
        chunk, rec = self._query(obs, policy)
        self._live.append((t, chunk, rec))
        while self._live and self._live[0][0] + len(self._live[0][1]) <= t:
            self._live.popleft()
        rows = [(c[t - t0], t - t0, r) for t0, c, r in self._live if t - t0 < len(c)]
        w = np.exp(-self.m * np.arange(len(rows), dtype=np.float64))
        w /= w.sum()
        action = np.zeros(ACTION_DIM, dtype=np.float64)
        for (a, i, r), wi in zip(rows, w):
            action += wi * a
            if r is not None:
                r.executed.append(int(i))
                r.weights.append(float(wi))
        self.step += 1
        return action.astype(np.float32)


def make_executor(
    cfg: ExecutorConfig, record: bool = False, keep_observations: bool = False
) -> ChunkExecutor:
    """The executor an :class:`ExecutorConfig` names."""
    if cfg.name == "receding":
        return RecedingExecutor(cfg.replan_interval, record=record, keep_observations=keep_observations)
    if cfg.name == "ensemble":
        return EnsembleExecutor(cfg.m, record=record, keep_observations=keep_observations)
    raise ConfigError(f"executor must be one of {list(EXECUTORS)}, got {cfg.name!r}")
