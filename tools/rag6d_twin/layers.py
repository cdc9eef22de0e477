"""The building blocks of the rag6d network, with rag6d's parameter names (nn/*.h), which are
PyTorch's where PyTorch has the layer: torchvision's ResNet without `fc`, nn.MultiheadAttention's
projections (separate q/k/v weights when the query width differs from embed_dim, which PyTorch's
own module does not allow), the PointNet's Sequential indices, Siren's net.<i>.linear.
"""
import math

import torch
import torch.nn as nn
import torch.nn.functional as F

# How attention is formed: "matmul" is softmax(q k^T / sqrt(d)) v with plain matrix products;
# "sdpa" is torch 1.13's private F._scaled_dot_product_attention (the same maths in one call; 1.13
# has no public scaled_dot_product_attention and no fused CPU kernel).
ATTENTION_FORMULATIONS = ("matmul", "sdpa")


def attention(q, k, v, formulation="matmul"):
    """q (N, H, Lq, d), k and v (N, H, Lk, d) -> (N, H, Lq, d)."""
    if formulation == "sdpa":
        return F._scaled_dot_product_attention(q, k, v, None, 0.0, False, False)[0]
    if formulation != "matmul":
        raise ValueError(f"attention formulation {formulation!r} is not one of {ATTENTION_FORMULATIONS}")
    weights = torch.softmax(torch.matmul(q, k.transpose(-2, -1)) * (1.0 / math.sqrt(q.shape[-1])), dim=-1)
    return torch.matmul(weights, v)


class BasicBlock(nn.Module):
    expansion = 1

    def __init__(self, in_channels, planes, stride, groups, width_per_group):
        super().__init__()
        if groups != 1 or width_per_group != 64:
            raise ValueError("BasicBlock: only groups = 1 and width_per_group = 64 (as torchvision)")
        self.conv1 = nn.Conv2d(in_channels, planes, 3, stride, 1, bias=False)
        self.bn1 = nn.BatchNorm2d(planes)
        self.conv2 = nn.Conv2d(planes, planes, 3, 1, 1, bias=False)
        self.bn2 = nn.BatchNorm2d(planes)
        self.downsample = _downsample(in_channels, planes, stride)

    def forward(self, x):
        y = self.bn2(self.conv2(F.relu(self.bn1(self.conv1(x)))))
        return F.relu(y + (self.downsample(x) if self.downsample is not None else x))


class Bottleneck(nn.Module):
    expansion = 4

    def __init__(self, in_channels, planes, stride, groups, width_per_group):
        super().__init__()
        width = planes * width_per_group // 64 * groups
        self.conv1 = nn.Conv2d(in_channels, width, 1, bias=False)
        self.bn1 = nn.BatchNorm2d(width)
        self.conv2 = nn.Conv2d(width, width, 3, stride, 1, groups=groups, bias=False)
        self.bn2 = nn.BatchNorm2d(width)
        self.conv3 = nn.Conv2d(width, planes * 4, 1, bias=False)
        self.bn3 = nn.BatchNorm2d(planes * 4)
        self.downsample = _downsample(in_channels, planes * 4, stride)

    def forward(self, x):
        y = F.relu(self.bn1(self.conv1(x)))
        y = F.relu(self.bn2(self.conv2(y)))
        y = self.bn3(self.conv3(y))
        return F.relu(y + (self.downsample(x) if self.downsample is not None else x))


def _downsample(in_channels, out_channels, stride):
    if stride == 1 and in_channels == out_channels:
        return None
    return nn.Sequential(nn.Conv2d(in_channels, out_channels, 1, stride, bias=False), nn.BatchNorm2d(out_channels))


_BLOCKS = {18: [2, 2, 2, 2], 34: [3, 4, 6, 3], 50: [3, 4, 6, 3], 101: [3, 4, 23, 3], 152: [3, 8, 36, 3]}


class ResNet(nn.Module):
    """torchvision's ResNet / ResNeXt (v1.5) as a feature extractor of `stages` stages (nn/resnet.h)."""

    def __init__(self, depth, groups=1, width_per_group=64, stages=4):
        super().__init__()
        if depth not in _BLOCKS:
            raise ValueError(f"ResNet: depth {depth} is not one of {sorted(_BLOCKS)}")
        block = Bottleneck if depth >= 50 else BasicBlock
        self.conv1 = nn.Conv2d(3, 64, 7, 2, 3, bias=False)
        self.bn1 = nn.BatchNorm2d(64)
        in_channels = 64
        self.stage_channels = []
        for s in range(stages):
            planes = 64 << s
            blocks = []
            for b in range(_BLOCKS[depth][s]):
                blocks.append(block(in_channels, planes, 2 if b == 0 and s > 0 else 1, groups, width_per_group))
                in_channels = planes * block.expansion
            self.add_module(f"layer{s + 1}", nn.Sequential(*blocks))
            self.stage_channels.append(in_channels)
        self.stages = stages

    def forward(self, x):
        """-> (conv1 after bn1 + relu, [layer1 ...], global average of the last stage)."""
        stem = F.relu(self.bn1(self.conv1(x)))
        y = F.max_pool2d(stem, 3, 2, 1)
        layers = []
        for s in range(self.stages):
            y = getattr(self, f"layer{s + 1}")(y)
            layers.append(y)
        return stem, layers, y.mean(dim=(2, 3))


