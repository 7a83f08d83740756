"""Tiny TinyVLA-like policy: small shared conv encoder with spatial-softmax keypoints per camera, a state
MLP, an instruction embedding (hashed by default) and an MLP trunk, with a continuous or a token head.

- ``head=continuous``: Linear -> (k, 31) normalized actions; L1 on unpadded chunk steps.
- ``head=tokens``: factorized classification head: Linear -> (k * 31, token_dim) codes, plus a learned
  per-(step, DOF) embedding, GELU, then one shared Linear(token_dim, 256) -> logits; cross-entropy as the
  token policy. Far fewer parameters than a dense k x 31 x 256 output layer.
- ``aux_target_weight > 0``: during training an MLP on the keypoints alone predicts the target object's
  start position (``aux.target_xy``, standardized), and its mean squared error joins the loss; the logged
  ``target_err_cm`` is the mean distance (cm, world x-y plane) between prediction and label. Inference
  never runs it.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import torch
import torch.nn.functional as F
from torch import Tensor, nn

from vla.errors import DataError
from vla.keys import TARGET_XY
from vla.policies.act.model import masked_l1
from vla.policies.base import PolicyFeatures, TokenHeadMixin, VLAPolicy
from vla.policies.encoders.language import build_language_encoder
from vla.policies.encoders.vision import ImageNormalizer, feature_map_size, small_cnn
from vla.policies.normalize import Normalization
from vla.policies.tiny.config import TinyConfig
from vla.policies.token.model import token_loss
from vla.policies.tokens import undiscretize

AUX_HIDDEN = 64
"""Width of the auxiliary target-position MLP."""


class SpatialSoftmax(nn.Module):
    """(N, C, h, w) features -> (N, 2K): expected (x, y) in [-1, 1] of K learned keypoint heatmaps."""

    def __init__(self, channels: int, keypoints: int, fmap: tuple[int, int]) -> None:
        super().__init__()
        self.conv = nn.Conv2d(channels, keypoints, kernel_size=1)
        h, w = fmap
        ys, xs = torch.meshgrid(torch.linspace(-1, 1, h), torch.linspace(-1, 1, w), indexing="ij")
        self.register_buffer("grid", torch.stack([xs.reshape(-1), ys.reshape(-1)], dim=1), persistent=False)

    def forward(self, x: Tensor) -> Tensor:
        att = torch.softmax(self.conv(x).flatten(2).float(), dim=-1)  # (N, K, hw)
        return (att @ self.grid).flatten(1)  # (N, 2K)


class TinyPolicy(TokenHeadMixin, VLAPolicy):
    """Small and fast on CPU; ``has_token_head`` is True only with ``head=tokens``."""

    name = "tiny"

    def __init__(self, config: TinyConfig, normalization: Normalization, features: PolicyFeatures) -> None:
        super().__init__(config, normalization, features)
        self.config: TinyConfig = config
        self.has_token_head = config.head == "tokens"
        self.n_bins = config.n_bins
        self.n_cams = len(config.cameras)
        self.normalizer = ImageNormalizer()
        self.cnn = small_cnn(tuple(config.channels))
        fmap = feature_map_size(self.cnn, features.image_size)
        self.keypoints = SpatialSoftmax(config.channels[-1], config.keypoints, fmap)
        self.state_mlp = nn.Sequential(nn.Linear(features.state_dim, config.state_hidden), nn.ReLU())
        self.language = build_language_encoder(
            config.language,
            dim=config.lang_dim,
            buckets=config.hash_buckets,
            model_name=config.language_model,
        )
        self.lang_proj = (
            nn.Identity()
            if self.language.out_dim == config.lang_dim and not self.language.frozen
            else nn.Linear(self.language.out_dim, config.lang_dim)
        )
        kp_width = self.n_cams * 2 * config.keypoints
        width = kp_width + config.state_hidden + config.lang_dim
        layers: list[nn.Module] = []
        for _ in range(config.n_layers):
            layers += [nn.Linear(width, config.hidden_dim), nn.ReLU(), nn.Dropout(config.dropout)]
            width = config.hidden_dim
        self.trunk = nn.Sequential(*layers)
        k, a = config.chunk_size, features.action_dim
        if self.has_token_head:
            self.code = nn.Linear(width, k * a * config.token_dim)
            self.slot_embed = nn.Parameter(torch.randn(k * a, config.token_dim) * 0.1)
            self.bins = nn.Linear(config.token_dim, config.n_bins)
            # int8 stays off the shared 16 -> 256 bin decoder: quantizing it moved the argmax bin of 11% of
            # the (step, joint) tokens (2% with it in float32) and took pick_red_cup from 42/100 (fp32) to
            # 28/100; with it in float32, int8 scored 45/100
            self.int8_float_modules = ("bins",)
        else:
            self.out = nn.Linear(width, k * a)
        # built last, so that every other weight starts as it does without the auxiliary loss
        self.aux_target_weight = float(config.aux_target_weight)
        if self.aux_target_weight > 0:
            if normalization.target_mean is None:
                raise DataError(
                    f"policy.aux_target_weight={config.aux_target_weight} needs the dataset's {TARGET_XY} "
                    "label, which it lacks: re-convert the raw episodes with vla convert"
                )
            self.register_buffer("target_mean", torch.from_numpy(normalization.target_mean.copy()))
            self.register_buffer("target_std", torch.from_numpy(normalization.target_std.copy()))
            self.target_head = nn.Sequential(
                nn.Linear(kp_width, AUX_HIDDEN), nn.ReLU(), nn.Linear(AUX_HIDDEN, 2)
            )

    @property
    def language_encoder(self) -> nn.Module:
        return self.language

    def backbone_parameters(self) -> list[nn.Parameter]:
        return list(self.cnn.parameters())

    def _encode(self, batch: Mapping[str, Any]) -> tuple[Tensor, Tensor]:
        """(trunk features (B, hidden_dim), keypoints (B, n_cams * 2K) in [-1, 1] image coordinates)."""
        images = self.batch_images(batch)
        b = images[0].shape[0]
        x = self.normalizer(torch.cat(images, dim=0) if self.n_cams > 1 else images[0])
        kp = self.keypoints(self.cnn(x))  # (n_cams * B, 2K)
        kp = kp.view(self.n_cams, b, -1).transpose(0, 1).reshape(b, -1)
        state = self.state_mlp(self.batch_state(batch))
        lang = self.lang_proj(self.batch_language(batch, b, state.device))
        return self.trunk(torch.cat([kp.to(state.dtype), state, lang.to(state.dtype)], dim=1)), kp

    def _features(self, batch: Mapping[str, Any]) -> Tensor:
        return self._encode(batch)[0]

    def _logits(self, h: Tensor) -> Tensor:
        b = h.shape[0]
        code = self.code(h).view(b, -1, self.config.token_dim) + self.slot_embed
        return self.bins(F.gelu(code)).view(b, self.chunk_size, self.action_dim, self.n_bins)

    def token_logits(self, batch_obs: Mapping[str, Any]) -> Tensor:
        """(B, k, action_dim, n_bins) logits (``head=tokens`` only)."""
        if not self.has_token_head:
            raise AttributeError("tiny policy with head=continuous has no token logits")
        return self._logits(self._features(batch_obs))

    def _target_loss(self, kp: Tensor, batch: Mapping[str, Any]) -> dict[str, Tensor]:
        """The auxiliary localization loss (MSE on the standardized x, y) and its error in cm."""
        xy = batch.get(TARGET_XY)
        if xy is None:
            raise DataError(
                f"policy.aux_target_weight={self.aux_target_weight} but the batch has no '{TARGET_XY}': "
                "train on a dataset that vla convert wrote with the label"
            )
        if xy.shape != (kp.shape[0], 2):
            raise DataError(f"'{TARGET_XY}' has shape {tuple(xy.shape)}: expected ({kp.shape[0]}, 2)")
        pred = self.target_head(kp.float())
        mse = F.mse_loss(pred, (xy.float() - self.target_mean) / self.target_std)
        err = ((pred.detach() * self.target_std + self.target_mean - xy.float()).norm(dim=1)).mean()
        return {"aux_target": mse, "target_err_cm": 100.0 * err}

    def forward(self, batch: Mapping[str, Any]) -> dict[str, Tensor]:
        target, valid = self.batch_targets(batch)
        h, kp = self._encode(batch)
        if self.has_token_head:
            out = token_loss(self._logits(h), target, valid, self.n_bins, self.config.label_smoothing)
        else:
            pred = self.out(h).view(-1, self.chunk_size, self.action_dim)
            l1 = masked_l1(pred, target, valid)
            out = {"loss": l1, "l1": l1.detach()}
        if self.aux_target_weight > 0:
            aux = self._target_loss(kp, batch)
            out["loss"] = out["loss"] + self.aux_target_weight * aux["aux_target"]
            out["aux_target"] = aux["aux_target"].detach()
            out["target_err_cm"] = aux["target_err_cm"]
        return out

    def _predict_normalized(self, batch: Mapping[str, Any]) -> Tensor:
        if self.has_token_head:
            return undiscretize(self.token_logits(batch).argmax(-1), self.n_bins)
        pred = self.out(self._features(batch)).view(-1, self.chunk_size, self.action_dim)
        return pred.float().clamp(-1.0, 1.0)
