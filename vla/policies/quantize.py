"""int8 dynamic quantization for fast batch-1 CPU inference."""

from __future__ import annotations

import copy
import warnings
from collections.abc import Sequence

import torch
from torch import nn

from vla.policies.base import VLAPolicy


def quantize_dynamic_int8(model: VLAPolicy, float_modules: Sequence[str] | None = None) -> VLAPolicy:
    """A CPU copy of ``model`` with every ``nn.Linear`` replaced by a dynamic int8 one (weights int8 with
    one scale per output channel, activations quantized per call), except those named in
    ``float_modules`` (default ``model.int8_float_modules``, what ``quantize=int8`` runs); convolutions,
    norms and embeddings stay float32. Inference only.

    Per-channel weight scales: with one scale per tensor, the token policy's 256 -> 31 x 256-bin output
    layer moved enough argmax bins to take pick_red_cup from 8/100 (fp32) to 4/100; per channel it scored
    7/100 at the same batch-1 speed-up (1.57x against 1.59x, scripts/bench_policies.py, 1 thread)."""
    q = copy.deepcopy(model).cpu().eval()
    keep = set(model.int8_float_modules if float_modules is None else float_modules)
    names = {n for n, m in q.named_modules() if isinstance(m, nn.Linear) and n not in keep}
    engines = torch.backends.quantized.supported_engines
    for engine in ("x86", "fbgemm", "qnnpack"):
        if engine in engines:
            torch.backends.quantized.engine = engine
            break
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        spec = {n: torch.ao.quantization.per_channel_dynamic_qconfig for n in names}
        torch.ao.quantization.quantize_dynamic(q, spec, dtype=torch.qint8, inplace=True)
    for p in q.parameters():
        p.requires_grad_(False)
    q.quantized = "int8"
    return q
