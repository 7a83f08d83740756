"""Action-token policy: ACT's encoders and transformer with parallel classification heads.

Each DOF of the normalized action ([-1, 1]) is discretized into ``n_bins`` (256) equal bins. The decoder's
k query features (B, k, D) feed one linear layer to k x 31 x 256 logits: one categorical distribution per
chunk step and DOF, all predicted in parallel. With ``token_dim > 0`` the head is factorized instead: 31
codes per query and one Linear(token_dim, 256) shared by every token (:func:`~vla.policies.tokens.
factorized_codes`), trained through the fused Linear + cross-entropy. Loss: cross-entropy on unpadded steps
(+ the auxiliary target loss with ``aux_target_weight``, :mod:`vla.policies.target_aux`). Actions are the
bin centres of argmax tokens (``predict_chunk``) or of tokens sampled with a temperature (``sample``).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import torch
import torch.nn.functional as F
from torch import Tensor, nn

from vla.policies.base import PolicyFeatures, TokenHeadMixin, VLAPolicy
from vla.policies.core import ObservationTransformer, build_target_aux, target_features
from vla.policies.linear_ce import linear_cross_entropy
from vla.policies.normalize import Normalization
from vla.policies.target_aux import TargetAuxMixin
from vla.policies.token.config import TokenConfig
from vla.policies.tokens import discretize, factorized_codes, undiscretize


def token_loss(
    logits: Tensor, target_norm: Tensor, valid: Tensor, n_bins: int, label_smoothing: float = 0.0
) -> dict[str, Tensor]:
    """Cross-entropy of logits (B, k, A, n_bins) against the bins of target (B, k, A) on valid steps (B, k).

    Returns ``loss`` (mean CE over valid steps and DOFs), ``accuracy`` (argmax == target bin) and ``l1``
    (|bin centre of argmax - target|, normalized units), the last two detached.
    """
    target = discretize(target_norm, n_bins)
    b, k, a, nb = logits.shape
    ce = F.cross_entropy(
        logits.float().reshape(-1, nb), target.reshape(-1), reduction="none", label_smoothing=label_smoothing
    ).view(b, k, a)
    with torch.no_grad():
        pred = logits.argmax(-1)
    return _token_terms(ce, pred, target, target_norm, valid, n_bins)


def linear_token_loss(
    codes: Tensor,
    linear: nn.Linear,
    target_norm: Tensor,
    valid: Tensor,
    n_bins: int,
    label_smoothing: float = 0.0,
) -> dict[str, Tensor]:
    """:func:`token_loss` of the logits ``linear(codes)`` (codes (B, k, A, D), ``linear``: D -> n_bins,
    shared by every token), through :func:`~vla.policies.linear_ce.linear_cross_entropy`, which never
    builds the logits' separate softmax and gradient tensors. The same terms to float32 rounding."""
    target = discretize(target_norm, n_bins)
    b, k, a, d = codes.shape
    ce, pred = linear_cross_entropy(codes.reshape(-1, d), linear.weight, linear.bias, target, label_smoothing)
    return _token_terms(ce.view(b, k, a), pred.view(b, k, a), target, target_norm, valid, n_bins)


def head_token_loss(policy: Any, feats: Tensor, target_norm: Tensor, valid: Tensor) -> dict[str, Tensor]:
    """The token loss of a token policy's head features ``feats``, with its ``label_smoothing``: with
    ``policy.fused_token_loss``, :func:`linear_token_loss` of ``policy._codes(feats)`` through its shared
    ``bins`` Linear (a factorized head), else :func:`token_loss` of ``policy._logits(feats)``; the same
    values either way. Serves the token and tiny policies."""
    ls = policy.config.label_smoothing
    if policy.fused_token_loss:
        return linear_token_loss(policy._codes(feats), policy.bins, target_norm, valid, policy.n_bins, ls)
    return token_loss(policy._logits(feats), target_norm, valid, policy.n_bins, ls)


