"""``vla grpo checkpoint=<token ckpt> task=<name|all> out=<dir> iterations=<N> groups=<G> group_size=<n>
seed=<S> workers=<W>``: GRPO fine-tuning of a token policy on sparse task success.

The algorithm and its seeds are described in :mod:`vla.train.grpo`. In short: each iteration samples G
initial states (env seeds ``vla.train.grpo.group_seed(S, iteration, q)``, all >= 1,000,000: disjoint from
eval's default seeds 100000 + i and collect's 0 + i) and n token-sampled rollouts from each (at
``temperature``); reward = success (0/1); advantage = (R - group mean) / (group std + eps); groups with
equal rewards are dropped and resampled (at most ``group_budget`` groups an iteration); ``epochs``
passes of the asymmetric clipped objective (``clip_low`` / ``clip_high``, default 0.2 / 0.28), its
tokens averaged per rollout (``loss_agg=rollout``, the default) or all together (``loss_agg=token``), with
an optional ``kl_coef`` KL penalty to the frozen initial policy.

Outputs in ``out``: ``checkpoints/<iteration:06d>/`` + ``checkpoints/last`` (the ``vla train`` layout;
``vla eval checkpoint=<out>`` loads the newest), ``metrics.jsonl`` (a line per iteration: iteration,
success_rate, groups_kept, mean_abs_advantage, clip_fraction, kl, seconds and its rollout_seconds and
update_seconds, ...), ``summary.json``, ``config.yaml``. ``resume=true`` continues from
``checkpoints/last`` (same seed: same results); ``overwrite=true`` starts over.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from vla.config.scene import SceneStageConfig
from vla.errors import ConfigError
from vla.rollout.executor import ExecutorConfig
from vla.train.logging import WandbConfig

HELP = "GRPO fine-tuning of a token policy on task success: group advantages, dynamic filtering, clipped loss"
LOSS_AGGS = ("rollout", "token")
"""How the clipped loss averages its tokens (``GRPOConfig.loss_agg``)."""


@dataclass
class GRPOConfig(SceneStageConfig):
    """checkpoint: the token checkpoint to start from (a step dir, checkpoints dir or run dir).
    out: the run directory; overwrite / resume: replace it / continue it from ``checkpoints/last``.
    iterations: N; groups: G kept groups per iteration; group_size: n rollouts per group (>= 2);
    group_budget: most groups sampled in one iteration while resampling filtered ones (null: 3 G).
    temperature: token sampling temperature (> 0). eps: advantage denominator guard.
    clip_low / clip_high: the ratio clip range [1 - clip_low, 1 + clip_high]. loss_agg: ``rollout`` (each
    rollout's tokens averaged, then the rollouts: GRPO) or ``token`` (all executed tokens: DAPO; it lets a
    long failed rollout outweigh a short success). kl_coef: weight of the k3
    KL(current || initial) penalty (0: reported only). epochs: optimizer passes over each batch;
    minibatch_size: chunks per optimizer step; lr, weight_decay (AdamW), max_grad_norm.
    lr_decay_iterations: D > 0 decays the learning rate linearly from ``lr`` at iteration 1 to
    ``lr_min_ratio`` x ``lr`` at iteration D + 1 and holds it there (null: constant ``lr``); see
    :func:`vla.train.grpo.learning_rate`. max_steps: cap on control steps per rollout (null: the task's
    max_seconds). executor: the chunk executor (receding by default). workers: rollout processes;
    threads: torch threads per worker; device: the learner's torch device. wandb: logging; progress: rich
    bars."""

    checkpoint: str = ""
    out: str = "runs/grpo"
    overwrite: bool = False
    resume: bool = False
    iterations: int = 10
    groups: int = 8
    group_size: int = 8
    group_budget: int | None = None
    temperature: float = 1.0
    eps: float = 1e-6
    clip_low: float = 0.2
    clip_high: float = 0.28
    loss_agg: str = "rollout"
    kl_coef: float = 0.0
    epochs: int = 2
    minibatch_size: int = 64
    lr: float = 2e-5
    lr_decay_iterations: int | None = None
    lr_min_ratio: float = 0.0
    weight_decay: float = 0.0
    max_grad_norm: float = 1.0
    max_steps: int | None = None
    executor: ExecutorConfig = field(default_factory=ExecutorConfig)
    workers: int = 1
    threads: int = 1
    device: str = "cpu"
    wandb: WandbConfig = field(default_factory=WandbConfig)
    progress: bool = True

    def __post_init__(self) -> None:
        if not str(self.checkpoint).strip():
            raise ConfigError("checkpoint= is required: a token checkpoint dir (vla train policy=token ...)")
        if not Path(self.checkpoint).expanduser().exists():
            raise ConfigError(f"checkpoint={self.checkpoint} does not exist: pass a token checkpoint dir")
        if not str(self.out).strip():
            raise ConfigError("out must name a directory, e.g. out=runs/grpo")
        for name in ("iterations", "groups", "epochs", "minibatch_size", "workers", "threads"):
            if int(getattr(self, name)) < 1:
                raise ConfigError(f"{name} must be >= 1, got {getattr(self, name)}")
        if int(self.group_size) < 2:
            raise ConfigError(
                f"group_size must be >= 2 (advantages are relative to the group), got {self.group_size}"
            )
        if self.group_budget is not None and int(self.group_budget) < int(self.groups):
            raise ConfigError(
                f"group_budget must be >= groups={self.groups} (or null), got {self.group_budget}"
            )
        if int(self.seed) < 0:
            raise ConfigError(f"seed must be >= 0, got {self.seed}")
        if not self.temperature > 0:
            raise ConfigError(f"temperature must be > 0 for GRPO sampling, got {self.temperature}")
        if self.loss_agg not in LOSS_AGGS:
            raise ConfigError(f"unknown loss_agg {self.loss_agg!r}: use one of {', '.join(LOSS_AGGS)}")
        if not (0 <= self.clip_low < 1 and self.clip_high >= 0):
            raise ConfigError(
                f"need 0 <= clip_low < 1 and clip_high >= 0, got {self.clip_low} / {self.clip_high}"
            )
        if (
            self.kl_coef < 0
            or self.eps <= 0
            or self.lr <= 0
            or self.max_grad_norm <= 0
            or self.weight_decay < 0
        ):
            raise ConfigError("need kl_coef >= 0, eps > 0, lr > 0, max_grad_norm > 0 and weight_decay >= 0")
        if self.lr_decay_iterations is not None and int(self.lr_decay_iterations) < 1:
            raise ConfigError(
                f"lr_decay_iterations must be >= 1 (null: constant lr), got {self.lr_decay_iterations}"
            )
        if not 0.0 <= float(self.lr_min_ratio) <= 1.0:
            raise ConfigError(f"lr_min_ratio must be in [0, 1] (a fraction of lr), got {self.lr_min_ratio}")
        if self.max_steps is not None and int(self.max_steps) < 1:
            raise ConfigError(f"max_steps must be >= 1 (or null), got {self.max_steps}")
        if self.overwrite and self.resume:
            raise ConfigError("pass overwrite=true or resume=true, not both")

    @property
    def budget(self) -> int:
        """Most groups sampled in one iteration."""
        return int(self.group_budget) if self.group_budget is not None else 3 * int(self.groups)


SCHEMA = GRPOConfig


def run(cfg: GRPOConfig):
    from vla.train.grpo import train_grpo

    return train_grpo(cfg)
