"""Discretization of normalized actions into per-DOF bins (action tokens).

Normalized actions lie in [-1, 1] (see :mod:`vla.policies.normalize`). ``n_bins`` equal bins cover that
range; a value maps to the bin containing it and a token maps back to its bin centre, so the round trip
error is at most half a bin width, ``1 / n_bins`` in normalized units.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import Tensor, nn


def discretize(action_norm: Tensor, n_bins: int) -> Tensor:
    """Normalized actions (any shape, values clamped to [-1, 1]) -> int64 tokens in [0, n_bins)."""
    x = (action_norm.float().clamp(-1.0, 1.0) + 1.0) * (0.5 * n_bins)
    return x.floor().long().clamp_(0, n_bins - 1)


def undiscretize(tokens: Tensor, n_bins: int) -> Tensor:
    """int64 tokens -> normalized bin centres ``-1 + (t + 0.5) * 2 / n_bins`` (float32)."""
    return (tokens.float() + 0.5) * (2.0 / n_bins) - 1.0


def factorized_codes(code: nn.Linear, slot_embed: Tensor, h: Tensor, token_dim: int) -> Tensor:
    """The codes of a factorized token head: ``GELU(code(h) + slot_embed)``.

    ``code(h)`` (..., n * token_dim) is cut into n codes of ``token_dim``; ``slot_embed`` (n, token_dim)
    tells the n (chunk step, DOF) slots apart. Returns (..., n, token_dim): one shared
    ``Linear(token_dim, n_bins)`` turns each into logits (:func:`~vla.policies.linear_ce.linear_cross_entropy`
    fuses it with the loss). The tiny policy (one code Linear for all k x 31 slots) and the token policy
    (per decoder query: 31 slots) share it.
    """
    return F.gelu(code(h).view(*h.shape[:-1], -1, token_dim) + slot_embed)


LOG_PROB_FLOOR = -80.0
"""Sampling treats bins with a log-probability below this as impossible (exp(-80) = 1.8e-35)."""


def sample_tokens(
    logits: Tensor, temperature: float, generator: torch.Generator | None = None
) -> tuple[Tensor, Tensor]:
    """Draw tokens from ``logits`` (..., n_bins) and return (tokens, log-probs of the drawn tokens).

    ``temperature == 0``: argmax, log-probs under the temperature-1 distribution.
    ``temperature > 0``: tokens ~ softmax(logits / T); log-probs under that same distribution. Drawn by
    inverting each row's CDF at one uniform draw from ``generator`` (the first bin whose cumulative
    probability exceeds it, so a zero-probability bin is never drawn). Bins below ``exp(-80)`` count as
    zero: float32 cannot resolve them in a cumulative sum anyway, and their ``exp`` would be subnormal,
    which is slow on CPUs. 4x faster than ``torch.multinomial`` at (10, 31, 256) on one CPU thread.
    """
    if temperature < 0:
        raise ValueError(f"temperature must be >= 0, got {temperature}")
    logits = logits.float()
    if temperature == 0:
        tokens = logits.argmax(dim=-1)
        logp = torch.log_softmax(logits, dim=-1)
    else:
        logp = torch.log_softmax(logits / temperature, dim=-1)
        cdf = logp.clamp_min(LOG_PROB_FLOOR).exp_().masked_fill_(logp < LOG_PROB_FLOOR, 0.0).cumsum_(dim=-1)
        u = torch.rand((*logp.shape[:-1], 1), generator=generator, dtype=cdf.dtype) * cdf[..., -1:]
        tokens = torch.searchsorted(cdf, u, right=True).squeeze(-1).clamp_(max=logp.shape[-1] - 1)
    return tokens, logp.gather(-1, tokens.unsqueeze(-1)).squeeze(-1)


def token_log_probs(logits: Tensor, tokens: Tensor, temperature: float = 1.0) -> Tensor:
    """Differentiable log-probs of ``tokens`` under softmax(logits / T) (T == 0 is treated as 1)."""
    t = 1.0 if temperature == 0 else float(temperature)
    logp = torch.log_softmax(logits.float() / t, dim=-1)
    return logp.gather(-1, tokens.long().unsqueeze(-1)).squeeze(-1)
