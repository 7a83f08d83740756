"""Real (untrained) tiny-policy checkpoints for the tests that drive eval and grpo through the CLI."""

from __future__ import annotations

from pathlib import Path
from typing import Any

UNIT_STATS = {
    "mean": [0.0] * 31,
    "std": [1.0] * 31,
    "min": [-1.0] * 31,
    "max": [1.0] * 31,
    "q01": [-1.0] * 31,
    "q99": [1.0] * 31,
}
"""Normalization statistics of a unit box in every joint (state and action alike)."""

TINY = {
    "name": "tiny",
    "chunk_size": 5,
    "channels": [8, 8],
    "keypoints": 4,
    "hidden_dim": 32,
    "state_hidden": 16,
    "lang_dim": 16,
    "hash_buckets": 64,
}
"""A tiny policy small enough for tests (chunk 5)."""


def save_tiny_checkpoint(
    root: Path,
    image_size: int,
    stats: dict[str, list[float]] | None = None,
    seed: int | None = None,
    **cfg: Any,
) -> Path:
    """Build ``TINY`` (updated with ``cfg``) for two cameras at ``image_size`` with ``stats`` (default
    ``UNIT_STATS``) for state and action, seeding torch first when ``seed`` is given, and save it with
    ``save_checkpoint`` as step 0 in ``root``."""
    import torch

    from vla.policies.base import PolicyFeatures
    from vla.policies.checkpoint import save_checkpoint
    from vla.policies.factory import make_policy
    from vla.policies.normalize import Normalization

    st = UNIT_STATS if stats is None else stats
    norm = Normalization.from_stats({"observation.state": st, "action": st})
    if seed is not None:
        torch.manual_seed(seed)
    model = make_policy({**TINY, **cfg}, norm, PolicyFeatures(("head", "wrist"), (image_size, image_size)))
    save_checkpoint(root, model, step=0)
    return root
