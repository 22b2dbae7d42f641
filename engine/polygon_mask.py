"""Polygons burnt onto a raster grid (GDAL/OGR, no QGIS): water masks, zones, exclusions.

One implementation for every stage: the water MASK of the velocity and mesh
steps, the ZONE / EXCLUDE of patch extraction. A cell is inside when its
centre is (GDAL's default rasterisation rule). Large grids are rasterised one
block of rows at a time (:meth:`PolygonMask.block`), so memory is bounded by
the block, not the grid.
"""

import numpy as np

from .errors import RiverFlowError


class PolygonMask:
    """Polygons (WKT, in the grid's CRS; the caller reprojects) on ``grid``.

    ``what`` names the parameter in error messages. With ``allow_empty`` an
    empty polygon list gives an all-False mask instead of an error.
    """

    def __init__(self, grid, polygons_wkt, what="MASK", allow_empty=False):
        from osgeo import gdal, ogr, osr

        gdal.UseExceptions()
        ogr.UseExceptions()
        self.grid = grid
        self._ds = ogr.GetDriverByName("Memory").CreateDataSource("mask")
        srs = None
        if grid.crs_wkt:
            srs = osr.SpatialReference()
            srs.ImportFromWkt(grid.crs_wkt)
        self._layer = self._ds.CreateLayer("mask", srs, ogr.wkbUnknown)
        self.count = 0
        for wkt in ([polygons_wkt] if isinstance(polygons_wkt, str) else polygons_wkt or []):
            if not wkt or not str(wkt).strip():
                continue
            try:
                geom = ogr.CreateGeometryFromWkt(str(wkt))
            except RuntimeError as err:
                raise RiverFlowError(f"A {what} polygon is not valid WKT ({err}): {str(wkt)[:80]}...") from err
            if geom is None or geom.IsEmpty():
                continue
            if ogr.GT_Flatten(geom.GetGeometryType()) not in (ogr.wkbPolygon, ogr.wkbMultiPolygon):
                raise RiverFlowError(f"{what} must hold polygons; got a {geom.GetGeometryName()}. "
                                     "Use the water-area polygons of the reach.")
            feat = ogr.Feature(self._layer.GetLayerDefn())
            feat.SetGeometry(geom)
            self._layer.CreateFeature(feat)
            self.count += 1
        if self.count == 0 and not allow_empty:
            raise RiverFlowError(f"{what} holds no polygon: give the water-area polygons or leave {what} empty.")

    def block(self, row0, rows):
        """Boolean (rows, width) for grid rows ``row0 .. row0 + rows - 1``."""
        from osgeo import gdal

        g = self.grid
        if self.count == 0:
            return np.zeros((rows, g.width), dtype=bool)
        mem = gdal.GetDriverByName("MEM").Create("", g.width, rows, 1, gdal.GDT_Byte)
        mem.SetGeoTransform((g.x0, g.res, 0.0, g.y0 - row0 * g.res, 0.0, -g.res))
        if g.crs_wkt:
            mem.SetProjection(g.crs_wkt)
        gdal.RasterizeLayer(mem, [1], self._layer, burn_values=[1])
        return mem.GetRasterBand(1).ReadAsArray().astype(bool)

    def full(self):
        """Boolean (height, width) over the whole grid."""
        return self.block(0, self.grid.height)


def rasterize_polygons(grid, polygons_wkt, what="MASK", allow_empty=False):
    """Boolean (height, width): True for cells whose centre lies inside any polygon."""
    return PolygonMask(grid, polygons_wkt, what, allow_empty).full()
