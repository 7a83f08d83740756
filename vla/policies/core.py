"""The observation encoder + action-query decoder shared by the ``act`` and ``token`` policies.

Encoder tokens, in order: [extra tokens (ACT's latent z), state, instruction, image feature tokens of
every camera]; the prefix tokens get learned 1D positions, image tokens 2D sinusoidal ones (+ a learned
camera embedding). The decoder runs ``chunk_size`` learned queries (DETR-style: zero inputs, learned
query positions) against the encoder output and returns one feature vector per chunk step.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import torch
from torch import Tensor, nn

from vla.policies.base import PolicyFeatures, VLAPolicy
from vla.policies.config import TransformerPolicyConfig
from vla.policies.encoders.language import build_language_encoder
from vla.policies.encoders.vision import VisionTokenizer
from vla.policies.transformer import TransformerDecoder, TransformerEncoder


class ObservationTransformer(nn.Module):
    """Images + normalized state + instruction (+ extra tokens) -> decoder features (B, k, dim_model)."""

    def __init__(
        self, cfg: TransformerPolicyConfig, features: PolicyFeatures, n_extra_tokens: int = 0
    ) -> None:
        super().__init__()
        d = cfg.dim_model
        self.dim = d
        self.chunk_size = cfg.chunk_size
        self.vision = VisionTokenizer(
            cfg.cameras,
            features.image_size,
            d,
            backbone=cfg.backbone,
            pretrained=cfg.pretrained_backbone,
            share_backbone=cfg.share_backbone,
            channels=cfg.small_cnn_channels,
            camera_embedding=cfg.camera_embedding,
        )
        self.language = build_language_encoder(
            cfg.language, dim=d, buckets=cfg.hash_buckets, model_name=cfg.language_model
        )
        self.lang_proj = nn.Linear(self.language.out_dim, d)
        self.state_proj = nn.Linear(features.state_dim, d)
        self.n_prefix = n_extra_tokens + 2
        self.prefix_pos = nn.Embedding(self.n_prefix, d)
        args = (d, cfg.n_heads, cfg.dim_feedforward, cfg.dropout, cfg.activation, cfg.pre_norm)
        self.encoder = TransformerEncoder(cfg.n_encoder_layers, *args)
        self.decoder = TransformerDecoder(cfg.n_decoder_layers, *args)
        self.query_pos = nn.Embedding(cfg.chunk_size, d)

    def encoder_positions(self) -> Tensor:
        """(n_tokens, D) positions of the encoder tokens."""
        return torch.cat([self.prefix_pos.weight, self.vision.positions()], dim=0)

    def forward(self, policy: VLAPolicy, batch: Mapping[str, Any], extra_tokens: list[Tensor] = ()) -> Tensor:
        """extra_tokens: (B, D) each (ACT's projected latent). Returns (B, k, D)."""
        images = policy.batch_images(batch)
        b = images[0].shape[0]
        state = self.state_proj(policy.batch_state(batch))
        lang = self.lang_proj(policy.batch_language(batch, b, state.device))
        prefix = torch.stack([*extra_tokens, state, lang.to(state.dtype)], dim=1)  # (B, n_prefix, D)
        tokens = torch.cat([prefix, self.vision(images).to(prefix.dtype)], dim=1)
        pos = self.encoder_positions().unsqueeze(0)
        memory = self.encoder(tokens, pos)
        queries = torch.zeros((b, self.chunk_size, self.dim), dtype=memory.dtype, device=memory.device)
        return self.decoder(queries, memory, self.query_pos.weight.unsqueeze(0), pos)
