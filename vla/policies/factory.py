"""Build a policy from its config (the Hydra ``policy`` node or a checkpoint's ``config.yaml``)."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

from vla.errors import ConfigError
from vla.policies.act.config import ACTConfig
from vla.policies.base import PolicyFeatures, VLAPolicy
from vla.policies.config import PolicyConfig, field_names
from vla.policies.normalize import Normalization
from vla.policies.tiny.config import TinyConfig
from vla.policies.token.config import TokenConfig

CONFIGS: dict[str, type[PolicyConfig]] = {"act": ACTConfig, "token": TokenConfig, "tiny": TinyConfig}


def _model_class(name: str) -> type[VLAPolicy]:
    if name == "act":
        from vla.policies.act.model import ACTPolicy

        return ACTPolicy
    if name == "token":
        from vla.policies.token.model import TokenPolicy

        return TokenPolicy
    from vla.policies.tiny.model import TinyPolicy

    return TinyPolicy


def _to_plain(cfg: Any) -> dict[str, Any]:
    if isinstance(cfg, PolicyConfig):
        return cfg.to_dict()
    try:
        from omegaconf import DictConfig, OmegaConf

        if isinstance(cfg, DictConfig):
            cfg = OmegaConf.to_container(cfg, resolve=True)
    except ImportError:  # pragma: no cover - omegaconf is a dependency of hydra
        pass
    if not isinstance(cfg, Mapping):
        raise ConfigError(f"policy config must be a mapping with a 'name', got {type(cfg).__name__}")
    return dict(cfg)


def policy_config_from_dict(cfg: Mapping[str, Any] | PolicyConfig | Any) -> PolicyConfig:
    """``{"name": act|token|tiny, **fields}`` -> the typed config (ConfigError naming a bad key or value)."""
    if isinstance(cfg, PolicyConfig):
        return dataclasses.replace(cfg)
    d = _to_plain(cfg)
    name = d.pop("name", None)
    if name not in CONFIGS:
        raise ConfigError(
            f"policy.name={name!r} is invalid: expected {' | '.join(CONFIGS)} (e.g. policy=act)"
        )
    cls = CONFIGS[name]
    allowed = field_names(cls)
    unknown = sorted(set(d) - set(allowed))
    if unknown:
        raise ConfigError(f"policy={name} has no field(s) {unknown}; valid fields: {', '.join(allowed)}")
    try:
        return cls(**d)
    except TypeError as e:  # pragma: no cover - guarded by the unknown-key check
        raise ConfigError(f"policy={name}: {e}") from None


def make_policy(
    cfg: Mapping[str, Any] | PolicyConfig | Any, normalization: Normalization, features: PolicyFeatures
) -> VLAPolicy:
    """Construct an untrained policy for ``features`` with ``normalization`` baked in (train mode)."""
    config = policy_config_from_dict(cfg)
    return _model_class(config.name)(config, normalization, features)
