"""LSPIV: FFT cross-correlation on interrogation windows (as PIVlab, pyorc, RIVeR).

For each interrogation window of ``window`` px in the first frame of a pair,
the search area of ``window + 2*search`` px around it in the second frame is
correlated by FFT (linear correlation: the template is zero-padded, so lags
``-search..+search`` involve no wrap-around). The correlation planes of all
frame pairs of a time window are summed before the peak is located
("ensemble correlation"), which is far more robust on weakly seeded water
than averaging per-pair vectors. The peak is refined to sub-pixel precision
by the Gaussian 3-point fit; vectors are rejected by

* the peak ratio (highest over second-highest correlation peak) below
  ``peak_ratio``: an ambiguous match;
* the normalised median test (Westerweel & Scarano 2005, Exp. Fluids 39):
  residual against the median of the 3x3 neighbours, normalised by their
  median residual plus ``median_eps`` px, above ``median_threshold``;
* a peak on the border of the search area (displacement at or beyond
  ``search`` px: the search area is too small for this flow).

The vector grid is then interpolated bilinearly back onto the raster.

One pass, on purpose. Tried on the `small` synthetic surveys (seeds 0-2, strides 1
and 2, 16 px windows, 8 px search, against the truth): a second pass whose search
area is offset by the rounded first-pass vector (PIVlab's window offset) lowered
the median EPE_phys by only 1.0-3.5 %, and a second pass on 8 or 12 px windows raised
it by 17-98 %: with ensemble correlation over the pairs, the error here is set by
the texture a window holds, not by in-window loss of pairs.
"""

import warnings

import numpy as np

from ..errors import RiverFlowError


def _window_starts(length, window, search, step):
    first = search
    last = length - window - search
    if last < first:
        return np.array([], dtype=int)
    return np.arange(first, last + 1, step)


def correlate_window(frames, window=32, overlap=50, search=16, peak_ratio=1.2, median_threshold=2.0,
                     median_eps=0.1):
    """Displacement (2, h, w) in px per frame step of a window of frames (N, h, w).

    Frames ``k`` and ``k+1`` of the window form the pairs. NaN where no vector
    survived the filters or where interrogation windows do not reach.
    """
    frames = np.asarray(frames, dtype=np.float32)
    n, h, w = frames.shape
    window, search = int(window), int(search)
    if window < 8:
        raise RiverFlowError(f"PIV_WINDOW is {window} px; use 8 px or more (16 to 64 px is usual).")
    if not 0 <= overlap < 100:
        raise RiverFlowError(f"PIV_OVERLAP is {overlap} %; give 0 to 99 (50 % is usual).")
    if search < 2:
        raise RiverFlowError(f"PIV_SEARCH is {search} px; give at least 2 px.")
    step = max(1, int(round(window * (1.0 - overlap / 100.0))))
    size = window + 2 * search
    rows = _window_starts(h, window, search, step)
    cols = _window_starts(w, window, search, step)
    if rows.size == 0 or cols.size == 0:
        raise RiverFlowError(
            f"An area of {w} x {h} px is too small for PIV_WINDOW={window} px with a search margin of "
            f"{search} px (needs {size} x {size} px). Use a smaller PIV_WINDOW or a larger TILE_SIZE.")
    lags = 2 * search + 1
    plane = np.zeros((rows.size, cols.size, lags, lags), dtype=np.float64)
    energy_a = np.zeros((rows.size, cols.size))
    energy_b = np.zeros((rows.size, cols.size))
    from numpy.lib.stride_tricks import sliding_window_view

    for k in range(n - 1):
        a = sliding_window_view(frames[k], (window, window))[rows][:, cols]
        b = sliding_window_view(frames[k + 1], (size, size))[rows - search][:, cols - search]
        a = a - a.mean(axis=(-1, -2), keepdims=True)
        b = b - b.mean(axis=(-1, -2), keepdims=True)
        fa = np.fft.rfft2(a, s=(size, size))
        fb = np.fft.rfft2(b)
        corr = np.fft.irfft2(np.conj(fa) * fb, s=(size, size))
        plane += corr[..., :lags, :lags]
        energy_a += (a * a).sum(axis=(-1, -2))
        energy_b += (b * b).sum(axis=(-1, -2)) * (window * window) / float(size * size)
    # normalised (a correlation coefficient, roughly): peak ratios compare like with like
    norm = np.sqrt(energy_a * energy_b)
    textured = norm > 1e-6 * max(1.0, float(norm.max()))
    plane = plane / np.where(textured, norm, 1.0)[..., None, None]

    flat = plane.reshape(rows.size, cols.size, -1)
    peak = flat.argmax(axis=-1)
    pr, pc = np.unravel_index(peak, (lags, lags))
    p1 = np.take_along_axis(flat, peak[..., None], axis=-1)[..., 0]
    p2 = second_peak(plane, pr, pc)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(p2 > 0, p1 / p2, np.inf)
    on_border = (pr == 0) | (pr == lags - 1) | (pc == 0) | (pc == lags - 1)
    dy = _gaussian_subpixel(plane, pr, pc, axis=0) + pr - search
    dx = _gaussian_subpixel(plane, pr, pc, axis=1) + pc - search
    good = textured & ~on_border & (ratio >= peak_ratio) & (p1 > 0) & np.isfinite(dx) & np.isfinite(dy)
    dx = np.where(good, dx, np.nan)
    dy = np.where(good, dy, np.nan)
    outlier = normalised_median_outliers(dx, dy, median_threshold, median_eps)
    dx[outlier] = np.nan
    dy[outlier] = np.nan
    centre_r = rows + (window - 1) / 2.0
    centre_c = cols + (window - 1) / 2.0
    return vectors_to_raster(dx, dy, centre_r, centre_c, (h, w))


