"""Configuration of the action-token policy: ACT's encoders and transformer with a discretized head."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from vla.policies.config import TransformerPolicyConfig, _check


@dataclass
class TokenConfig(TransformerPolicyConfig):
    """Token-policy fields on top of the shared transformer fields.

    n_bins: bins per DOF over the normalized action range [-1, 1] (256, as in RT-2/OpenVLA).
    label_smoothing: cross-entropy label smoothing (0 = none).
    """

    name: ClassVar[str] = "token"

    n_bins: int = 256
    label_smoothing: float = 0.0

    def __post_init__(self) -> None:
        super().__post_init__()
        _check(
            isinstance(self.n_bins, int) and not isinstance(self.n_bins, bool) and 2 <= self.n_bins <= 65536,
            "n_bins",
            self.n_bins,
            "an integer in [2, 65536]",
        )
        _check(
            isinstance(self.label_smoothing, (int, float)) and 0 <= self.label_smoothing < 1,
            "label_smoothing",
            self.label_smoothing,
            "0 <= x < 1",
        )