class MultiheadAttention(nn.Module):
    """nn.MultiheadAttention (batch_first) with rag6d's names (nn/attention.h): in_proj_weight when
    every input has embed_dim columns, else q_proj_weight / k_proj_weight / v_proj_weight."""

    def __init__(self, embed_dim, num_heads, qdim=None, kdim=None, vdim=None, fused=True):
        super().__init__()
        qdim, kdim, vdim = qdim or embed_dim, kdim or embed_dim, vdim or embed_dim
        self.embed_dim, self.num_heads, self.widths = embed_dim, num_heads, (qdim, kdim, vdim)
        self.fused = fused and qdim == kdim == vdim == embed_dim
        if self.fused:
            self.in_proj_weight = nn.Parameter(torch.empty(3 * embed_dim, embed_dim))
        else:
            self.q_proj_weight = nn.Parameter(torch.empty(embed_dim, qdim))
            self.k_proj_weight = nn.Parameter(torch.empty(embed_dim, kdim))
            self.v_proj_weight = nn.Parameter(torch.empty(embed_dim, vdim))
        self.in_proj_bias = nn.Parameter(torch.zeros(3 * embed_dim))
        self.out_proj = nn.Linear(embed_dim, embed_dim)
        for w in self._projection_weights():
            nn.init.xavier_uniform_(w)
        nn.init.zeros_(self.out_proj.bias)
        self.formulation = "matmul"

    def _projection_weights(self):
        if self.fused:
            return self.in_proj_weight.chunk(3, 0)
        return self.q_proj_weight, self.k_proj_weight, self.v_proj_weight

    def _project(self, x, i):
        """Projection i (0 q, 1 k, 2 v) of x, split into heads: (N, L, width) -> (N, H, L, E/H)."""
        y = F.linear(x, self._projection_weights()[i], self.in_proj_bias.chunk(3, 0)[i])
        return y.reshape(y.shape[0], y.shape[1], self.num_heads, -1).transpose(1, 2)

    def forward(self, query, key, value):
        """query (N, Lq, qdim), key (N, Lk, kdim), value (N, Lk, vdim) -> (N, Lq, embed_dim)."""
        q, k, v = (self._project(x, i) for i, x in enumerate((query, key, value)))
        out = attention(q, k, v, self.formulation).transpose(1, 2)
        return self.out_proj(out.reshape(query.shape[0], query.shape[1], self.embed_dim))

    def attention_logits(self, query, key):
        """-> (N, H, Lq, Lk): q.k / sqrt(head width), before the softmax."""
        q, k = self._project(query, 0), self._project(key, 1)
        return torch.matmul(q, k.transpose(-2, -1)) * (1.0 / math.sqrt(q.shape[-1]))


class PointNet(nn.Module):
    """Conv1d(k=1) + BatchNorm1d + ReLU per width but the last, then a plain Conv1d (nn/pointnet.h)."""

    def __init__(self, widths):
        super().__init__()
        layers = []
        for i in range(len(widths) - 1):
            layers.append(nn.Conv1d(widths[i], widths[i + 1], 1))
            if i + 2 < len(widths):
                layers += [nn.BatchNorm1d(widths[i + 1]), nn.ReLU()]
        self.layers = nn.Sequential(*layers)

    def forward(self, x):
        return self.layers(x)


class SineLayer(nn.Module):
    def __init__(self, in_features, out_features, is_first, omega_0):
        super().__init__()
        self.omega_0 = omega_0
        self.linear = nn.Linear(in_features, out_features)
        bound = 1.0 / in_features if is_first else math.sqrt(6.0 / in_features) / omega_0
        nn.init.uniform_(self.linear.weight, -bound, bound)

    def forward(self, x):
        return torch.sin(self.omega_0 * self.linear(x))


class Siren(nn.Module):
    """`layers` sine layers then a linear layer, Sitzmann's initialisation (nn/siren.h)."""

    def __init__(self, in_features, hidden, layers, out_features, omega_0):
        super().__init__()
        net = [SineLayer(in_features, hidden, True, omega_0)]
        net += [SineLayer(hidden, hidden, False, omega_0) for _ in range(1, layers)]
        last = nn.Linear(hidden, out_features)
        bound = math.sqrt(6.0 / hidden) / omega_0
        nn.init.uniform_(last.weight, -bound, bound)
        self.net = nn.Sequential(*net, last)

    def forward(self, x):
        return self.net(x)


class DoubleConv(nn.Module):
    """(Conv3x3 pad 1 + ReLU) x 2, no normalisation (nn/unet.h)."""

    def __init__(self, in_channels, mid_channels, out_channels):
        super().__init__()
        self.net = nn.Sequential(nn.Conv2d(in_channels, mid_channels, 3, 1, 1), nn.ReLU(),
                                 nn.Conv2d(mid_channels, out_channels, 3, 1, 1), nn.ReLU())

    def forward(self, x):
        return self.net(x)


def upsample2x(x):
    return F.interpolate(x, size=(2 * x.shape[2], 2 * x.shape[3]), mode="bilinear", align_corners=True)
