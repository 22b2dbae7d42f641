"""All-pairs correlation pyramid and its lookup (RAFT section 3.2).

The volume C(x, y) = <F_ref(x), F_tgt(y)> / sqrt(D) is built ONCE per forward
pass between the two fused feature maps of :mod:`.fuse_gru`; its last two
dimensions are average-pooled into ``levels`` levels; each update iteration
samples, at every level, the (2r+1)^2 values around the current match
x + flow(x) by bilinear interpolation.
"""

import torch
import torch.nn.functional as F


class CorrelationPyramid:
    def __init__(self, fmap_ref, fmap_tgt, levels=4, radius=4):
        if fmap_ref.shape != fmap_tgt.shape:
            raise ValueError(f"correlated feature maps differ in shape: {tuple(fmap_ref.shape)} vs "
                             f"{tuple(fmap_tgt.shape)}")
        self.levels = levels
        self.radius = radius
        batch, dim, h, w = fmap_ref.shape
        corr = torch.matmul(fmap_ref.reshape(batch, dim, h * w).transpose(1, 2), fmap_tgt.reshape(batch, dim, h * w))
        corr = (corr / dim ** 0.5).reshape(batch * h * w, 1, h, w)
        self.pyramid = [corr]
        for _ in range(levels - 1):
            corr = F.avg_pool2d(corr, 2, stride=2)
            self.pyramid.append(corr)

    @property
    def channels(self):
        """Channels of one lookup: levels * (2r+1)^2."""
        return self.levels * (2 * self.radius + 1) ** 2

    def __call__(self, coords):
        """coords (B, 2, h, w) = x + flow in 1/8-resolution px (x, y) -> (B, levels*(2r+1)^2, h, w)."""
        r = self.radius
        batch, _, h, w = coords.shape
        centre = coords.permute(0, 2, 3, 1).reshape(batch * h * w, 1, 1, 2)
        d = torch.linspace(-r, r, 2 * r + 1, device=coords.device, dtype=coords.dtype)
        # offsets (dx, dy) laid out so that the output row index is dy, column index dx
        dy, dx = torch.meshgrid(d, d, indexing="ij")
        delta = torch.stack([dx, dy], dim=-1).view(1, 2 * r + 1, 2 * r + 1, 2)
        out = []
        for level, corr in enumerate(self.pyramid):
            points = centre / 2 ** level + delta
            out.append(_bilinear(corr, points).view(batch, h, w, -1))
        return torch.cat(out, dim=-1).permute(0, 3, 1, 2).contiguous()


def _bilinear(image, points):
    """Sample ``image`` (M, C, H, W) at pixel coordinates ``points`` (M, h, w, 2) (x, y); zeros outside."""
    height, width = image.shape[-2:]
    x = 2 * points[..., 0] / max(width - 1, 1) - 1
    y = 2 * points[..., 1] / max(height - 1, 1) - 1
    return F.grid_sample(image, torch.stack([x, y], dim=-1), mode="bilinear", padding_mode="zeros",
                         align_corners=True)
