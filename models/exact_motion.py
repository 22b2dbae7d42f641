"""Training instances whose motion is known exactly: surface textures carried by a steady flow.

Why: the bundled weights were supervised by synthetic FEM fields, whose
imagery always mixed the moving surface with a static bed (visibility
0.1-0.7) and whose targets carry the FEM's model error. On a texture that
only translates, the case with the plainest answer, they read 1.13-1.37 x
the true displacement (0.5-6 px per stride, four texture kinds,
``benchmarks/bench_exact_motion.py``): they learnt to push their answer up
against the pull of the static layer, and on water without a visible bed
(most real rivers) that push is a bias. Instances here state the surface
motion exactly, with and without a static layer, so fine-tuning on them
(``scripts/finetune_exact_motion.py``) ties the network's scale to the image
motion itself.

One instance: a steady flow field ``u(x)`` (px per stride; a uniform part of
0.25-9 px drawn log-uniformly in any direction, with smooth variations of
magnitude and direction), a surface texture moved along the flow's
trajectories (frame ``k`` samples the texture at ``phi_-k(x)``, the point
that reaches ``x`` after ``k`` strides, integrated in quarter-stride steps,
so the imagery is exact for non-uniform flows too), optionally a second,
independent texture moved the same way and cross-faded in over the window
(the surface pattern renews itself while it travels), optionally a static bed
seen through the water and a static bank where the target is invalid. The
target is the displacement over one stride of the content at each pixel (the forward flow map,
within a fraction of a pixel of ``u``). The same
photometric randomisation and square symmetries (imagery and vectors
together) as the FEM-supported patches follow (``dataset.randomise``).

Clip instances (:func:`make_clip_instance`) render a whole stack the same way and hand the network
one window of it as the velocity engine would after removing the stack's temporal median (the static
bed's remedy, ``engine/velocity/preprocess.py``): on short clips that median still holds a blurred
copy of the moving pattern, which weights trained on raw frames misread (1.0-2.5 x the truth on
the held-out 1 s clips); weights trained on clips are meant to read through it (tried on the CPU
and not bundled: ``benchmarks/results/heldout_median_removed_not_bundled.md``).

Everything is drawn from ``numpy.random.default_rng([seed, epoch, index])``:
a given instance is the same on every run and in every worker.
"""

import math

import numpy as np

#: displacement per stride of the uniform part (px), drawn log-uniformly: the span the toolbox
#: advises networks to work in (0.3-8 px) with a little beyond it on both sides
DISPLACEMENT_RANGE = (0.25, 9.0)
#: share of instances with a static bed seen through the water, and its visibility (0 = none)
BED_PROBABILITY = 0.5
BED_VISIBILITY = (0.05, 0.6)
#: share of instances with a static bank (target invalid there) over part of the patch
BANK_PROBABILITY = 0.2
#: share of instances whose surface pattern renews itself over the window, and the cross-fade
#: angle per stride (radians: cos/sin weights of two independently moving textures)
RENEWAL_PROBABILITY = 0.5
RENEWAL_RATE = (0.05, 0.3)
#: trajectory integration step (strides)
SUBSTEP = 0.25


def _smooth(rng, shape, scale):
    """Smooth random field of unit standard deviation varying over about ``scale`` px."""
    from ..engine.synthetic.render import fractal_noise

    return fractal_noise(rng, shape, [scale])


def surface_texture(rng, shape):
    """One water-surface texture (float32, zero mean, unit std) of a randomly chosen kind."""
    import cv2

    kind = rng.integers(0, 4)
    h, w = shape
    if kind == 0:  # fractal ripples over several scales
        scales = sorted(rng.uniform(1.2, 16.0, size=int(rng.integers(2, 5))))
        from ..engine.synthetic.render import fractal_noise

        tex = fractal_noise(rng, shape, scales, list(rng.uniform(0.3, 1.0, size=len(scales))))
    elif kind == 1:  # tracers / foam flecks: Gaussian spots
        tex = np.zeros(shape, dtype=np.float32)
        count = int(h * w * rng.uniform(0.004, 0.04))
        ys, xs = rng.integers(0, h, count), rng.integers(0, w, count)
        np.add.at(tex, (ys, xs), rng.uniform(0.5, 1.0, count).astype(np.float32) * rng.choice([-1, 1]))
        tex = cv2.GaussianBlur(tex, (0, 0), sigmaX=float(rng.uniform(0.8, 2.5)))
    elif kind == 2:  # speckle: blurred white noise
        tex = cv2.GaussianBlur(rng.standard_normal(shape).astype(np.float32), (0, 0),
                               sigmaX=float(rng.uniform(0.7, 1.5)))
    else:  # streaks: noise smeared along a random direction (foam lines, wind rows)
        tex = rng.standard_normal(shape).astype(np.float32)
        length = float(rng.uniform(3.0, 9.0))
        angle = float(rng.uniform(0, 180))
        kernel = np.zeros((int(2 * length) + 1,) * 2, dtype=np.float32)
        c = kernel.shape[0] // 2
        ox, oy = length * math.cos(math.radians(angle)), length * math.sin(math.radians(angle))
        cv2.line(kernel, (int(c - ox), int(c - oy)), (int(c + ox), int(c + oy)), 1.0)
        tex = cv2.filter2D(tex, -1, kernel / kernel.sum())
        tex = cv2.GaussianBlur(tex, (0, 0), sigmaX=0.8)
    tex = tex.astype(np.float32)
    tex -= tex.mean()
    return tex / (tex.std() + 1e-9)


