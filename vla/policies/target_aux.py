"""The auxiliary target-localization loss, shared by every policy (``policy.aux_target_weight``).

During training a small MLP predicts the task's target object's start position (``aux.target_xy``: world
frame x, y in metres, standardized by the dataset's statistics) from image keypoints (expected (x, y)
positions in [-1, 1] image coordinates of learned heatmaps over the camera feature maps, see
:class:`vla.policies.encoders.vision.SpatialSoftmax`), and its mean squared error, times the weight, joins
the loss. The gradient teaches the vision encoder where the target is. The logged ``target_err_cm`` is the
mean distance (cm, world x-y plane) between prediction and label. Inference never runs the head and never
needs the label.

The tiny policy feeds its own keypoints (the ones its trunk reads); the transformer policies (``act``,
``token``) get a keypoint layer over their projected image feature maps plus the instruction embedding
(so that a multi-task policy can tell which object the instruction names).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import torch
import torch.nn.functional as F
from torch import Tensor, nn

from vla.errors import DataError
from vla.keys import TARGET_XY
from vla.policies.normalize import Normalization

AUX_HIDDEN = 64
"""Width of the auxiliary target-position MLP."""

AUX_KEYPOINTS = 32
"""Keypoints per camera of the transformer policies' auxiliary keypoint layer."""


def target_mlp(in_dim: int) -> nn.Sequential:
    """in_dim -> AUX_HIDDEN -> ReLU -> 2 (standardized x, y): the head, and the shape of its probe."""
    return nn.Sequential(nn.Linear(in_dim, AUX_HIDDEN), nn.ReLU(), nn.Linear(AUX_HIDDEN, 2))


class TargetAuxMixin:
    """``_init_target_aux`` (call it last in ``__init__``, so that every other weight starts as it does
    without the loss) and ``_add_target_loss`` for a policy's ``forward``.

    State-dict entries with the loss on: ``target_mean``, ``target_std`` (buffers, metres) and
    ``target_head.*``; nothing is added with the weight at 0.
    """

    aux_target_weight: float = 0.0

    def _init_target_aux(self, weight: float, normalization: Normalization, in_dim: int) -> bool:
        """Build the head for ``in_dim`` input features when ``weight > 0``; returns whether it did. A
        dataset without the label (no target statistics) is refused with a one-line DataError."""
        self.aux_target_weight = float(weight)
        if self.aux_target_weight <= 0:
            return False
        if normalization.target_mean is None:
            raise DataError(
                f"policy.aux_target_weight={weight} needs the dataset's {TARGET_XY} "
                "label, which it lacks: re-convert the raw episodes with vla convert"
            )
        self.register_buffer("target_mean", torch.from_numpy(normalization.target_mean.copy()))
        self.register_buffer("target_std", torch.from_numpy(normalization.target_std.copy()))
        self.target_head = target_mlp(in_dim)
        return True

    def _target_loss(self, feats: Tensor, batch: Mapping[str, Any]) -> dict[str, Tensor]:
        """The auxiliary MSE on the standardized x, y of ``feats`` (B, in_dim) and its error in cm."""
        xy = batch.get(TARGET_XY)
        if xy is None:
            raise DataError(
                f"policy.aux_target_weight={self.aux_target_weight} but the batch has no '{TARGET_XY}': "
                "train on a dataset that vla convert wrote with the label"
            )
        if xy.shape != (feats.shape[0], 2):
            raise DataError(f"'{TARGET_XY}' has shape {tuple(xy.shape)}: expected ({feats.shape[0]}, 2)")
        pred = self.target_head(feats.float())
        mse = F.mse_loss(pred, (xy.float() - self.target_mean) / self.target_std)
        err = ((pred.detach() * self.target_std + self.target_mean - xy.float()).norm(dim=1)).mean()
        return {"aux_target": mse, "target_err_cm": 100.0 * err}

    def _add_target_loss(self, out: dict[str, Tensor], feats: Tensor, batch: Mapping[str, Any]) -> None:
        """Add ``aux_target_weight`` * MSE to ``out["loss"]`` and log ``aux_target``, ``target_err_cm``."""
        aux = self._target_loss(feats, batch)
        out["loss"] = out["loss"] + self.aux_target_weight * aux["aux_target"]
        out["aux_target"] = aux["aux_target"].detach()
        out["target_err_cm"] = aux["target_err_cm"]


__all__ = ["AUX_HIDDEN", "AUX_KEYPOINTS", "TargetAuxMixin", "target_mlp"]
