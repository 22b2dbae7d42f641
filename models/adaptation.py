"""Self-supervised adaptation of a network to the stack it is about to measure.

A network trained on synthetic surveys meets a domain gap on every real
river: another texture, another scale, another light. No labels exist on the
user's river, but the video itself says whether a flow is right: frame
``k + j`` moved back by ``j`` times the flow must look like frame ``k``. The
adaptation fine-tunes a copy of the weights on crops of the user's own stack
(inside the water) with losses that need no reference, as the unsupervised
optical-flow literature does (UFlow, SMURF, ARFlow), chosen for river water:

* **census photometric loss** (7 x 7 soft ternary census, robust
  ``d^2 / (0.1 + d^2)`` distance, UFlow's form): insensitive to the
  brightness changes of glare and cloud shadow; computed on the
  background-subtracted frames, so the static bed seen through the water and
  fixed glare (which match themselves at zero motion) do not pull the flow
  towards zero;
* **multi-frame consistency of a steady surface flow**: every pair
  ``(k, k + j)`` of the window for ``j = 1 .. J`` is compared after warping by
  ``j x flow``. The flow over stride ``2k`` is twice the flow over stride ``k``;
  the longer pairs make a scale error ``j`` times larger in pixels, which is
  what removes the speed bias of a mis-scaled network;
* **border and nodata masking**: pixels whose warped position leaves the
  crop, or falls outside the water, do not count (the occlusion of a surface
  flow is its inflow across the crop's border);
* **edge-aware first-order smoothness** of the flow (weight
  ``SMOOTHNESS``), damped across image edges, as surface flow is smooth but
  banks and boulders are not;
* random orientation (the 8 symmetries of the square) of every crop, so the
  adapted weights do not learn one orientation of the footage.

Deterministic for a given seed on the CPU (crops, orientations and window
starts come from one NumPy generator; torch's seed is set). Cost: one step is
one forward and backward pass on ``BATCH`` crops; :func:`auto_steps` sizes the
step count so that adaptation takes about as long as the inference it precedes.
"""

import copy
import math

import numpy as np

from ..engine.errors import RiverFlowError

#: crop side (px): the bundled weights were trained on 64 px crops of 96 px patches
CROP = 96
#: crops per step
BATCH = 2
#: longest pair gap (in strides) whose photometric consistency is used
MAX_GAP = 3
#: weight of the edge-aware smoothness term
SMOOTHNESS = 0.05
#: AdamW learning rate and its cosine decay to 10 % over the steps (2e-5 moved nothing in 40 steps;
#: 1e-4 for 60 steps took the held-out `fast` survey from 1.09 to 1.005 of the true along-flow speed)
LEARNING_RATE = 1e-4
#: refinement iterations during adaptation (inference keeps ITERATIONS)
ITERATIONS = 8
#: least share of water in a crop for it to be used, and least crops a stack must offer
MIN_WATER_SHARE = 0.5
MIN_CANDIDATES = 4
#: the automatic step count is clipped to this range: fewer than 60 steps at LEARNING_RATE left most of a
#: 13 % over-read in place (30 steps at half the rate: 1.130 -> 1.078 of the true speed; 60: 1.040)
AUTO_STEPS_RANGE = (60, 150)
#: one adaptation step (BATCH crops of CROP px, forward and backward at ITERATIONS) costs about this many
#: inference forward passes of one 128 px tile at 12 iterations: 1.3 s against about 0.09 s on the 2-core
#: CPU since the inference runs windows in batches of 8 (0.24 s one at a time, when this was 5.5; held-out
#: `fast` survey, 640 x 480 px stack, and benchmarks/results/mfraft_speed.md)
STEP_COST_IN_FORWARDS = 14.0


def auto_steps(forwards):
    """Steps for ADAPTATION_STEPS = -1: about the cost of the inference's ``forwards`` tile passes."""
    steps = int(round(float(forwards) / STEP_COST_IN_FORWARDS))
    return int(min(max(steps, AUTO_STEPS_RANGE[0]), AUTO_STEPS_RANGE[1]))


#: grey levels are divided by this before the census (UFlow's soft census is made for 0..1 images:
#: differences of a few hundredths then stay in its soft, differentiable range; on 0..255 grey levels
#: it saturates to a sign and the loss around the true flow is half as deep)
CENSUS_SCALE = 255.0


