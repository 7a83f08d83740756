"""Configuration of the tiny TinyVLA-like policy (small conv encoder, state MLP, hashed instruction, MLP)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from vla.policies.config import PolicyConfig, _as_tuple, _check, _check_token_head, _positive_int

HEADS = ("continuous", "tokens")


@dataclass
class TinyConfig(PolicyConfig):
    """Tiny-policy fields on top of the common ones.

    head: ``continuous`` (L1 on the normalized chunk) or ``tokens`` (256-bin classification per step and DOF).
    channels: output channels of the shared stride-2 conv stages applied to every camera.
    keypoints: spatial-softmax keypoints per camera (each gives an expected (x, y) in [-1, 1] image coords).
    state_hidden, lang_dim: widths of the state MLP and of the instruction embedding.
    hidden_dim, n_layers: the fused MLP trunk.
    token_dim: per-(step, DOF) code size of the factorized token head (``head=tokens``).
    n_bins, label_smoothing: as in the token policy.
    dropout: dropout in the trunk.
    aux_target_weight (every policy's, :class:`~vla.policies.config.PolicyConfig`): here the auxiliary head
      reads the camera keypoints (the ones the trunk reads).
    aux_language: the auxiliary head also reads the instruction embedding (the trunk's ``lang_dim``
      input). Needed by a multi-task policy, whose label is the position of the object the instruction
      names: the keypoints alone cannot say which one that is.
    film: the instruction embedding modulates every conv stage (FiLM: a per-channel scale and shift after
      each GroupNorm, zero-initialized), so that the keypoints themselves can follow the named object.
    time_input: the state MLP also reads the episode time (``timestamp``, s, scaled by ``1 / time_scale``).
      The expert is a timed planner (segment durations jittered by 10%), so the time tells the phase where
      the joint positions repeat: the pauses of the close and hold segments, the slow ends of each
      minimum-jerk move. The policy then needs the time in every observation.
    time_scale: seconds that map to 1.0 of the time input (about a pick's length).
    """

    name: ClassVar[str] = "tiny"

    head: str = "continuous"
    channels: tuple[int, ...] = (16, 32, 64, 64)
    keypoints: int = 32
    state_hidden: int = 64
    lang_dim: int = 64
    hidden_dim: int = 256
    n_layers: int = 2
    token_dim: int = 16
    n_bins: int = 256
    label_smoothing: float = 0.0
    dropout: float = 0.0
    aux_language: bool = False
    film: bool = False
    time_input: bool = False
    time_scale: float = 10.0

    def __post_init__(self) -> None:
        super().__post_init__()
        _check(self.head in HEADS, "head", self.head, " | ".join(HEADS))
        self.channels = _as_tuple(self.channels, "channels", int)
        _check(
            len(self.channels) > 0 and all(c > 0 for c in self.channels),
            "channels",
            self.channels,
            "a non-empty list of positive ints",
        )
        _positive_int(self, "keypoints", "state_hidden", "lang_dim", "hidden_dim", "n_layers", "token_dim")
        _check_token_head(self)
        _check(isinstance(self.aux_language, bool), "aux_language", self.aux_language, "true | false")
        _check(isinstance(self.film, bool), "film", self.film, "true | false")
        _check(isinstance(self.time_input, bool), "time_input", self.time_input, "true | false")
        _check(
            isinstance(self.time_scale, (int, float))
            and not isinstance(self.time_scale, bool)
            and self.time_scale > 0,
            "time_scale",
            self.time_scale,
            "seconds > 0",
        )
        _check(
            isinstance(self.dropout, (int, float)) and 0 <= self.dropout < 1,
            "dropout",
            self.dropout,
            "0 <= x < 1",
        )
