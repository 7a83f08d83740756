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


def checkpoint_table(title: str, results: list[dict]):
    """A rich table with a label column and one column ``[i]`` per result (a checkpoint)."""
    from rich.table import Table

    table = Table(title=title)
    table.add_column("", no_wrap=True)
    for i in range(len(results)):
        table.add_column(f"[{i + 1}]", justify="right")
    return table


def show_results(table, results: list[dict], out: Path | None, label_width: int = 40) -> None:
    """Print ``table`` (wide enough for its columns) and which checkpoint each ``[i]`` is; write
    ``results`` as JSON to ``out`` when given."""
    import json

    from rich.console import Console

    console = Console()
    Console(width=max(console.width, label_width + 10 * len(results))).print(table)
    for i, r in enumerate(results):
        console.print(f"[{i + 1}] {r['checkpoint']}", markup=False, highlight=False, soft_wrap=True)
    if out:
        out.write_text(json.dumps(results, indent=1))
