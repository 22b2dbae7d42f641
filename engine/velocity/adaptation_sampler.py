"""Crops of the stack being measured, for a network's self-supervised adaptation.

The network learns from the user's own frames (``models.adaptation``); this
sampler is the engine's side of it: it knows the stack, the water, the
nodata and the pre-processing, and hands out random windows of random crops
inside the water, in two forms: as the network sees them (the same
pre-processing as at inference) and background-subtracted for the loss (the
static bed and fixed glare removed, as the classical methods see them).
"""

import numpy as np

from . import preprocess

#: crops whose water share is below this are not offered
MIN_WATER_SHARE = 0.5
#: crops whose first frame varies less than this (grey levels, std over the water) have no texture
MIN_TEXTURE_STD = 2.0
#: at most this many crop positions are kept (chosen at random, seeded), each with its background cached
MAX_CANDIDATES = 64


class StackCropSampler:
    """Random training windows of ``crop`` px crops inside the water of a frame stack."""

    def __init__(self, stack, sequence_length, stride, mask, nodata, contrast, background, read_frames, crop,
                 seed=0, input_background=False, input_frames=None):
        self.stack = stack
        self.n = int(sequence_length)
        #: the first ``input_frames`` of each drawn window are the network's input (all by default);
        #: the loss sees every frame
        self.input_frames = int(input_frames) if input_frames else self.n
        self.stride = int(stride)
        self.contrast = bool(contrast)
        self.background = background
        #: whether the network's input is background-subtracted too (SUBTRACT_BACKGROUND set for a network)
        self.input_background = bool(input_background)
        self._read = read_frames
        self.nodata = nodata
        self.crop = int(crop)
        self.span = 1 + (self.n - 1) * self.stride
        self._backgrounds = {}
        self.positions = self._candidates(mask, np.random.default_rng(seed))

    @property
    def candidates(self):
        return len(self.positions)

    def _candidates(self, mask, rng):
        grid = self.stack.grid
        c = self.crop
        if grid.height < c or grid.width < c or self.stack.frame_count < self.span:
            return []
        # crop positions a quarter crop apart: overlapping crops, several even on a small stack
        rows = range(0, grid.height - c + 1, max(8, c // 4))
        cols = range(0, grid.width - c + 1, max(8, c // 4))
        first = self.stack.read_frame(0)
        if first.ndim == 3:
            first = first.mean(axis=-1)
        valid = np.ones(first.shape, dtype=bool) if mask is None else np.asarray(mask, dtype=bool)
        if self.nodata is not None:
            valid = valid & (first != self.nodata)
        out = []
        for r in rows:
            for col in cols:
                water = valid[r:r + c, col:col + c]
                if water.mean() < MIN_WATER_SHARE:
                    continue
                if float(first[r:r + c, col:col + c][water].std()) < MIN_TEXTURE_STD:
                    continue
                out.append((r, col))
        if len(out) > MAX_CANDIDATES:
            keep = rng.choice(len(out), MAX_CANDIDATES, replace=False)
            out = [out[i] for i in sorted(keep)]
        self._valid = valid
        return out

    def _tile(self, r, col):
        from .tiling import Tile

        return Tile(r, col, self.crop, self.crop, (False, False, False, False))

    def _background_of(self, position):
        if self.background == "none":
            return None
        if position not in self._backgrounds:
            frames, _ = self._read(self.stack, preprocess.background_frames(self.stack.frame_count),
                                   self._tile(*position), None)
            self._backgrounds[position] = preprocess.temporal_background(frames, self.background)
        return self._backgrounds[position]

    def draw(self, rng, crop):
        """``(frames, loss_frames, water)`` of one random window of one random crop."""
        r, col = self.positions[int(rng.integers(len(self.positions)))]
        start = int(rng.integers(0, self.stack.frame_count - self.span + 1))
        indices = [start + k * self.stride for k in range(self.n)]
        frames, invalid = self._read(self.stack, indices, self._tile(r, col), self.nodata)
        invalid_or_none = invalid if invalid.any() else None
        background = self._background_of((r, col))
        network = preprocess.prepare_window(frames, background if self.input_background else None, self.contrast,
                                            invalid_or_none)
        loss = preprocess.prepare_window(frames, background, True, invalid_or_none)
        water = self._valid[r:r + self.crop, col:col + self.crop] & ~invalid
        return network, loss, water
