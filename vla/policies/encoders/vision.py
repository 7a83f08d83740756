"""Vision encoders shared by all policies: uint8 images in, feature maps / feature tokens out.

Images enter as uint8 RGB (B, 3, H, W); :class:`ImageNormalizer` maps them to ImageNet-normalized float
inside the model (one fused multiply-add), so data pipelines ship uint8.
Backbones: ``resnet18`` (torchvision, frozen batch norm as in ACT/DETR, stride 32, 512 channels) and
``small_cnn`` (stride-2 conv stages with GroupNorm + ReLU, stride ``2**len(channels)``; for CPU configs).
"""

from __future__ import annotations

import math

import torch
import torch.nn.functional as F
from torch import Tensor, nn
from torchvision.ops.misc import FrozenBatchNorm2d

from vla.errors import ConfigError, DataError

IMAGENET_MEAN = (0.485, 0.456, 0.406)
IMAGENET_STD = (0.229, 0.224, 0.225)


class ImageNormalizer(nn.Module):
    """uint8 (B, 3, H, W) in [0, 255] -> float32 ``(x / 255 - mean) / std`` (ImageNet statistics)."""

    def __init__(self) -> None:
        super().__init__()
        std = torch.tensor(IMAGENET_STD).view(1, 3, 1, 1)
        mean = torch.tensor(IMAGENET_MEAN).view(1, 3, 1, 1)
        self.register_buffer("scale", 1.0 / (255.0 * std), persistent=False)
        self.register_buffer("shift", -mean / std, persistent=False)

    def forward(self, images: Tensor) -> Tensor:
        if images.dtype == torch.uint8:
            images = images.float()
        return torch.addcmul(self.shift, images, self.scale)