def second_peak(plane, pr, pc):
    """Height of the highest local maximum of each correlation plane other than the first peak.

    A local maximum is a lag at least as high as its 8 neighbours (lags on the plane's edge compare
    with the neighbours they have). The first peak's own lobe is no competitor however broad it is:
    weakly seeded calm water correlates over ripples and blobs many pixels wide, and a fixed
    exclusion box round the peak (5 x 5 lags) then finds its shoulder as the "second peak", the
    peak ratio falls to about 1.05 and all but a few percent of the vectors were rejected; the few
    left were the ones locked onto what does not move (issue 23: 0.13 px per stride where the
    water moved 2.2 px).
    """
    from scipy import ndimage

    neighbours = np.ones((1, 1, 3, 3), dtype=bool)
    neighbours[..., 1, 1] = False
    around = ndimage.maximum_filter(plane, footprint=neighbours, mode="constant", cval=-np.inf)
    local_max = plane >= around
    i, j = np.indices(pr.shape)
    local_max[i, j, pr, pc] = False
    flat = np.where(local_max, plane, -np.inf).reshape(plane.shape[0], plane.shape[1], -1)
    return flat.max(axis=-1)


def _gaussian_subpixel(plane, pr, pc, axis):
    """Gaussian 3-point peak fit along ``axis``: offset in (-0.5, 0.5) px."""
    lags = plane.shape[-1]
    i, j = np.indices(pr.shape)
    if axis == 0:
        lo = plane[i, j, np.clip(pr - 1, 0, lags - 1), pc]
        hi = plane[i, j, np.clip(pr + 1, 0, lags - 1), pc]
    else:
        lo = plane[i, j, pr, np.clip(pc - 1, 0, lags - 1)]
        hi = plane[i, j, pr, np.clip(pc + 1, 0, lags - 1)]
    mid = plane[i, j, pr, pc]
    with np.errstate(divide="ignore", invalid="ignore"):
        l_lo, l_mid, l_hi = (np.log(np.maximum(x, 1e-12)) for x in (lo, mid, hi))
        gauss = (l_lo - l_hi) / (2.0 * (l_lo - 2.0 * l_mid + l_hi))
        # three-point parabola where a neighbour is not positive (the log fit is undefined)
        parab = (lo - hi) / (2.0 * (lo - 2.0 * mid + hi))
    off = np.where((lo > 0) & (hi > 0), gauss, parab)
    return np.where(np.abs(off) <= 0.5, off, np.nan)


def normalised_median_outliers(dx, dy, threshold=2.0, eps=0.1):
    """Westerweel & Scarano (2005) normalised median test on a vector grid (NaN-aware)."""
    ny, nx = dx.shape
    res = np.zeros((ny, nx))
    for comp in (dx, dy):
        padded = np.pad(comp, 1, constant_values=np.nan)
        neigh = np.stack([padded[1 + di:1 + di + ny, 1 + dj:1 + dj + nx]
                          for di in (-1, 0, 1) for dj in (-1, 0, 1) if (di, dj) != (0, 0)])
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            med = np.nanmedian(neigh, axis=0)
            rm = np.nanmedian(np.abs(neigh - med), axis=0)
        r = np.abs(comp - med) / (rm + eps)
        res = res + np.where(np.isfinite(r), r * r, 0.0)
    # a vector with no valid neighbour cannot be tested and is kept
    return np.sqrt(res) > threshold


def vectors_to_raster(dx, dy, centre_rows, centre_cols, shape):
    """Bilinear interpolation of a vector grid onto raster pixels, NaN-aware.

    Pixels beyond the outermost window centres take the nearest vectors
    (within half a window); a pixel whose surrounding vectors are mostly
    rejected stays NaN.
    """
    from scipy import ndimage

    h, w = shape
    step_r = centre_rows[1] - centre_rows[0] if centre_rows.size > 1 else 1.0
    step_c = centre_cols[1] - centre_cols[0] if centre_cols.size > 1 else 1.0
    gi = np.clip((np.arange(h) - centre_rows[0]) / step_r, 0, centre_rows.size - 1)
    gj = np.clip((np.arange(w) - centre_cols[0]) / step_c, 0, centre_cols.size - 1)
    coords = np.meshgrid(gi, gj, indexing="ij")
    valid = np.isfinite(dx) & np.isfinite(dy)
    weight = ndimage.map_coordinates(valid.astype(np.float64), coords, order=1, mode="nearest")
    out = []
    for comp in (dx, dy):
        num = ndimage.map_coordinates(np.where(valid, comp, 0.0), coords, order=1, mode="nearest")
        with np.errstate(invalid="ignore", divide="ignore"):
            out.append(np.where(weight >= 0.5, num / np.maximum(weight, 1e-12), np.nan))
    return np.stack(out).astype(np.float32)
