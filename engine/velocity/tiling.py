"""Overlapping tiles of the network input size, blended without seams.

Memory is bounded by the tile size whatever the raster size: a tile reads
only its own window of each frame. Neighbouring tiles overlap by
``overlap`` pixels; inside the overlap each tile's weight falls smoothly
(sin^2 ramp) to almost zero at its edge, where optical flow is least reliable
(the network and the classical methods see no context beyond the edge), and
the blended value is the weighted mean. Edges on the raster border keep full
weight: there is no neighbour to hand over to.

A network's reading still depends a little on where a cell lies in its tile
(its edges see no context beyond them), so one grid of tiles leaves a periodic
pattern along the grid: seams. :func:`tile_plans` therefore spreads the windows
of a run, in runs of whole cycles, over grids moved by a fraction of the tile step; the
velocity engine averages the grids' maps, and the pattern of one grid falls
where the other is smooth (two grids half a step apart cancel its fundamental).
Each window still runs once: the cost is that of one grid.
"""

import dataclasses

import numpy as np

from ..errors import RiverFlowError


@dataclasses.dataclass(frozen=True)
class Tile:
    row0: int
    col0: int
    rows: int
    cols: int
    #: which edges lie on the raster border: (top, bottom, left, right)
    border: tuple

    @property
    def window(self):
        """GDAL read window (col, row, width, height)."""
        return (self.col0, self.row0, self.cols, self.rows)

    @property
    def slices(self):
        return (slice(self.row0, self.row0 + self.rows), slice(self.col0, self.col0 + self.cols))


def _starts(length, tile, overlap, offset=0):
    if length <= tile:
        return [0], length
    step = tile - overlap
    starts = list(range(int(offset), length - tile, step))
    # the last tile is moved inwards to stay full size: the network sees one input size; a grid
    # moved by ``offset`` keeps a tile at 0 so that the raster's first ``offset`` px stay covered
    starts += [0, length - tile]
    return sorted(set(starts)), tile


def plan_tiles(shape, tile_size, overlap, mask=None, offset=0):
    """Tiles covering ``shape`` (rows, cols); tiles with no water in ``mask`` are left out.

    ``offset`` (px, less than the step ``tile_size - overlap``) moves the grid's inner tiles along
    both axes (a tile stays at each raster edge)."""
    tile_size, overlap = int(tile_size), int(overlap)
    if tile_size < 16:
        raise RiverFlowError(f"TILE_SIZE is {tile_size} px; use at least 16 px (the network works on 512).")
    if not 0 <= overlap < tile_size // 2:
        raise RiverFlowError(f"TILE_OVERLAP is {overlap} px; it must be 0 or more and less than half of "
                             f"TILE_SIZE ({tile_size} px).")
    rows, cols = shape
    row_starts, th = _starts(rows, tile_size, overlap, offset)
    col_starts, tw = _starts(cols, tile_size, overlap, offset)
    tiles = []
    for r0 in row_starts:
        for c0 in col_starts:
            tile = Tile(r0, c0, th, tw, (r0 == 0, r0 + th == rows, c0 == 0, c0 + tw == cols))
            if mask is not None and not mask[tile.slices].any():
                continue
            tiles.append(tile)
    return tiles


def tile_plans(shape, tile_size, overlap, mask, windows, grids=1, cycle=1):
    """``[(tiles, window numbers)]``: which windows of a run of ``windows`` go through which tile grid.

    ``grids`` > 1: the run's whole ``cycle``-window cycles are split into ``grids`` consecutive runs
    as equal as can be, the last grid also taking the windows of an unfinished cycle (a network's
    orientation cycle stays whole, so every grid averages every orientation); grid ``g`` is moved by
    ``g / grids`` of the tile step. Consecutive windows, not cycles dealt in turn: windows that share
    frames then go through the same tiles, where a network reuses those frames' encodings (dealt in
    turn, the windows one cycle apart, the nearest in the same orientation, always fell in the other
    grid; on a crop of the Navizence stack at every window: 79.6 / 69.5 s against 92.9 / 75.6 s, two
    runs each, benchmarks/results/mfraft_speed.md). One grid (all
    windows) where there are fewer than ``grids`` whole cycles, or where the raster fits in one tile
    (nothing to move).
    """
    windows, grids, cycle = int(windows), max(1, int(grids)), max(1, int(cycle))
    step = int(tile_size) - int(overlap)
    fits = all(int(length) <= int(tile_size) for length in shape)
    cycles = windows // cycle
    if grids == 1 or cycles < grids or fits:
        return [(plan_tiles(shape, tile_size, overlap, mask), list(range(windows)))]
    bounds = [cycle * (g * cycles // grids) for g in range(grids)] + [windows]
    return [(plan_tiles(shape, tile_size, overlap, mask, offset=g * step // grids),
             list(range(bounds[g], bounds[g + 1]))) for g in range(grids)]


def _ramp(n, overlap, start_on_border, end_on_border):
    w = np.ones(n, dtype=np.float64)
    if overlap <= 0:
        return w
    i = np.arange(overlap, dtype=np.float64)
    # sin^2 ramp from ~0 to 1; never exactly 0 so that a pixel seen by one tile only keeps it
    ramp = np.sin(0.5 * np.pi * (i + 0.5) / overlap) ** 2
    m = min(overlap, n)
    if not start_on_border:
        w[:m] = np.minimum(w[:m], ramp[:m])
    if not end_on_border:
        w[n - m:] = np.minimum(w[n - m:], ramp[:m][::-1])
    return w


def blend_weights(tile, overlap):
    """Weight (rows, cols) of ``tile``'s pixels in the blend."""
    top, bottom, left, right = tile.border
    return np.outer(_ramp(tile.rows, overlap, top, bottom), _ramp(tile.cols, overlap, left, right))


class TileBlender:
    """Weighted accumulation of per-tile bands into full-raster bands (NaN-aware).

    Float32 sums: 32 bytes per raster pixel for the four bands, whatever the tile count.
    """

    def __init__(self, shape, names, overlap):
        self.shape = tuple(shape)
        self.overlap = int(overlap)
        self._sum = {n: np.zeros(self.shape, dtype=np.float32) for n in names}
        self._weight = {n: np.zeros(self.shape, dtype=np.float32) for n in names}

    def add(self, tile, bands):
        w = blend_weights(tile, self.overlap)
        for name, arr in bands.items():
            ok = np.isfinite(arr)
            self._sum[name][tile.slices] += np.where(ok, arr * w, 0.0)
            self._weight[name][tile.slices] += np.where(ok, w, 0.0)

    def result(self, name):
        weight = self._weight[name]
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(weight > 0, self._sum[name] / np.where(weight > 0, weight, 1.0), np.nan)
