"""``vla render task=<name> seed=<int> out=<file.png>``: the head and wrist images of the reset scene."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from vla.config import save_config
from vla.config.scene import SceneStageConfig
from vla.errors import ConfigError

HELP = "write the head and wrist camera images of a reset scene side by side to a PNG"


@dataclass
class RenderConfig(SceneStageConfig):
    """out: the PNG to write (its composed config goes beside it as ``<out>.yaml``); overwrite: replace it."""

    out: str = "data/render/scene.png"
    overwrite: bool = True

    def __post_init__(self) -> None:
        if not self.out.endswith(".png"):
            raise ConfigError(f"out={self.out!r} must name a .png file")
        if self.task.is_multi:
            raise ConfigError("render takes a single task, not task=all: e.g. task=pick_red_cup")


SCHEMA = RenderConfig


def run(cfg: RenderConfig) -> Path:
    from vla.sim.env import G1TableEnv
    from vla.sim.render import render_reset_png

    out = Path(cfg.out)
    if out.exists() and not cfg.overwrite:
        raise ConfigError(f"{out} exists: pass overwrite=true to replace it")
    env = G1TableEnv(cfg.sim, cfg.robot, cfg.task, cfg.condition)
    try:
        render_reset_png(env, cfg.seed, out)
    finally:
        env.close()
    save_config(cfg, out.with_suffix(".yaml"))
    print(f"wrote {out} ({cfg.task.name}, seed {cfg.seed}, {cfg.condition.name})")
    return out
