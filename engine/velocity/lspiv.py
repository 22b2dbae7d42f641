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

import math
import os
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
                     median_eps=0.1, threads=None):
    """Displacement (2, h, w) in px per frame step of a window of frames (N, h, w).

    Frames ``k`` and ``k+1`` of the window form the pairs. NaN where no vector
    survived the filters or where interrogation windows do not reach.
    ``threads``: rows of interrogation windows are shared among this many threads
    (default: the CPU count); the result does not depend on it.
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
    plane, energy_a, energy_b = ensemble_correlation(frames, rows, cols, window, search, threads)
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


#: the frame pairs are summed in groups of BATCH_BLOCKS // (blocks of a pair) pairs (at least one); kept
#: as it was when it also sized the transform calls, so that the sums, and the fields, keep their bits
BATCH_BLOCKS = 4096

#: blocks (pairs x blocks) per transform call: about 10 MiB of complex64 spectrum per buffer, below
#: glibc's mmap threshold, so that the buffers are reused and not mapped afresh for every call (the
#: 512 x 384 px benchmark stack: 0.62-0.66 s at 4096 blocks a call, 0.48-0.54 s at 1024)
CHUNK_BLOCKS = 1024

#: precision of the correlation FFTs
FFT_DTYPE = np.float32


def default_threads():
    """Threads the correlation uses when not told: one per CPU core."""
    return max(1, os.cpu_count() or 1)


def ensemble_correlation(frames, rows, cols, window, search, threads=None):
    """Correlation planes summed over the frame pairs, and the windows' energies.

    ``frames`` (N, h, w); interrogation windows of ``window`` px start at ``rows`` x ``cols`` (a
    regular grid). Returns ``plane`` (R, C, 2*search+1, 2*search+1), index ``(search, search)``
    being zero displacement, of ``sum over pairs, sum over x in the window of
    (a(x) - mean a) (b(x + lag) - mean b)``, and the energies ``sum (a - mean a)^2`` of the
    templates and ``sum (b - mean b)^2`` of the search areas scaled to a template's area.

    Overlapping windows share their work: a window is cut into square blocks of
    ``g = gcd(window, step)`` px, each block of the frame is correlated once with its own search
    area (``g + 2*search`` px, an FFT 1.7 times smaller than a window's at the default 32 px,
    50 %), and a window's plane is the sum of its blocks' planes. Linear in the frames, so the
    means come out exactly: since ``a - mean a`` sums to zero, ``mean b`` drops out, and
    ``sum (a - mean a) b(x + lag) = sum a b(x + lag) - mean a * (box sum of b at the lag)``, box
    sums read from summed-area tables. The blocks of several pairs go through batched
    single-precision FFTs (``scipy.fft``, ``threads`` workers, default the CPU count; a band of
    block rows a call, :data:`CHUNK_BLOCKS`);
    the pairs' spectra are summed before the one inverse transform (ensemble correlation), and
    only the lags the peak search reads are transformed back.
    """
    import scipy.fft as sfft

    threads = default_threads() if threads is None else max(1, int(threads))
    frames = np.asarray(frames, dtype=np.float32)
    # a frame's own mean taken out first keeps the products small next to float32's precision; the
    # correlation of mean-free windows does not change (see above)
    frames = (frames - frames.mean(axis=(1, 2), keepdims=True, dtype=np.float64)).astype(FFT_DTYPE)
    pairs = len(frames) - 1
    step = int(rows[1] - rows[0]) if rows.size > 1 else (int(cols[1] - cols[0]) if cols.size > 1 else window)
    g = math.gcd(window, step)
    per_window, stride = window // g, step // g  # blocks along a window's side, block stride between windows
    ny, nx = rows.size, cols.size
    nby, nbx = (ny - 1) * stride + per_window, (nx - 1) * stride + per_window  # blocks down and across
    brows = rows[0] + g * np.arange(nby)
    bcols = cols[0] + g * np.arange(nbx)
    area = g + 2 * search
    lags = 2 * search + 1
    n_fft = sfft.next_fast_len(area, real=True)
    # the blocks tile the windows' area edge to edge: a reshaped view of the frames, no gather
    blocks_a = frames[:, brows[0]:brows[0] + g * nby, bcols[0]:bcols[0] + g * nbx] \
        .reshape(len(frames), nby, g, nbx, g).transpose(0, 1, 3, 2, 4)
    blocks_b = np.lib.stride_tricks.sliding_window_view(frames, (area, area), axis=(1, 2))
    rs, cs = (brows - search)[:, None], (bcols - search)[None, :]
    batch = max(1, BATCH_BLOCKS // (nby * nbx))
    # each transform call on a band of block rows small enough that its buffers stay in the allocator's
    # heap (freshly mapped pages for every call cost more than the transforms); the bands do not change
    # the numbers: every block is transformed on its own and the pairs are summed in the same groups
    band = max(1, CHUNK_BLOCKS // (batch * nbx))
    spectrum = np.empty((nby, nbx, n_fft, n_fft // 2 + 1), dtype=np.complex64)
    for k0 in range(0, pairs, batch):
        k1 = min(pairs, k0 + batch)
        for i0 in range(0, nby, band):
            i1 = min(nby, i0 + band)
            # the template's zero padding skipped in its row transforms (g of the n_fft rows hold data):
            # the same numbers as rfft2 with s=(n_fft, n_fft), in fewer transforms
            fa = sfft.fft(sfft.rfft(blocks_a[k0:k1, i0:i1], n_fft, axis=-1, workers=threads), n_fft, axis=-2,
                          workers=threads)
            fb = sfft.rfft2(blocks_b[k0 + 1:k1 + 1, rs[i0:i1], cs], s=(n_fft, n_fft), workers=threads)
            np.conj(fa, out=fa)
            fa *= fb
            part = fa.sum(axis=0)
            if k0 == 0:
                spectrum[i0:i1] = part
            else:
                spectrum[i0:i1] += part
    block_planes = sfft.irfft(sfft.ifft(spectrum, n_fft, axis=-2, workers=threads)[..., :lags, :], n_fft,
                              axis=-1, workers=threads)[..., :lags].astype(np.float64)
    raw = np.zeros((ny, nx, lags, lags))
    for i in range(per_window):
        for j in range(per_window):
            raw += block_planes[i:i + (ny - 1) * stride + 1:stride, j:j + (nx - 1) * stride + 1:stride]

    # mean-free templates: sums from the blocks the FFTs read; search areas and lag boxes: summed-area tables
    a_blocks = blocks_a[:pairs].astype(np.float64)
    sum_a = _window_sums(a_blocks.sum(axis=(-1, -2)), per_window, stride, ny, nx)  # (pairs, R, C)
    sum_a2 = _window_sums(np.square(a_blocks).sum(axis=(-1, -2)), per_window, stride, ny, nx)
    del a_blocks
    energy_a = (sum_a2 - sum_a * sum_a / float(window * window)).sum(axis=0)
    mean_a = sum_a / float(window * window)
    size = window + 2 * search
    area_rows, area_cols = rows - search, cols - search
    energy_b = np.zeros((ny, nx))
    correction = np.zeros_like(raw)
    for k in range(pairs):
        table, table2 = _summed_areas(frames[k + 1])
        sum_b = _boxes(table, size)[area_rows[:, None], area_cols[None, :]]
        sum_b2 = _boxes(table2, size)[area_rows[:, None], area_cols[None, :]]
        energy_b += (sum_b2 - sum_b * sum_b / float(size * size)) * (window * window) / float(size * size)
        # the mean of the template times the box sum of b under it, at every lag: the windows' search
        # areas lie on a regular grid, so a strided view of the box sums holds every window's lags
        lag_boxes = np.lib.stride_tricks.sliding_window_view(_boxes(table, window), (lags, lags))
        lag_boxes = lag_boxes[area_rows[0]::step, area_cols[0]::step][:ny, :nx]
        correction += mean_a[k][..., None, None] * lag_boxes
    return raw - correction, np.maximum(energy_a, 0.0), np.maximum(energy_b, 0.0)


def _summed_areas(image):
    """Summed-area tables (h + 1, w + 1) of ``image`` and of its square, float64 (OpenCV's integral:
    one pass, where two numpy cumulative sums per table took ten times as long)."""
    import cv2

    return cv2.integral2(np.ascontiguousarray(image, dtype=np.float32), sdepth=cv2.CV_64F, sqdepth=cv2.CV_64F)


def _boxes(table, size):
    """Sums over every ``size`` x ``size`` box, indexed by the box's top-left pixel, from a summed-area table."""
    return table[size:, size:] - table[:-size, size:] - table[size:, :-size] + table[:-size, :-size]


