"""A velocity raster sampled at field points.

Two ways, as a hydrologist compares a current-meter reading with a map:

* ``bilinear``: interpolation between the four cell centres around the point
  (exact for a field linear in x and y). Next to nodata (a bank, a masked
  boulder) the weights of the valid neighbours are renormalised if they
  carry at least half of the weight, i.e. the point is nearer valid cells
  than missing ones; otherwise the point has no data (the engine's one
  bilinear rule, ``engine/raster_sampling.py``, which the discharge sections
  use too).
* ``radius``: the mean of u and v over the valid cells whose centres lie
  within ``radius`` metres (plus the cell holding the point), which matches
  a meter that integrates over a small area and damps pixel noise.

A point without data is reported with its reason and NaN values; it is
never given a zero velocity.
"""

import dataclasses

import numpy as np

from .. import raster_sampling
from ..errors import RiverFlowError

BILINEAR = "bilinear"
RADIUS = "radius"
METHODS = (BILINEAR, RADIUS)

OK = "ok"
OUTSIDE = "outside raster"
NO_DATA = "no data at point"


@dataclasses.dataclass
class SampledVelocity:
    """Velocity (m/s) at each point; NaN and a ``status`` other than ``ok`` where there is none."""

    u: np.ndarray
    v: np.ndarray
    status: np.ndarray
    cells: np.ndarray

    @property
    def ok(self):
        return self.status == OK

    @property
    def speed(self):
        return np.hypot(self.u, self.v)


def sample_velocity(raster, x, y, method=BILINEAR, radius=0.0, progress=None):
    """Sample ``raster`` (:class:`~..geotiff.VelocityRaster`) at map points ``x, y`` (its CRS)."""
    if method not in METHODS:
        raise ValueError(f"unknown sampling method {method!r}")
    x = np.atleast_1d(np.asarray(x, dtype=np.float64))
    y = np.atleast_1d(np.asarray(y, dtype=np.float64))
    if method == RADIUS and not radius > 0:
        raise RiverFlowError(f"SAMPLING_RADIUS must be a positive number of metres for 'mean in radius' "
                             f"sampling, got {radius}.")
    grid = raster.grid
    col, row = grid.map_to_pixel(x, y)
    inside = (col >= 0) & (col <= grid.width) & (row >= 0) & (row <= grid.height) & np.isfinite(col + row)
    u = np.full(x.shape, np.nan)
    v = np.full(x.shape, np.nan)
    cells = np.zeros(x.shape, dtype=np.int64)
    status = np.where(inside, NO_DATA, OUTSIDE).astype(object)
    idx = np.flatnonzero(inside)
    if method == BILINEAR:
        _bilinear(raster, col[idx] - 0.5, row[idx] - 0.5, idx, u, v, cells)
    else:
        _mean_in_radius(raster, x, y, radius, idx, u, v, cells, progress)
    status[np.isfinite(u) & np.isfinite(v)] = OK
    return SampledVelocity(u, v, status, cells)


def _bilinear(raster, fc, fr, idx, u_out, v_out, cells_out):
    """Bilinear values on cell centres (fractional index fc, fr: centre of cell 0 at 0), the engine's
    one rule (``engine/raster_sampling.py``)."""
    (u, v), corners = raster_sampling.bilinear([raster.u, raster.v], fc, fr)
    u_out[idx], v_out[idx], cells_out[idx] = u, v, corners


def _mean_in_radius(raster, x, y, radius, idx, u_out, v_out, cells_out, progress):
    grid = raster.grid
    h, w = grid.shape
    reach = int(np.ceil(radius / grid.res)) + 1
    for k, i in enumerate(idx):
        if progress is not None and k % 200 == 0:
            progress.update(k / max(idx.size, 1))
        col, row = grid.map_to_pixel(x[i], y[i])
        c_here = min(int(np.floor(col)), w - 1)
        r_here = min(int(np.floor(row)), h - 1)
        c_lo, c_hi = max(c_here - reach, 0), min(c_here + reach + 1, w)
        r_lo, r_hi = max(r_here - reach, 0), min(r_here + reach + 1, h)
        cx = grid.x0 + (np.arange(c_lo, c_hi) + 0.5) * grid.res
        cy = grid.y0 - (np.arange(r_lo, r_hi) + 0.5) * grid.res
        near = (cx[None, :] - x[i]) ** 2 + (cy[:, None] - y[i]) ** 2 <= radius * radius
        near[r_here - r_lo, c_here - c_lo] = True
        cu = raster.u[r_lo:r_hi, c_lo:c_hi][near]
        cv = raster.v[r_lo:r_hi, c_lo:c_hi][near]
        good = np.isfinite(cu) & np.isfinite(cv)
        if good.any():
            u_out[i] = cu[good].mean()
            v_out[i] = cv[good].mean()
            cells_out[i] = int(good.sum())


def sample_band(raster, name, x, y):
    """Bilinear sample of the extra band ``name`` (e.g. ``valid_fraction``) at map points; NaN without data."""
    from ..geotiff import VelocityRaster

    band = raster.bands[name]
    scalar = VelocityRaster(raster.grid, band, np.where(np.isfinite(band), 0.0, np.nan))
    return sample_velocity(scalar, x, y).u
