"""State and action normalization statistics that travel inside every checkpoint.

Built once from a LeRobot dataset's ``meta/stats.json`` (lerobot 0.6.1 writes, per feature, ``min``,
``max``, ``mean``, ``std``, ``count`` and quantiles ``q01``, ``q10``, ``q50``, ``q90``, ``q99``), stored as
``normalization.json`` next to the weights and applied inside the policy as registered buffers, so
evaluation uses exactly the training normalization.

- States (radians) -> ``(x - mean) / std``, with ``std`` floored at ``std_floor`` (radians): joints that
  never move in the data would otherwise amplify simulator jitter.
- Actions (radians) -> ``2 (a - low) / (high - low) - 1`` clamped to [-1, 1]; ``low``/``high`` are
  ``min``/``max`` (``action_norm=minmax``) or ``q01``/``q99`` (``quantile``); a range narrower than
  ``range_floor`` (radians) is widened symmetrically to it.
- Delta actions (``policy.action_frame=delta``): the chunk relative to the observed joint positions,
  ``a_k - s`` (radians), mapped to [-1, 1] by bounds of their own per chunk step and DOF,
  ``delta_low``/``delta_high`` (k, action_dim), taken from the training frames' chunks by
  :meth:`Normalization.with_chunk_deltas` (the same ``minmax``/``quantile`` rule and ``range_floor``). The
  dataset statistics cannot give them: they depend on the chunk size.
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vla.errors import DataError
from vla.keys import ACTION, OBS_STATE, TARGET_XY

FORMAT = "vla.normalization/1"
TARGET_STD_FLOOR = 1e-3
"""Metres: a target that never moves in the data would otherwise make its standardized label blow up."""


def _vector(stats: dict, feature: str, key: str, source: str) -> np.ndarray:
    try:
        value = stats[feature][key]
    except (KeyError, TypeError):
        raise DataError(
            f"{source} has no '{feature}.{key}' statistic: recompute the dataset statistics (vla convert)"
        ) from None
    arr = np.asarray(value, dtype=np.float64).reshape(-1)
    if arr.size == 0 or not np.all(np.isfinite(arr)):
        raise DataError(f"{source}: '{feature}.{key}' is empty or not finite")
    return arr


def _widened(low: np.ndarray, high: np.ndarray, range_floor: float) -> tuple[np.ndarray, np.ndarray]:
    """``(low, high)`` with every range narrower than ``range_floor`` widened symmetrically to it."""
    centre = 0.5 * (low + high)
    half = 0.5 * np.maximum(high - low, range_floor)
    return centre - half, centre + half


def _finite_list(v: Any) -> bool:
    return isinstance(v, list) and all(
        isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in v
    )


@dataclass
class Normalization:
    """Per-DOF statistics (all radians, float32 vectors of length state_dim / action_dim)."""

    state_mean: np.ndarray
    state_std: np.ndarray
    action_low: np.ndarray
    action_high: np.ndarray
    action_norm: str = "minmax"
    target_mean: np.ndarray | None = None
    """Mean and std (metres, world frame x, y) of the dataset's ``aux.target_xy`` label; None without one."""
    target_std: np.ndarray | None = None
    delta_low: np.ndarray | None = None
    """Bounds (radians, (k, action_dim)) of ``a_k - s``, chunk step k after the observed state s; None
    unless the policy predicts delta actions (:meth:`with_chunk_deltas`)."""
    delta_high: np.ndarray | None = None

    def __post_init__(self) -> None:
        if (self.delta_low is None) != (self.delta_high is None):
            raise DataError("normalization: delta_low and delta_high come together (or neither)")
        if self.delta_low is not None:
            for name in ("delta_low", "delta_high"):
                arr = np.asarray(getattr(self, name), dtype=np.float32)
                if arr.ndim != 2 or arr.size == 0 or not np.all(np.isfinite(arr)):
                    raise DataError(f"normalization.{name} must be a finite (chunk_size, action_dim) table")
                setattr(self, name, arr)
            if self.delta_low.shape != self.delta_high.shape or np.any(self.delta_high <= self.delta_low):
                raise DataError("normalization: delta_low/delta_high must have one shape and high > low")
        names = ["state_mean", "state_std", "action_low", "action_high"]
        if (self.target_mean is None) != (self.target_std is None):
            raise DataError("normalization: target_mean and target_std come together (or neither)")
        if self.target_mean is not None:
            names += ["target_mean", "target_std"]
        for name in names:
            arr = np.asarray(getattr(self, name), dtype=np.float32).reshape(-1)
            if arr.size == 0 or not np.all(np.isfinite(arr)):
                raise DataError(f"normalization.{name} is empty or not finite")
            setattr(self, name, arr)
        if self.target_mean is not None and (
            self.target_mean.shape != (2,) or self.target_std.shape != (2,) or np.any(self.target_std <= 0)
        ):
            raise DataError("normalization: target_mean/target_std must be 2 values each, std > 0")
        if self.state_mean.shape != self.state_std.shape:
            raise DataError(
                f"normalization: state_mean has {self.state_mean.size} vs state_std {self.state_std.size}"
            )
        if self.action_low.shape != self.action_high.shape:
            raise DataError(
                f"normalization: action_low has {self.action_low.size} entries but action_high "
                f"{self.action_high.size}"
            )
        if np.any(self.state_std <= 0) or np.any(self.action_high <= self.action_low):
            raise DataError("normalization: state_std must be > 0 and action_high > action_low")
        if self.delta_low is not None and self.delta_low.shape[1] != self.action_dim:
            raise DataError(
                f"normalization: delta bounds have {self.delta_low.shape[1]} DOFs but the actions "
                f"{self.action_dim}"
            )

    @property
    def state_dim(self) -> int:
        return int(self.state_mean.size)

    @property
    def action_dim(self) -> int:
        return int(self.action_low.size)

    @classmethod
    def from_stats(
        cls,
        stats: dict[str, Any],
        *,
        action_norm: str = "minmax",
        std_floor: float = 1e-2,
        range_floor: float = 1e-2,
        source: str = "dataset statistics",
    ) -> Normalization:
        """Build from parsed LeRobot ``stats.json`` content (``observation.state`` and ``action`` entries)."""
        if action_norm not in ("minmax", "quantile"):
            raise DataError(f"action_norm={action_norm!r} is invalid: expected minmax | quantile")
        mean = _vector(stats, OBS_STATE, "mean", source)
        std = np.maximum(_vector(stats, OBS_STATE, "std", source), std_floor)
        lo_key, hi_key = ("min", "max") if action_norm == "minmax" else ("q01", "q99")
        low = _vector(stats, ACTION, lo_key, source)
        high = _vector(stats, ACTION, hi_key, source)
        if low.shape != high.shape:
            raise DataError(f"{source}: action {lo_key} and {hi_key} have different sizes")
        low, high = _widened(low, high, range_floor)
        target_mean = target_std = None
        if TARGET_XY in stats:
            target_mean = _vector(stats, TARGET_XY, "mean", source)
            target_std = np.maximum(_vector(stats, TARGET_XY, "std", source), TARGET_STD_FLOOR)
        return cls(mean, std, low, high, action_norm, target_mean, target_std)

    def with_chunk_deltas(
        self, states: np.ndarray, chunks: np.ndarray, valid: np.ndarray, range_floor: float = 1e-2
    ) -> Normalization:
        """A copy with ``delta_low``/``delta_high`` from training chunks, by this ``action_norm``.

        states: (N, action_dim) observed joint positions, radians; chunks: (N, k, action_dim) the action
        chunks that follow them, radians; valid: (N, k) bool, False for steps past the episode's end
        (ignored). ``minmax`` takes each (step, DOF)'s min/max, ``quantile`` its q01/q99; a range
        narrower than ``range_floor`` radians is widened symmetrically to it.
        """
        states = np.asarray(states, np.float32)
        chunks = np.asarray(chunks, np.float32)
        valid = np.asarray(valid, bool)
        if (
            chunks.ndim != 3
            or states.shape != (chunks.shape[0], chunks.shape[2])
            or valid.shape != chunks.shape[:2]
        ):
            raise DataError(
                f"delta bounds: states {states.shape}, chunks {chunks.shape} and valid {valid.shape} "
                "do not match as (N, A), (N, k, A) and (N, k)"
            )
        if self.state_dim != self.action_dim:
            raise DataError(
                f"delta actions need the state to hold the {self.action_dim} commanded joints in action "
                f"order, but state_dim is {self.state_dim}: use policy.action_frame=absolute"
            )
        if chunks.shape[2] != self.action_dim:
            raise DataError(
                f"delta bounds: chunks have {chunks.shape[2]} DOFs, the actions {self.action_dim}"
            )
        if not valid.any(axis=0).all():
            raise DataError("delta bounds: some chunk step has no valid frame (episodes shorter than k?)")
        delta = chunks - states[:, None, :]
        delta[~valid] = np.nan  # padded steps repeat the last action: not part of the data
        if self.action_norm == "minmax":
            low, high = np.nanmin(delta, axis=0), np.nanmax(delta, axis=0)
        else:
            low, high = np.nanquantile(delta, [0.01, 0.99], axis=0)
        low, high = _widened(low, high, range_floor)
        return dataclasses.replace(self, delta_low=low, delta_high=high)

    @classmethod
    def from_stats_file(cls, path: str | Path, **kwargs: Any) -> Normalization:
        """Read a LeRobot ``meta/stats.json`` file; see :meth:`from_stats` for the keyword arguments."""
        path = Path(path)
        try:
            stats = json.loads(path.read_text())
        except FileNotFoundError:
            raise DataError(f"{path} not found: is this a LeRobot dataset (meta/stats.json)?") from None
        except (OSError, ValueError) as e:
            raise DataError(
                f"{path} is not readable JSON ({type(e).__name__}): recompute the statistics"
            ) from None
        return cls.from_stats(stats, source=str(path), **kwargs)

    @classmethod
    def from_dataset_root(cls, root: str | Path, **kwargs: Any) -> Normalization:
        """Read ``<root>/meta/stats.json`` of a LeRobot v3 dataset."""
        return cls.from_stats_file(Path(root) / "meta" / "stats.json", **kwargs)

    def to_dict(self) -> dict[str, Any]:
        d = {
            "format": FORMAT,
            "action_norm": self.action_norm,
            "state_mean": self.state_mean.tolist(),
            "state_std": self.state_std.tolist(),
            "action_low": self.action_low.tolist(),
            "action_high": self.action_high.tolist(),
        }
        if self.target_mean is not None:
            d["target_mean"], d["target_std"] = self.target_mean.tolist(), self.target_std.tolist()
        if self.delta_low is not None:
            d["delta_low"], d["delta_high"] = self.delta_low.tolist(), self.delta_high.tolist()
        return d

    def to_json(self) -> str:
        """JSON text (float32 values round-trip exactly through Python floats)."""
        return json.dumps(self.to_dict(), indent=1)

    @classmethod
    def from_dict(cls, d: dict[str, Any], source: str = "normalization") -> Normalization:
        try:
            vals = {k: d[k] for k in ("state_mean", "state_std", "action_low", "action_high")}
            vals.update({k: d[k] for k in ("target_mean", "target_std") if k in d})
            tables = {k: d[k] for k in ("delta_low", "delta_high") if k in d}
            action_norm = str(d.get("action_norm", "minmax"))
        except (KeyError, TypeError) as e:
            raise DataError(f"{source} lacks {e}: the checkpoint is incomplete, re-save it") from None
        for k, v in vals.items():
            if not _finite_list(v):
                raise DataError(f"{source}: '{k}' is not a list of finite numbers")
        for k, v in tables.items():
            if not (isinstance(v, list) and v and all(_finite_list(row) for row in v)):
                raise DataError(f"{source}: '{k}' is not a table (list of lists) of finite numbers")
        vals.update(tables)
        return cls(**vals, action_norm=action_norm)

    @classmethod
    def from_json(cls, text: str, source: str = "normalization.json") -> Normalization:
        try:
            d = json.loads(text)
        except ValueError:
            raise DataError(f"{source} is not valid JSON: the checkpoint is corrupt") from None
        if not isinstance(d, dict):
            raise DataError(f"{source} is not a JSON object: the checkpoint is corrupt")
        return cls.from_dict(d, source)

    def normalize_state(self, state: np.ndarray) -> np.ndarray:
        """numpy helper: radians -> normalized state."""
        return (np.asarray(state, np.float32) - self.state_mean) / self.state_std

    def normalize_action(self, action: np.ndarray) -> np.ndarray:
        """numpy helper: radians -> [-1, 1] (clamped)."""
        a = (
            2.0 * (np.asarray(action, np.float32) - self.action_low) / (self.action_high - self.action_low)
            - 1.0
        )
        return np.clip(a, -1.0, 1.0)

    def unnormalize_action(self, action: np.ndarray) -> np.ndarray:
        """numpy helper: [-1, 1] -> radians."""
        a = np.clip(np.asarray(action, np.float32), -1.0, 1.0)
        return (a + 1.0) * 0.5 * (self.action_high - self.action_low) + self.action_low
