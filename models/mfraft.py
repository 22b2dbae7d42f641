"""MF-RAFT: multi-frame RAFT with the Fuse-GRU before the correlation volume (paper Figure 3).

Data flow for frames (B, N, C, H, W), 0..255::

    every frame --feature encoder (shared, instance norm)--> f_0 .. f_{N-1}   (1/8 res)
    f_0 .. f_{N-1} --Fuse-GRU (fuse_gru.py)--> F_ref, F_tgt
    F_ref, F_tgt --all-pairs correlation, pyramid--> C
    frame 0 --context encoder--> GRU state h, context
    repeat ITERATIONS times: lookup C at x + flow -> update block -> flow += delta
    each iteration's flow --convex upsampling--> (B, 2, H, W)

Output: the list of per-iteration flows in px per frame step at input
resolution, [dx, dy] with dx to the right (+col) and dy down (+row), the same
convention as the training patches.

N = 2 is exactly two-frame RAFT (Teed & Deng 2020): the Fuse-GRU then runs no
step and passes f_0, f_1 to the correlation unchanged (see fuse_gru.py); the
encoders, correlation and update block are RAFT's. The only parameters not in
RAFT are the Fuse-GRU's, unused at N = 2, so a two-frame model of a
configuration is the same architecture and checkpoint format.

Configurations (``CONFIGS``), parameter counts measured with :func:`parameter_count`:

* ``"full"``  (8,797,248 parameters): RAFT's full model (256-d features,
  128-d GRU state and context, 4 levels of radius 4, separable GRU, convex
  upsampling; 5,257,536 parameters, as RAFT) plus a 3x3 Fuse-GRU over 256
  channels (3,539,712).
* ``"small"`` (1,286,064 parameters): for training and inference on CPU;
  bottleneck encoders (stem 32, stages 32/64/96), 96-d features, 64-d GRU
  state and 64-d context, 4 levels of radius 3, plain 3x3 GRU, convex
  upsampling with a 96-channel mask head, and a 3x3 Fuse-GRU over 96
  channels (497,952). One training step (batch 4, N = 4, 128x128 px,
  12 iterations) takes about 0.7 s on 2 CPU cores (benchmarks/results/mfraft_training.md).
"""

import copy

import torch
from torch import nn
import torch.nn.functional as F

from .correlation import CorrelationPyramid
from .encoders import context_encoder, feature_encoder, split_context
from .fuse_gru import FuseGRU
from .update import UpdateBlock, bilinear_upsample, convex_upsample

#: every hyper-parameter of the network, by configuration name
CONFIGS = {
    "full": {
        "in_channels": 3,
        "feature_layers": [64, 64, 96, 128],
        "feature_dim": 256,
        "feature_block": "residual",
        "context_layers": [64, 64, 96, 128],
        "context_norm": "batch",
        "context_block": "residual",
        "hidden_dim": 128,
        "context_dim": 128,
        "fuse_kernel": 3,
        "corr_levels": 4,
        "corr_radius": 4,
        "motion": {"corr_layers": [256, 192], "flow_layers": [128, 64], "out_dim": 128},
        "update_gru": "separable",
        "head_dim": 256,
        "mask_dim": 256,
        "dropout": 0.0,
    },
    "small": {
        "in_channels": 3,
        "feature_layers": [32, 32, 64, 96],
        "feature_dim": 96,
        "feature_block": "bottleneck",
        "context_layers": [32, 32, 64, 96],
        "context_norm": "none",
        "context_block": "bottleneck",
        "hidden_dim": 64,
        "context_dim": 64,
        "fuse_kernel": 3,
        "corr_levels": 4,
        "corr_radius": 3,
        "motion": {"corr_layers": [96], "flow_layers": [64, 32], "out_dim": 80},
        "update_gru": "plain",
        "head_dim": 128,
        "mask_dim": 96,
        "dropout": 0.0,
    },
}

#: luminance weights (ITU-R BT.601) for RGB input to a gray model
_LUMA = (0.299, 0.587, 0.114)