def _window_sums(block_sums, per_window, stride, ny, nx):
    """(..., R, C) sums over each window's ``per_window`` x ``per_window`` blocks from per-block sums."""
    out = 0.0
    for i in range(per_window):
        for j in range(per_window):
            out = out + block_sums[..., i:i + (ny - 1) * stride + 1:stride, j:j + (nx - 1) * stride + 1:stride]
    return out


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
    local_max = plane >= _max_3x3(plane)
    i, j = np.indices(pr.shape)
    local_max[i, j, pr, pc] = False
    flat = np.where(local_max, plane, -np.inf).reshape(plane.shape[0], plane.shape[1], -1)
    return flat.max(axis=-1)


def _max_3x3(plane):
    """Maximum over each lag's 3 x 3 neighbourhood in the last two axes, itself included (lags beyond the
    plane's edge do not count).

    ``plane >= _max_3x3(plane)`` is "at least as high as its 8 neighbours": the centre's own value
    cannot exceed itself. Two passes of shifted maxima (the 3 x 3 maximum is separable), about ten
    times faster than ``scipy.ndimage.maximum_filter`` on these 4-d stacks of small planes, and the
    same comparisons of the same float64 values. NaN (never in a correlation of finite frames) would
    spread here where scipy ignores it: such planes take scipy's filter.
    """
    if not np.isfinite(plane).all():
        from scipy import ndimage

        return ndimage.maximum_filter(plane, size=(1, 1, 3, 3), mode="constant", cval=-np.inf)
    rows = plane.copy()
    np.maximum(rows[..., 1:, :], plane[..., :-1, :], out=rows[..., 1:, :])
    np.maximum(rows[..., :-1, :], plane[..., 1:, :], out=rows[..., :-1, :])
    out = rows.copy()
    np.maximum(out[..., :, 1:], rows[..., :, :-1], out=out[..., :, 1:])
    np.maximum(out[..., :, :-1], rows[..., :, 1:], out=out[..., :, :-1])
    return out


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
    h, w = shape
    step_r = centre_rows[1] - centre_rows[0] if centre_rows.size > 1 else 1.0
    step_c = centre_cols[1] - centre_cols[0] if centre_cols.size > 1 else 1.0
    gi = np.clip((np.arange(h) - centre_rows[0]) / step_r, 0, centre_rows.size - 1)
    gj = np.clip((np.arange(w) - centre_cols[0]) / step_c, 0, centre_cols.size - 1)
    valid = np.isfinite(dx) & np.isfinite(dy)
    bilinear = _TensorBilinear(gi, gj, valid.shape)
    weight = bilinear(valid.astype(np.float64))
    out = []
    for comp in (dx, dy):
        num = bilinear(np.where(valid, comp, 0.0))
        with np.errstate(invalid="ignore", divide="ignore"):
            out.append(np.where(weight >= 0.5, num / np.maximum(weight, 1e-12), np.nan))
    return np.stack(out).astype(np.float32)


