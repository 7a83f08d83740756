"""The typed config of ``vla train`` (``configs/train.yaml``), validated at construction."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from omegaconf import MISSING

from vla.data.dataset import DRIVEN_CHUNKS, AugmentConfig
from vla.errors import ConfigError
from vla.train.logging import WandbConfig
from vla.train.optim import LR_SCALINGS
from vla.train.runtime import AMP_MODES, DEVICES

ACTION_NORMS = ("minmax", "quantile")


@dataclass
class TrainConfig:
    """Behavior cloning of a chunked policy on a LeRobot v3 dataset.

    policy: the policy config group (``policy=act|token|tiny``, files in ``configs/policy/``).
    dataset: the LeRobot dataset folder (``vla convert`` output), or a list of them trained on as one
        (``dataset=[<dir>,<dir>]``: a DAgger round's episodes beside the expert's, without converting
        them again; ``vla.data.dataset.ConcatChunkDataset``). repo_id: the LeRobot repo id of a single
        dataset (default: the one ``vla convert`` recorded, else ``local/<folder name>``).
    out: the run folder: ``config.yaml``, ``metrics.jsonl``, ``summary.json``, ``wandb/`` and
        ``checkpoints/<step:06d>/`` + ``checkpoints/last``. An existing run is refused unless
        ``resume=true`` (continue from ``checkpoints/last``) or ``overwrite=true`` (start over). A resume
        must keep the checkpoint's batch stream: its ``seed``, ``batch_size``, process count and
        ``task_balance`` (another value of any is refused; ``init_from`` fine-tunes instead).
    steps: total optimizer updates of the run (a resumed run trains up to ``steps``);
        stop_after: end this invocation after that many total updates (a checkpoint is written), as a
        preemption would; the schedule still spans ``steps`` and ``resume=true`` continues exactly.
    batch_size: samples per update *per process*. Under ``torchrun --nproc_per_node=N`` (or
        ``accelerate launch``) every process draws its own disjoint ``batch_size`` slice of one global
        batch, so the effective batch is ``batch_size * N``; ``lr_scaling`` sets how the learning rate
        follows: ``none`` (use ``lr`` as given), ``linear`` (``lr * N``) or ``sqrt`` (``lr * sqrt(N)``,
        usually the safer choice for AdamW). Halving batch_size with N=2 keeps the single-process
        effective batch and learning rate.
    init_from: fine-tune: start from the weights of this checkpoint (a step, checkpoints or run dir) of the
        same policy config, keeping its action and state bounds (the meaning of its tokens) in place of
        the dataset's; the optimizer, schedule and update count start afresh. None: a fresh init.
    driven_chunk: in DAgger frames a trained policy drove (the dataset's ``aux.driven``), ``first`` trains
        only chunk step 0 (the expert's answer to that state; its later labels follow the policy's own
        path) and ``all`` every step, as in expert frames. No effect on datasets without ``aux.driven``.
    task_balance: draw each task's frames equally often (``StepSampler`` groups by the frames' task): an
        epoch keeps its length, a task with fewer frames is repeated and a larger one subsampled afresh
        per epoch. False: every training frame once per epoch, so tasks weigh by their frame counts.
    seed: seeds the model init, the episode split, the batch stream and augmentation: the frames of
        update s are a pure function of (seed, s).
    lr, weight_decay, warmup_steps, min_lr_ratio: AdamW (decay on weight matrices only) with linear
        warmup over ``warmup_steps`` updates, then cosine decay to ``lr * min_lr_ratio`` at ``steps``.
    backbone_lr: learning rate of the policy's vision backbone (None = ``lr``); scaled like ``lr``.
    grad_clip: max global gradient L2 norm (0 = no clipping).
    ema, ema_decay: keep an exponential moving average of the weights; checkpoints then hold the
        averaged weights (what eval loads) and validation uses them.
    val_episodes: held-out episodes (chosen by ``seed``); when None, ``floor(val_fraction * episodes)``.
        val_every: validation period in updates (and at the end; 0 = only at the end); val_samples:
        the most held-out frames evaluated (an evenly spaced fixed subset).
    save_every: checkpoint period in updates (and at the end; 0 = only at the end).
    log_every: period of ``metrics.jsonl`` lines (step, loss and the policy's terms averaged over the
        period, grad_norm, lr, samples_per_s, epoch, time_s / cpu_s = wall / process CPU seconds since
        this invocation's loop began), wandb points and progress-bar updates; validation adds lines
        with ``val_*`` keys.
    num_workers: background threads that build upcoming batches (0 = in the training loop).
    device: ``auto`` (CUDA when visible, else CPU) | ``cpu`` | ``cuda``.
    amp: ``auto`` (bf16 autocast on CUDA and on CPUs with AMX-BF16) | ``bf16`` | ``off`` (fp32).
    threads: torch CPU threads per process (0 = torch's default, one per core; 1 is faster for tiny
        models and when other jobs share the CPU, where spinning OpenMP threads stall each other).
    chunk_size: k actions per target; the policy's ``chunk_size`` follows it (must agree).
    action_norm: action bounds from the dataset statistics, ``minmax`` (min/max) or ``quantile``
        (q01/q99); the policy's ``action_norm`` follows it (must agree).
    augment: image augmentation of training batches (random shift, colour jitter).
    cache_dir: the uint8 frame-cache root (default ``$VLA_CACHE/frames`` or ``<dataset>/.vla_cache``).
    progress: show the rich progress bar.
    """

    policy: Any = MISSING
    dataset: Any = MISSING
    out: str = MISSING
    repo_id: str | None = None
    steps: int = 2000
    stop_after: int | None = None
    batch_size: int = 32
    seed: int = 0
    lr: float = 3e-4
    lr_scaling: str = "none"
    backbone_lr: float | None = None
    weight_decay: float = 1e-4
    warmup_steps: int = 100
    min_lr_ratio: float = 0.1
    grad_clip: float = 10.0
    ema: bool = False
    ema_decay: float = 0.999
    val_episodes: int | None = None
    val_fraction: float = 0.1
    val_every: int = 500
    val_samples: int = 512
    save_every: int = 1000
    log_every: int = 10
    num_workers: int = 0
    device: str = "auto"
    amp: str = "auto"
    threads: int = 0
    chunk_size: int = 10
    action_norm: str = "minmax"
    augment: AugmentConfig = field(default_factory=AugmentConfig)
    wandb: WandbConfig = field(default_factory=WandbConfig)
    cache_dir: str | None = None
    init_from: str | None = None
    driven_chunk: str = "first"
    task_balance: bool = False
    resume: bool = False
    overwrite: bool = False
    progress: bool = True

    def __post_init__(self) -> None:
        def positive(name: str, allow_zero: bool = False) -> None:
            v = getattr(self, name)
            ok = isinstance(v, int) and not isinstance(v, bool) and (v >= 0 if allow_zero else v > 0)
            if not ok:
                raise ConfigError(
                    f"{name}={v!r} must be a {'non-negative' if allow_zero else 'positive'} integer"
                )

        for name in ("steps", "batch_size", "log_every", "val_samples", "chunk_size"):
            positive(name)
        for name in ("warmup_steps", "val_every", "save_every", "num_workers", "threads"):
            positive(name, allow_zero=True)
        if self.stop_after is not None:
            positive("stop_after")
        if self.val_episodes is not None:
            positive("val_episodes", allow_zero=True)
        if not self.lr > 0:
            raise ConfigError(f"lr={self.lr} must be > 0")
        if self.backbone_lr is not None and not self.backbone_lr > 0:
            raise ConfigError(f"backbone_lr={self.backbone_lr} must be > 0 (or null for lr)")
        for name in ("weight_decay", "grad_clip"):
            if not getattr(self, name) >= 0:
                raise ConfigError(f"{name}={getattr(self, name)} must be >= 0")
        if not 0 <= self.min_lr_ratio <= 1:
            raise ConfigError(f"min_lr_ratio={self.min_lr_ratio} must be in [0, 1]")
        if not 0 <= self.val_fraction < 1:
            raise ConfigError(f"val_fraction={self.val_fraction} must be in [0, 1)")
        if not 0 < self.ema_decay < 1:
            raise ConfigError(f"ema_decay={self.ema_decay} must be in (0, 1)")
        for name, value, choices in (
            ("device", self.device, DEVICES),
            ("amp", self.amp, AMP_MODES),
            ("lr_scaling", self.lr_scaling, LR_SCALINGS),
            ("action_norm", self.action_norm, ACTION_NORMS),
            ("driven_chunk", self.driven_chunk, DRIVEN_CHUNKS),
        ):
            if value not in choices:
                raise ConfigError(f"{name}={value!r} is invalid: expected {' | '.join(choices)}")
        if self.resume and self.overwrite:
            raise ConfigError("resume=true and overwrite=true contradict each other: choose one")
        if not isinstance(self.out, str) or not self.out:
            raise ConfigError("out= is required: pass out=<dir>")
        datasets = self.datasets if isinstance(self.dataset, (str, Sequence)) else []
        if not datasets or not all(isinstance(d, str) and d for d in datasets):
            raise ConfigError("dataset= is required: pass dataset=<dir> (or dataset=[<dir>,<dir>])")
        resolved = [Path(d).expanduser().resolve() for d in datasets]
        if len(set(resolved)) != len(resolved):
            raise ConfigError(f"dataset={list(datasets)} lists a dataset twice; list each once")
        if len(datasets) > 1 and self.repo_id is not None:
            raise ConfigError(
                "repo_id= names a single dataset; with several, drop it (each uses the id vla convert wrote)"
            )
        if self.init_from is not None and not Path(str(self.init_from)).expanduser().exists():
            raise ConfigError(
                f"init_from={self.init_from} does not exist: pass a checkpoint dir of `vla train` or drop it"
            )
        from vla.policies.config import PolicyConfig
        from vla.policies.factory import policy_config_from_dict

        if isinstance(self.policy, Mapping):
            self.policy = policy_config_from_dict(self.policy)
        if not isinstance(self.policy, PolicyConfig):
            raise ConfigError("policy= is required: pass policy=act|token|tiny")
        policy = self.policy
        if policy.chunk_size != self.chunk_size:
            raise ConfigError(
                f"policy.chunk_size={policy.chunk_size} disagrees with chunk_size={self.chunk_size}: "
                "set chunk_size=<k> (the policy follows it)"
            )
        if policy.action_norm != self.action_norm:
            raise ConfigError(
                f"policy.action_norm={policy.action_norm!r} disagrees with action_norm={self.action_norm!r}: "
                "set action_norm=<minmax|quantile> (the policy follows it)"
            )

    @property
    def datasets(self) -> list[str]:
        """``dataset`` as a list (one entry for a single folder)."""
        return [self.dataset] if isinstance(self.dataset, str) else list(self.dataset)

    @property
    def policy_name(self) -> str:
        return type(self.policy).name

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python dict of the whole config (the policy as its ``to_dict``, with ``name``)."""
        import dataclasses

        out = {}
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if f.name == "policy":
                v = v.to_dict()
            elif dataclasses.is_dataclass(v):
                v = dataclasses.asdict(v)
            out[f.name] = v
        return out
