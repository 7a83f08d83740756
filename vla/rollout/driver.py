"""A learned policy that drives the robot while the expert labels (DAgger, Ross et al. 2011).

A behaviour-cloned policy fails in states its demonstrations never visit: its own small errors take it
there, and then it has no example of how to come back. DART (:mod:`vla.rollout.noise`) widens the
demonstrations with random perturbations; DAgger goes to the states the policy itself reaches. Here the
trained policy (a checkpoint, through its own chunk executor) drives each episode from the start until a
*handover* time drawn per episode, after which the expert drives to the end. The expert is queried at
every control step all along, from the measured state, so every frame's label is the expert's action
there: before the handover, its correction from where the policy took the robot; after it, the
recovery the expert then demonstrates. The executed actions are recorded apart from the labels
(``executed_action``, as for DART). An episode the expert cannot finish from where the policy left it
(an object knocked over) is kept with ``success=false``, and ``vla convert`` drops it like any failed
demonstration.

The handover time is uniform in ``handover`` seconds, drawn from the episode seed, so the same seed
gives the same episode; ``handover: [0, 0]`` never lets the policy act.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from vla.errors import ConfigError
from vla.rollout.executor import ExecutorConfig, make_executor
from vla.rollout.noise import in_fraction


@dataclass
class DriverConfig:
    """``collect driver.*``: a trained policy drives, the expert labels (DAgger).

    checkpoint: the policy's checkpoint (a step dir, a checkpoints dir or a run dir; empty: off, the
    default). policy_format: ``vla`` or ``lerobot``. executor: the policy's chunk executor (default the
    temporal ensemble, m = 0.1). handover: [lo, hi] seconds; each driven episode hands over to the expert
    at a time uniform in it. episodes_fraction: the share of episodes the policy drives (the same
    low-discrepancy split as ``noise.episodes_fraction``; the others are plain expert episodes).
    """

    checkpoint: str = ""
    policy_format: str = "vla"
    executor: ExecutorConfig = field(default_factory=lambda: ExecutorConfig(name="ensemble", m=0.1))
    handover: list[float] = field(default_factory=lambda: [1.0, 6.0])
    episodes_fraction: float = 1.0

    def __post_init__(self) -> None:
        h = list(self.handover)
        if len(h) != 2 or not all(math.isfinite(float(v)) and float(v) >= 0 for v in h) or h[0] > h[1]:
            raise ConfigError(
                f"driver.handover must be [lo, hi] seconds with 0 <= lo <= hi, got {self.handover}"
            )
        self.handover = [float(v) for v in h]
        if not (0.0 <= self.episodes_fraction <= 1.0):
            raise ConfigError(f"driver.episodes_fraction must be in [0, 1], got {self.episodes_fraction}")
        ckpt = str(self.checkpoint).strip()
        if ckpt == "expert":
            raise ConfigError(
                "driver.checkpoint=expert: the expert already labels every step; pass a trained checkpoint"
            )
        if ckpt and not Path(ckpt).expanduser().exists():
            raise ConfigError(
                f"driver.checkpoint={ckpt} does not exist: pass a `vla train` run or checkpoint dir "
                "(or a lerobot pretrained_model dir with driver.policy_format=lerobot)"
            )

    @property
    def enabled(self) -> bool:
        return bool(str(self.checkpoint).strip()) and self.episodes_fraction > 0

    def applies_to(self, index: int) -> bool:
        """Whether the policy drives episode ``index`` of a run."""
        return self.enabled and in_fraction(index, self.episodes_fraction)


class PolicyDriver:
    """Drives with ``policy`` through its own executor until the episode's handover step.

    ``reset(seed)`` starts an episode (resets the policy and executor and draws the handover step);
    ``__call__(obs)`` returns the policy's action (31,) radians for this control step, or None from the
    handover on (the expert's action is then executed). ``handover_step`` is this episode's.
    """

    def __init__(self, cfg: DriverConfig, policy: Any, dt: float) -> None:
        if not (dt > 0):
            raise ConfigError(f"driver needs a positive control period, got dt={dt}")
        self.cfg = cfg
        self.policy = policy
        self.dt = float(dt)
        self.executor = make_executor(cfg.executor)
        self.handover_step = 0
        self._step = 0

    def reset(self, seed: int) -> None:
        from vla.rollout.runner import reset_policy

        rng = np.random.default_rng([int(seed), 0xDA66])
        lo, hi = self.cfg.handover
        self.handover_step = int(round(float(rng.uniform(lo, hi)) / self.dt))
        self._step = 0
        reset_policy(self.policy, seed)
        self.executor.reset()

    @property
    def driving(self) -> bool:
        """Whether the policy acts at the current control step."""
        return self._step < self.handover_step

    def __call__(self, obs: dict[str, Any]) -> np.ndarray | None:
        action = self.executor.act(obs, self.policy) if self.driving else None
        self._step += 1
        return None if action is None else np.asarray(action, dtype=np.float32)
