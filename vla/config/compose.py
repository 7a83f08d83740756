"""``compose_stage``: a stage's typed config from command-line overrides, by Hydra's compose API.

What ``vla <stage> key=value ...`` builds before it runs, for code that needs the config without running
the stage (the CLI's up-front validation, scripts, tests): the stage's schema registered, its
``configs/<stage>.yaml`` composed with the overrides, the dataclass built (every ``__post_init__`` check).
"""

from __future__ import annotations

import importlib
from collections.abc import Sequence
from typing import Any

from vla.config.paths import CONFIG_DIR
from vla.config.structured import to_object
from vla.errors import ConfigError


def compose_stage(stage: str, overrides: Sequence[str] = ()) -> Any:
    """The config dataclass of ``vla <stage> <overrides>`` (a ``vla.stages.<stage>`` module's ``SCHEMA``).

    Raises ConfigError (one line) for an unknown stage or a value its schema refuses; Hydra's own
    composition errors (an unknown key or group option) propagate as Hydra raises them."""
    from hydra import compose, initialize_config_dir
    from hydra.core.config_store import ConfigStore

    try:
        module = importlib.import_module(f"vla.stages.{stage}")
        schema = module.SCHEMA
    except (ImportError, AttributeError):
        raise ConfigError(f"unknown stage {stage!r}: no vla.stages.{stage} with a SCHEMA") from None
    ConfigStore.instance().store(name=f"{stage}_schema", node=schema)
    with initialize_config_dir(config_dir=str(CONFIG_DIR), version_base=None, job_name=stage):
        cfg = compose(config_name=stage, overrides=list(overrides))
    return to_object(cfg)