class _TensorBilinear:
    """Bilinear interpolation of a grid at the points ``gi x gj`` (fractional grid indices, inside the grid).

    The same arithmetic as ``scipy.ndimage.map_coordinates(order=1, mode="nearest")`` on that tensor grid
    (weights ``1 - t, t`` per axis, terms summed row-major as ``value * w_row * w_col``), so the result is
    bit for bit scipy's, at a fraction of the cost: the indices and weights are shared by every call.
    """

    def __init__(self, gi, gj, shape):
        i0, j0 = np.floor(gi).astype(np.intp), np.floor(gj).astype(np.intp)
        ti, tj = gi - i0, gj - j0
        i1, j1 = np.minimum(i0 + 1, shape[0] - 1), np.minimum(j0 + 1, shape[1] - 1)
        self.index = [(i[:, None], j[None, :]) for i in (i0, i1) for j in (j0, j1)]
        self.weights = [(wi[:, None], wj[None, :]) for wi in (1.0 - ti, ti) for wj in (1.0 - tj, tj)]

    def __call__(self, grid):
        out = None
        for (i, j), (wi, wj) in zip(self.index, self.weights):
            # rows first (a small gather), then whole columns: the same values as grid[i, j]
            term = np.take(grid[i[:, 0]], j[0], axis=1)
            term *= wi
            term *= wj
            # scipy starts its sum at 0.0: 0.0 + -0.0 is +0.0, and the sign of a zero is in the bytes
            out = term.__iadd__(0.0) if out is None else out.__iadd__(term)
        return out