def draw_magnitude(rng):
    """The uniform part's displacement per stride (px), log-uniform over :data:`DISPLACEMENT_RANGE`."""
    lo, hi = DISPLACEMENT_RANGE
    return math.exp(rng.uniform(math.log(lo), math.log(hi)))


def flow_field(rng, shape, magnitude=None):
    """A steady flow (2, h, w) in px per stride: a uniform part with smooth variations."""
    if magnitude is None:
        magnitude = draw_magnitude(rng)
    direction = rng.uniform(0, 2 * math.pi)
    scale = float(rng.uniform(40.0, 160.0))
    gain = 1.0 + rng.uniform(0.0, 0.35) * _smooth(rng, shape, scale)
    turn = rng.uniform(0.0, 0.3) * _smooth(rng, shape, scale)
    speed = magnitude * np.clip(gain, 0.3, None)
    return np.stack([speed * np.cos(direction + turn), speed * np.sin(direction + turn)]).astype(np.float32)


def _sample(image, x, y):
    import cv2

    return cv2.remap(image, x.astype(np.float32), y.astype(np.float32), cv2.INTER_CUBIC,
                     borderMode=cv2.BORDER_REFLECT101)


def trajectory_origins(flow, strides, direction=-1.0, substep=SUBSTEP):
    """For every pixel x, the point ``phi_-k(x)`` that reaches x after k strides, k = 0..strides-1.

    Backward integration (midpoint rule, ``substep`` strides a step, 1 / an integer) of the steady
    field, sampled bilinearly; returns a list of (x, y) coordinate arrays. ``direction`` +1: forwards,
    the points x reaches after k strides.
    """
    import cv2

    per = max(1, int(round(1.0 / substep)))
    step = -float(direction) / per

    h, w = flow.shape[1:]
    gx, gy = np.meshgrid(np.arange(w, dtype=np.float32), np.arange(h, dtype=np.float32))
    x, y = gx.copy(), gy.copy()
    out = [(x.copy(), y.copy())]
    for _ in range(1, strides):
        for _ in range(per):
            u = cv2.remap(flow[0], x, y, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
            v = cv2.remap(flow[1], x, y, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
            xm, ym = x - 0.5 * step * u, y - 0.5 * step * v
            u = cv2.remap(flow[0], xm, ym, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
            v = cv2.remap(flow[1], xm, ym, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
            x, y = x - step * u, y - step * v
        out.append((x.copy(), y.copy()))
    return out


def make_instance(rng, size, sequence_length):
    """frames (N, size, size) float 0..255, flow (2, size, size) px per stride, valid (size, size)."""
    n = int(sequence_length)
    lo, hi = DISPLACEMENT_RANGE
    # the texture extends beyond the patch by the longest trajectory, so nothing is sampled off it
    margin = int(math.ceil(hi * 1.5 * (n - 1))) + 8
    big = size + 2 * margin
    flow = flow_field(rng, (big, big))
    origins = trajectory_origins(flow, n)
    surface = surface_texture(rng, (big, big))
    renew = rng.random() < RENEWAL_PROBABILITY
    second = surface_texture(rng, (big, big)) if renew else None
    rate = rng.uniform(*RENEWAL_RATE) if renew else 0.0
    frames = np.empty((n, big, big), dtype=np.float32)
    for k, (x, y) in enumerate(origins):
        frame = _sample(surface, x, y)
        if renew:
            frame = math.cos(rate * k) * frame + math.sin(rate * k) * _sample(second, x, y)
        frames[k] = frame
    # the target: where the content at x moves over one stride (the forward flow map phi_1(x) - x,
    # the same for every frame pair of a steady flow), which is what the frames show exactly;
    # it differs from the Eulerian u(x) by the flow's change along one stride's path
    ahead = trajectory_origins(flow, 2, direction=1.0)[1]
    gx, gy = np.meshgrid(np.arange(big, dtype=np.float32), np.arange(big, dtype=np.float32))
    flow = np.stack([ahead[0] - gx, ahead[1] - gy])
    sl = slice(margin, margin + size)
    frames, flow = frames[:, sl, sl], flow[:, sl, sl]
    frames, flow, valid = _static_layers(rng, frames, flow)
    return frames, flow, valid


def _static_layers(rng, frames, flow):
    """The surface texture (N, P, P; zero mean, unit std) to grey levels, with the static layers drawn
    from ``rng``: a bed seen through the water (:data:`BED_PROBABILITY`), a bank where the target is
    invalid (:data:`BANK_PROBABILITY`). Returns frames float32 0..255, flow (zero on the bank), valid."""
    size = frames.shape[-1]
    frames = frames * rng.uniform(18.0, 45.0)  # surface contrast, grey levels per unit std
    valid = np.ones((size, size), dtype=np.float32)
    if rng.random() < BED_PROBABILITY:
        visibility = rng.uniform(*BED_VISIBILITY)
        bed = surface_texture(rng, (size, size)) * rng.uniform(18.0, 45.0)
        frames = (1.0 - visibility) * frames + visibility * bed[None]
    if rng.random() < BANK_PROBABILITY:
        # a straight bank line through the patch; on the bank the image is a static texture
        angle = rng.uniform(0, 2 * math.pi)
        offset = rng.uniform(0.15, 0.4) * size
        yy, xx = np.mgrid[:size, :size].astype(np.float32) - size / 2
        bank = (xx * math.cos(angle) + yy * math.sin(angle)) > (size / 2 - offset)
        land = surface_texture(rng, (size, size)) * rng.uniform(25.0, 60.0) + rng.uniform(-40, 40)
        frames = np.where(bank[None], land[None], frames)
        valid[bank] = 0.0
        flow = np.where(bank[None], 0.0, flow)
    frames = frames + rng.uniform(90.0, 160.0)
    return np.clip(frames, 0.0, 255.0).astype(np.float32), flow.astype(np.float32), valid


#: clip instances (:func:`make_clip_instance`): the network's stride in stack frames, the stack's length
#: (frames, drawn log-uniformly) and the most the pattern travels over it (px)
CLIP_STRIDES = (1, 4)
CLIP_FRAMES = (10, 60)
CLIP_MAX_TRAVEL_PX = 200.0


def make_clip_instance(rng, size, sequence_length, info=None):
    """One window as the velocity engine hands it to a network after removing the stack's temporal median.

    A whole stack of ``M`` frames (the network's stride ``s`` stack frames, so the pattern moves
    ``1 / s`` of the per-stride displacement from frame to frame) is rendered exactly as in
    :func:`make_instance` (static bed, bank, renewal), photometrically randomised as a video would be
    (brightness, gamma, flicker, noise per frame, before any processing), then one window of
    ``sequence_length`` frames ``s`` apart is taken from it and prepared by the engine's own
    ``preprocess.prepare_window`` with the median of ``preprocess.background_frames(M)`` frames removed
    and contrast normalisation, as ``engine/velocity/run.py`` does. Short stacks (little travel)
    leave a blurred copy of the moving pattern in the median: the network learns to read through it,
    which is what weights that always see the median removed need.

    Returns frames (N, size, size) float 0..255 (prepared), flow (2, size, size) px per stride,
    valid (size, size). ``info``, a dict, receives the draw: ``stride``, ``frames`` (M) and ``travel``
    (px the uniform part carries the pattern over the stack).
    """
    from .dataset import randomise

    n = int(sequence_length)
    stride = int(rng.integers(CLIP_STRIDES[0], CLIP_STRIDES[1] + 1))
    need = (n - 1) * stride + 1
    lo_m, hi_m = max(need, CLIP_FRAMES[0]), max(need, CLIP_FRAMES[1])
    frames_count = int(round(math.exp(rng.uniform(math.log(lo_m), math.log(hi_m)))))
    # the uniform part is drawn per stride, as the network reads it; the flow integrated is per stack frame
    magnitude = draw_magnitude(rng)
    per_frame = magnitude / stride
    frames_count = max(need, min(frames_count, int(CLIP_MAX_TRAVEL_PX / per_frame) + 1))
    # the texture extends beyond the patch by the longest trajectory (as in make_instance)
    margin = int(math.ceil(1.5 * per_frame * (frames_count - 1))) + 8
    big = size + 2 * margin
    flow = flow_field(rng, (big, big), magnitude) / stride
    substep = 0.5 if per_frame > 1.0 else 1.0
    if info is not None:
        info.update(stride=stride, frames=frames_count, travel=per_frame * (frames_count - 1))
    origins = trajectory_origins(flow, frames_count, substep=substep)
    surface = surface_texture(rng, (big, big))
    renew = rng.random() < RENEWAL_PROBABILITY
    second = surface_texture(rng, (big, big)) if renew else None
    rate = rng.uniform(*RENEWAL_RATE) / stride if renew else 0.0
    sl = slice(margin, margin + size)
    clip = np.empty((frames_count, size, size), dtype=np.float32)
    for k, (x, y) in enumerate(origins):
        x, y = x[sl, sl], y[sl, sl]
        frame = _sample(surface, x, y)
        if renew:
            frame = math.cos(rate * k) * frame + math.sin(rate * k) * _sample(second, x, y)
        clip[k] = frame
    # the target: where the content moves over one network stride (s stack frames)
    ahead = trajectory_origins(flow, stride + 1, direction=1.0, substep=substep)[stride]
    gx, gy = np.meshgrid(np.arange(big, dtype=np.float32), np.arange(big, dtype=np.float32))
    target = np.stack([ahead[0] - gx, ahead[1] - gy])[:, sl, sl]
    clip, target, valid = _static_layers(rng, clip, target)
    # the camera's photometry and the square symmetries on the whole video (time reversal included)
    clip, target, valid = randomise(clip[..., None], target, valid, rng, colour=False)
    return window_with_median_removed(rng, np.clip(clip[..., 0], 0.0, 255.0), stride, n), target, valid


def window_with_median_removed(rng, clip, stride, sequence_length):
    """One window of ``sequence_length`` frames ``stride`` apart, at a random start in ``clip`` (M, h, w),
    prepared as the engine prepares a network's frames with SUBTRACT_BACKGROUND median: the median of
    ``preprocess.background_frames(M)`` frames removed, contrast normalised. float32 (N, h, w) 0..255."""
    from ..engine.velocity import preprocess

    need = (int(sequence_length) - 1) * int(stride) + 1
    start = int(rng.integers(0, clip.shape[0] - need + 1))
    window = clip[start:start + need:stride]
    background = preprocess.temporal_background(clip[preprocess.background_frames(clip.shape[0])], "median")
    return preprocess.prepare_window(window, background, contrast=True).astype(np.float32)


class ExactMotionDataset:
    """``len`` instances of :func:`make_instance`, as items of :class:`models.dataset.PatchDataset`
    (frames (N, C, P, P) float 0..255, flow (2, P, P), valid (P, P) tensors)."""

    def __init__(self, length, size=64, sequence_length=6, channels=3, augment=True, seed=0, clips=False):
        self.length, self.size, self.sequence_length = int(length), int(size), int(sequence_length)
        self.channels, self.augment, self.seed, self.epoch = int(channels), bool(augment), int(seed), 0
        #: windows of whole stacks with the temporal median removed (:func:`make_clip_instance`)
        self.clips = bool(clips)

    def set_epoch(self, epoch):
        self.epoch = int(epoch)

    def __len__(self):
        return self.length

    def __getitem__(self, index):
        import torch

        from .dataset import randomise

        rng = np.random.default_rng([self.seed, self.epoch, int(index)])
        if self.clips:
            # randomised as a video before the engine's preparation, inside make_clip_instance
            frames, flow, valid = make_clip_instance(rng, self.size, self.sequence_length)
            frames = np.repeat(frames[..., None], self.channels, axis=-1)
            return {"frames": torch.from_numpy(np.ascontiguousarray(np.moveaxis(frames, -1, 1))),
                    "flow": torch.from_numpy(np.ascontiguousarray(flow)),
                    "valid": torch.from_numpy(np.ascontiguousarray(valid))}
        frames, flow, valid = make_instance(rng, self.size, self.sequence_length)
        frames = np.repeat(frames[..., None], self.channels, axis=-1)
        if self.augment:
            frames, flow, valid = randomise(frames, flow, valid, rng, colour=False)
        frames = np.clip(frames, 0.0, 255.0)
        return {"frames": torch.from_numpy(np.ascontiguousarray(np.moveaxis(frames, -1, 1))),
                "flow": torch.from_numpy(np.ascontiguousarray(flow)),
                "valid": torch.from_numpy(np.ascontiguousarray(valid))}
