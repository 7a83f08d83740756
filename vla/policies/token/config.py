"""Configuration of the action-token policy: ACT's encoders and transformer with a discretized head."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from vla.policies.config import TransformerPolicyConfig, _check, _check_token_head


@dataclass
class TokenConfig(TransformerPolicyConfig):
    """Token-policy fields on top of the shared transformer fields.

    n_bins: bins per DOF over the normalized action range [-1, 1] (256, as in RT-2/OpenVLA).
    label_smoothing: cross-entropy label smoothing (0 = none).
    token_dim: 0 (default): one Linear from each decoder query (dim_model) to its 31 x n_bins logits. > 0:
        a factorized head, as the tiny policy's: a Linear to 31 codes of ``token_dim`` per query, a learned
        per-DOF embedding, GELU, then one ``Linear(token_dim, n_bins)`` shared by every token, trained
        through the fused Linear + cross-entropy (:mod:`vla.policies.linear_ce`). At chunk 50, batch 64
        and dim_model 128 its head and loss take about half the dense head's time on a 2-core CPU.
    """

    name: ClassVar[str] = "token"

    n_bins: int = 256
    label_smoothing: float = 0.0
    token_dim: int = 0

    def __post_init__(self) -> None:
        super().__post_init__()
        _check_token_head(self)
        td = self.token_dim
        _check(
            isinstance(td, int) and not isinstance(td, bool) and td >= 0,
            "token_dim",
            td,
            "an integer >= 0 (0: the dense head)",
        )
