"""Run logging shared by the training stages: wandb, a rich progress bar, a metrics file and a summary table.

Only the main process (rank 0) should create these with ``enabled=True``; on other ranks every method
is a no-op so the training loop needs no rank checks.
"""

from __future__ import annotations

import json
import math
import os
import time
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from vla.errors import ConfigError

WANDB_MODES = ("offline", "online", "disabled")


@dataclass
class WandbConfig:
    """wandb logging.

    mode: ``offline`` (default: logs under ``<out>/wandb``, sync later with ``wandb sync``), ``online``
        (needs network and a login) or ``disabled``.
    project: the wandb project; name: the run name (default: the output folder's name).
    """

    mode: str = "offline"
    project: str = "vla"
    name: str | None = None

    def __post_init__(self) -> None:
        if self.mode not in WANDB_MODES:
            raise ConfigError(f"wandb.mode={self.mode!r} is invalid: expected {' | '.join(WANDB_MODES)}")


class RunLogger:
    """wandb (``WANDB_DIR`` = ``out``) plus ``<out>/metrics.jsonl`` (one JSON object per logged step).

    ``resume``: keep earlier metrics lines up to ``start_step`` (later ones, logged after the checkpoint
    a resumed run starts from, are dropped) and continue the same wandb run id.
    """

    def __init__(
        self,
        cfg: WandbConfig,
        out: Path,
        config: Mapping[str, Any],
        enabled: bool = True,
        resume: bool = False,
        start_step: int = 0,
        job_type: str = "train",
    ):
        self.enabled = enabled
        self.out = Path(out)
        self.metrics_path = self.out / "metrics.jsonl"
        self._run = None
        if not enabled:
            return
        self.out.mkdir(parents=True, exist_ok=True)
        self._truncate_metrics(start_step if resume else 0)
        self._metrics = open(self.metrics_path, "a", encoding="utf-8")
        if cfg.mode != "disabled":
            self._run = _wandb_init(cfg, self.out, dict(config), resume, job_type)

    def _truncate_metrics(self, keep_until: int) -> None:
        if not self.metrics_path.exists():
            return
        lines = []
        for line in self.metrics_path.read_text(encoding="utf-8").splitlines():
            try:
                if json.loads(line).get("step", 0) <= keep_until:
                    lines.append(line)
            except json.JSONDecodeError:
                continue  # a line cut by a crash
        tmp = self.metrics_path.with_name(f".{self.metrics_path.name}.tmp-{os.getpid()}")
        tmp.write_text("".join(x + "\n" for x in lines), encoding="utf-8")
        tmp.replace(self.metrics_path)

    def log(self, metrics: Mapping[str, Any], step: int) -> None:
        """Append ``{"step": step, **metrics}`` to metrics.jsonl and log it to wandb at ``step``."""
        if not self.enabled:
            return
        row = {"step": int(step), **{k: _jsonable(v) for k, v in metrics.items()}}
        self._metrics.write(json.dumps(row) + "\n")
        self._metrics.flush()
        if self._run is not None:
            self._run.log({k: v for k, v in row.items() if k != "step"}, step=int(step))

    def summary(self, values: Mapping[str, Any]) -> None:
        if self._run is not None:
            for k, v in values.items():
                self._run.summary[k] = _jsonable(v)

    def finish(self) -> None:
        if not self.enabled:
            return
        self._metrics.close()
        if self._run is not None:
            self._run.finish(quiet=True)
            self._run = None


def _wandb_init(cfg: WandbConfig, out: Path, config: dict, resume: bool, job_type: str):
    os.environ["WANDB_DIR"] = str(out)
    os.environ.setdefault("WANDB_SILENT", "true")
    import wandb

    id_file = out / "wandb_run_id"
    run_id = id_file.read_text().strip() if resume and id_file.exists() else wandb.util.generate_id()
    id_file.write_text(run_id + "\n")
    return wandb.init(
        project=cfg.project,
        name=cfg.name or out.name,
        id=run_id,
        resume="allow",
        mode=cfg.mode,
        dir=str(out),
        config=config,
        job_type=job_type,
        settings=wandb.Settings(console="off", silent=True, x_disable_stats=True),
    )


def _jsonable(v: Any) -> Any:
    if hasattr(v, "item") and callable(v.item):
        v = v.item()
    if isinstance(v, float) and not math.isfinite(v):
        return str(v)
    return v


class TrainProgress:
    """A rich progress bar over steps showing the latest loss, learning rate and samples/s."""

    def __init__(self, total: int, start: int = 0, enabled: bool = True, description: str = "train"):
        self.enabled = enabled
        self._bar = None
        if not enabled:
            return
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        self._bar = Progress(
            TextColumn("[bold]{task.description}"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("{task.fields[info]}"),
            TimeElapsedColumn(),
            TimeRemainingColumn(),
        )
        self._bar.start()
        self._task = self._bar.add_task(description, total=total, completed=start, info="")

    def update(self, step: int, **fields: float) -> None:
        """Move to ``step`` and show ``fields`` (e.g. loss=..., lr=..., samples_s=...)."""
        if self._bar is None:
            return
        info = "  ".join(f"{k} {_fmt(v)}" for k, v in fields.items())
        self._bar.update(self._task, completed=step, info=info)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.stop()
            self._bar = None


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        if v != 0 and (abs(v) < 1e-3 or abs(v) >= 1e5):
            return f"{v:.2e}"
        return f"{v:.4g}"
    return str(v)


def summary_table(title: str, rows: Mapping[str, Any], enabled: bool = True) -> None:
    """Print a two-column rich table (metric, value)."""
    if not enabled:
        return
    from rich.console import Console
    from rich.table import Table

    table = Table(title=title)
    table.add_column("metric")
    table.add_column("value", justify="right")
    for k, v in rows.items():
        table.add_row(str(k), _fmt(v) if v is not None else "-")
    Console().print(table)


class Throughput:
    """Samples per second over a sliding window of recent steps (wall clock, seconds)."""

    def __init__(self, window: int = 20):
        self.window = window
        self._marks: list[tuple[float, int]] = []

    def mark(self, samples_done: int) -> None:
        self._marks.append((time.perf_counter(), samples_done))
        if len(self._marks) > self.window + 1:
            self._marks.pop(0)

    def rate(self) -> float:
        if len(self._marks) < 2:
            return float("nan")
        (t0, n0), (t1, n1) = self._marks[0], self._marks[-1]
        return (n1 - n0) / max(t1 - t0, 1e-9)
