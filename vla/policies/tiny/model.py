"""Tiny TinyVLA-like policy: small shared conv encoder with spatial-softmax keypoints per camera, a state
MLP, an instruction embedding (hashed by default) and an MLP trunk, with a continuous or a token head.

- ``head=continuous``: Linear -> (k, 31) normalized actions; L1 on unpadded chunk steps.
- ``head=tokens``: factorized classification head: Linear -> (k * 31, token_dim) codes, plus a learned
  per-(step, DOF) embedding, GELU, then one shared Linear(token_dim, 256) -> logits; cross-entropy as the
  token policy, trained through the fused Linear + cross-entropy of :mod:`vla.policies.linear_ce`. Far
  fewer parameters than a dense k x 31 x 256 output layer.
- ``film``: the instruction embedding modulates every conv stage (FiLM, as RT-1 and BC-Z), so that the
  keypoints can follow the object the instruction names rather than every object in view.
- ``time_input``: the state MLP also reads the episode time (``timestamp``, s), which tells the timed
  expert's phase where the joint positions repeat.
- ``aux_target_weight > 0``: during training an MLP on the keypoints (with ``aux_language``, also the
  instruction embedding) predicts the target object's start position (``aux.target_xy``), and its mean
  squared error joins the loss (:mod:`vla.policies.target_aux`). Inference never runs it.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import torch
from torch import Tensor, nn

from vla.policies.act.model import masked_l1
from vla.policies.base import PolicyFeatures, TokenHeadMixin, VLAPolicy
from vla.policies.encoders.language import build_language_encoder
from vla.policies.encoders.vision import (
    ImageNormalizer,
    SpatialSoftmax,
    feature_map_size,
    film_generator,
    per_sample,
    small_cnn,
    small_cnn_film,
)
from vla.policies.normalize import Normalization
from vla.policies.target_aux import TargetAuxMixin
from vla.policies.tiny.config import TinyConfig
from vla.policies.token.model import head_token_loss
from vla.policies.tokens import factorized_codes, undiscretize


class TinyPolicy(TargetAuxMixin, TokenHeadMixin, VLAPolicy):
    """Small and fast on CPU; ``has_token_head`` is True only with ``head=tokens``."""

    name = "tiny"

    def __init__(self, config: TinyConfig, normalization: Normalization, features: PolicyFeatures) -> None:
        super().__init__(config, normalization, features)
        self.config: TinyConfig = config
        self.has_token_head = config.head == "tokens"
        self.fused_token_loss = True
        """Training loss through :func:`~vla.policies.token.model.linear_token_loss` (the same values as
        :func:`~vla.policies.token.model.token_loss` on the logits, with fewer passes over them);
        ``scripts/bench_tiny_update.py`` times both."""
        self.n_bins = config.n_bins
        self.n_cams = len(config.cameras)
        self.normalizer = ImageNormalizer()
        self.cnn = small_cnn(tuple(config.channels))
        fmap = feature_map_size(self.cnn, features.image_size)
        self.keypoints = SpatialSoftmax(config.channels[-1], config.keypoints, fmap)
        self.uses_time = config.time_input
        state_in = features.state_dim + (1 if self.uses_time else 0)
        self.state_mlp = nn.Sequential(nn.Linear(state_in, config.state_hidden), nn.ReLU())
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
        # FiLM generator, zero-initialized so that training starts from the unconditioned network
        self.film: nn.Linear | None = None
        if config.film:
            self.film = film_generator(config.lang_dim, tuple(config.channels))
        # built last, so that every other weight starts as it does without the auxiliary loss
        aux_width = kp_width + (config.lang_dim if config.aux_language else 0)
        self._init_target_aux(config.aux_target_weight, normalization, aux_width)

    @property
    def language_encoder(self) -> nn.Module:
        return self.language

    def backbone_parameters(self) -> list[nn.Parameter]:
        return list(self.cnn.parameters())

    def _encode(self, batch: Mapping[str, Any]) -> tuple[Tensor, Tensor, Tensor]:
        """(trunk features (B, hidden_dim), keypoints (B, n_cams * 2K) in [-1, 1] image coordinates,
        instruction embedding (B, lang_dim)): the trunk's output and two of its inputs."""
        images = self.batch_images(batch)
        b = images[0].shape[0]
        state = self.batch_state(batch)
        if self.uses_time:
            state = torch.cat([state, self.batch_time(batch) / self.config.time_scale], dim=1)
        state = self.state_mlp(state)
        lang = self.lang_proj(self.batch_language(batch, b, state.device)).to(state.dtype)
        x = self.normalizer(torch.cat(images, dim=0) if self.n_cams > 1 else images[0])
        if self.film is None:
            fmap = self.cnn(x)
        else:  # the cameras are stacked along the batch, camera-major: repeat the modulation to match
            fmap = small_cnn_film(self.cnn, x, self.film(lang).repeat(self.n_cams, 1).to(x.dtype))
        kp = per_sample(self.keypoints(fmap), b).to(state.dtype)  # (B, n_cams * 2K)
        return self.trunk(torch.cat([kp, state, lang], dim=1)), kp, lang

    def _features(self, batch: Mapping[str, Any]) -> Tensor:
        return self._encode(batch)[0]

    def _codes(self, h: Tensor) -> Tensor:
        """(B, k, action_dim, token_dim): the per-(step, DOF) codes that the shared ``bins`` Linear reads."""
        codes = factorized_codes(self.code, self.slot_embed, h, self.config.token_dim)
        return codes.view(h.shape[0], self.chunk_size, self.action_dim, self.config.token_dim)

    def _logits(self, h: Tensor) -> Tensor:
        return self.bins(self._codes(h))

    def token_logits(self, batch_obs: Mapping[str, Any]) -> Tensor:
        """(B, k, action_dim, n_bins) logits (``head=tokens`` only)."""
        if not self.has_token_head:
            raise AttributeError("tiny policy with head=continuous has no token logits")
        return self._logits(self._features(batch_obs))

    def forward(self, batch: Mapping[str, Any]) -> dict[str, Tensor]:
        target, valid = self.batch_targets(batch)
        h, kp, lang = self._encode(batch)
        if self.has_token_head:
            out = head_token_loss(self, h, target, valid)
        else:
            pred = self.out(h).view(-1, self.chunk_size, self.action_dim)
            l1 = masked_l1(pred, target, valid)
            out = {"loss": l1, "l1": l1.detach()}
        if self.aux_target_weight > 0:  # training only: inference never builds the head's input
            aux_in = torch.cat([kp, lang], dim=1) if self.config.aux_language else kp
            self._add_target_loss(out, aux_in, batch)
        return out

    def _predict_normalized(self, batch: Mapping[str, Any]) -> Tensor:
        if self.has_token_head:
            return undiscretize(self.token_logits(batch).argmax(-1), self.n_bins)
        pred = self.out(self._features(batch)).view(-1, self.chunk_size, self.action_dim)
        return pred.float().clamp(-1.0, 1.0)
