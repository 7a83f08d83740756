"""``vla render``'s core: the head and wrist images of a reset scene, side by side, as a PNG."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

from vla.errors import ConfigError, VLAError
from vla.keys import OBS_HEAD, OBS_WRIST


def side_by_side(obs: dict) -> np.ndarray:
    """The observation's head and wrist images next to each other (uint8 (H, 2W, 3) RGB); cameras that
    are off are skipped."""
    imgs = [obs[k] for k in (OBS_HEAD, OBS_WRIST) if k in obs]
    if not imgs:
        raise ConfigError("no camera images to write; enable sim.cameras (head, wrist)")
    return np.concatenate(imgs, axis=1)


def write_png(image: np.ndarray, path: str | Path) -> Path:
    """Write an RGB uint8 image as PNG under a temporary name, then rename it to ``path``."""
    import cv2

    path = Path(path)
    if path.suffix.lower() != ".png":
        raise ConfigError(f"out must be a .png file, got {str(path)!r}")
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name + ".", suffix=".tmp.png")
    os.close(fd)
    try:
        if not cv2.imwrite(tmp, cv2.cvtColor(np.ascontiguousarray(image), cv2.COLOR_RGB2BGR)):
            raise VLAError(f"could not write {path}")
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def render_reset_png(env, seed: int, path: str | Path) -> Path:
    """Reset ``env`` with ``seed`` and write its head and wrist images side by side to ``path`` (PNG).
    Returns the path."""
    obs = env.reset(seed)
    return write_png(side_by_side(obs), path)
