"""RAFT's recurrent update operator (section 3.3): motion encoder, GRU, flow head, upsampling mask."""

import torch
from torch import nn
import torch.nn.functional as F


class MotionEncoder(nn.Module):
    """Correlation lookup + current flow -> motion features (the flow itself is appended, as RAFT does)."""

    def __init__(self, corr_channels, corr_layers=(256, 192), flow_layers=(128, 64), out_dim=128):
        super().__init__()
        convs = []
        c = corr_channels
        for i, planes in enumerate(corr_layers):
            convs.append(nn.Conv2d(c, planes, 1 if i == 0 else 3, padding=0 if i == 0 else 1))
            c = planes
        self.corr_convs = nn.ModuleList(convs)
        f1, f2 = flow_layers
        self.flow_conv1 = nn.Conv2d(2, f1, 7, padding=3)
        self.flow_conv2 = nn.Conv2d(f1, f2, 3, padding=1)
        self.conv = nn.Conv2d(c + f2, out_dim - 2, 3, padding=1)
        self.out_dim = out_dim

    def forward(self, flow, corr):
        c = corr
        for conv in self.corr_convs:
            c = F.relu(conv(c))
        f = F.relu(self.flow_conv2(F.relu(self.flow_conv1(flow))))
        out = F.relu(self.conv(torch.cat([c, f], dim=1)))
        return torch.cat([out, flow], dim=1)


class ConvGRU(nn.Module):
    """Convolutional GRU; ``kernel_size`` an int (square, RAFT-small: 3) or a (kh, kw) pair."""

    def __init__(self, hidden_dim, input_dim, kernel_size=3):
        super().__init__()
        k = (kernel_size, kernel_size) if isinstance(kernel_size, int) else tuple(kernel_size)
        pad = (k[0] // 2, k[1] // 2)
        self.convz = nn.Conv2d(hidden_dim + input_dim, hidden_dim, k, padding=pad)
        self.convr = nn.Conv2d(hidden_dim + input_dim, hidden_dim, k, padding=pad)
        self.convq = nn.Conv2d(hidden_dim + input_dim, hidden_dim, k, padding=pad)

    def forward(self, h, x):
        hx = torch.cat([h, x], dim=1)
        z = torch.sigmoid(self.convz(hx))
        r = torch.sigmoid(self.convr(hx))
        q = torch.tanh(self.convq(torch.cat([r * h, x], dim=1)))
        return (1 - z) * h + z * q


class SepConvGRU(nn.Module):
    """Separable GRU: a 1x5 then a 5x1 pass (RAFT full): a large receptive field for fewer weights."""

    def __init__(self, hidden_dim, input_dim, kernel_size=5):
        super().__init__()
        self.horizontal = ConvGRU(hidden_dim, input_dim, (1, kernel_size))
        self.vertical = ConvGRU(hidden_dim, input_dim, (kernel_size, 1))

    def forward(self, h, x):
        return self.vertical(self.horizontal(h, x), x)


class FlowHead(nn.Module):
    def __init__(self, hidden_dim, head_dim):
        super().__init__()
        self.conv1 = nn.Conv2d(hidden_dim, head_dim, 3, padding=1)
        self.conv2 = nn.Conv2d(head_dim, 2, 3, padding=1)

    def forward(self, h):
        return self.conv2(F.relu(self.conv1(h)))


class UpsamplingMask(nn.Module):
    """Weights of the convex combination of 3x3 coarse neighbours for each of the 8x8 fine pixels."""

    def __init__(self, hidden_dim, mask_dim, factor=8):
        super().__init__()
        self.conv1 = nn.Conv2d(hidden_dim, mask_dim, 3, padding=1)
        self.conv2 = nn.Conv2d(mask_dim, factor * factor * 9, 1)

    def forward(self, h):
        # RAFT scales the mask by 0.25 to balance its gradients against the flow head's
        return 0.25 * self.conv2(F.relu(self.conv1(h)))


class UpdateBlock(nn.Module):
    """One refinement: (GRU state, context, correlation, flow) -> (new state, delta flow, upsampling mask)."""

    def __init__(self, corr_channels, hidden_dim, context_dim, motion, gru, head_dim, mask_dim):
        super().__init__()
        self.motion_encoder = MotionEncoder(corr_channels, **motion)
        gru_input = self.motion_encoder.out_dim + context_dim
        if gru == "separable":
            self.gru = SepConvGRU(hidden_dim, gru_input)
        elif gru == "plain":
            self.gru = ConvGRU(hidden_dim, gru_input)
        else:
            raise ValueError(f"unknown update GRU {gru!r}: use 'separable' or 'plain'")
        self.flow_head = FlowHead(hidden_dim, head_dim)
        self.mask = UpsamplingMask(hidden_dim, mask_dim) if mask_dim else None

    def forward(self, h, context, corr, flow, with_mask=True):
        """``with_mask=False`` skips the upsampling mask (returned as None): at inference only the last
        iteration's flow is upsampled, and the mask head is about a sixth of an iteration's work."""
        motion = self.motion_encoder(flow, corr)
        h = self.gru(h, torch.cat([context, motion], dim=1))
        delta = self.flow_head(h)
        mask = self.mask(h) if self.mask is not None and with_mask else None
        return h, delta, mask


def convex_upsample(flow, mask, factor=8):
    """Coarse flow (B, 2, h, w) -> (B, 2, 8h, 8w): each fine vector a convex mix of its 3x3 coarse neighbours."""
    batch, _, h, w = flow.shape
    mask = torch.softmax(mask.view(batch, 1, 9, factor, factor, h, w), dim=2)
    neighbours = F.unfold(factor * flow, [3, 3], padding=1).view(batch, 2, 9, 1, 1, h, w)
    up = torch.sum(mask * neighbours, dim=2)  # (B, 2, 8, 8, h, w)
    return up.permute(0, 1, 4, 2, 5, 3).reshape(batch, 2, factor * h, factor * w)


def bilinear_upsample(flow, factor=8):
    """For configurations without a mask: bilinear upsampling, vectors scaled to fine pixels."""
    return factor * F.interpolate(flow, scale_factor=factor, mode="bilinear", align_corners=True)
