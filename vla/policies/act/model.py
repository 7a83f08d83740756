"""ACT: Action Chunking with Transformers (Zhao et al. 2023), with an instruction token.

Training: a CVAE (style) encoder, a transformer over [CLS, state, action chunk] (fixed sinusoidal
positions, padded chunk steps masked), gives the posterior (mu, log sigma^2) of a latent z (32-d); a
sample of z, projected, is the first encoder token of :class:`ObservationTransformer` (then the state,
the instruction and the image feature tokens); the decoder's k learned queries regress the normalized
action chunk. Loss = L1 over unpadded chunk steps + ``kl_weight`` * KL(q(z|a,s) || N(0, I)) (+
``aux_target_weight`` * the auxiliary target-position MSE, :mod:`vla.policies.target_aux`).
Inference: z = 0 (the prior mean).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import torch
from torch import Tensor, nn

from vla.policies.act.config import ACTConfig
from vla.policies.base import PolicyFeatures, VLAPolicy
from vla.policies.core import ObservationTransformer, build_target_aux, target_features
from vla.policies.normalize import Normalization
from vla.policies.target_aux import TargetAuxMixin
from vla.policies.transformer import TransformerEncoder, sinusoidal_pos_1d


def masked_l1(pred: Tensor, target: Tensor, valid: Tensor) -> Tensor:
    """Mean |pred - target| over valid chunk steps (B, k) and all DOFs (float32)."""
    err = (pred.float() - target).abs() * valid.unsqueeze(-1)
    return err.sum() / (valid.sum().clamp_min(1) * pred.shape[-1])


class ACTPolicy(TargetAuxMixin, VLAPolicy):
    """Chunked CVAE transformer policy; outputs (B, k, 31) radians."""

    name = "act"
    has_token_head = False

    def __init__(self, config: ACTConfig, normalization: Normalization, features: PolicyFeatures) -> None:
        super().__init__(config, normalization, features)
        self.config: ACTConfig = config
        d = config.dim_model
        self.core = ObservationTransformer(config, features, n_extra_tokens=1)
        self.latent_proj = nn.Linear(config.latent_dim, d)
        self.action_head = nn.Linear(d, features.action_dim)
        if config.use_vae:
            self.vae_cls = nn.Parameter(torch.zeros(1, 1, d))
            nn.init.normal_(self.vae_cls, std=0.02)
            self.vae_state_proj = nn.Linear(features.state_dim, d)
            self.vae_action_proj = nn.Linear(features.action_dim, d)
            self.vae_encoder = TransformerEncoder(
                config.n_vae_encoder_layers,
                d,
                config.n_heads,
                config.dim_feedforward,
                config.dropout,
                config.activation,
                config.pre_norm,
            )
            self.vae_latent = nn.Linear(d, 2 * config.latent_dim)
            self.register_buffer(
                "vae_pos", sinusoidal_pos_1d(config.chunk_size + 2, d).unsqueeze(0), persistent=False
            )
        self.register_buffer("zero_latent", torch.zeros(1, config.latent_dim), persistent=False)
        # built last, so that every other weight starts as it does without the auxiliary loss
        build_target_aux(self, config.aux_target_weight, normalization)

    @property
    def language_encoder(self) -> nn.Module:
        return self.core.language

    def backbone_parameters(self) -> list[nn.Parameter]:
        return list(self.core.vision.backbones.parameters())

    def _posterior(self, state_n: Tensor, action_n: Tensor, valid: Tensor) -> tuple[Tensor, Tensor]:
        """(mu, log sigma^2), each (B, latent_dim), from the CVAE encoder."""
        b = state_n.shape[0]
        tokens = torch.cat(
            [
                self.vae_cls.expand(b, -1, -1),
                self.vae_state_proj(state_n).unsqueeze(1),
                self.vae_action_proj(action_n),
            ],
            dim=1,
        )
        pad = torch.cat([torch.zeros((b, 2), dtype=torch.bool, device=valid.device), ~valid], dim=1)
        out = self.vae_encoder(tokens, self.vae_pos, key_padding_mask=pad)[:, 0]
        mu, log_var = self.vae_latent(out).float().chunk(2, dim=-1)
        return mu, log_var

    def forward(self, batch: Mapping[str, Any]) -> dict[str, Tensor]:
        """Training loss: ``loss`` = ``l1`` + kl_weight * ``kld`` (``kld`` absent without the VAE), plus
        aux_target_weight * ``aux_target`` when the auxiliary loss is on."""
        target, valid = self.batch_targets(batch)
        out: dict[str, Tensor] = {}
        if self.config.use_vae:
            mu, log_var = self._posterior(self.batch_state(batch), target, valid)
            z = mu + (0.5 * log_var).exp() * torch.randn_like(mu)
            kld = (-0.5 * (1 + log_var - mu.pow(2) - log_var.exp())).sum(-1).mean()
        else:
            z = self.zero_latent.expand(target.shape[0], -1)
            kld = None
        latent = self.latent_proj(z.to(self.zero_latent.dtype))
        feats, vision, lang = self.core(self, batch, [latent], with_inputs=True)
        l1 = masked_l1(self.action_head(feats), target, valid)
        loss = l1
        out["l1"] = l1.detach()
        if kld is not None:
            loss = l1 + self.config.kl_weight * kld
            out["kld"] = kld.detach()
        out["loss"] = loss
        if self.aux_target_weight > 0:
            self._add_target_loss(out, target_features(self, vision, lang), batch)
        return out

    def _predict_normalized(self, batch: Mapping[str, Any]) -> Tensor:
        b = batch[self.image_keys[0]].shape[0]
        z = self.latent_proj(self.zero_latent).expand(b, -1)
        return self.action_head(self.core(self, batch, [z])).float().clamp(-1.0, 1.0)
