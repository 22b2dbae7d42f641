"""Mesh or point velocities -> velocity raster file (INTERFACE conventions).

Grids up to ``IN_MEMORY_CELLS`` go through :func:`..geotiff.write_velocity_raster`;
larger ones (a 10k x 10k frame-stack grid) are streamed block by block into
the same GeoTIFF layout (bands ``u``, ``v``, ``speed``, nodata -9999, the
same metadata and creation options), so memory stays bounded by the block.
"""

import numpy as np

from ..errors import RiverFlowError
from ..geotiff import VelocityRasterWriter, check_output_size, write_velocity_raster
from ..polygon_mask import PolygonMask
from ..progress import NO_PROGRESS
from .rasterize import DEFAULT_BLOCK_CELLS, interpolate_on_grid

IN_MEMORY_CELLS = 16_000_000


def check_projected(crs_wkt, what="The output grid"):
    """Refuse a geographic CRS: cells and velocities are in metres."""
    if not crs_wkt:
        return
    from osgeo import osr

    srs = osr.SpatialReference()
    try:
        srs.ImportFromWkt(crs_wkt)
    except RuntimeError:
        return
    if srs.IsGeographic():
        raise RiverFlowError(
            f"{what} uses the geographic CRS '{srs.GetName()}' (degrees). Velocity rasters need a projected "
            "CRS in metres: choose CRS (or a REFERENCE raster) in the local UTM zone or national grid; the "
            "mesh is transformed to it.")
    if srs.IsProjected() and abs(srs.GetLinearUnits() - 1.0) > 1e-9:
        raise RiverFlowError(
            f"{what} uses the CRS '{srs.GetName()}' whose unit is {srs.GetLinearUnitsName()}, not metres. "
            "Choose a CRS in metres so that RESOLUTION is m/px and velocities m/s.")


def write_mesh_velocity_raster(path, grid, nodes_xy, faces, u, v, location="vertices", mask_polygons=None,
                               metadata=None, progress=NO_PROGRESS, block_cells=DEFAULT_BLOCK_CELLS,
                               in_memory_cells=IN_MEMORY_CELLS):
    """Interpolate (u, v) of a mesh onto ``grid`` and write the velocity raster at ``path``.

    ``u``, ``v``: node values (``location="vertices"``) or face values
    (``"faces"``), m/s east / north in the grid CRS. ``mask_polygons``: WKT
    polygons in the grid CRS; cells outside become nodata. Returns a dict
    with ``valid_cells`` and ``cells``.
    """
    check_projected(grid.crs_wkt)
    if grid.width < 1 or grid.height < 1:
        raise RiverFlowError("The output grid is empty; check RESOLUTION and EXTENT.")
    values = np.column_stack([np.asarray(u, dtype=np.float64).ravel(), np.asarray(v, dtype=np.float64).ravel()])
    mask = PolygonMask(grid, mask_polygons) if mask_polygons else None
    md = {"RIVERFLOW_SOURCE_KIND": "fem_mesh"}
    md.update(metadata or {})
    check_output_size(grid.width * grid.height * 12, path, what="velocity raster")
    valid = [0]

    def masked(row0, block):
        if mask is not None:
            block[:, ~mask.block(row0, block.shape[1])] = np.nan
        valid[0] += int(np.count_nonzero(np.isfinite(block[0]) & np.isfinite(block[1])))
        return block

    cells = grid.width * grid.height
    if cells <= in_memory_cells:
        full = interpolate_on_grid(grid, nodes_xy, faces, values, location, progress=progress.sub(0, 0.9),
                                   block_cells=block_cells)
        full = masked(0, full)
        if valid[0] == 0:
            raise _no_valid_cells()
        progress.update(0.9, "writing")
        write_velocity_raster(path, grid, full[0], full[1], metadata=md)
    else:
        with VelocityRasterWriter(path, grid, metadata=md) as out:
            interpolate_on_grid(grid, nodes_xy, faces, values, location,
                                block_sink=lambda r0, b: out.write(r0, *masked(r0, b)),
                                progress=progress.sub(0, 0.98), block_cells=block_cells)
            if valid[0] == 0:
                raise _no_valid_cells()
    progress.update(1.0)
    return {"valid_cells": valid[0], "cells": cells}


def _no_valid_cells():
    return RiverFlowError(
        "No cell centre of the output grid falls inside the mesh (and the MASK): the raster would be all "
        "nodata. Use a finer RESOLUTION, an EXTENT / REFERENCE over the meshed reach, or check MASK.")


def write_points_velocity_raster(path, grid, xy, u, v, triangles=None, max_edge=None, mask_polygons=None,
                                 metadata=None, progress=NO_PROGRESS):
    """Scattered (u, v) samples -> velocity raster by Delaunay triangulation + linear interpolation.

    ``triangles`` (M, 3), when the export carries its own mesh (COMSOL
    sectionwise ``%Elements``), are used as given; else the points are
    triangulated (Delaunay), dropping triangles with an edge over
    ``max_edge`` metres. Samples with NaN u or v are left out first.
    """
    from .points import delaunay_triangles

    xy = np.asarray(xy, dtype=np.float64)[:, :2]
    u = np.asarray(u, dtype=np.float64).ravel()
    v = np.asarray(v, dtype=np.float64).ravel()
    check_projected(grid.crs_wkt)
    if triangles is None:
        ok = np.isfinite(u) & np.isfinite(v) & np.all(np.isfinite(xy), axis=1)
        if ok.sum() < len(u):
            progress.info(f"{int(len(u) - ok.sum())} point(s) without a velocity or coordinates left out.")
        xy, u, v = xy[ok], u[ok], v[ok]
        triangles, kept = delaunay_triangles(xy, max_edge)
        xy, u, v = xy[kept], u[kept], v[kept]
    else:
        triangles = np.asarray(triangles, dtype=np.int64)
        if max_edge:
            p = xy[triangles]
            longest = np.max(np.hypot(*(p - np.roll(p, 1, axis=1)).transpose(2, 0, 1)), axis=1)
            triangles = triangles[longest <= max_edge]
            if not len(triangles):
                raise RiverFlowError(f"MAX_EDGE = {max_edge} m removes every triangle of the export's mesh.")
    md = {"RIVERFLOW_SOURCE_KIND": "velocity_points"}
    md.update(metadata or {})
    stats = write_mesh_velocity_raster(path, grid, xy, triangles, u, v, mask_polygons=mask_polygons,
                                       metadata=md, progress=progress)
    stats["triangles"] = int(len(triangles))
    return stats
