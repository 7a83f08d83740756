"""Optimization pieces shared by behavior cloning and GRPO: AdamW groups, warmup + cosine, EMA.

Steps are optimizer updates (0-based ``step`` = updates already done). Learning rates are absolute
(per update); ``scaled_lr`` applies the data-parallel scaling rule chosen in the config.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Iterable

import torch
from torch import nn

from vla.errors import ConfigError

LR_SCALINGS = ("none", "linear", "sqrt")


def scaled_lr(lr: float, world_size: int, rule: str = "none") -> float:
    """LR for ``world_size`` data-parallel processes (effective batch: batch_size * world_size).

    ``none`` keeps ``lr``; ``linear`` multiplies it by world_size (Goyal et al. 2017); ``sqrt`` by
    sqrt(world_size) (often better for Adam-type optimizers).
    """
    if rule not in LR_SCALINGS:
        raise ConfigError(f"lr_scaling={rule!r} is invalid: expected {' | '.join(LR_SCALINGS)}")
    if rule == "linear":
        return lr * world_size
    if rule == "sqrt":
        return lr * math.sqrt(world_size)
    return lr


def param_groups(
    model: nn.Module, weight_decay: float, lr: float, backbone_lr: float | None = None
) -> list[dict]:
    """AdamW groups: weight decay on matrices/kernels (ndim >= 2) only, none on biases, norms, embeddings.

    When the model has ``param_groups(lr, backbone_lr)`` (the vla policies: the vision backbone may use
    its own learning rate), each of its groups is split that way; otherwise all trainable parameters
    use ``lr``. Frozen parameters are skipped. Every group carries its ``lr``.
    """
    no_decay_ids: set[int] = set()
    for module in model.modules():
        if isinstance(module, nn.Embedding | nn.EmbeddingBag):
            no_decay_ids.update(id(p) for p in module.parameters(recurse=False))
    if hasattr(model, "param_groups"):
        base = model.param_groups(lr, backbone_lr)
    else:
        base = [{"params": [p for p in model.parameters() if p.requires_grad], "lr": lr}]
    groups, seen = [], set()
    for g in base:
        decay, no_decay = [], []
        for p in g["params"]:
            if not p.requires_grad or id(p) in seen:
                continue
            seen.add(id(p))
            (no_decay if p.ndim < 2 or id(p) in no_decay_ids else decay).append(p)
        if decay:
            groups.append({"params": decay, "lr": g["lr"], "weight_decay": weight_decay})
        if no_decay:
            groups.append({"params": no_decay, "lr": g["lr"], "weight_decay": 0.0})
    if not groups:
        raise ConfigError("the model has no trainable parameters")
    return groups


def build_optimizer(
    model: nn.Module,
    lr: float,
    weight_decay: float = 0.0,
    backbone_lr: float | None = None,
    betas: tuple[float, float] = (0.9, 0.999),
) -> torch.optim.AdamW:
    """AdamW over ``param_groups(model, weight_decay, lr, backbone_lr)`` (the fused implementation)."""
    groups = param_groups(model, weight_decay, lr, backbone_lr)
    # The fused kernel (CPU and CUDA) measured 4-5x faster than the foreach and per-tensor loops for a
    # 16M-parameter step on this CPU; it needs every parameter floating point on one device type.
    params = [p for g in groups for p in g["params"]]
    fused = all(p.is_floating_point() for p in params) and len({p.device.type for p in params}) == 1
    return torch.optim.AdamW(groups, lr=lr, betas=betas, fused=fused or None, foreach=None if fused else True)


def warmup_cosine_factor(step: int, warmup_steps: int, total_steps: int, min_lr_ratio: float = 0.0) -> float:
    """LR multiplier of update ``step`` (0-based): linear warmup to 1, then cosine down to min_lr_ratio.

    Update ``step`` < ``warmup_steps`` uses (step + 1) / warmup_steps; afterwards the cosine runs from
    the end of warmup to ``total_steps`` (the multiplier is ``min_lr_ratio`` at and beyond it).
    """
    if warmup_steps > 0 and step < warmup_steps:
        return (step + 1) / warmup_steps
    span = max(1, total_steps - warmup_steps)
    progress = min(1.0, (step - warmup_steps) / span)
    return min_lr_ratio + (1.0 - min_lr_ratio) * 0.5 * (1.0 + math.cos(math.pi * progress))


def warmup_cosine(
    optimizer: torch.optim.Optimizer, warmup_steps: int, total_steps: int, min_lr_ratio: float = 0.0
) -> torch.optim.lr_scheduler.LambdaLR:
    """A ``LambdaLR`` with ``warmup_cosine_factor``; call ``.step()`` once after every optimizer update.

    Its state (``last_epoch`` = updates done, ``base_lrs``) is saved and restored with ``state_dict``;
    the total may change between a run and its resume (the factor is recomputed from the new total).
    """

    def factor(step: int) -> float:
        return warmup_cosine_factor(step, warmup_steps, total_steps, min_lr_ratio)

    return torch.optim.lr_scheduler.LambdaLR(optimizer, factor)


class EMA:
    """Exponential moving average of a model's parameters and floating buffers.

    ``module`` is a frozen copy holding the averages (evaluate or checkpoint it). After update n
    (1-based) the decay used is ``min(decay, (1 + n) / (10 + n))``, so early averages are not dominated
    by the random initialization.
    """

    def __init__(self, model: nn.Module, decay: float = 0.999):
        if not 0.0 < decay < 1.0:
            raise ConfigError(f"ema_decay={decay} must be in (0, 1)")
        self.decay = decay
        self.updates = 0
        self.module = copy.deepcopy(model).eval()
        for p in self.module.parameters():
            p.requires_grad_(False)

    def _pairs(self, model: nn.Module) -> Iterable[tuple[torch.Tensor, torch.Tensor]]:
        src = dict(model.named_parameters())
        src.update(dict(model.named_buffers()))
        for name, t in list(self.module.named_parameters()) + list(self.module.named_buffers()):
            yield t, src[name]

    @torch.no_grad()
    def update(self, model: nn.Module) -> None:
        """Blend ``model``'s current values into the averages (call after every optimizer update)."""
        self.updates += 1
        d = min(self.decay, (1 + self.updates) / (10 + self.updates))
        floats_avg, floats_new = [], []
        for avg, new in self._pairs(model):
            if avg.dtype.is_floating_point:
                floats_avg.append(avg)
                floats_new.append(new.detach())
            else:
                avg.copy_(new)
        if floats_avg:
            torch._foreach_lerp_(floats_avg, floats_new, 1.0 - d)

    def state_dict(self) -> dict:
        return {"decay": self.decay, "updates": self.updates, "module": self.module.state_dict()}

    def load_state_dict(self, state: dict) -> None:
        self.decay = float(state["decay"])
        self.updates = int(state["updates"])
        self.module.load_state_dict(state["module"])
