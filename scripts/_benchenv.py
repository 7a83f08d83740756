"""Start-up shared by the benchmark scripts: the project importable, and the headless, offline defaults
that ``make`` and the tests also set (EGL rendering, llvmpipe without its own threads, offline hubs, the
shared menagerie model when it is present). Call :func:`setup` before importing ``vla`` or ``mujoco``."""

from __future__ import annotations

import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
"""The project root."""

DEFAULTS = {"MUJOCO_GL": "egl", "LP_NUM_THREADS": "0", "HF_HUB_OFFLINE": "1"}


def setup() -> Path:
    """Put the project on ``sys.path`` and set the environment defaults (an explicit value wins)."""
    if str(ROOT) not in sys.path:
        sys.path.insert(0, str(ROOT))
    for key, value in DEFAULTS.items():
        os.environ.setdefault(key, value)
    shared = ROOT.parent / "shared" / "menagerie"
    if "MENAGERIE_ROOT" not in os.environ and shared.is_dir():
        os.environ["MENAGERIE_ROOT"] = str(shared)
    return ROOT
