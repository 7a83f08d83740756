"""Typed policy configuration dataclasses shared by every policy (validated at construction).

A policy config is what the Hydra ``policy`` node holds (``name`` + fields) and what a checkpoint's
``config.yaml`` stores; ``vla.policies.factory.policy_config_from_dict`` turns either back into one of these.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any, ClassVar

from vla.errors import ConfigError

ACTION_NORMS = ("minmax", "quantile")
ACTION_FRAMES = ("absolute", "delta")
LANGUAGE_ENCODERS = ("hash", "minilm", "clip")
BACKBONES = ("small_cnn", "resnet18")
ACTIVATIONS = ("relu", "gelu")


def _check(cond: bool, name: str, value: Any, expect: str) -> None:
    """Raise a one-line ConfigError for ``policy.<name>=<value>`` unless ``cond``."""
    if not cond:
        raise ConfigError(f"policy.{name}={value!r} is invalid: expected {expect}")


def _positive_int(cfg: Any, *names: str) -> None:
    for n in names:
        v = getattr(cfg, n)
        _check(isinstance(v, int) and not isinstance(v, bool) and v > 0, n, v, "a positive integer")


def _check_token_head(cfg: Any) -> None:
    """The discretized action head's fields: ``n_bins`` in [2, 65536], ``label_smoothing`` in [0, 1)."""
    n = cfg.n_bins
    _check(
        isinstance(n, int) and not isinstance(n, bool) and 2 <= n <= 65536,
        "n_bins",
        n,
        "an integer in [2, 65536]",
    )
    ls = cfg.label_smoothing
    _check(isinstance(ls, (int, float)) and 0 <= ls < 1, "label_smoothing", ls, "0 <= x < 1")


def _as_tuple(value: Any, name: str, item_type: type) -> tuple:
    if isinstance(value, str) or not isinstance(value, Iterable):
        raise ConfigError(f"policy.{name}={value!r} is invalid: expected a list of {item_type.__name__}")
    out = tuple(value)
    for v in out:
        ok = isinstance(v, item_type) and not isinstance(v, bool)
        _check(ok, name, value, f"a list of {item_type.__name__}")
    return out


