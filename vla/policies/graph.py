"""A policy's batch-1 inference as one traced and frozen TorchScript graph (fast CPU inference).

Eager batch-1 inference of these small networks spends a large share of each call in Python: module
calls, shape checks, dict lookups. :class:`InferenceGraph` traces ``model.predict_chunk`` once for the
fixed batch-1 input shapes with ``torch.jit.trace`` and freezes it (``torch.jit.freeze``: weights and
buffers folded in as constants, int8 packed weights included; no rewrites that change the numerics). The
instruction is not part of the graph: it is encoded eagerly (once per distinct text) and passed in as
``TASK_FEATURES``, so one graph serves every instruction. The graph returns the same chunk (raw radians)
as the eager model, checked when it is built; it holds the weights of that moment, so changing the
model's weights afterwards needs a new graph.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from typing import Any

import torch
from torch import Tensor, nn

from vla.errors import VLAError
from vla.keys import OBS_STATE, TASK, TASK_FEATURES, TIMESTAMP
from vla.policies.base import VLAPolicy

CHECK_TOLERANCE = 1e-4
"""Largest allowed |traced - eager| of the check chunk, radians."""


class GraphError(VLAError):
    """The traced graph could not be built or does not reproduce the eager model."""


class _Inputs(nn.Module):
    """``model.predict_chunk`` over positional tensors: one uint8 (1, 3, H, W) image per camera (the
    model's ``image_keys`` order), the state (1, state_dim) radians, the episode time (1,) s when the model
    ``uses_time``, and the language features (1, out_dim) float32."""

    def __init__(self, model: VLAPolicy) -> None:
        super().__init__()
        self.model = model
        self.keys = tuple(model.image_keys)
        self.uses_time = bool(model.uses_time)

    def forward(self, *inputs: Tensor) -> Tensor:
        n = len(self.keys)
        batch: dict[str, Any] = dict(zip(self.keys, inputs[:n], strict=True))
        batch[OBS_STATE] = inputs[n]
        if self.uses_time:
            batch[TIMESTAMP] = inputs[n + 1]
        batch[TASK_FEATURES] = inputs[-1]
        return self.model.predict_chunk(batch)


class InferenceGraph:
    """``model.predict_chunk`` for batch-1 batches as a frozen TorchScript graph.

    model: a :class:`VLAPolicy` (float32 or int8-quantized), put in eval mode; its weights must not change
    afterwards. Call it with the batch :class:`vla.policies.base.LearnedPolicy` builds (uint8 (1, 3, H, W)
    per image key, ``observation.state`` (1, state_dim) radians, ``timestamp`` (1,) s for a model that
    ``uses_time``, ``task`` a one-element list) and get the
    (1, k, action_dim) chunk in radians. Raises :class:`GraphError` when tracing fails or when the graph's
    chunk on a random check input differs from the eager model's by more than ``CHECK_TOLERANCE``.
    """

    def __init__(self, model: VLAPolicy, device: torch.device | str = "cpu") -> None:
        self.model = model.eval()
        self.device = torch.device(device)
        self.keys = tuple(model.image_keys)
        self._language: dict[str, Tensor] = {}
        h, w = model.features.image_size
        g = torch.Generator().manual_seed(0)
        images = [torch.randint(0, 256, (1, 3, h, w), generator=g, dtype=torch.uint8) for _ in self.keys]
        noise = torch.randn(model.state_dim, generator=g)
        state = (model.state_mean.cpu() + model.state_std.cpu() * noise).unsqueeze(0)
        self.uses_time = bool(model.uses_time)
        times = (torch.full((1,), 2.5),) if self.uses_time else ()
        example = [t.to(self.device) for t in (*images, state.float(), *times)]
        text = "pick up the red cup"
        with torch.inference_mode():
            example.append(self.language(text))
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")  # TracerWarnings: the batch-1 shapes are fixed
                    traced = torch.jit.trace(_Inputs(self.model), tuple(example), check_trace=False)
                    # optimize_numerics=False: no conv-batchnorm folding and the like, so the graph computes
                    # what the eager model does (with folding, int8 ACT-resnet18 moved by 0.056 rad)
                    self.graph = torch.jit.freeze(traced.eval(), optimize_numerics=False)
                n = len(self.keys)
                batch = {**dict(zip(self.keys, example, strict=False)), OBS_STATE: example[n], TASK: [text]}
                if self.uses_time:
                    batch[TIMESTAMP] = example[n + 1]
                eager = self.model.predict_chunk(batch)
                for _ in range(2):  # the profiling executor specializes the graph on its first runs
                    out = self.graph(*example)
            except Exception as ex:  # noqa: BLE001 - any tracing failure is reported the same way
                raise GraphError(
                    f"tracing {model.name}'s inference graph failed ({type(ex).__name__}: "
                    f"{' '.join(str(ex).split())[:200]}): pass jit=false to run it eagerly"
                ) from ex
        err = float((out - eager).abs().max())
        if not err <= CHECK_TOLERANCE:
            raise GraphError(
                f"{model.name}'s traced inference graph differs from the eager model by {err:.2e} rad "
                f"(> {CHECK_TOLERANCE:g}): pass jit=false to run it eagerly"
            )

    def language(self, text: str) -> Tensor:
        """The (1, out_dim) language features of ``text`` (encoded once per distinct text)."""
        feats = self._language.get(text)
        if feats is None:
            with torch.inference_mode():
                feats = self.model.language_encoder([text], device=self.device).float()
            self._language[text] = feats
        return feats

    def __call__(self, batch: Mapping[str, Any]) -> Tensor:
        texts = batch[TASK]
        text = texts if isinstance(texts, str) else texts[0]
        images = [batch[k] for k in self.keys]
        times = (batch[TIMESTAMP],) if self.uses_time else ()
        return self.graph(*images, batch[OBS_STATE], *times, self.language(str(text)))
