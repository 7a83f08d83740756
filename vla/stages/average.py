"""``vla average checkpoints=[<a>,<b>,...] [weights=[wa,wb,...]] out=<dir>``: one checkpoint from several.

Uniform weights average one run's checkpoints (LAWA / fairseq checkpoint averaging); ``weights`` mix a start
and its ``init_from`` fine-tune (WiSE-FT, Wortsman et al. 2022: ``weights=[0.5,0.5]``). The result is
``<out>/<step:06d>/`` with ``<out>/last`` pointing at it, so ``vla eval checkpoint=<out>`` runs it and
``vla pipeline`` reuses it; ``<out>/average.yaml`` holds the composed config and ``<out>/summary.json`` the
members, their weights and the seconds it took. Every checkpoint must be the
same policy (config, features, normalization): see ``vla.policies.checkpoint.average_checkpoints``.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path

from vla.errors import ConfigError

HELP = "average checkpoints' weights into one (LAWA, or WiSE-FT of a start and its fine-tune)"


@dataclass
class AverageConfig:
    """checkpoints: step, checkpoints or run dirs (the last one's meta is kept); weights: one per checkpoint,
    scaled to sum to 1 (empty: uniform); out: the checkpoints dir that receives ``<step:06d>/`` and
    ``last``; step: the step recorded (-1: the last checkpoint's); overwrite: replace an existing
    ``<out>/<step:06d>/``; seed: unused (averaging draws nothing), kept so every stage takes one."""

    checkpoints: list[str] = field(default_factory=list)
    weights: list[float] = field(default_factory=list)
    out: str = "data/average"
    step: int = -1
    overwrite: bool = False
    seed: int = 0

    def __post_init__(self) -> None:
        self.checkpoints = [str(c) for c in self.checkpoints]
        self.weights = [float(w) for w in self.weights]
        if not self.checkpoints:
            raise ConfigError("checkpoints is empty: pass checkpoints=[<run or step dir>,...]")
        if self.weights and len(self.weights) != len(self.checkpoints):
            raise ConfigError(
                f"{len(self.weights)} weights for {len(self.checkpoints)} checkpoints: give one weight per "
                "checkpoint (or none for a uniform mean)"
            )
        if self.step < -1:
            raise ConfigError(f"step={self.step} must be >= 0 (or -1 for the last checkpoint's step)")


SCHEMA = AverageConfig


def run(cfg: AverageConfig) -> Path:
    from rich.console import Console
    from rich.table import Table

    from vla.config import save_config
    from vla.data.atomic import atomic_write_text
    from vla.policies import average_checkpoints, read_meta
    from vla.policies.checkpoint import resolve_checkpoint_dir

    t0 = time.perf_counter()
    dirs = [resolve_checkpoint_dir(c) for c in cfg.checkpoints]
    metas = [read_meta(d) for d in dirs]
    step = int(metas[-1]["step"]) if cfg.step < 0 else cfg.step
    written = average_checkpoints(
        dirs, cfg.out, step=step, update_last=True, overwrite=cfg.overwrite, weights=cfg.weights or None
    )
    mix = read_meta(written).get("averaged_weights") or [1 / len(dirs)] * len(dirs)
    seconds = time.perf_counter() - t0
    summary = {
        "checkpoint": str(written),
        "members": [str(d) for d in dirs],
        "weights": mix,
        "seconds": seconds,
    }
    atomic_write_text(Path(cfg.out) / "summary.json", json.dumps(summary, indent=2) + "\n")
    save_config(cfg, Path(cfg.out) / "average.yaml")
    table = Table(title=f"vla average -> {written} ({seconds:.1f} s)")
    for col in ("checkpoint", "step", "weight"):
        table.add_column(col, justify="left" if col == "checkpoint" else "right")
    for d, meta, w in zip(dirs, metas, mix, strict=True):
        table.add_row(str(d), str(meta.get("step", "?")), f"{w:.4g}")
    Console().print(table)
    return written