def config_for(name_or_config):
    """A full configuration dict from a name in ``CONFIGS`` or a dict (missing keys are an error)."""
    if isinstance(name_or_config, str):
        if name_or_config not in CONFIGS:
            raise ValueError(f"unknown MF-RAFT configuration {name_or_config!r}: use one of {sorted(CONFIGS)}")
        return copy.deepcopy(CONFIGS[name_or_config])
    config = copy.deepcopy(dict(name_or_config))
    missing = sorted(set(CONFIGS["full"]) - set(config))
    unknown = sorted(set(config) - set(CONFIGS["full"]))
    if missing or unknown:
        raise ValueError(f"MF-RAFT configuration: missing keys {missing}, unknown keys {unknown}")
    return config


def build_mfraft(config="small"):
    """The network for a configuration name or dict (every hyper-parameter explicit, see ``CONFIGS``)."""
    return MFRAFT(config_for(config))


def parameter_count(model):
    return sum(p.numel() for p in model.parameters())


class MFRAFT(nn.Module):
    def __init__(self, config):
        super().__init__()
        self.config = config_for(config)
        c = self.config
        self.hidden_dim = c["hidden_dim"]
        self.feature_encoder = feature_encoder(c["in_channels"], c["feature_layers"], c["feature_dim"],
                                               c["feature_block"], c["dropout"])
        self.context_encoder = context_encoder(c["in_channels"], c["context_layers"], c["hidden_dim"],
                                               c["context_dim"], c["context_norm"], c["context_block"],
                                               c["dropout"])
        self.fuse_gru = FuseGRU(c["feature_dim"], c["fuse_kernel"])
        corr_channels = c["corr_levels"] * (2 * c["corr_radius"] + 1) ** 2
        self.update_block = UpdateBlock(corr_channels, c["hidden_dim"], c["context_dim"], c["motion"],
                                        c["update_gru"], c["head_dim"], c["mask_dim"])

    @property
    def min_size(self):
        """Smallest padded H, W: the coarsest correlation level must keep at least one cell."""
        return 8 * 2 ** (self.config["corr_levels"] - 1)

    def forward(self, frames, iterations=12, flow_init=None, all_iterations=True):
        """frames (B, N, C, H, W) in 0..255, N >= 2, C = 1 or 3 -> list of flows (B, 2, H, W), px per step.

        ``flow_init`` (B, 2, H, W), optional: a first guess in px per step at
        input resolution (e.g. the previous window's result). With
        ``all_iterations=False`` only the final flow is upsampled and returned
        (a list of one), which saves time and memory at inference.
        """
        images, pad = self.prepare(frames)
        batch, n, _, hp, wp = images.shape
        features = self.encode_features(images.flatten(0, 1)).view(batch, n, -1, hp // 8, wp // 8)
        return self.flow_from_encoding(features, self.encode_context(images[:, 0]), pad, frames.shape[-2:],
                                       iterations, flow_init, all_iterations)

    def prepare(self, frames):
        """Frames (B, N, C, H, W) in 0..255 -> the network's padded images in -1..1 and the padding."""
        frames = self._check_frames(frames)
        images, pad = self._pad(2.0 * (frames / 255.0) - 1.0)
        return images, pad

    def encode_features(self, images):
        """Padded images (K, C, Hp, Wp) -> per-frame features (K, D, Hp/8, Wp/8). Each image is encoded
        on its own (instance norm per image), so a frame's features do not depend on its window."""
        return self.feature_encoder(images)

    def encode_context(self, images):
        """Padded reference images (B, C, Hp, Wp) -> the context encoder's raw output (no norm across the
        batch at inference), split by :meth:`flow_from_encoding`."""
        return self.context_encoder(images)

    def flow_from_encoding(self, features, context, pad, size, iterations=12, flow_init=None,
                           all_iterations=True):
        """The flows of windows from their frames' features (B, N, D, h8, w8) and the raw context of
        their first frames (B, hidden + context, h8, w8): the Fuse-GRU, the correlation pyramid and the
        recurrent updates of :meth:`forward`, which calls it."""
        batch, _, _, h8, w8 = features.shape
        height, width = int(size[0]), int(size[1])
        fmap_ref, fmap_tgt = self.fuse_gru(features)
        corr = CorrelationPyramid(fmap_ref, fmap_tgt, self.config["corr_levels"], self.config["corr_radius"])
        net, context = split_context(context, self.hidden_dim)

        coords0 = _pixel_grid(batch, h8, w8, features.device, features.dtype)
        flow = torch.zeros_like(coords0)
        if flow_init is not None:
            flow = self._coarse_flow(flow_init, pad, batch, height, width)
        predictions = []
        for i in range(iterations):
            flow = flow.detach()  # RAFT: gradients do not flow through the lookup positions
            upsampled = all_iterations or i == iterations - 1
            net, delta, mask = self.update_block(net, context, corr(coords0 + flow), flow, with_mask=upsampled)
            flow = flow + delta
            if upsampled:
                up = convex_upsample(flow, mask) if mask is not None else bilinear_upsample(flow)
                predictions.append(up[:, :, pad[2]:pad[2] + height, pad[0]:pad[0] + width])
        return predictions

    def _check_frames(self, frames):
        if not torch.is_tensor(frames) or frames.dim() != 5:
            shape = tuple(frames.shape) if hasattr(frames, "shape") else type(frames).__name__
            raise ValueError(f"MF-RAFT expects frames as a tensor (batch, N, channels, height, width), got {shape}")
        batch, n, channels, height, width = frames.shape
        if n < 2:
            raise ValueError(f"MF-RAFT needs a sequence of at least 2 frames, got N = {n}")
        if channels not in (1, 3):
            raise ValueError(f"frames must have 1 (gray) or 3 (RGB) channels in dimension 2, got {channels} "
                             f"(shape {tuple(frames.shape)}; expected (batch, N, channels, height, width))")
        if not frames.is_floating_point():
            frames = frames.float()
        want = self.config["in_channels"]
        if channels == 1 and want == 3:
            frames = frames.expand(-1, -1, 3, -1, -1)
        elif channels == 3 and want == 1:
            luma = torch.tensor(_LUMA, dtype=frames.dtype, device=frames.device).view(1, 1, 3, 1, 1)
            frames = (frames * luma).sum(dim=2, keepdim=True)
        return frames

    def _pad(self, images):
        """Replicate-pad H, W up to multiples of 8 (and at least ``min_size``), split evenly as RAFT does."""
        height, width = images.shape[-2:]
        hp = max(-(-height // 8) * 8, self.min_size)
        wp = max(-(-width // 8) * 8, self.min_size)
        if hp != height and height < 2 or wp != width and width < 2:
            raise ValueError(f"frames of {height}x{width} px are too small for MF-RAFT")
        top, left = (hp - height) // 2, (wp - width) // 2
        pad = (left, wp - width - left, top, hp - height - top)
        if any(pad):
            b, n = images.shape[:2]
            images = F.pad(images.flatten(0, 1), pad, mode="replicate").view(b, n, -1, hp, wp)
        return images, pad

    def _coarse_flow(self, flow_init, pad, batch, height, width):
        if tuple(flow_init.shape) != (batch, 2, height, width):
            raise ValueError(f"flow_init must be (batch, 2, height, width) = {(batch, 2, height, width)}, "
                             f"got {tuple(flow_init.shape)}")
        flow = F.pad(flow_init.float(), pad, mode="replicate")
        return F.avg_pool2d(flow, 8) / 8.0


def _pixel_grid(batch, h, w, device, dtype):
    """(B, 2, h, w) pixel centres (x, y) of the 1/8-resolution grid."""
    ys, xs = torch.meshgrid(torch.arange(h, device=device, dtype=dtype),
                            torch.arange(w, device=device, dtype=dtype), indexing="ij")
    return torch.stack([xs, ys], dim=0).unsqueeze(0).expand(batch, -1, -1, -1)
