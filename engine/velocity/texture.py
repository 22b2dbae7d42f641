"""The grain of the water's surface texture, in pixels: how coarse the pattern the methods follow is.

A network's reading of a motion depends on how large the pattern it follows looks in its input
pixels (``benchmarks/results/exact_motion.md``: the same river texture resampled by 0.5 / 1 / 2 read
0.94-1.00 / 0.95-0.98 / 1.01-1.06 of an exact translation by the bundled MF-RAFT, while DIS read
0.99-1.00 at every scale). The grain measured here is the radius at which the autocorrelation of
the moving pattern falls to half its peak: for a pattern of Gaussian blobs of standard deviation
``s`` it is about ``1.67 s``; for white noise blurred the same way the same.

The moving pattern is each frame minus the temporal median of the frames (what does not move: bed,
banks, fixed glare, a sky gradient), inside the water. On a short clip over which the pattern
travels little the median still holds some of it, and the grain comes out smaller than it is,
never larger. Sensor noise, which is uncorrelated from pixel to pixel, only adds to the peak at
lag 0; the peak is therefore extrapolated from the lags of 1 and 2 px rather than read.
"""

import math

import numpy as np

#: the autocorrelation is averaged over at most this many frames (spread over the ones given)
GRAIN_FRAMES = 6
#: the radial profile is read out to this lag (px): a grain beyond it is reported as this
MAX_LAG = 32
#: least water cells for a grain to be measured
MIN_CELLS = 256


def texture_grain(frames, background, water=None):
    """Half-width (px) of the autocorrelation of ``frames - background`` over ``water``; NaN when it
    cannot be measured (too little water, or a pattern without contrast).

    ``frames``: (N, h, w) grey levels; ``background``: (h, w) or None (the frames' own median);
    ``water``: (h, w) bool or None (every cell). Cells that are 0 in any frame (nodata) do not count.
    """
    frames = np.asarray(frames, dtype=np.float64)
    if frames.ndim != 3 or frames.shape[0] < 1:
        return math.nan
    if background is None:
        background = np.median(frames, axis=0)
    keep = np.all(frames > 0, axis=0)
    if water is not None:
        keep &= np.asarray(water, dtype=bool)
    if keep.sum() < MIN_CELLS:
        return math.nan
    h, w = keep.shape
    shape = (2 * h, 2 * w)  # zero padding: no wrap-around between opposite edges
    weight = keep.astype(np.float64)
    spectrum_w = np.fft.rfft2(weight, s=shape)
    # how many cell pairs each lag has inside the water (the masked autocorrelation's normaliser)
    pairs = np.fft.irfft2(spectrum_w * np.conj(spectrum_w), s=shape)
    total = np.zeros(shape)
    picks = np.unique(np.linspace(0, frames.shape[0] - 1, min(GRAIN_FRAMES, frames.shape[0])).astype(int))
    for k in picks:
        moving = (frames[k] - background) * weight
        moving -= weight * (moving[keep].mean())
        spectrum = np.fft.rfft2(moving, s=shape)
        total += np.fft.irfft2(spectrum * np.conj(spectrum), s=shape)
    # only the lags up to MAX_LAG matter: the window of the (centred) autocorrelation around lag 0
    lag = min(MAX_LAG, h - 1, w - 1)
    autocorrelation = np.fft.fftshift(total / np.maximum(pairs, 1.0))[h - lag:h + lag + 1, w - lag:w + lag + 1]
    dy, dx = np.mgrid[-lag:lag + 1, -lag:lag + 1]
    exact = np.hypot(dy, dx)
    ring = np.rint(exact).astype(int)
    near = ring <= lag
    counts = np.maximum(np.bincount(ring[near], minlength=lag + 1), 1)
    profile = np.bincount(ring[near], weights=autocorrelation[near], minlength=lag + 1) / counts
    radius = np.bincount(ring[near], weights=exact[near], minlength=lag + 1) / counts
    squared = np.bincount(ring[near], weights=exact[near] ** 2, minlength=lag + 1) / counts
    # lag 0 without the noise's share: the autocorrelation of a smooth pattern is quadratic in r near 0,
    # extrapolated from the rings at 1 and 2 px (their mean r^2)
    peak = (squared[2] * profile[1] - squared[1] * profile[2]) / (squared[2] - squared[1])
    if not peak > 0:
        return math.nan
    profile = profile / peak
    below = np.nonzero(profile[1:] < 0.5)[0]
    if below.size == 0:
        return float(lag)
    k = int(below[0]) + 1
    if k == 1:
        return float(radius[1])
    # linear interpolation between the last ring above half and the first below, at their mean radii
    t = (profile[k - 1] - 0.5) / (profile[k - 1] - profile[k])
    return float(radius[k - 1] + t * (radius[k] - radius[k - 1]))
