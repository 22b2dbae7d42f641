"""Feature and context encoders (RAFT, Teed & Deng 2020, section 3.1).

Both map an image to a 1/8-resolution feature map with three stages of
residual blocks (strides 2, 2, 2). The feature encoder is shared over all
frames of the sequence and uses instance norm, so that the correlation of
section 2.3 compares features whose scale does not depend on the brightness
of a frame; the context encoder sees only the reference frame and uses batch
norm (full) or no norm (small), as RAFT does.
"""

import torch
from torch import nn


def _norm(kind, channels, groups=8):
    if kind == "instance":
        return nn.InstanceNorm2d(channels)
    if kind == "batch":
        return nn.BatchNorm2d(channels)
    if kind == "group":
        return nn.GroupNorm(num_groups=max(1, channels // groups), num_channels=channels)
    if kind == "none":
        return nn.Identity()
    raise ValueError(f"unknown norm {kind!r}: use 'instance', 'batch', 'group' or 'none'")


class ResidualBlock(nn.Module):
    """Two 3x3 convolutions with a skip (RAFT's full encoder block)."""

    def __init__(self, in_planes, planes, norm, stride=1):
        super().__init__()
        self.conv1 = nn.Conv2d(in_planes, planes, 3, padding=1, stride=stride)
        self.conv2 = nn.Conv2d(planes, planes, 3, padding=1)
        self.norm1 = _norm(norm, planes)
        self.norm2 = _norm(norm, planes)
        self.relu = nn.ReLU(inplace=True)
        if stride == 1 and in_planes == planes:
            self.downsample = None
        else:
            self.downsample = nn.Sequential(nn.Conv2d(in_planes, planes, 1, stride=stride), _norm(norm, planes))

    def forward(self, x):
        y = self.relu(self.norm1(self.conv1(x)))
        y = self.relu(self.norm2(self.conv2(y)))
        if self.downsample is not None:
            x = self.downsample(x)
        return self.relu(x + y)


class BottleneckBlock(nn.Module):
    """1x1 -> 3x3 -> 1x1 convolutions with a skip (RAFT-small's block: fewer weights)."""

    def __init__(self, in_planes, planes, norm, stride=1):
        super().__init__()
        mid = max(planes // 4, 8)
        self.conv1 = nn.Conv2d(in_planes, mid, 1)
        self.conv2 = nn.Conv2d(mid, mid, 3, padding=1, stride=stride)
        self.conv3 = nn.Conv2d(mid, planes, 1)
        self.norm1 = _norm(norm, mid)
        self.norm2 = _norm(norm, mid)
        self.norm3 = _norm(norm, planes)
        self.relu = nn.ReLU(inplace=True)
        if stride == 1 and in_planes == planes:
            self.downsample = None
        else:
            self.downsample = nn.Sequential(nn.Conv2d(in_planes, planes, 1, stride=stride), _norm(norm, planes))

    def forward(self, x):
        y = self.relu(self.norm1(self.conv1(x)))
        y = self.relu(self.norm2(self.conv2(y)))
        y = self.relu(self.norm3(self.conv3(y)))
        if self.downsample is not None:
            x = self.downsample(x)
        return self.relu(x + y)


BLOCKS = {"residual": ResidualBlock, "bottleneck": BottleneckBlock}


class Encoder(nn.Module):
    """Image (B, C, H, W) -> features (B, output_dim, H/8, W/8).

    ``layers`` = channels of the stem and of the three stages, e.g. (64, 64, 96, 128)
    for RAFT's full encoder: a 7x7 stride-2 stem, then stages at strides 1, 2, 2,
    two blocks each, then a 1x1 projection to ``output_dim``.
    """

    def __init__(self, in_channels, layers, output_dim, norm, block="residual", dropout=0.0):
        super().__init__()
        if len(layers) != 4:
            raise ValueError(f"encoder layers must be 4 channel counts (stem, stage 1-3), got {layers}")
        if block not in BLOCKS:
            raise ValueError(f"unknown encoder block {block!r}: use one of {sorted(BLOCKS)}")
        Block = BLOCKS[block]
        stem, c1, c2, c3 = layers
        self.stem = nn.Sequential(nn.Conv2d(in_channels, stem, 7, stride=2, padding=3), _norm(norm, stem),
                                  nn.ReLU(inplace=True))
        stages = []
        in_planes = stem
        for planes, stride in ((c1, 1), (c2, 2), (c3, 2)):
            stages.append(nn.Sequential(Block(in_planes, planes, norm, stride), Block(planes, planes, norm, 1)))
            in_planes = planes
        self.stages = nn.Sequential(*stages)
        self.projection = nn.Conv2d(in_planes, output_dim, 1)
        self.dropout = nn.Dropout2d(p=dropout) if dropout > 0 else nn.Identity()
        for m in self.modules():
            if isinstance(m, nn.Conv2d):
                nn.init.kaiming_normal_(m.weight, mode="fan_out", nonlinearity="relu")
                if m.bias is not None:
                    nn.init.zeros_(m.bias)
            elif isinstance(m, (nn.BatchNorm2d, nn.InstanceNorm2d, nn.GroupNorm)):
                if m.weight is not None:
                    nn.init.ones_(m.weight)
                if m.bias is not None:
                    nn.init.zeros_(m.bias)

    def forward(self, image):
        return self.dropout(self.projection(self.stages(self.stem(image))))


def feature_encoder(in_channels, layers, output_dim, block, dropout=0.0):
    """The per-frame feature encoder, shared over all N frames (instance norm)."""
    return Encoder(in_channels, layers, output_dim, norm="instance", block=block, dropout=dropout)


def context_encoder(in_channels, layers, hidden_dim, context_dim, norm, block, dropout=0.0):
    """The context encoder of the reference frame: output split into GRU state and context."""
    return Encoder(in_channels, layers, hidden_dim + context_dim, norm=norm, block=block, dropout=dropout)


def split_context(context, hidden_dim):
    """RAFT: tanh of the first ``hidden_dim`` channels is the initial GRU state, relu of the rest the context."""
    net, inp = torch.split(context, [hidden_dim, context.shape[1] - hidden_dim], dim=1)
    return torch.tanh(net), torch.relu(inp)
