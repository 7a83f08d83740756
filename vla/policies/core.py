"""The observation encoder + action-query decoder shared by the ``act`` and ``token`` policies.

Encoder tokens, in order: [extra tokens (ACT's latent z), state, instruction, image feature tokens of
every camera]; the prefix tokens get learned 1D positions, image tokens 2D sinusoidal ones (+ a learned
camera embedding). With ``film`` the instruction embedding also modulates every conv stage of the
``small_cnn`` backbone (:func:`vla.policies.encoders.vision.small_cnn_film`). The decoder runs
``chunk_size`` learned queries (DETR-style: zero inputs, learned query positions) against the encoder
output and returns one feature vector per chunk step.

With ``policy.aux_target_weight > 0`` (:mod:`vla.policies.target_aux`) a keypoint layer over every
camera's projected feature map, with the instruction embedding, feeds the auxiliary target-position head
(:func:`build_target_aux`, :func:`target_features`).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import torch
from torch import Tensor, nn

from vla.policies.base import PolicyFeatures, VLAPolicy
from vla.policies.config import TransformerPolicyConfig
from vla.policies.encoders.language import build_language_encoder
from vla.policies.encoders.vision import SpatialSoftmax, VisionTokenizer, film_generator, per_sample
from vla.policies.normalize import Normalization
from vla.policies.target_aux import AUX_KEYPOINTS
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
        self.film: nn.Linear | None = None
        if cfg.film:  # zero-initialized: training starts from the plain backbone
            self.film = film_generator(self.language.out_dim, tuple(cfg.small_cnn_channels))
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

    def forward(
        self,
        policy: VLAPolicy,
        batch: Mapping[str, Any],
        extra_tokens: list[Tensor] = (),
        with_inputs: bool = False,
    ) -> Tensor | tuple[Tensor, Tensor, Tensor]:
        """extra_tokens: (B, D) each (ACT's projected latent). Returns (B, k, D); with ``with_inputs`` also
        the image feature tokens (B, n_cams * h * w, D) and the projected instruction embedding (B, D)."""
        images = policy.batch_images(batch)
        b = images[0].shape[0]
        state = self.state_proj(policy.batch_state(batch))
        embedding = policy.batch_language(batch, b, state.device)
        lang = self.lang_proj(embedding)
        prefix = torch.stack([*extra_tokens, state, lang.to(state.dtype)], dim=1)  # (B, n_prefix, D)
        film = None if self.film is None else self.film(embedding)
        vision = self.vision(images, film).to(prefix.dtype)
        tokens = torch.cat([prefix, vision], dim=1)
        pos = self.encoder_positions().unsqueeze(0)
        memory = self.encoder(tokens, pos)
        queries = torch.zeros((b, self.chunk_size, self.dim), dtype=memory.dtype, device=memory.device)
        out = self.decoder(queries, memory, self.query_pos.weight.unsqueeze(0), pos)
        return (out, vision, lang) if with_inputs else out


def build_target_aux(policy: VLAPolicy, weight: float, normalization: Normalization) -> None:
    """The auxiliary target head of a policy with a ``core`` (call it last in ``__init__``; nothing with
    ``weight`` 0): a keypoint layer (``target_keypoints``, AUX_KEYPOINTS per camera) over the projected
    feature maps, and the MLP on those keypoints plus the instruction embedding."""
    core: ObservationTransformer = policy.core
    width = core.vision.n_cams * 2 * AUX_KEYPOINTS + core.dim
    if policy._init_target_aux(weight, normalization, width):
        policy.target_keypoints = SpatialSoftmax(core.dim, AUX_KEYPOINTS, core.vision.fmap)


def target_features(policy: VLAPolicy, vision: Tensor, lang: Tensor) -> Tensor:
    """(B, n_cams * 2 * AUX_KEYPOINTS + D) float32 input of the auxiliary head, from the outputs of
    ``core.forward(..., with_inputs=True)``: every camera's keypoints (x, y in [-1, 1]), then the
    instruction embedding."""
    kp = policy.target_keypoints(policy.core.vision.feature_maps(vision))  # (n_cams * B, 2K)
    return torch.cat([per_sample(kp, vision.shape[0]), lang.float()], dim=1)
