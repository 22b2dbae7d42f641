"""A known answer on the user's own imagery: how the method reads an exact translation of it.

A velocity map has no ground truth, but one test with a known answer can always be built from
the stack itself: take one frame of the wettest tile, move it by the displacement the run found
(same length, same direction, per stride) with cubic resampling, and read the moved frames with
the same method and preprocessing. A method that reads ``r`` times that exact displacement on the
river's own texture carries a scale error of about ``r - 1`` there, whatever the water does; DIS
read on the same frames shows what an unbiased reading looks like (within 0.98-1.08 on the
known-answer benchmark, ``benchmarks/results/exact_motion.md``).

It cannot see what the translation leaves out: a static bed or glare (the moved frame carries
its bed along), waves, shear, renewal of the pattern. It measures the method, not the river.
"""

import math

import numpy as np

from . import preprocess
from .tiling import plan_tiles

#: below this displacement per stride (px) the check is not run: the ratio is noise
MIN_DISPLACEMENT_PX = 0.2
#: cells this far (px) beyond the longest shift from the tile edge count (the resampling reflects
#: at the border, which is not a translation)
EDGE_MARGIN_PX = 8
#: a ratio outside this band is reported as a warning
WARN_BAND = (0.95, 1.05)


def translated_frames(frame, dx, dy, count):
    """``count`` frames: ``frame`` moved by k (dx, dy) px, k = 0..count-1 (cubic, border reflected)."""
    import cv2

    frame = np.asarray(frame, dtype=np.float32)
    h, w = frame.shape
    out = np.empty((count, h, w), dtype=np.float32)
    for k in range(count):
        m = np.float32([[1, 0, k * dx], [0, 1, k * dy]])
        out[k] = cv2.warpAffine(frame, m, (w, h), flags=cv2.INTER_CUBIC, borderMode=cv2.BORDER_REFLECT101)
    return out


def along_ratio(flow, dx, dy, keep):
    """Median of the flow's component along (dx, dy), divided by |(dx, dy)|, over ``keep``: the
    consensus check's ratio (``run.consensus_ratio``) against a uniform reference."""
    from .run import consensus_ratio

    return consensus_ratio(flow[0][keep], flow[1][keep], np.full(int(keep.sum()), dx), np.full(int(keep.sum()), dy))


def check(estimator, referee, stack, mask, nodata, read_frames, tile_size, n, contrast, dx, dy):
    """``(ratio of the method, ratio of DIS or None)`` on an exact translation by (dx, dy) px per stride.

    ``read_frames(stack, indices, tile, nodata)`` as the velocity engine's; the tile is the
    wettest of ``tile_size`` (the whole stack when smaller). NaN when the displacement is too small
    to test or the tile has too little water left away from its edges.
    """
    d = math.hypot(dx, dy)
    if not (np.isfinite(d) and d >= MIN_DISPLACEMENT_PX):
        return math.nan, None
    tiles = plan_tiles(stack.grid.shape, tile_size, 0, mask)
    if not tiles:
        return math.nan, None
    tile = max(tiles, key=lambda t: int(mask[t.slices].sum())) if mask is not None else tiles[len(tiles) // 2]
    frame, invalid = read_frames(stack, (0,), tile, nodata)
    frames = translated_frames(frame[0], dx, dy, n)
    keep = ~invalid if mask is None else (mask[tile.slices] & ~invalid)
    edge = int(math.ceil(d * (n - 1))) + EDGE_MARGIN_PX
    keep[:edge], keep[-edge:], keep[:, :edge], keep[:, -edge:] = False, False, False, False
    if keep.sum() < 64:
        return math.nan, None
    # no background subtraction: the moved frame carries everything along, nothing in it is static
    prepared = preprocess.prepare_window(frames, None, contrast, invalid if invalid.any() else None)
    ratio = along_ratio(np.asarray(estimator(prepared, 0, 1), dtype=np.float64), dx, dy, keep)
    reference = None
    if referee is not None:
        reference = along_ratio(np.asarray(referee(prepared, 0, 1), dtype=np.float64), dx, dy, keep)
    return ratio, reference


def messages(ratio, reference, label, d):
    """The log lines, in a hydrologist's words."""
    if not np.isfinite(ratio):
        return []
    line = (f"Known-answer check: on this stack's own texture moved by exactly {d:.2f} px per stride (the "
            f"run's median displacement), {label} reads {ratio:.3f} times the true displacement"
            + (f" (DIS: {reference:.3f})." if reference is not None and np.isfinite(reference) else "."))
    low, high = WARN_BAND
    if low <= ratio <= high:
        return [line]
    side = "fast" if ratio > high else "slow"
    return [line, f"Warning: {label} reads a plain translation of this river's texture {abs(ratio - 1) * 100:.0f} % "
                  f"too {side}. Its speeds here likely carry a scale error of that order (a static bed or glare, "
                  "which the check leaves out, can add to it or cancel it). Compare with DIS or LSPIV before "
                  "relying on a discharge from it."]
