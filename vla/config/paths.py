"""Where the Hydra config tree lives (``configs/`` at the project root)."""

import os
from pathlib import Path


def repo_root() -> Path:
    """The project root: the folder that holds ``configs/`` next to the ``vla`` package."""
    return Path(__file__).resolve().parents[2]


CONFIG_DIR = Path(os.environ.get("VLA_CONFIG_DIR", repo_root() / "configs")).resolve()
