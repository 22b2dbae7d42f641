"""Arrow points on a regular grid of VECTOR_SPACING metres inside the water.

Each point is the centre of a spacing x spacing block of raster cells and
carries the mean of the valid cells in the block; a point is kept only when
its centre cell is water with a velocity and at least half of the block's
cells are valid, so arrows never stand on the bank.
"""

import numpy as np

from ..errors import RiverFlowError

FIELDS = ("u", "v", "speed", "direction", "speed_std", "valid_fraction")


def azimuth(u, v):
    """Degrees clockwise from north of the heading (u east, v north) the water flows towards."""
    return np.mod(np.degrees(np.arctan2(u, v)), 360.0)


def vector_points(grid, u, v, speed_std=None, valid_fraction=None, spacing=0.5, min_cover=0.5):
    """Dict of 1-D arrays ``x, y`` plus :data:`FIELDS` for every arrow point."""
    if not spacing > 0:
        raise RiverFlowError(f"VECTOR_SPACING is {spacing} m; give a positive spacing in metres.")
    cells = max(1, int(round(spacing / grid.res)))
    h, w = grid.shape
    nbr, nbc = -(-h // cells), -(-w // cells)
    valid = np.isfinite(u) & np.isfinite(v)
    br = np.repeat(np.arange(nbr), cells)[:h]
    bc = np.repeat(np.arange(nbc), cells)[:w]
    block = (br[:, None] * nbc + bc[None, :]).ravel()
    nblocks = nbr * nbc
    size = np.bincount(block, minlength=nblocks).astype(np.float64)
    cnt = np.bincount(block, weights=valid.ravel().astype(np.float64), minlength=nblocks)

    def block_mean(arr):
        ok = np.isfinite(arr) & valid
        s = np.bincount(block, weights=np.where(ok, arr, 0.0).ravel(), minlength=nblocks)
        n = np.bincount(block, weights=ok.ravel().astype(np.float64), minlength=nblocks)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(n > 0, s / np.maximum(n, 1), np.nan)

    mu, mv = block_mean(u), block_mean(v)
    # block centres in cell units; the centre cell must be water
    cr = (np.arange(nbr) * cells + (cells - 1) / 2.0)
    cc = (np.arange(nbc) * cells + (cells - 1) / 2.0)
    CR, CC = np.meshgrid(cr, cc, indexing="ij")
    CR, CC = CR.ravel(), CC.ravel()
    ir = np.clip(np.round(CR).astype(int), 0, h - 1)
    ic = np.clip(np.round(CC).astype(int), 0, w - 1)
    keep = (CR <= h - 1) & (CC <= w - 1) & valid[ir, ic] & (cnt >= min_cover * size) & np.isfinite(mu)
    x, y = grid.pixel_to_map(CC + 0.5, CR + 0.5)
    out = {"x": x[keep], "y": y[keep], "u": mu[keep], "v": mv[keep]}
    out["speed"] = np.hypot(out["u"], out["v"])
    out["direction"] = azimuth(out["u"], out["v"])
    out["speed_std"] = block_mean(speed_std)[keep] if speed_std is not None else np.full(keep.sum(), np.nan)
    out["valid_fraction"] = (block_mean(valid_fraction)[keep] if valid_fraction is not None
                             else np.full(keep.sum(), np.nan))
    return out
