"""Typed configs: OmegaConf -> dataclasses (validated at construction), saving the composed config."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf

from vla.errors import ConfigError


def to_object(cfg: DictConfig) -> Any:
    """Turn a composed structured config into its dataclass, running every ``__post_init__`` check."""
    try:
        return OmegaConf.to_object(cfg)
    except ConfigError:
        raise
    except Exception as ex:  # OmegaConf validation (missing value, wrong type) -> one line
        raise ConfigError(one_line(ex)) from None


def one_line(ex: BaseException) -> str:
    """Collapse an exception message (OmegaConf/Hydra messages span several lines) into one line."""
    text = str(ex).strip() or type(ex).__name__
    lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
    keep = [ln for ln in lines if not ln.startswith(("Set the environment variable", "object_type", "See "))]
    return "; ".join(keep[:4])


def save_config(cfg: Any, path: Path) -> Path:
    """Write the composed config (a DictConfig or a config dataclass) as YAML, atomically."""
    if dataclasses.is_dataclass(cfg):
        cfg = OmegaConf.structured(cfg)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(OmegaConf.to_yaml(cfg, resolve=True))
    tmp.replace(path)
    return path


def instantiate_vla(node: Any, **kwargs: Any) -> Any:
    """``hydra.utils.instantiate`` restricted to classes inside ``vla`` (no arbitrary imports from
    configs)."""
    from hydra.utils import instantiate

    target = node.get("_target_") if isinstance(node, dict | DictConfig) else None
    if not isinstance(target, str) or not (target.startswith("vla.") or target == "vla"):
        raise ConfigError(
            f"_target_ {target!r} is not a class inside vla: only vla.* targets may be instantiated"
        )
    return instantiate(node, **kwargs)
