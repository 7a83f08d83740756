"""Configuration of the action-token policy: ACT's encoders and transformer with a discretized head."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from vla.policies.config import TransformerPolicyConfig, _check_token_head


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
        _check_token_head(self)