@dataclass
class PolicyConfig:
    """Fields every policy has.

    chunk_size: k, actions predicted per call (one per 1/fps s control step).
    cameras: camera names used (keys ``observation.images.<name>``), a subset of the dataset's.
    action_norm: how action bounds come from the dataset statistics: ``minmax`` (min/max) or ``quantile``
        (q01/q99); actions are mapped to [-1, 1] by those bounds and clamped.
    action_frame: what the head predicts: ``absolute`` joint targets, or ``delta``, each chunk step's target
        relative to the observed joint positions (``a_k - s``, radians, bounds per chunk step and DOF from
        the training chunks: :meth:`vla.policies.normalize.Normalization.with_chunk_deltas`). With
        ``delta`` holding still is the centre of every bin range, and a token's meaning does not depend on
        where the arm is. ``predict_chunk`` returns absolute targets either way.
    absolute_dofs: with ``action_frame=delta``, the action indices (0-based, the order of
        ``docs/data_format.md``: 0-2 the waist) that stay absolute targets, as with ``absolute``.
    language: instruction encoder ``hash`` (learned hashed word/bigram embedding), ``minilm`` (frozen
        all-MiniLM-L6-v2, 384-d) or ``clip`` (frozen CLIP text tower, weights must be present locally).
    language_model: the CLIP model name/path for ``language=clip`` (ignored otherwise).
    hash_buckets: number of hash buckets of the ``hash`` encoder.
    aux_target_weight: weight of the auxiliary loss (0 = off) that predicts the task's target object's start
        position (``aux.target_xy``, world x, y, standardized by the dataset statistics) from image
        keypoints through a small MLP used in training only, so that the vision encoder localizes the
        target (:mod:`vla.policies.target_aux`). Needs a dataset with that label (``vla convert`` writes it).
    """

    name: ClassVar[str] = ""

    chunk_size: int = 10
    cameras: tuple[str, ...] = ("head", "wrist")
    action_norm: str = "minmax"
    action_frame: str = "absolute"
    absolute_dofs: tuple[int, ...] = ()
    language: str = "hash"
    language_model: str = "openai/clip-vit-base-patch32"
    hash_buckets: int = 4096
    aux_target_weight: float = 0.0

    def __post_init__(self) -> None:
        self.cameras = _as_tuple(self.cameras, "cameras", str)
        _check(len(self.cameras) > 0, "cameras", self.cameras, "at least one camera name")
        _check(len(set(self.cameras)) == len(self.cameras), "cameras", self.cameras, "distinct camera names")
        _positive_int(self, "chunk_size", "hash_buckets")
        _check(self.action_norm in ACTION_NORMS, "action_norm", self.action_norm, " | ".join(ACTION_NORMS))
        _check(
            self.action_frame in ACTION_FRAMES, "action_frame", self.action_frame, " | ".join(ACTION_FRAMES)
        )
        self.absolute_dofs = _as_tuple(self.absolute_dofs, "absolute_dofs", int)
        _check(
            len(set(self.absolute_dofs)) == len(self.absolute_dofs)
            and all(i >= 0 for i in self.absolute_dofs),
            "absolute_dofs",
            self.absolute_dofs,
            "distinct action indices >= 0",
        )
        _check(
            not self.absolute_dofs or self.action_frame == "delta",
            "absolute_dofs",
            self.absolute_dofs,
            "empty unless action_frame=delta",
        )
        _check(self.language in LANGUAGE_ENCODERS, "language", self.language, " | ".join(LANGUAGE_ENCODERS))
        _check(isinstance(self.language_model, str), "language_model", self.language_model, "a string")
        _check(
            isinstance(self.aux_target_weight, (int, float))
            and not isinstance(self.aux_target_weight, bool)
            and 0 <= self.aux_target_weight < float("inf"),
            "aux_target_weight",
            self.aux_target_weight,
            "a finite number >= 0",
        )

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python dict (``name`` first, tuples as lists): what ``config.yaml`` stores."""
        out: dict[str, Any] = {"name": self.name}
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            out[f.name] = list(v) if isinstance(v, tuple) else v
        return out


@dataclass
class TransformerPolicyConfig(PolicyConfig):
    """Fields of the transformer policies (``act`` and ``token``): encoders and the encoder-decoder.

    backbone: per-camera vision backbone, ``small_cnn`` (CPU) or ``resnet18`` (torchvision, frozen BN).
    pretrained_backbone: load ImageNet weights for ``resnet18`` (needs them cached or internet).
    share_backbone: one backbone for all cameras (run as one batched call) instead of one per camera.
    small_cnn_channels: output channels of the ``small_cnn`` stride-2 conv stages (stride 2**len overall).
    dim_model, n_heads, dim_feedforward, n_encoder_layers, n_decoder_layers, dropout, pre_norm, activation:
        the transformer (DETR/ACT style: positions added to queries and keys at every layer).
    camera_embedding: add a learned per-camera embedding to the image feature tokens.
    film: the instruction embedding modulates every ``small_cnn`` conv stage (FiLM, as RT-1 and BC-Z, and
        as the tiny policy's ``film``), zero-initialized so that training starts from the plain network.
    """

    backbone: str = "small_cnn"
    pretrained_backbone: bool = False
    share_backbone: bool = True
    small_cnn_channels: tuple[int, ...] = (32, 64, 128, 128)
    dim_model: int = 256
    n_heads: int = 8
    dim_feedforward: int = 1024
    n_encoder_layers: int = 4
    n_decoder_layers: int = 1
    dropout: float = 0.1
    pre_norm: bool = False
    activation: str = "relu"
    camera_embedding: bool = True
    film: bool = False

    def __post_init__(self) -> None:
        super().__post_init__()
        _check(self.backbone in BACKBONES, "backbone", self.backbone, " | ".join(BACKBONES))
        _check(
            isinstance(self.pretrained_backbone, bool),
            "pretrained_backbone",
            self.pretrained_backbone,
            "bool",
        )
        _check(
            not (self.pretrained_backbone and self.backbone != "resnet18"),
            "pretrained_backbone",
            self.pretrained_backbone,
            "false unless backbone=resnet18",
        )
        self.small_cnn_channels = _as_tuple(self.small_cnn_channels, "small_cnn_channels", int)
        _check(
            len(self.small_cnn_channels) > 0 and all(c > 0 for c in self.small_cnn_channels),
            "small_cnn_channels",
            self.small_cnn_channels,
            "a non-empty list of positive ints",
        )
        _positive_int(self, "dim_model", "n_heads", "dim_feedforward", "n_encoder_layers", "n_decoder_layers")
        _check(
            self.dim_model % self.n_heads == 0 and self.dim_model % 4 == 0,
            "dim_model",
            self.dim_model,
            f"a multiple of 4 and of n_heads={self.n_heads}",
        )
        _check(
            isinstance(self.dropout, (int, float)) and 0 <= self.dropout < 1,
            "dropout",
            self.dropout,
            "0 <= x < 1",
        )
        _check(self.activation in ACTIVATIONS, "activation", self.activation, " | ".join(ACTIVATIONS))
        _check(isinstance(self.film, bool), "film", self.film, "true | false")
        _check(
            not (self.film and self.backbone != "small_cnn"),
            "film",
            self.film,
            "false unless backbone=small_cnn",
        )


def field_names(cls: type) -> list[str]:
    """The settable field names of a config dataclass (for error messages)."""
    return [f.name for f in dataclasses.fields(cls)]


__all__ = ["PolicyConfig", "TransformerPolicyConfig", "field_names"]
