"""``vla convert raw=<dir> out=<dir> repo_id=<str>``: HDF5 episodes -> a LeRobot v3.0 dataset.

Written with the lerobot library itself and verified after writing (``vla.data.lerobot.convert``).
Several shard directories may be given: ``raw=[data/collect/s0,data/collect/s1]``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from vla.data.lerobot import DEFAULT_CRF, DEFAULT_VCODEC, DEFAULT_VIDEO_FILE_MB
from vla.errors import ConfigError

HELP = "convert HDF5 episodes (one or more collect dirs) to a LeRobot v3 dataset with lerobot itself"


@dataclass
class ConvertConfig:
    """raw: collect output dir(s); out: the dataset root to create; repo_id: stored LeRobot id (no upload).

    images: ``video`` (mp4, ``vcodec`` at ``crf``) or ``png``; video_file_mb: start a new mp4 per camera past
    this size (bounds lerobot's remux of the growing file per episode); include_failed: keep success=false
    episodes;
    overwrite: replace an existing ``out``; seed: unused by the conversion itself (deterministic), kept so
    every stage takes one.
    """

    raw: Any = "data/collect"  # a dir or a list of dirs
    out: str = "data/lerobot/dataset"
    repo_id: str = "local/vla_g1"
    images: str = "video"
    vcodec: str = DEFAULT_VCODEC
    crf: int = DEFAULT_CRF
    video_file_mb: int = DEFAULT_VIDEO_FILE_MB
    include_failed: bool = False
    overwrite: bool = False
    progress: bool = True
    seed: int = 0

    def __post_init__(self) -> None:
        raw = [self.raw] if isinstance(self.raw, str) else list(self.raw)
        self.raw = [str(r) for r in raw]
        if not self.raw:
            raise ConfigError("raw is empty: pass raw=<collect dir> or raw=[dir1,dir2]")
        if int(self.video_file_mb) < 1:
            raise ConfigError(f"video_file_mb={self.video_file_mb} must be >= 1 (MB)")
        if self.images not in ("video", "png"):
            raise ConfigError(f"images={self.images!r}: choose images=video or images=png")
        for r in self.raw:
            if not Path(r).is_dir():
                raise ConfigError(f"raw dir {r} does not exist: pass raw=<the out of vla collect>")


SCHEMA = ConvertConfig


def run(cfg: ConvertConfig):
    from rich.console import Console

    from vla.config import save_config
    from vla.data.lerobot import convert

    report = convert(
        cfg.raw,
        cfg.out,
        cfg.repo_id,
        images=cfg.images,
        include_failed=cfg.include_failed,
        overwrite=cfg.overwrite,
        vcodec=cfg.vcodec,
        crf=cfg.crf,
        progress=cfg.progress,
        video_file_mb=cfg.video_file_mb,
    )
    save_config(cfg, Path(cfg.out) / "meta" / "vla_convert.yaml")
    console = Console()
    console.print(report.table())
    if report.skipped:
        console.print(report.skipped_table())
    return report
