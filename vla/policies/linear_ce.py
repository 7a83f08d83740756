"""Fused linear + cross-entropy for token heads whose last layer is one Linear shared by every token.

The tiny policy's token head (and the token policy's with ``token_dim > 0``) ends in ``Linear(token_dim,
n_bins)`` applied to each of the k x 31 (chunk step, joint) codes of every sample: for the tiny policy at
batch 64 that is 19,840 rows of 256 logits (20 MB in float32).
Through ``nn.Linear`` and ``F.cross_entropy`` that tensor is streamed through memory by the bias copy, the
matmul, ``log_softmax``, ``argmax`` (for the accuracy), ``nll_loss``'s zero-filled gradient and
``log_softmax``'s backward. :class:`LinearCrossEntropy` does the same arithmetic in fewer passes: the
forward pass turns the logits into probabilities in place and keeps them, and the backward pass forms
``(softmax - one_hot) * grad`` from them in place before the two matmuls (so the graph can be
back-propagated once, as a training step does). The result equals
``F.cross_entropy(h @ W.T + b, target, reduction="none", label_smoothing=eps)`` to float32 rounding.
"""

from __future__ import annotations

import torch
from torch import Tensor
from torch.autograd.function import once_differentiable


class LinearCrossEntropy(torch.autograd.Function):
    """Per-row cross-entropy of ``h @ weight.T + bias`` against ``target``, and the argmax of each row.

    forward(h (N, D), weight (C, D), bias (C,) or None, target (N,) int64, label_smoothing)
    -> (ce (N,) float32, differentiable; argmax (N,) int64, not). Computed in float32 whatever the
    input dtypes (autocast is turned off inside); gradients come back in the inputs' dtypes.
    """

    @staticmethod
    def forward(ctx, h, weight, bias, target, label_smoothing=0.0):
        eps = float(label_smoothing)
        with torch.autocast(device_type=h.device.type, enabled=False):
            hf, wf = h.float(), weight.float()
            z = hf @ wf.T if bias is None else torch.addmm(bias.float(), hf, wf.T)
            argmax = z.argmax(1)
            picked = z.gather(1, target[:, None]).squeeze(1)
            mean_z = z.mean(1) if eps > 0 else None
            m = z.amax(1, keepdim=True)
            p = z.sub_(m).exp_()  # the logits become probabilities in place: the one (N, C) tensor kept
            total = p.sum(1, keepdim=True)
            p.div_(total)
            lse = total.log_().add_(m).squeeze(1)
            ce = lse - picked if mean_z is None else lse - (1.0 - eps) * picked - eps * mean_z
        ctx.save_for_backward(h, weight, target, p)
        ctx.label_smoothing, ctx.bias_dtype, ctx.spent = eps, None if bias is None else bias.dtype, False
        ctx.mark_non_differentiable(argmax)
        return ce, argmax

    @staticmethod
    @once_differentiable
    def backward(ctx, grad_ce, _grad_argmax):
        if ctx.spent:
            raise RuntimeError(
                "linear_cross_entropy: its graph can be back-propagated once (no retain_graph=True)"
            )
        ctx.spent = True
        h, weight, target, p = ctx.saved_tensors
        eps = ctx.label_smoothing
        with torch.autocast(device_type=h.device.type, enabled=False):
            g = grad_ce.float()[:, None]
            # d ce / d z = softmax(z) - (1 - eps) * one_hot(target) - eps / C, times each row's grad
            dz = p.mul_(g)  # in place: the saved probabilities serve one backward pass
            if eps > 0:
                dz.sub_(g * (eps / p.shape[1]))
            dz.scatter_add_(1, target[:, None], g * -(1.0 - eps))
            need_h, need_w, need_b = ctx.needs_input_grad[:3]
            grad_h = (dz @ weight.float()).to(h.dtype) if need_h else None
            grad_w = (dz.T @ h.float()).to(weight.dtype) if need_w else None
            grad_b = dz.sum(0).to(ctx.bias_dtype) if (need_b and ctx.bias_dtype is not None) else None
        return grad_h, grad_w, grad_b, None, None


def linear_cross_entropy(
    h: Tensor, weight: Tensor, bias: Tensor | None, target: Tensor, label_smoothing: float = 0.0
) -> tuple[Tensor, Tensor]:
    """(per-row cross-entropy (N,), argmax class (N,)) of the logits ``h @ weight.T + bias`` (see
    :class:`LinearCrossEntropy`); ``h`` (N, D), ``target`` (N,) class indices in [0, C)."""
    return LinearCrossEntropy.apply(h, weight, bias, target.reshape(-1), float(label_smoothing))
