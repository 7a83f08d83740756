"""Action-noise injection for collecting demonstrations (DART, Laskey et al. 2017).

A behaviour-cloned policy drifts off the expert's states and has never seen how to come back: its
errors compound. DART perturbs the *executed* action while recording the expert's clean action as the
label, so the demonstrations visit states around the expert's path together with the expert's
correction from each of them (the expert solves its IK from the measured state every control step).

The perturbation is an Ornstein-Uhlenbeck process per joint (radians), stationary standard deviation
``std``, correlation time ``tau`` seconds (``tau = 0``: white noise, independent every control step).
Correlated noise moves the arm: white noise at 30 Hz is mostly filtered out by the joint position
servos. It is seeded by the episode seed, so the same seed gives the same perturbed episode.

Noise during contact knocks objects over (measured: 3/6 picks failed, all ``knocked_over``, at
std 0.03 rad throughout), so it is gated by the policy's ``phase``: new noise enters only while the
policy reports one of ``phases`` (the expert's free-space segments ``via`` and ``over`` by default), and
outside them the perturbation decays to zero with the same time constant, so the expert shows how it
returns to its path before it reaches the object.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from vla.errors import ConfigError
from vla.keys import ACTION_DIM
from vla.sim.robots import LEFT_ARM_SLICE, RIGHT_ARM_SLICE, WAIST_SLICE

NOISE_JOINTS = {
    "arms": (WAIST_SLICE, LEFT_ARM_SLICE, RIGHT_ARM_SLICE),
    "right_arm": (RIGHT_ARM_SLICE,),
    "all": (slice(0, ACTION_DIM),),
}
"""Which of the 31 action dims are perturbed: waist and both arms (default; the fingers are left to the
grasp state machine), the right arm only, or every dim."""


def in_fraction(index: int, fraction: float) -> bool:
    """Whether episode ``index`` falls in the first ``fraction`` of a run: ``(index * 0.618...) mod 1 <
    fraction``, a low-discrepancy split that keeps every prefix of the run balanced."""
    return (int(index) * 0.6180339887498949) % 1.0 < fraction


@dataclass
class ActionNoiseConfig:
    """``collect noise.*``: DART noise on the executed action (the label stays the expert's).

    std: stationary standard deviation per joint (radians); 0 turns injection off. tau: correlation
    time (seconds) of the Ornstein-Uhlenbeck process; 0 = white noise. joints: a key of
    ``NOISE_JOINTS``. episodes_fraction: the share of episodes that are perturbed (episode i is
    perturbed when ``(i * 0.6180339887) mod 1 < fraction``, a low-discrepancy split that keeps every
    prefix of the run balanced), so clean demonstrations stay in the mix. phases: the policy phases
    (``policy.phase``, the expert's plan segment) in which noise is injected; empty = always.
    """

    std: float = 0.0
    tau: float = 0.3
    joints: str = "arms"
    episodes_fraction: float = 1.0
    phases: list[str] = field(default_factory=lambda: ["via", "over"])

    def __post_init__(self) -> None:
        if not (math.isfinite(self.std) and self.std >= 0):
            raise ConfigError(f"noise.std must be a finite number >= 0 (radians), got {self.std}")
        if not (math.isfinite(self.tau) and self.tau >= 0):
            raise ConfigError(f"noise.tau must be a finite number >= 0 (seconds), got {self.tau}")
        if self.joints not in NOISE_JOINTS:
            raise ConfigError(f"noise.joints must be one of {sorted(NOISE_JOINTS)}, got {self.joints!r}")
        if not (0.0 <= self.episodes_fraction <= 1.0):
            raise ConfigError(f"noise.episodes_fraction must be in [0, 1], got {self.episodes_fraction}")

    @property
    def enabled(self) -> bool:
        return self.std > 0 and self.episodes_fraction > 0

    def applies_to(self, index: int) -> bool:
        """Whether episode ``index`` of a run is perturbed."""
        return self.enabled and in_fraction(index, self.episodes_fraction)


class ActionNoise:
    """Per-episode Ornstein-Uhlenbeck perturbation of a 31-D action (radians).

    ``reset(seed)`` starts an episode (the perturbation starts at zero); ``__call__(action, phase)``
    returns ``action + x_t`` on the configured joints and advances the process by one control step of
    ``dt`` seconds: an OU step while ``phase`` is one of ``cfg.phases`` (or ``phases`` is empty), a
    pure decay otherwise.
    """

    def __init__(self, cfg: ActionNoiseConfig, dt: float) -> None:
        if not (dt > 0):
            raise ConfigError(f"noise needs a positive control period, got dt={dt}")
        self.cfg = cfg
        self.decay = math.exp(-dt / cfg.tau) if cfg.tau > 0 else 0.0
        self.mask = np.zeros(ACTION_DIM, dtype=bool)
        for s in NOISE_JOINTS[cfg.joints]:
            self.mask[s] = True
        self.phases = frozenset(cfg.phases)
        self._rng = np.random.default_rng(0)
        self._x = np.zeros(ACTION_DIM)

    def reset(self, seed: int) -> None:
        self._rng = np.random.default_rng([int(seed), 0xDA27])
        self._x = np.zeros(ACTION_DIM)

    def active(self, phase: str | None) -> bool:
        return not self.phases or phase in self.phases

    def __call__(self, action: np.ndarray, phase: str | None = None) -> np.ndarray:
        kick = self._rng.normal(0.0, self.cfg.std * math.sqrt(1.0 - self.decay**2), ACTION_DIM)
        if not self.active(phase):
            kick[:] = 0.0
        self._x = np.where(self.mask, self.decay * self._x + kick, 0.0)
        return (np.asarray(action, dtype=np.float64) + self._x).astype(np.float32)
