"""The water MASK polygons burnt onto the frame-stack grid (GDAL/OGR, no QGIS)."""

import numpy as np

from ..errors import RiverFlowError
from ..polygon_mask import rasterize_polygons as _rasterize


def rasterize_polygons(grid, wkt_polygons):
    """Boolean (h, w): True for cells whose centre lies inside any MASK polygon (grid CRS)."""
    return _rasterize(grid, wkt_polygons, what="MASK")


def check_overlap(mask, grid):
    """Refuse a mask that covers no cell of the stack."""
    if mask is None:
        return
    if mask.shape != grid.shape:
        raise ValueError(f"mask {mask.shape} does not match the grid {grid.shape}")
    if not np.asarray(mask).any():
        xmin, ymin, xmax, ymax = grid.extent
        raise RiverFlowError(
            "The MASK polygons do not overlap the frame stack (stack extent "
            f"{xmin:.2f}, {ymin:.2f} - {xmax:.2f}, {ymax:.2f}). Check that the mask is drawn over this "
            "survey's water and in a CRS QGIS can transform, or leave MASK empty.")