def census(image, radius=3):
    """Soft ternary census transform (B, 1, H, W) -> (B, (2r+1)^2, H, W) (UFlow's form)."""
    import torch
    import torch.nn.functional as F

    image = image / CENSUS_SCALE
    k = 2 * radius + 1
    weights = torch.eye(k * k, dtype=image.dtype, device=image.device).view(k * k, 1, k, k)
    patches = F.conv2d(F.pad(image, (radius,) * 4, mode="replicate"), weights)
    diff = patches - image
    return diff / torch.sqrt(0.81 + diff * diff)


def census_distance(a, b):
    """Robust per-pixel distance of two census transforms (B, 1, H, W)."""
    d2 = (a - b) ** 2
    return (d2 / (0.1 + d2)).sum(dim=1, keepdim=True)


def warp(image, flow):
    """``image`` (B, C, H, W) sampled at x + flow (B, 2, H, W), bilinear; and where that lies inside."""
    import torch
    import torch.nn.functional as F

    b, _, h, w = image.shape
    rows, cols = torch.meshgrid(torch.arange(h, dtype=flow.dtype, device=flow.device),
                                torch.arange(w, dtype=flow.dtype, device=flow.device), indexing="ij")
    x = cols[None] + flow[:, 0]
    y = rows[None] + flow[:, 1]
    grid = torch.stack([2.0 * x / max(w - 1, 1) - 1.0, 2.0 * y / max(h - 1, 1) - 1.0], dim=-1)
    sampled = F.grid_sample(image, grid, mode="bilinear", padding_mode="border", align_corners=True)
    inside = ((x >= 0) & (x <= w - 1) & (y >= 0) & (y <= h - 1)).to(image.dtype)[:, None]
    return sampled, inside


def smoothness(flow, image):
    """Edge-aware first-order smoothness: |grad flow| damped by exp(-|grad image| / 10 grey levels)."""
    import torch

    def grads(t):
        return t[..., :, 1:] - t[..., :, :-1], t[..., 1:, :] - t[..., :-1, :]

    fx, fy = grads(flow)
    ix, iy = grads(image)
    wx = torch.exp(-ix.abs() / 10.0)
    wy = torch.exp(-iy.abs() / 10.0)
    return 0.5 * ((wx * fx.abs()).mean() + (wy * fy.abs()).mean())


def self_supervised_loss(flow, loss_frames, water):
    """Census consistency over every pair gap 1..MAX_GAP + smoothness; flow (B, 2, H, W) px per stride.

    ``loss_frames`` (B, N, H, W): the window after background subtraction; ``water`` (B, 1, H, W) 0/1.
    Frame ``k + gap`` and its water are warped back by ``gap x flow`` (one bilinear sample of two
    planes), then census-transformed and compared with frame ``k``'s census. Returns the loss and the
    mean photometric term (for the log).
    """
    import torch

    n = loss_frames.shape[1]
    photometric, count = 0.0, 0
    transforms = [census(loss_frames[:, k:k + 1]) for k in range(n)]
    for gap in range(1, min(MAX_GAP, n - 1) + 1):
        for k in range(n - gap):
            warped, inside = warp(torch.cat([loss_frames[:, k + gap:k + gap + 1], water], dim=1), gap * flow)
            target_census, target_water = census(warped[:, :1]), warped[:, 1:]
            valid = water * inside * (target_water > 0.999).to(flow.dtype)
            distance = census_distance(transforms[k], target_census)
            photometric = photometric + (distance * valid).sum() / (valid.sum() + 1.0)
            count += 1
    photometric = photometric / max(count, 1)
    loss = photometric + SMOOTHNESS * smoothness(flow, loss_frames[:, :1])
    return loss, float(photometric.detach())


