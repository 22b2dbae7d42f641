"""Bilinear sampling of raster bands at map points: one rule for the whole engine.

Field validation (``validation/sampling.py``) and the discharge sections
(``discharge/sections.py``, ``discharge/profile.py``) read velocity rasters at
points the same way:

* the value between the four cell centres around the point, weighted
  bilinearly (exact for a field linear in x and y);
* between the outermost cell centres and the raster's edge the edge cells'
  values hold (a cell's value stands for the whole cell); beyond the edge
  there is no value;
* cells without data (NaN, or False in ``ok``) drop out of the weights, and
  the remaining weights are renormalised when they carry at least half of
  the total: the point is nearer to data than to missing data. Otherwise
  the point has no value (NaN), never a zero.
"""

import numpy as np

#: least share of the bilinear weight that must fall on cells with data
MIN_VALID_WEIGHT = 0.5


def cell_coordinates(grid, x, y):
    """Fractional cell-centre indices (column, row) of map points: the centre of cell 0 is at 0."""
    col, row = grid.map_to_pixel(np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64))
    return col - 0.5, row - 0.5


def bilinear(fields, fc, fr, ok=None):
    """Bilinear values of ``fields`` (a list of 2-D arrays of one shape) at fractional indices ``fc, fr``.

    ``ok``: cells with data (default: every field finite there). Points off the raster get NaN.
    Returns ``(values, corners)``: one array per field, and the number of corners with data and a
    positive weight that made each value (0 where there is none).
    """
    shape = fields[0].shape
    h, w = shape
    fc = np.atleast_1d(np.asarray(fc, dtype=np.float64))
    fr = np.atleast_1d(np.asarray(fr, dtype=np.float64))
    on = (fc >= -0.5) & (fc <= w - 0.5) & (fr >= -0.5) & (fr <= h - 0.5) & np.isfinite(fc + fr)
    if ok is None:
        ok = np.ones(shape, dtype=bool)
        for field in fields:
            ok &= np.isfinite(field)
    # hold the edge cells' values out to the raster's edge
    c = np.clip(np.where(on, fc, 0.0), 0.0, w - 1.0)
    r = np.clip(np.where(on, fr, 0.0), 0.0, h - 1.0)
    c0 = np.clip(np.floor(c).astype(np.int64), 0, max(w - 2, 0))
    r0 = np.clip(np.floor(r).astype(np.int64), 0, max(h - 2, 0))
    c1, r1 = np.minimum(c0 + 1, w - 1), np.minimum(r0 + 1, h - 1)
    tx, ty = c - c0, r - r0
    sums = [np.zeros(fc.shape) for _ in fields]
    weight = np.zeros(fc.shape)
    corners = np.zeros(fc.shape, dtype=np.int64)
    for rr, cc, wt in ((r0, c0, (1 - tx) * (1 - ty)), (r0, c1, tx * (1 - ty)),
                       (r1, c0, (1 - tx) * ty), (r1, c1, tx * ty)):
        good = ok[rr, cc] & on
        wt = np.where(good, wt, 0.0)
        weight += wt
        corners += good & (wt > 0)
        for total, field in zip(sums, fields):
            total += wt * np.where(good, field[rr, cc], 0.0)
    usable = weight >= MIN_VALID_WEIGHT - 1e-12
    values = [np.where(usable, total / np.where(usable, weight, 1.0), np.nan) for total in sums]
    return values, np.where(usable, corners, 0)
