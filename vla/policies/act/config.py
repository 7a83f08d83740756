"""Configuration of the ACT policy (Zhao et al. 2023, "Learning Fine-Grained Bimanual Manipulation with
Low-Cost Hardware"): a CVAE over action chunks with a transformer encoder-decoder."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from vla.policies.config import TransformerPolicyConfig, _check, _positive_int


@dataclass
class ACTConfig(TransformerPolicyConfig):
    """ACT fields on top of the shared transformer fields.

    use_vae: train with the CVAE encoder (z from the action chunk); otherwise z = 0 always.
    latent_dim: size of z (32 as published).
    n_vae_encoder_layers: layers of the CVAE (style) encoder over [CLS, state, action chunk].
    kl_weight: weight of the KL term (10 as published).

    Defaults are the CPU config (small_cnn, dim_model 256); ``configs/policy/act_full.yaml`` is the
    published size (resnet18, dim_model 512, dim_feedforward 3200).
    """

    name: ClassVar[str] = "act"

    use_vae: bool = True
    latent_dim: int = 32
    n_vae_encoder_layers: int = 4
    kl_weight: float = 10.0

    def __post_init__(self) -> None:
        super().__post_init__()
        _check(isinstance(self.use_vae, bool), "use_vae", self.use_vae, "bool")
        _positive_int(self, "latent_dim", "n_vae_encoder_layers")
        _check(
            isinstance(self.kl_weight, (int, float)) and self.kl_weight >= 0,
            "kl_weight",
            self.kl_weight,
            ">= 0",
        )
