"""Random target points inside the water zone (paper sec. 2.5).

The zone (where targets may fall) minus the excluded polygons (banks, piers,
shore: "excluding non-flow regions") is rasterised on the frame-stack grid;
points are drawn uniformly in that area: a cell chosen with equal probability
among the zone cells, then a uniform position inside the cell. That is exactly
uniform over the rasterised zone (cells are equal squares), i.e. uniform in
area up to the stack's cell size along the zone boundary.
"""

import numpy as np

from ..errors import RiverFlowError
from ..polygon_mask import rasterize_polygons as _rasterize


def _as_wkt_list(polygons):
    if polygons is None:
        return []
    if isinstance(polygons, str):
        return [polygons] if polygons.strip() else []
    return [p for p in polygons if p and str(p).strip()]


def rasterize_polygons(polygons, grid, what="ZONE"):
    """Boolean (height, width) mask of cells whose centre lies in any polygon (WKT, grid CRS)."""
    return _rasterize(grid, _as_wkt_list(polygons), what=what, allow_empty=True)


def target_mask(zone, exclude, grid):
    """Cells where targets may fall: ZONE minus EXCLUDE on ``grid``.

    ``zone`` / ``exclude``: WKT string(s) in the grid's CRS, or boolean arrays
    of the grid's shape (already rasterised).
    """
    zone_mask = _mask_of(zone, grid, "ZONE")
    if exclude is None:
        return zone_mask
    return zone_mask & ~_mask_of(exclude, grid, "EXCLUDE")


def _mask_of(polygons, grid, name):
    if isinstance(polygons, np.ndarray):
        if polygons.shape != grid.shape:
            raise RiverFlowError(f"The {name} mask has shape {polygons.shape} but the frame stack grid is "
                                 f"{grid.shape}; rasterise {name} on the frame-stack grid or give polygons.")
        return polygons.astype(bool)
    return rasterize_polygons(polygons, grid)


def sample_target_points(mask, grid, count, rng):
    """``count`` map points (x, y) uniform in the area of ``mask`` (seeded ``rng``)."""
    rows, cols = np.nonzero(mask)
    if rows.size == 0:
        xmin, ymin, xmax, ymax = grid.extent
        raise RiverFlowError(
            "The ZONE (minus EXCLUDE) does not overlap the frame stack, whose extent is "
            f"x {xmin:.2f}..{xmax:.2f}, y {ymin:.2f}..{ymax:.2f}. Draw the zone over the water inside the "
            "frame stack (and check that both use the same CRS).")
    if count < 1:
        raise RiverFlowError(f"POINTS must be at least 1, got {count}.")
    pick = rng.integers(0, rows.size, size=count)
    jitter = rng.random((count, 2))
    col = cols[pick] + jitter[:, 0]
    row = rows[pick] + jitter[:, 1]
    x, y = grid.pixel_to_map(col, row)
    return np.column_stack([x, y])
