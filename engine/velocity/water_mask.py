"""The water MASK polygons burnt onto the frame-stack grid (GDAL/OGR, no QGIS)."""

import numpy as np

from ..errors import RiverFlowError


def rasterize_polygons(grid, wkt_polygons):
    """Boolean (h, w): True for cells whose centre lies inside any polygon.

    ``wkt_polygons`` are in the grid's CRS (the caller reprojects).
    """
    from osgeo import gdal, ogr, osr

    gdal.UseExceptions()
    ds = gdal.GetDriverByName("MEM").Create("", grid.width, grid.height, 1, gdal.GDT_Byte)
    ds.SetGeoTransform(grid.geotransform)
    srs = None
    if grid.crs_wkt:
        srs = osr.SpatialReference()
        srs.ImportFromWkt(grid.crs_wkt)
        ds.SetProjection(grid.crs_wkt)
    vds = ogr.GetDriverByName("Memory").CreateDataSource("mask")
    layer = vds.CreateLayer("mask", srs, ogr.wkbMultiPolygon)
    count = 0
    for wkt in wkt_polygons:
        geom = ogr.CreateGeometryFromWkt(wkt)
        if geom is None or geom.IsEmpty():
            continue
        feat = ogr.Feature(layer.GetLayerDefn())
        feat.SetGeometry(geom)
        layer.CreateFeature(feat)
        count += 1
    if count == 0:
        raise RiverFlowError("The MASK layer has no polygon. Draw the water area as polygons, or leave MASK empty.")
    gdal.RasterizeLayer(ds, [1], layer, burn_values=[1])
    return ds.GetRasterBand(1).ReadAsArray().astype(bool)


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