def _token_terms(
    ce: Tensor, pred: Tensor, target: Tensor, target_norm: Tensor, valid: Tensor, n_bins: int
) -> dict[str, Tensor]:
    a = ce.shape[2]
    w = valid.unsqueeze(-1).float()
    denom = (valid.sum().clamp_min(1) * a).float()
    loss = (ce * w).sum() / denom
    with torch.no_grad():
        acc = ((pred == target).float() * w).sum() / denom
        l1 = ((undiscretize(pred, n_bins) - target_norm).abs() * w).sum() / denom
    return {"loss": loss, "ce": loss.detach(), "accuracy": acc, "l1": l1}


ATTN_PROJ = ("qk_proj", "v_proj", "out_proj")


class TokenPolicy(TargetAuxMixin, TokenHeadMixin, VLAPolicy):
    """Discretized-action transformer policy (``has_token_head = True``)."""

    name = "token"

    def __init__(self, config: TokenConfig, normalization: Normalization, features: PolicyFeatures) -> None:
        super().__init__(config, normalization, features)
        self.config: TokenConfig = config
        self.n_bins = config.n_bins
        self.core = ObservationTransformer(config, features, n_extra_tokens=0)
        self.token_dim = config.token_dim
        self.fused_token_loss = self.token_dim > 0
        """Training loss through :func:`linear_token_loss` (factorized head only; the same values as
        :func:`token_loss` on the logits)."""
        if self.token_dim > 0:
            self.code = nn.Linear(config.dim_model, features.action_dim * self.token_dim)
            self.slot_embed = nn.Parameter(torch.randn(features.action_dim, self.token_dim) * 0.1)
            self.bins = nn.Linear(self.token_dim, config.n_bins)
        else:
            self.head = nn.Linear(config.dim_model, features.action_dim * config.n_bins)
            nn.init.normal_(self.head.weight, std=0.01)
            nn.init.zeros_(self.head.bias)
        # int8 stays off the state projection and the first encoder layer's attention, the Linears whose
        # per-call (per-tensor) activation scales lose the joint state: on 148 closed-loop observations of
        # the 6000-update pick_red_cup checkpoint, all-int8 moved 2.9% of the argmax tokens, these 4 of 32
        # Linears in float32 0.9% (the state projection alone 2.0%, the output head alone 2.7%)
        # (and, as in the tiny policy, off the factorized head's shared bin decoder)
        float_names = (
            "core.state_proj",
            *(f"core.encoder.layers.0.self_attn.{n}" for n in ATTN_PROJ),
            "bins",
        )
        names = {n for n, _ in self.named_modules()}
        self.int8_float_modules = tuple(n for n in float_names if n in names)
        # built last, so that every other weight starts as it does without the auxiliary loss
        build_target_aux(self, config.aux_target_weight, normalization)

    @property
    def language_encoder(self) -> nn.Module:
        return self.core.language

    def backbone_parameters(self) -> list[nn.Parameter]:
        return list(self.core.vision.backbones.parameters())

    def _codes(self, feats: Tensor) -> Tensor:
        """(B, k, action_dim, token_dim): the factorized head's codes that the shared ``bins`` reads."""
        return factorized_codes(self.code, self.slot_embed, feats, self.token_dim)

    def _logits(self, feats: Tensor) -> Tensor:
        if self.token_dim > 0:
            return self.bins(self._codes(feats))
        b, k, _ = feats.shape
        return self.head(feats).view(b, k, self.action_dim, self.n_bins)

    def token_logits(self, batch_obs: Mapping[str, Any]) -> Tensor:
        """(B, k, action_dim, n_bins) logits."""
        return self._logits(self.core(self, batch_obs))

    def forward(self, batch: Mapping[str, Any]) -> dict[str, Tensor]:
        target, valid = self.batch_targets(batch)
        feats, vision, lang = self.core(self, batch, with_inputs=True)
        out = head_token_loss(self, feats, target, valid)
        if self.aux_target_weight > 0:
            self._add_target_loss(out, target_features(self, vision, lang), batch)
        return out

    def _predict_normalized(self, batch: Mapping[str, Any]) -> Tensor:
        return undiscretize(self.token_logits(batch).argmax(-1), self.n_bins)
