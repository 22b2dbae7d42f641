"""FRAME_STRIDE = 0: a stride chosen from the displacement the water actually shows.

Every method reads some displacements per stride better than others: the
networks the ones they were trained on (about 1.4 px per stride for the
bundled weights), DIS and Farneback a few pixels, LSPIV a good share of its
search area. A quick DIS probe on frame pairs one stack frame apart, over the
wettest tile of the stack, measures the median displacement per frame; the
stride is the whole number of frames that brings it nearest the method's
target, within what the stack allows (two windows at least where it can).
"""

import numpy as np

from ..errors import RiverFlowError
from . import preprocess
from .tiling import plan_tiles

#: probe: pairs one frame apart, spread over the stack, on one tile of at most this size (px)
PROBE_PAIRS = 5
PROBE_TILE = 512
#: below this median displacement per frame (px) the probe found no motion to scale a stride by
PROBE_MIN_MOTION = 0.02


def probe_displacement(stack, mask, nodata, read_frames):
    """Median DIS displacement (px per stack frame) over the water of the wettest tile."""
    from .classical import dis_window

    tiles = plan_tiles(stack.grid.shape, PROBE_TILE, 0, mask)
    if not tiles:
        raise RiverFlowError("FRAME_STRIDE 0 (auto): the water MASK covers no cell of the stack; give a MASK "
                             "over the river or a FRAME_STRIDE.")
    if mask is not None:
        tile = max(tiles, key=lambda t: int(mask[t.slices].sum()))
        water = mask[tile.slices]
    else:
        tile, water = tiles[len(tiles) // 2], None
    frames, _ = read_frames(stack, preprocess.background_frames(stack.frame_count), tile, None)
    background = preprocess.temporal_background(frames, "median")
    del frames
    starts = np.unique(np.linspace(0, stack.frame_count - 2, min(PROBE_PAIRS, stack.frame_count - 1)).astype(int))
    found = []
    for k in starts:
        pair, invalid = read_frames(stack, (int(k), int(k) + 1), tile, nodata)
        prepared = preprocess.prepare_window(pair, background, True, invalid if invalid.any() else None)
        flow = dis_window(prepared)
        d = np.hypot(flow[0], flow[1])
        keep = ~invalid if water is None else (water & ~invalid)
        if keep.any():
            found.append(float(np.median(d[keep])))
    return float(np.median(found)) if found else float("nan")


def choose_stride(per_frame, target, frame_count, sequence_length):
    """The stride nearest ``target`` px per stride for ``per_frame`` px per frame, within the stack.

    At most the stride that still leaves two windows (one where even that is impossible).
    """
    n = int(sequence_length)
    largest = max(1, (int(frame_count) - 1) // n)  # two windows one stride apart: 1 + n x stride frames
    if (int(frame_count) - 1) // (n - 1) < 1:
        raise RiverFlowError(f"FRAME_STRIDE 0 (auto): the stack has {frame_count} frames, too few for one window "
                             f"of {n} frames. Georeference more of the video.")
    if not np.isfinite(per_frame) or per_frame < PROBE_MIN_MOTION:
        return largest
    return int(min(max(1, round(target / per_frame)), largest))
