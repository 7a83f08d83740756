"""One training update of the chunk-50 transformer policies side by side: the token policy with its dense
head (``policy.token_dim=0``), with the factorized head (``token_dim=32``, the fused Linear +
cross-entropy) and, for reference, the continuous ACT with its CVAE encoder (2 layers over [CLS, state,
50 actions]) and without it (``policy.use_vae=false``: z = 0, no KL term).

    .venv/bin/python scripts/bench_token_head.py --threads 2              # 3 rounds of 10 updates each
    .venv/bin/python scripts/bench_token_head.py --threads 2 --json out.json

The policies are ``act_film_multi300_randomized_mix``'s, ``act_film_multi300_novae``'s and
``token_film_multi300_randomized_mix``'s
(k = 50, dim_model 128, 2 + 1 layers, FiLM on the [16, 32, 64, 64] small CNN, the auxiliary target loss,
frozen MiniLM when installed, else the hashed encoder), at batch 64 with two 64 x 64 cameras and random
uint8 images. An update is forward, backward and an AdamW step, as ``vla train`` runs it (without the data
loading, which is the same for all three). Rounds alternate the policies, so that a changing machine load
hits each; the ratios are of the medians over rounds.
"""

from __future__ import annotations

import functools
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

RECIPE = dict(
    chunk_size=50,
    aux_target_weight=1.0,
    film=True,
    small_cnn_channels=[16, 32, 64, 64],
    dim_model=128,
    n_heads=4,
    dim_feedforward=512,
    n_encoder_layers=2,
    n_decoder_layers=1,
)
"""The chunk-50 CPU recipe shared by the three policies (``configs/experiment/*_randomized_mix.yaml``)."""

POLICIES = {
    "token, dense head": dict(name="token", token_dim=0),
    "token, factorized head (token_dim=32)": dict(name="token", token_dim=32),
    "act (continuous)": dict(name="act", n_vae_encoder_layers=2),
    "act without the CVAE (use_vae=false)": dict(name="act", n_vae_encoder_layers=2, use_vae=False),
}


def main() -> None:
    args = update_bench_args(__doc__.split("\n\n")[0], threads=2, rounds=3, updates=10, per="policy")
    lang = frozen_language()
    features = PolicyFeatures(cameras=("head", "wrist"), image_size=(64, 64))
    batch = synthetic_update_batch(args.batch_size, RECIPE["chunk_size"])
    runs = {}
    for label, cfg in POLICIES.items():
        torch.manual_seed(0)
        policy = make_policy(dict(RECIPE, language=lang, **cfg), synthetic_normalization(), features)
        policy.train()
        runs[label] = (policy, torch.optim.AdamW(policy.parameters(), lr=3e-4))

    cases = {
        label: functools.partial(train_update, policy, opt, batch) for label, (policy, opt) in runs.items()
    }
    ms = alternating_ms(cases, args.rounds, args.updates, warmup=2)
    med = {label: statistics.median(v) for label, v in ms.items()}
    dense, factorized, act, act_novae = (med[label] for label in POLICIES)
    result = {
        "machine": machine(),
        "recipe": dict(RECIPE, language=lang),
        "policies": POLICIES,
        "batch_size": args.batch_size,
        "threads": args.threads,
        "ms_per_update": ms,
        "median_ms": med,
        "params": {label: sum(p.numel() for p in runs[label][0].parameters()) for label in runs},
        "speedup_factorized_over_dense": dense / factorized,
        "factorized_over_act": factorized / act,
        "speedup_act_without_cvae": act / act_novae,
    }
    title = f"one update at k = 50 (batch {args.batch_size}, {args.threads} thread(s), {lang})"
    params = {label: f"{n:,}" for label, n in result["params"].items()}
    table = rounds_table(title, "policy", ms, {"params": params})
    summary = (
        f"factorized / dense speed: {result['speedup_factorized_over_dense']:.2f}x; "
        f"factorized update / ACT update: {result['factorized_over_act']:.2f}x; "
        f"ACT without / with the CVAE speed: {result['speedup_act_without_cvae']:.2f}x"
    )
    report(table, summary, result, args.json)


if __name__ == "__main__":
    main()
