"""The transformer layers' CPU dropout and training-mode attention (vla.policies.transformer)."""

from __future__ import annotations

import pytest
import torch

from vla.policies.transformer import Attention, Dropout, dropout


@pytest.mark.parametrize("p", [0.1, 0.5])
def test_dropout_zeroes_a_p_fraction_and_scales_the_rest(p: float):
    torch.manual_seed(0)
    x = torch.rand(64, 50, 64) + 0.5  # no zeros of its own
    x.requires_grad_(True)
    y = dropout(x, p, training=True)
    dropped = y == 0
    # 204,800 elements: the binomial standard error of the fraction is under 0.0012
    assert abs(dropped.float().mean().item() - p) < 0.006
    torch.testing.assert_close(y[~dropped], x[~dropped] / (1 - p))
    y.sum().backward()
    torch.testing.assert_close(x.grad, (~dropped).float() / (1 - p))
    # independent along every axis: each row of the last axis and each slice of the first get their share
    assert dropped.float().mean(dim=(0, 1)).sub(p).abs().max() < 0.05
    assert dropped.float().mean(dim=(1, 2)).sub(p).abs().max() < 0.05


def test_dropout_follows_the_seed_and_is_the_identity_in_eval():
    x = torch.randn(8, 33, 17)  # a size that is not a multiple of 4
    torch.manual_seed(3)
    a = dropout(x, 0.2, True)
    torch.manual_seed(3)
    b = dropout(x, 0.2, True)
    torch.manual_seed(4)
    c = dropout(x, 0.2, True)
    assert torch.equal(a, b) and not torch.equal(a, c)
    layer = Dropout(0.2)
    assert torch.equal(layer.eval()(x), x) and torch.equal(dropout(x, 0.0, True), x)
    assert not torch.equal(layer.train()(x), x)


@pytest.mark.parametrize("cross", [False, True])
def test_training_attention_is_the_fused_kernels_attention_before_its_dropout(cross: bool):
    """The unfused CPU path (taken in training with dropout) computes SDPA's attention: with a dropout
    so small that it keeps every weight, training and eval outputs agree, padded keys included."""
    torch.manual_seed(0)
    attn = Attention(32, 4, dropout=1e-7, cross=cross)
    x, pos = torch.randn(3, 7, 32), torch.randn(1, 7, 32)
    memory, memory_pos = torch.randn(3, 9, 32), torch.randn(1, 9, 32)
    pad = torch.zeros(3, 9 if cross else 7, dtype=torch.bool)
    pad[0, -3:] = True
    pad[2, :2] = True
    kw = dict(memory=memory, memory_pos=memory_pos) if cross else {}
    train_out = attn.train()(x, pos, key_padding_mask=pad, **kw)
    eval_out = attn.eval()(x, pos, key_padding_mask=pad, **kw)
    torch.testing.assert_close(train_out, eval_out, rtol=1e-5, atol=1e-5)
    # and padded keys carry no weight: changing them changes nothing
    if cross:
        memory2 = memory.clone()
        memory2[0, -3:] += 5.0
        again = attn.train()(x, pos, memory=memory2, memory_pos=memory_pos, key_padding_mask=pad)
        torch.testing.assert_close(again, train_out, rtol=1e-5, atol=1e-5)


def test_attention_dropout_drops_weights_in_training_only():
    torch.manual_seed(0)
    attn = Attention(32, 4, dropout=0.5, cross=False)
    x = torch.randn(2, 6, 32)
    eval_out = attn.eval()(x)
    torch.manual_seed(1)
    a = attn.train()(x)
    torch.manual_seed(1)
    b = attn.train()(x)
    assert torch.equal(a, b) and not torch.allclose(a, eval_out, atol=1e-3)
    # the mean over many draws is the eval output (inverted dropout keeps the expectation)
    draws = torch.stack([attn.train()(x) for _ in range(400)]).mean(0)
    assert (draws - eval_out).abs().mean() < 0.1 * eval_out.abs().mean()
