"""One training update of the multi-task tiny token policy, with the fused linear + cross-entropy loss
(``vla/policies/linear_ce.py``, the default) against ``nn.Linear`` + ``F.cross_entropy`` on its logits.

    .venv/bin/python scripts/bench_tiny_update.py                       # 1 thread, 4 rounds of 20 updates
    .venv/bin/python scripts/bench_tiny_update.py --threads 2 --json out.json

The policy is ``tiny_film_multi300_2core``'s (``policy=tiny``, ``head=tokens``, FiLM, the auxiliary target
loss, frozen MiniLM when installed, else the hashed encoder), at batch 64 with two 64 x 64 cameras and
random uint8 images: the update's arithmetic does not depend on the pixel values. An update is forward,
backward and an AdamW step, as ``vla train`` runs it (without the data loading and augmentation, which
are the same for both). Rounds alternate the two losses on the same model and batch, so that a changing
machine load hits both; the ratio is of the medians over rounds. The losses agree to float32 rounding
(``tests/test_policies.py::test_factorized_token_loss_is_the_cross_entropy_of_its_logits``); this script
checks them once more on its batch before timing.
"""

from __future__ import annotations

import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _benchenv import (  # noqa: E402
    alternating_ms,
    frozen_language,
    machine,
    report,
    rounds_table,
    setup,
    synthetic_normalization,
    synthetic_update_batch,
    train_update,
    update_bench_args,
)

setup()

import torch  # noqa: E402

from vla.policies.base import PolicyFeatures  # noqa: E402
from vla.policies.factory import make_policy  # noqa: E402


def main() -> None:
    args = update_bench_args(__doc__.split("\n\n")[0], threads=1, rounds=4, updates=20, per="loss")
    torch.manual_seed(0)
    lang = frozen_language()
    cfg = dict(name="tiny", head="tokens", language=lang, aux_target_weight=1.0, film=True)
    norm = synthetic_normalization()
    policy = make_policy(cfg, norm, PolicyFeatures(cameras=("head", "wrist"), image_size=(64, 64)))
    policy.train()
    opt = torch.optim.AdamW(policy.parameters(), lr=3e-4)
    b = args.batch_size
    batch = synthetic_update_batch(b, policy.config.chunk_size)
    losses = {}
    for fused in (True, False):
        policy.fused_token_loss = fused
        losses[fused] = policy(batch)["loss"].item()
    if abs(losses[True] - losses[False]) > 1e-4 * abs(losses[False]):
        raise SystemExit(f"error: the two losses differ: {losses[True]} (fused) against {losses[False]}")

    def case(fused: bool):
        def call() -> None:
            policy.fused_token_loss = fused
            train_update(policy, opt, batch)

        return call

    cases = {"fused": case(True), "unfused": case(False)}
    ms = alternating_ms(cases, args.rounds, args.updates, warmup=3)
    med = {name: statistics.median(v) for name, v in ms.items()}
    result = {
        "machine": machine(),
        "policy": cfg,
        "batch_size": b,
        "threads": args.threads,
        "ms_per_update": ms,
        "median_ms": med,
        "speedup_fused_over_unfused": med["unfused"] / med["fused"],
        "loss": losses[True],
    }
    title = f"tiny token policy, one update (batch {b}, {args.threads} thread(s), {lang})"
    table = rounds_table(title, "token loss", ms)
    report(table, f"fused / unfused speed: {result['speedup_fused_over_unfused']:.2f}x", result, args.json)


if __name__ == "__main__":
    main()
