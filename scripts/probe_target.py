"""How well do a tiny policy's camera keypoints locate the task's target? A probe on frozen features.

    .venv/bin/python scripts/probe_target.py --dataset data/experiments/tiny_dart_cup300/lerobot \\
        --checkpoint data/experiments/grpo_dart_cup/tiny_tokens/checkpoints/008000 \\
        --checkpoint data/experiments/tiny_aux_cup/tiny_tokens_aux/checkpoints/008000

For each checkpoint (a ``policy=tiny`` one), the spatial-softmax keypoints of both cameras are computed,
frozen, on ``--frames`` frames drawn from the training episodes and on every ``--stride``-th frame of the
validation episodes (the trainer's split: ``--val-episodes`` as the run's ``val_episodes``, and the run's
``seed`` from the checkpoint). A
fresh MLP of the auxiliary loss's shape (``vla.policies.target_aux.target_mlp``) is fitted on the training
frames to the dataset's ``aux.target_xy`` label (the target object's start position, world x, y, metres),
and its mean error on the validation frames is reported in cm, beside the error of always guessing the
mean position. The same probe, seed and frames serve every checkpoint, so the numbers compare side by
side. The dataset must carry the label (``vla convert`` writes it).
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np
import torch
from _probe import probe_parser, run_split
from rich.console import Console
from rich.table import Table
from torch import nn

from vla.data.dataset import ChunkDataset
from vla.errors import VLAError
from vla.keys import TARGET_XY
from vla.policies.checkpoint import load_policy, read_meta
from vla.policies.target_aux import target_mlp


@torch.no_grad()
def keypoints(policy, ds: ChunkDataset, rows: np.ndarray, batch: int = 256) -> torch.Tensor:
    """(len(rows), n_cams * 2K) keypoints in [-1, 1] image coordinates."""
    out = []
    for i in range(0, len(rows), batch):
        b = ds.get_batch(rows[i : i + batch])
        out.append(policy._encode(b)[1].float())
    return torch.cat(out)


def fit_probe(x: torch.Tensor, y: torch.Tensor, steps: int, seed: int) -> nn.Module:
    """An MLP of the auxiliary head's shape fitted by Adam to the standardized label, full batch."""
    torch.manual_seed(seed)
    probe = target_mlp(x.shape[1])
    opt = torch.optim.Adam(probe.parameters(), lr=3e-3)
    for _ in range(steps):
        loss = nn.functional.mse_loss(probe(x), y)
        opt.zero_grad()
        loss.backward()
        opt.step()
    return probe


def main(argv: list[str] | None = None) -> int:
    ap = probe_parser(__doc__.splitlines()[0], val_episodes=20)
    ap.add_argument("--frames", type=int, default=8000, help="training frames the probe is fitted on")
    ap.add_argument("--steps", type=int, default=3000, help="Adam steps of the probe")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    torch.set_num_threads(args.threads)
    console = Console()
    try:
        ds = ChunkDataset(args.dataset, progress=True)
        if ds.target_xy is None:
            raise VLAError(f"{args.dataset} has no {TARGET_XY} label: re-convert it with vla convert")
        rows_out = []
        for ckpt in args.checkpoint:
            meta = read_meta(ckpt)
            train_eps, val_eps = run_split(ds.num_episodes, meta, args.val_episodes)
            rng = np.random.default_rng(args.seed)
            train_rows = np.sort(rng.choice(ds.frames_of(train_eps), size=args.frames, replace=False))
            val_rows = ds.frames_of(val_eps)[:: args.stride]
            policy = load_policy(ckpt, device="cpu")
            if policy.name != "tiny":
                raise VLAError(f"{ckpt} holds policy={policy.name}; the probe reads tiny keypoints")
            t0 = time.perf_counter()
            x_train, x_val = keypoints(policy, ds, train_rows), keypoints(policy, ds, val_rows)
            y_train = torch.from_numpy(ds.target_xy[train_rows])
            y_val = torch.from_numpy(ds.target_xy[val_rows])
            mean, std = y_train.mean(0), y_train.std(0)
            probe = fit_probe(x_train, (y_train - mean) / std, args.steps, args.seed)
            with torch.no_grad():
                pred = probe(x_val) * std + mean
                fit = probe(x_train) * std + mean
            err = 100 * (pred - y_val).norm(dim=1)
            rows_out.append(
                {
                    "checkpoint": str(ckpt),
                    "step": meta.get("step"),
                    "val_frames": len(val_rows),
                    "val_error_cm_mean": float(err.mean()),
                    "val_error_cm_median": float(err.median()),
                    "train_error_cm_mean": float((100 * (fit - y_train).norm(dim=1)).mean()),
                    "mean_guess_cm": float((100 * (mean - y_val).norm(dim=1)).mean()),
                    "seconds": time.perf_counter() - t0,
                }
            )
    except VLAError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    table = Table(title=f"target probe on frozen keypoints ({args.dataset})")
    for col in ("checkpoint", "val error cm (mean)", "median", "train fit cm", "guess the mean cm"):
        table.add_column(col, justify="left" if col == "checkpoint" else "right", no_wrap=col == "checkpoint")
    for r in rows_out:
        table.add_row(
            "/".join(Path(r["checkpoint"]).parts[-3:]),
            f"{r['val_error_cm_mean']:.2f}",
            f"{r['val_error_cm_median']:.2f}",
            f"{r['train_error_cm_mean']:.2f}",
            f"{r['mean_guess_cm']:.2f}",
        )
    console.print(table)
    if args.out:
        args.out.write_text(json.dumps(rows_out, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
