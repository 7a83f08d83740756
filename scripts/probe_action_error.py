"""Which joints does a policy get wrong? Per-joint action error on a run's held-out frames, in radians.

    .venv/bin/python scripts/probe_action_error.py --dataset data/experiments/tiny_aux_multi300/lerobot \\
        --val-episodes 50 \\
        --checkpoint data/experiments/tiny_film_multi300_2core/tiny_tokens_film/checkpoints/018000 \\
        --checkpoint data/experiments/tiny_film_multi300_lr1e3_ema/tiny_tokens_film/checkpoints/018000

For each checkpoint, the policy predicts its action chunk (``predict_chunk``: radians, what the executor
receives; the argmax bins for a token head) on every ``--stride``-th frame of the validation episodes (the
trainer's split: ``--val-episodes`` as the run's ``val_episodes``, seed from the checkpoint), and the mean
absolute error against the demonstrated chunk (unpadded steps) is reported per joint group (waist, right
arm, right hand, left arm and hand) and for the joints with the largest error, with the share of errors
above 0.1 rad. The baseline beside it holds the current joint state for the whole chunk (a policy that
does not move): the (chunk step, joint) slots whose mean error is more than twice that baseline's are
counted over the joints the demonstrations move. Validation loss says how well a policy fits the
demonstrations; this says where it misses, and in the units the robot moves in. The same frames serve
every checkpoint, so the numbers compare side by side.
"""

from __future__ import annotations

import sys

import numpy as np
import torch
from _probe import checkpoint_table, probe_parser, run_split, show_results

from vla.data.dataset import ChunkDataset
from vla.errors import VLAError
from vla.policies.checkpoint import load_policy, read_meta
from vla.sim.robots import (
    LEFT_ARM_JOINTS,
    LEFT_HAND_JOINTS,
    RIGHT_ARM_JOINTS,
    RIGHT_HAND_JOINTS,
    UPPER_BODY_JOINTS,
    WAIST_JOINTS,
)

GROUPS = {
    "waist": WAIST_JOINTS,
    "right arm": RIGHT_ARM_JOINTS,
    "right hand": RIGHT_HAND_JOINTS,
    "left arm + hand": LEFT_ARM_JOINTS + LEFT_HAND_JOINTS,
}


@torch.no_grad()
def slot_errors(
    policy, ds: ChunkDataset, rows: np.ndarray, batch: int = 128
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
    """Over ``rows``: the policy's absolute errors (valid chunk steps, 31) in radians, the same for holding
    the current joint state (every chunk step = ``observation.state``), and the per-(chunk step, joint)
    mean errors of both, (k, 31) each."""
    errs, holds, sums, hold_sums, counts = [], [], 0.0, 0.0, 0.0
    for i in range(0, len(rows), batch):
        b = ds.get_batch(rows[i : i + batch])
        target = b["action"].float()
        err = (policy.predict_chunk(b).float() - target).abs()
        hold = (b["observation.state"].float()[:, None, :] - target).abs()
        valid = ~b["action_is_pad"]
        errs.append(err[valid])
        holds.append(hold[valid])
        w = valid.float()[..., None]
        sums = sums + (err * w).sum(0)
        hold_sums = hold_sums + (hold * w).sum(0)
        counts = counts + w.sum(0)
    n = counts.clamp_min(1.0)
    return torch.cat(errs), torch.cat(holds), sums / n, hold_sums / n


def main(argv: list[str] | None = None) -> int:
    ap = probe_parser(__doc__.splitlines()[0], val_episodes=50)
    ap.add_argument("--top", type=int, default=6, help="joints listed by largest error")
    args = ap.parse_args(argv)
    torch.set_num_threads(args.threads)
    try:
        if args.out is not None and args.out.exists():
            raise VLAError(f"{args.out} exists: choose another --out or delete it")
        ds = ChunkDataset(args.dataset, progress=False)
        results = []
        for ckpt in args.checkpoint:
            _, val_eps = run_split(ds.num_episodes, read_meta(ckpt), args.val_episodes)
            policy = load_policy(ckpt, device="cpu")
            if policy.chunk_size != ds.chunk_size:
                ds = ChunkDataset(args.dataset, chunk_size=policy.chunk_size, progress=False)
            err, hold, slot, hold_slot = slot_errors(policy, ds, ds.frames_of(val_eps)[:: args.stride])
            per_joint = err.mean(0)
            moving = hold_slot.mean(0) > 1e-3  # joints the demonstrations move (not the held left arm)
            results.append(
                {
                    "checkpoint": str(ckpt),
                    "chunk_steps": int(err.shape[0]),
                    "mean_rad": float(err.mean()),
                    "hold_mean_rad": float(hold.mean()),
                    "share_above_0.1rad": float((err > 0.1).float().mean()),
                    "slots_worse_than_2x_hold": int((slot[:, moving] > 2 * hold_slot[:, moving]).sum()),
                    "moving_slots": int(moving.sum()) * int(slot.shape[0]),
                    "slot_rad": slot.tolist(),
                    "hold_slot_rad": hold_slot.tolist(),
                    "groups_rad": {
                        g: float(per_joint[[UPPER_BODY_JOINTS.index(j) for j in js]].mean())
                        for g, js in GROUPS.items()
                    },
                    "joints_rad": {j: float(per_joint[i]) for i, j in enumerate(UPPER_BODY_JOINTS)},
                }
            )
    except VLAError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    table = checkpoint_table(f"action error on held-out frames, rad ({args.dataset})", results)
    table.add_row("all joints", *[f"{r['mean_rad']:.4f}" for r in results])
    table.add_row("holding the current state", *[f"{r['hold_mean_rad']:.4f}" for r in results])
    table.add_row("share > 0.1 rad", *[f"{100 * r['share_above_0.1rad']:.1f}%" for r in results])
    table.add_row(
        "(step, joint) slots > 2x holding",
        *[f"{r['slots_worse_than_2x_hold']}/{r['moving_slots']}" for r in results],
    )
    for g in GROUPS:
        table.add_row(g, *[f"{r['groups_rad'][g]:.4f}" for r in results])
    ref = results[0]["joints_rad"]
    for j in sorted(ref, key=ref.get, reverse=True)[: args.top]:
        table.add_row(j, *[f"{r['joints_rad'][j]:.4f}" for r in results])
    show_results(table, results, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