def small_cnn(channels: tuple[int, ...]) -> nn.Sequential:
    """Stride-2 conv stages: 5x5 first, then 3x3; GroupNorm + ReLU after each (output stride 2**n)."""
    layers: list[nn.Module] = []
    c_in = 3
    for i, c in enumerate(channels):
        k = 5 if i == 0 else 3
        layers += [
            nn.Conv2d(c_in, c, k, stride=2, padding=k // 2, bias=False),
            nn.GroupNorm(math.gcd(8, c), c),
            nn.ReLU(inplace=True),
        ]
        c_in = c
    for m in layers:
        if isinstance(m, nn.Conv2d):
            nn.init.kaiming_normal_(m.weight, mode="fan_out", nonlinearity="relu")
    return nn.Sequential(*layers)


def film_width(channels: tuple[int, ...]) -> int:
    """Size of the FiLM vector that :func:`small_cnn_film` takes: a (gamma, beta) pair per channel of every
    stage."""
    return 2 * sum(channels)


def film_generator(in_dim: int, channels: tuple[int, ...]) -> nn.Linear:
    """The Linear that maps an instruction embedding (``in_dim``) to a :func:`small_cnn_film` vector for a
    :func:`small_cnn` of these ``channels``, zero-initialized so that training starts from the plain
    network."""
    film = nn.Linear(in_dim, film_width(tuple(channels)))
    nn.init.zeros_(film.weight)
    nn.init.zeros_(film.bias)
    return film


def small_cnn_film(cnn: nn.Sequential, x: Tensor, film: Tensor) -> Tensor:
    """Run a :func:`small_cnn` with feature-wise linear modulation (FiLM, Perez et al. 2018; as RT-1 and
    BC-Z condition their image encoders on the instruction): after each stage's GroupNorm,
    ``x <- x * (1 + gamma) + beta``, then the ReLU. ``film``: (N, :func:`film_width`) per image, stage by
    stage, gammas then betas; all zeros gives the plain network."""
    mods = list(cnn)
    at = 0
    for conv, norm, act in zip(mods[0::3], mods[1::3], mods[2::3], strict=True):
        x = norm(conv(x))
        c = x.shape[1]
        gamma = film[:, at : at + c, None, None]
        beta = film[:, at + c : at + 2 * c, None, None]
        at += 2 * c
        x = act(torch.addcmul(x + beta, x, gamma))
    if at != film.shape[1]:
        raise ConfigError(f"FiLM vector has {film.shape[1]} values; the network takes {at}")
    return x


class FusedFrozenBatchNorm2d(FrozenBatchNorm2d):
    """torchvision's FrozenBatchNorm2d (fixed statistics and affine, as in ACT/DETR) computed by one fused
    inference-mode ``batch_norm`` kernel instead of separate multiply and add passes; same values, same
    state-dict keys, gradients flow to the input only."""

    def forward(self, x: Tensor) -> Tensor:
        return F.batch_norm(
            x, self.running_mean, self.running_var, self.weight, self.bias, False, 0.0, self.eps
        )


def resnet18(pretrained: bool) -> nn.Sequential:
    """torchvision ResNet-18 up to layer4 (512 channels, stride 32) with FrozenBatchNorm2d (as in ACT).

    ``pretrained``: ImageNet-1k weights through torchvision's weights API (downloads to the torch hub cache
    unless already there); offline without a cached copy this raises a one-line DataError.
    """
    import torchvision

    weights = None
    if pretrained:
        weights = torchvision.models.ResNet18_Weights.IMAGENET1K_V1
    try:
        net = torchvision.models.resnet18(weights=weights, norm_layer=FusedFrozenBatchNorm2d)
    except Exception as e:  # URLError, HTTPError, OSError from the download
        raise DataError(
            f"could not load ImageNet ResNet-18 weights ({type(e).__name__}): they download from "
            f"{weights.url if weights else '?'} into the torch hub cache; set "
            "policy.pretrained_backbone=false offline"
        ) from None
    return nn.Sequential(
        net.conv1, net.bn1, net.relu, net.maxpool, net.layer1, net.layer2, net.layer3, net.layer4
    )


def build_backbone(
    name: str, *, pretrained: bool = False, channels: tuple[int, ...] = (32, 64, 128, 128)
) -> tuple[nn.Module, int]:
    """(backbone module mapping normalized (B,3,H,W) float -> (B,C,h,w), C)."""
    if name == "resnet18":
        return resnet18(pretrained), 512
    if name == "small_cnn":
        if pretrained:
            raise ConfigError(
                "policy.pretrained_backbone=true needs policy.backbone=resnet18 (small_cnn has no weights)"
            )
        return small_cnn(tuple(channels)), int(channels[-1])
    raise ConfigError(f"policy.backbone={name!r} is invalid: expected small_cnn | resnet18")


def feature_map_size(backbone: nn.Module, image_size: tuple[int, int]) -> tuple[int, int]:
    """(h, w) of the backbone's output for (H, W) inputs (one dry run on zeros)."""
    with torch.no_grad():
        was = backbone.training
        backbone.eval()
        out = backbone(torch.zeros(1, 3, *image_size))
        backbone.train(was)
    if out.shape[-1] < 1 or out.shape[-2] < 1:
        raise DataError(f"images of size {list(image_size)} are too small for this backbone")
    return int(out.shape[-2]), int(out.shape[-1])


def sinusoidal_pos_2d(h: int, w: int, dim: int) -> Tensor:
    """(h*w, dim) 2D sine/cosine position embedding, as in ACT/DETR (positions normalized to (0, 2*pi]).

    The first dim/2 channels encode the row, the last dim/2 the column (interleaved sin/cos).
    """
    half = dim // 2
    eps, two_pi = 1e-6, 2 * math.pi
    y = torch.arange(1, h + 1, dtype=torch.float32).view(h, 1).expand(h, w)
    x = torch.arange(1, w + 1, dtype=torch.float32).view(1, w).expand(h, w)
    y = y / (h + eps) * two_pi
    x = x / (w + eps) * two_pi
    inv_freq = 10000 ** (2 * (torch.arange(half, dtype=torch.float32) // 2) / half)
    px = x.unsqueeze(-1) / inv_freq
    py = y.unsqueeze(-1) / inv_freq
    px = torch.stack((px[..., 0::2].sin(), px[..., 1::2].cos()), dim=-1).flatten(2)
    py = torch.stack((py[..., 0::2].sin(), py[..., 1::2].cos()), dim=-1).flatten(2)
    return torch.cat((py, px), dim=-1).reshape(h * w, dim)


def per_sample(x: Tensor, batch: int) -> Tensor:
    """Camera-major rows (n_cams * B, F) (camera c of sample i at row c * B + i) -> (B, n_cams * F), each
    sample's cameras side by side."""
    return x.reshape(-1, batch, x.shape[-1]).transpose(0, 1).reshape(batch, -1)


class SpatialSoftmax(nn.Module):
    """(N, C, h, w) features -> (N, 2K): expected (x, y) in [-1, 1] image coordinates (x right, y down) of
    K learned keypoint heatmaps (a 1x1 conv, then a softmax over the h * w locations; Levine et al. 2016)."""

    def __init__(self, channels: int, keypoints: int, fmap: tuple[int, int]) -> None:
        super().__init__()
        self.conv = nn.Conv2d(channels, keypoints, kernel_size=1)
        h, w = fmap
        ys, xs = torch.meshgrid(torch.linspace(-1, 1, h), torch.linspace(-1, 1, w), indexing="ij")
        self.register_buffer("grid", torch.stack([xs.reshape(-1), ys.reshape(-1)], dim=1), persistent=False)

    def forward(self, x: Tensor) -> Tensor:
        att = torch.softmax(self.conv(x).flatten(2).float(), dim=-1)  # (N, K, hw)
        return (att @ self.grid).flatten(1)  # (N, 2K)


class VisionTokenizer(nn.Module):
    """Images of several cameras -> feature tokens (B, n_cams * h * w, dim) plus their positions (n_tok, dim).

    One backbone shared by all cameras (run once on the cameras stacked along the batch) or one per camera;
    a 1x1 conv projects to ``dim``; positions are the 2D sinusoidal embedding of each camera's feature map
    plus, optionally, a learned per-camera embedding.
    """

    def __init__(
        self,
        cameras: tuple[str, ...],
        image_size: tuple[int, int],
        dim: int,
        *,
        backbone: str = "small_cnn",
        pretrained: bool = False,
        share_backbone: bool = True,
        channels: tuple[int, ...] = (32, 64, 128, 128),
        camera_embedding: bool = True,
    ) -> None:
        super().__init__()
        self.n_cams = len(cameras)
        self.share = share_backbone or self.n_cams == 1
        self.normalizer = ImageNormalizer()
        nets = []
        for _ in range(1 if self.share else self.n_cams):
            net, c_out = build_backbone(backbone, pretrained=pretrained, channels=channels)
            nets.append(net)
        self.backbones = nn.ModuleList(nets)
        self.proj = nn.Conv2d(c_out, dim, kernel_size=1)
        self.fmap = feature_map_size(self.backbones[0], image_size)
        pos = sinusoidal_pos_2d(*self.fmap, dim)
        self.register_buffer("pos_2d", pos, persistent=False)
        self.camera_embed = (
            nn.Parameter(torch.zeros(self.n_cams, 1, dim)) if camera_embedding and self.n_cams > 1 else None
        )
        self.tokens_per_camera = self.fmap[0] * self.fmap[1]

    @property
    def num_tokens(self) -> int:
        return self.n_cams * self.tokens_per_camera

    def positions(self) -> Tensor:
        """(n_cams * h * w, dim) positions of the tokens that :meth:`forward` returns."""
        pos = self.pos_2d.unsqueeze(0).expand(self.n_cams, -1, -1)
        if self.camera_embed is not None:
            pos = pos + self.camera_embed
        return pos.reshape(-1, pos.shape[-1])

    def feature_maps(self, tokens: Tensor) -> Tensor:
        """Tokens (B, n_cams * h * w, dim) of :meth:`forward` -> feature maps (n_cams * B, dim, h, w),
        camera-major (camera c of sample i at row c * B + i)."""
        b, _, d = tokens.shape
        h, w = self.fmap
        maps = tokens.reshape(b, self.n_cams, h, w, d).permute(1, 0, 4, 2, 3)
        return maps.reshape(self.n_cams * b, d, h, w)

    def _backbone(self, net: nn.Module, x: Tensor, film: Tensor | None) -> Tensor:
        return net(x) if film is None else small_cnn_film(net, x, film.to(x.dtype))

    def forward(self, images: list[Tensor], film: Tensor | None = None) -> Tensor:
        """List of uint8 (B, 3, H, W), one per camera -> tokens (B, n_cams * h * w, dim). ``film``: a
        (B, :func:`film_width`) modulation of every conv stage of a ``small_cnn`` backbone
        (:func:`small_cnn_film`), the same for all cameras of a sample; None: the plain backbone."""
        b = images[0].shape[0]
        if self.share:
            x = self.normalizer(torch.cat(images, dim=0) if self.n_cams > 1 else images[0])
            mod = None if film is None else film.repeat(self.n_cams, 1)  # camera-major, as x
            f = self.proj(self._backbone(self.backbones[0], x, mod))  # (n_cams * B, D, h, w)
            f = f.flatten(2).transpose(1, 2)  # (n_cams * B, hw, D)
            return f.reshape(self.n_cams, b, -1, f.shape[-1]).transpose(0, 1).reshape(b, -1, f.shape[-1])
        feats = [
            self.proj(self._backbone(net, self.normalizer(img), film)).flatten(2).transpose(1, 2)
            for net, img in zip(self.backbones, images)
        ]
        return torch.cat(feats, dim=1)