class AdaptationReport:
    """What the adaptation did, for the log, the raster's metadata and the OUTPUT_MODEL file."""

    def __init__(self, steps, losses, skipped_reason=None):
        self.steps = int(steps)
        self.losses = list(losses)
        self.skipped_reason = skipped_reason

    @property
    def adapted(self):
        return self.skipped_reason is None and self.steps > 0

    def loss_change(self):
        """Mean photometric loss of the first and the last tenth of the steps."""
        if not self.losses:
            return math.nan, math.nan
        tenth = max(1, len(self.losses) // 10)
        return float(np.mean(self.losses[:tenth])), float(np.mean(self.losses[-tenth:]))


def _orient(arrays, choice):
    """The same one of the 8 symmetries of the square applied to every (…, H, W) array."""
    transpose, mirror_x, mirror_y = choice
    out = []
    for a in arrays:
        if transpose:
            a = np.swapaxes(a, -1, -2)
        if mirror_x:
            a = a[..., ::-1]
        if mirror_y:
            a = a[..., ::-1, :]
        out.append(np.ascontiguousarray(a))
    return out


def adapt_network(model, sampler, steps, seed=0, progress=None, device="cpu"):
    """Fine-tune ``model`` in place on crops drawn by ``sampler``; returns an :class:`AdaptationReport`.

    ``sampler.draw(rng, crop)`` returns ``(frames, loss_frames, water)``: the network's input
    (N, crop, crop) in 0..255, the background-subtracted frames (N, crop, crop) for the loss and
    the water (crop, crop) bool, or None when the stack has too few crops to learn from
    (``sampler.candidates``). The network is fed the first ``sampler.input_frames`` frames of each
    window (two for the two-frame RAFT) and judged on every pair gap of the whole window all the
    same: the flow of a steady surface is one field.
    """
    import torch

    if sampler.candidates < MIN_CANDIDATES:
        return AdaptationReport(0, [], "the stack offers too few water areas of "
                                f"{CROP} x {CROP} px with texture ({sampler.candidates}; at least "
                                f"{MIN_CANDIDATES} are needed)")
    rng = np.random.default_rng(seed)
    torch.manual_seed(seed)
    model.train()
    parameters = [p for p in model.parameters() if p.requires_grad]
    optimiser = torch.optim.AdamW(parameters, lr=LEARNING_RATE, weight_decay=0.0)
    losses = []
    symmetries = [(t, x, y) for t in (False, True) for x in (False, True) for y in (False, True)]
    try:
        for step in range(int(steps)):
            lr = LEARNING_RATE * (0.1 + 0.9 * 0.5 * (1.0 + math.cos(math.pi * step / max(1, steps))))
            for group in optimiser.param_groups:
                group["lr"] = lr
            batch_frames, batch_loss, batch_water = [], [], []
            for _ in range(BATCH):
                frames, loss_frames, water = sampler.draw(rng, CROP)
                frames, loss_frames, water = _orient((frames, loss_frames, water.astype(np.float32)),
                                                     symmetries[int(rng.integers(len(symmetries)))])
                batch_frames.append(frames)
                batch_loss.append(loss_frames)
                batch_water.append(water)
            x = torch.from_numpy(np.stack(batch_frames)[:, :, None].astype(np.float32)).to(device)
            x = x[:, :sampler.input_frames]
            target = torch.from_numpy(np.stack(batch_loss).astype(np.float32)).to(device)
            water = torch.from_numpy(np.stack(batch_water)[:, None].astype(np.float32)).to(device)
            flow = model(x, iterations=ITERATIONS, all_iterations=False)[-1]
            loss, photometric = self_supervised_loss(flow, target, water)
            optimiser.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(parameters, 1.0)
            optimiser.step()
            losses.append(photometric)
            if progress is not None:
                progress.update((step + 1) / steps, f"adaptation step {step + 1}/{steps}, loss {photometric:.4f}")
    finally:
        model.eval()
    return AdaptationReport(steps, losses)


def adapted_copy(model):
    """A copy of the network to adapt (the loaded weights stay as they were)."""
    return copy.deepcopy(model)


def check_writable(path):
    """OUTPUT_MODEL in a folder that can be written: say so before any work."""
    import os

    folder = os.path.dirname(os.path.abspath(path)) or "."
    if not os.path.isdir(folder):
        try:
            os.makedirs(folder, exist_ok=True)
        except OSError as err:
            raise RiverFlowError(f"OUTPUT_MODEL: the folder {folder} does not exist and cannot be created "
                                 f"({err.strerror}). Choose a folder you can write to.") from err
    if not os.access(folder, os.W_OK):
        raise RiverFlowError(f"OUTPUT_MODEL: the folder {folder} cannot be written. Choose a folder you can "
                             "write to.")
