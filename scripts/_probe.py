"""What the probe scripts (``probe_target.py``, ``probe_action_error.py``) share: their common arguments
and the trainer's held-out split of a checkpoint's run."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np


def probe_parser(description: str, val_episodes: int) -> argparse.ArgumentParser:
    """A parser with ``--dataset``, ``--checkpoint`` (repeatable), ``--stride``, ``--val-episodes``,
    ``--threads`` and ``--out``."""
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("--dataset", required=True, type=Path)
    ap.add_argument("--checkpoint", required=True, action="append", type=Path)
    ap.add_argument("--stride", type=int, default=5, help="every n-th validation frame is scored")
    ap.add_argument("--val-episodes", type=int, default=val_episodes, help="the training run's val_episodes")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out", type=Path, help="write the results as JSON here")
    return ap


def run_split(num_episodes: int, meta: dict, val_episodes: int) -> tuple[np.ndarray, np.ndarray]:
    """(train, validation) episode indices as a checkpoint's training run split them (the ``train.seed``
    of its ``meta``, ``vla.policies.read_meta``)."""
    from vla.data.dataset import split_episodes

    return split_episodes(num_episodes, val_episodes, int(meta.get("train", {}).get("seed", 0)))
