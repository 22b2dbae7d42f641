"""The Fuse-GRU of the paper's Figure 3: temporal fusion of per-frame features.

Section 2.3: "each frame is first processed by the standard feature encoder,
after which the extracted features from frame pairs are fused using a
Fuse-GRU before correlation volume computation". The paper gives no more
detail; this is our precise reading, chosen so that N = 2 is exactly RAFT.

For per-frame features f_0 .. f_{N-1} (1/8 resolution), ONE convolutional GRU
(shared weights) produces two fused maps, which take the places of RAFT's
frame-1 and frame-2 features in the correlation volume:

* reference  F_ref: the GRU starts from the state f_{N-2} and reads
  f_{N-3}, ..., f_0 (backwards in time), so its last input is frame 0;
* target     F_tgt: it starts from f_{N-1} and reads f_{N-2}, ..., f_1, so its
  last input is frame 1.

Why this pairing:

* The target sequence is the reference sequence shifted one frame later in
  time, fused by the same weights. For a steady surface flow (the paper's
  stationary velocity field) and a translation-equivariant network the
  target map is therefore the reference map moved by exactly one frame step,
  so the correlation peak sits at the displacement per step: the quantity the
  training targets hold (px per stride).
* Both end on frames 0 and 1, so the fused maps are registered to the
  geometry of frame 0, where the context encoder looks (as in RAFT) and where
  the flow is predicted.
* With N = 2 each sequence is a single frame, the GRU runs zero steps and
  F_ref = f_0, F_tgt = f_1: plain two-frame RAFT, our ablation baseline, with
  the Fuse-GRU weights present but unused.

Both sequences run as one batch (2B), N - 2 GRU steps in all.
"""

import torch
from torch import nn

from .update import ConvGRU


class FuseGRU(nn.Module):
    """Per-frame features (B, N, D, h, w) -> (F_ref, F_tgt), each (B, D, h, w); see the module text."""

    def __init__(self, channels, kernel_size=3):
        super().__init__()
        # the same convolutional GRU cell as RAFT's update block (Cho et al. 2014), over frames
        self.cell = ConvGRU(channels, channels, kernel_size)

    def forward(self, features):
        if features.dim() != 5 or features.shape[1] < 2:
            raise ValueError(f"FuseGRU expects per-frame features (B, N>=2, D, h, w), got {tuple(features.shape)}")
        batch, n = features.shape[:2]
        # reference and target sequences side by side in the batch: (2B, D, h, w)
        state = torch.cat([features[:, n - 2], features[:, n - 1]], dim=0)
        for k in range(n - 3, -1, -1):
            state = self.cell(state, torch.cat([features[:, k], features[:, k + 1]], dim=0))
        return state[:batch], state[batch:]
