"""Batch-first DETR/ACT-style transformer layers on ``scaled_dot_product_attention``.

As in ACT (and lerobot's ``modeling_act``), positional embeddings are added to queries and keys (not
values) at every layer, layers are post-norm unless ``pre_norm``, and the decoder ends in a LayerNorm.
Differences are only in execution: batch-first tensors (no transposes), one fused query+key projection
for self-attention, fused SDPA kernels without materializing attention weights (except in training with
attention dropout on CPU), and a CPU dropout about 3x faster than torch's (:func:`dropout`).
"""

from __future__ import annotations

import math

import torch
import torch.nn.functional as F
from torch import Tensor, nn

_KEEP_BITS = 15  # resolution of the keep test: p is rounded to a multiple of 2**-15


def dropout(x: Tensor, p: float, training: bool) -> Tensor:
    """Inverted dropout: zero each element with probability ``p``, scale the rest by 1 / (1 - p).

    On CPU, ``F.dropout`` draws one random number per element (``bernoulli_``), which took a quarter of
    a chunk-50 ACT update on 2 cores. Here each 64-bit word from torch's generator gives four 15-bit
    uniforms, so it draws a quarter as many (2.75-2.95x faster forward and backward on ACT's feed-forward
    activations, scripts/bench_dropout.py); ``p`` is rounded to a multiple of 2**-15
    (0.1 -> 0.100006). The draw uses the default generator, so ``torch.manual_seed`` fixes it.
    Elsewhere (CUDA) it is ``F.dropout``.
    """
    if not training or p == 0.0:
        return x
    if x.device.type != "cpu":
        return F.dropout(x, p, True)
    n = x.numel()
    words = torch.empty((n + 3) // 4, dtype=torch.int64).random_()  # 63 random bits each
    bits = words.view(torch.int16)[:n].view(x.shape) & ((1 << _KEEP_BITS) - 1)
    keep = bits >= round(p * (1 << _KEEP_BITS))
    return x * keep.to(x.dtype).mul_(1.0 / (1.0 - p))


class Dropout(nn.Module):
    """``nn.Dropout`` on :func:`dropout` (the same ``p`` and train/eval behaviour)."""

    def __init__(self, p: float) -> None:
        super().__init__()
        self.p = p

    def forward(self, x: Tensor) -> Tensor:
        return dropout(x, self.p, self.training)

    def extra_repr(self) -> str:
        return f"p={self.p}"


def sinusoidal_pos_1d(n: int, dim: int) -> Tensor:
    """(n, dim) fixed 1D sine/cosine embedding ("Attention is all you need"), interleaved sin/cos."""
    pos = torch.arange(n, dtype=torch.float64).unsqueeze(1)
    j = torch.arange(dim, dtype=torch.float64)
    angle = pos / torch.pow(10000.0, 2 * torch.div(j, 2, rounding_mode="floor") / dim)
    out = torch.empty(n, dim, dtype=torch.float64)
    out[:, 0::2] = torch.sin(angle[:, 0::2])
    out[:, 1::2] = torch.cos(angle[:, 1::2])
    return out.float()


def _activation(name: str):
    return F.gelu if name == "gelu" else F.relu


class Attention(nn.Module):
    """Multi-head attention. Self: q = k = x + pos, v = x. Cross: q = x + pos_q, k = m + pos_k, v = m."""

    def __init__(self, dim: int, n_heads: int, dropout: float, cross: bool) -> None:
        super().__init__()
        self.n_heads = n_heads
        self.dropout = dropout
        self.cross = cross
        if cross:
            self.q_proj = nn.Linear(dim, dim)
            self.k_proj = nn.Linear(dim, dim)
        else:
            self.qk_proj = nn.Linear(dim, 2 * dim)
        self.v_proj = nn.Linear(dim, dim)
        self.out_proj = nn.Linear(dim, dim)

    def _heads(self, x: Tensor) -> Tensor:
        b, s, d = x.shape
        return x.view(b, s, self.n_heads, d // self.n_heads).transpose(1, 2)

    def forward(
        self,
        x: Tensor,
        pos: Tensor | None = None,
        memory: Tensor | None = None,
        memory_pos: Tensor | None = None,
        key_padding_mask: Tensor | None = None,
    ) -> Tensor:
        """x (B, S, D); memory (B, M, D) for cross-attention; pos broadcastable to x / memory;
        key_padding_mask (B, S or M) bool, True = ignore that key."""
        xq = x if pos is None else x + pos
        if self.cross:
            assert memory is not None
            q = self.q_proj(xq)
            k = self.k_proj(memory if memory_pos is None else memory + memory_pos)
            v = self.v_proj(memory)
        else:
            q, k = self.qk_proj(xq).chunk(2, dim=-1)
            v = self.v_proj(x)
        mask = None
        if key_padding_mask is not None:
            mask = (~key_padding_mask)[:, None, None, :]
        q, k, v = self._heads(q), self._heads(k), self._heads(v)
        if self.training and self.dropout > 0 and q.device.type == "cpu":
            # SDPA's CPU kernel with dropout is the unfused math path with bernoulli_; the same
            # attention with the cheaper mask
            logits = (q @ k.transpose(-2, -1)) * (1.0 / math.sqrt(q.shape[-1]))
            if mask is not None:
                logits = logits.masked_fill(~mask, float("-inf"))
            out = dropout(logits.softmax(dim=-1), self.dropout, True) @ v
        else:
            out = F.scaled_dot_product_attention(
                q, k, v, attn_mask=mask, dropout_p=self.dropout if self.training else 0.0
            )
        b, h, s, dh = out.shape
        return self.out_proj(out.transpose(1, 2).reshape(b, s, h * dh))


class FeedForward(nn.Module):
    def __init__(self, dim: int, hidden: int, dropout: float, activation: str) -> None:
        super().__init__()
        self.linear1 = nn.Linear(dim, hidden)
        self.linear2 = nn.Linear(hidden, dim)
        self.dropout = Dropout(dropout)
        self.act = _activation(activation)

    def forward(self, x: Tensor) -> Tensor:
        return self.linear2(self.dropout(self.act(self.linear1(x))))


class EncoderLayer(nn.Module):
    def __init__(
        self, dim: int, n_heads: int, ff: int, dropout: float, activation: str, pre_norm: bool
    ) -> None:
        super().__init__()
        self.self_attn = Attention(dim, n_heads, dropout, cross=False)
        self.ff = FeedForward(dim, ff, dropout, activation)
        self.norm1 = nn.LayerNorm(dim)
        self.norm2 = nn.LayerNorm(dim)
        self.drop1 = Dropout(dropout)
        self.drop2 = Dropout(dropout)
        self.pre_norm = pre_norm

    def forward(self, x: Tensor, pos: Tensor | None = None, key_padding_mask: Tensor | None = None) -> Tensor:
        if self.pre_norm:
            h = self.norm1(x)
            x = x + self.drop1(self.self_attn(h, pos, key_padding_mask=key_padding_mask))
            return x + self.drop2(self.ff(self.norm2(x)))
        x = self.norm1(x + self.drop1(self.self_attn(x, pos, key_padding_mask=key_padding_mask)))
        return self.norm2(x + self.drop2(self.ff(x)))


class DecoderLayer(nn.Module):
    def __init__(
        self, dim: int, n_heads: int, ff: int, dropout: float, activation: str, pre_norm: bool
    ) -> None:
        super().__init__()
        self.self_attn = Attention(dim, n_heads, dropout, cross=False)
        self.cross_attn = Attention(dim, n_heads, dropout, cross=True)
        self.ff = FeedForward(dim, ff, dropout, activation)
        self.norm1 = nn.LayerNorm(dim)
        self.norm2 = nn.LayerNorm(dim)
        self.norm3 = nn.LayerNorm(dim)
        self.drop1 = Dropout(dropout)
        self.drop2 = Dropout(dropout)
        self.drop3 = Dropout(dropout)
        self.pre_norm = pre_norm

    def forward(
        self, x: Tensor, memory: Tensor, query_pos: Tensor | None, memory_pos: Tensor | None
    ) -> Tensor:
        if self.pre_norm:
            x = x + self.drop1(self.self_attn(self.norm1(x), query_pos))
            x = x + self.drop2(self.cross_attn(self.norm2(x), query_pos, memory, memory_pos))
            return x + self.drop3(self.ff(self.norm3(x)))
        x = self.norm1(x + self.drop1(self.self_attn(x, query_pos)))
        x = self.norm2(x + self.drop2(self.cross_attn(x, query_pos, memory, memory_pos)))
        return self.norm3(x + self.drop3(self.ff(x)))


class TransformerEncoder(nn.Module):
    """Stack of encoder layers; final LayerNorm only with pre-norm layers (as in ACT)."""

    def __init__(
        self, n_layers: int, dim: int, n_heads: int, ff: int, dropout: float, activation: str, pre_norm: bool
    ) -> None:
        super().__init__()
        self.layers = nn.ModuleList(
            EncoderLayer(dim, n_heads, ff, dropout, activation, pre_norm) for _ in range(n_layers)
        )
        self.norm = nn.LayerNorm(dim) if pre_norm else nn.Identity()
        xavier_init(self)

    def forward(self, x: Tensor, pos: Tensor | None = None, key_padding_mask: Tensor | None = None) -> Tensor:
        for layer in self.layers:
            x = layer(x, pos, key_padding_mask)
        return self.norm(x)


class TransformerDecoder(nn.Module):
    """Stack of decoder layers followed by a LayerNorm (as in ACT)."""

    def __init__(
        self, n_layers: int, dim: int, n_heads: int, ff: int, dropout: float, activation: str, pre_norm: bool
    ) -> None:
        super().__init__()
        self.layers = nn.ModuleList(
            DecoderLayer(dim, n_heads, ff, dropout, activation, pre_norm) for _ in range(n_layers)
        )
        self.norm = nn.LayerNorm(dim)
        xavier_init(self)

    def forward(
        self, x: Tensor, memory: Tensor, query_pos: Tensor | None, memory_pos: Tensor | None
    ) -> Tensor:
        for layer in self.layers:
            x = layer(x, memory, query_pos, memory_pos)
        return self.norm(x)


def xavier_init(module: nn.Module) -> None:
    """Xavier-uniform init of every >1-D parameter (the original ACT/DETR transformer init)."""
    for p in module.parameters():
        if p.dim() > 1:
            nn.init.xavier_uniform_(p)


__all__ = [
    "Attention",
    "Dropout",
    "TransformerDecoder",
    "TransformerEncoder",
    "dropout",
    "sinusoidal_pos_1d",
    "xavier_init",
]
