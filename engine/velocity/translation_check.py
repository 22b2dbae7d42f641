"""A known answer on the user's own imagery: how the method reads an exact translation of it.

A velocity map has no ground truth, but one test with a known answer can always be built from
the stack itself: take one frame of the wettest tile, move it by the displacement the run found
(same length, same direction, per stride) with cubic resampling, and read the moved frames with
the same method and preprocessing. A method with a plain scale error reads ``r`` times that exact
displacement and carries the same ``r - 1`` on the river (a method that reads 1.2 x everything
reads 1.2 here); DIS read on the same frames shows what an unbiased reading looks like.

It cannot see what the translation leaves out: a static bed or glare (the moved frame carries
its bed along), waves, shear, renewal of the pattern. It measures the method on this texture,
not the river, and for the bundled MF-RAFT weights the two differ: on 22 surveys and scenes with
exact truth the check and the network's along-flow ratio on the real flow differed by 4.6 % on
average and up to 12 % (correlation 0.49), and at a 0.95-1.05 band it would have warned wrongly
in 7 and missed 4 (``benchmarks/results/trust_checks.md``). It therefore warns only outside
0.85-1.15, beyond anything that gap reached, and the consensus check (DIS on the real flow, within
0.7 % of the truth's ratio there) is the one to read first.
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
#: a ratio outside this band is reported as a warning: beyond the 12 % by which the check and the speed
#: error on the real flow differed on surveys with exact truth (see above)
WARN_BAND = (0.85, 1.15)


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
    """Median of the flow's component along the known displacement (dx, dy), divided by its length, over
    ``keep``: the direction is known here, so nothing else is projected on."""
    d = math.hypot(dx, dy)
    along = (flow[0][keep] * dx + flow[1][keep] * dy) / d
    along = along[np.isfinite(along)]
    return float(np.median(along)) / d if along.size else math.nan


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
                  f"too {side}: it does not read this texture right. Its speeds may be off by a similar amount "
                  "(on surveys with exact truth this check and the speed error differed by up to 12 %: a static "
                  "bed, glare, shear and the renewal of the pattern, which the check leaves out, add to it or "
                  "cancel it). Read the consensus check, and compare with DIS or LSPIV before relying on a "
                  "discharge from it."]
