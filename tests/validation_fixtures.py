"""Known-truth velocity rasters and field points for the validation tests.

The truth is a linear velocity field (bilinear sampling reproduces it
exactly), on a UTM 34N grid whose left edge is the zone's central meridian
(easting 500000), where grid north and true north agree to 1e-4 degrees, so
measurements in EPSG:4326 with true azimuths match the grid exactly.
"""

import numpy as np

from riverflow.engine.geotiff import Grid, write_velocity_raster

X0, Y0, RES, WIDTH, HEIGHT = 500000.0, 6000100.0, 0.1, 200, 150


def utm34_wkt():
    from osgeo import osr

    srs = osr.SpatialReference()
    srs.ImportFromEPSG(32634)
    return srs.ExportToWkt()


def truth_grid(res=RES, width=WIDTH, height=HEIGHT, x0=X0, y0=Y0):
    return Grid(x0, y0, res, width, height, utm34_wkt())


def linear_u(x, y):
    return 0.4 + 0.01 * (x - X0) + 0.004 * (Y0 - y)


def linear_v(x, y):
    return -0.2 + 0.006 * (x - X0) - 0.003 * (Y0 - y)


def write_truth(path, grid=None, du=0.0, dv=0.0, metadata=None, mask=None):
    """The linear field (+ a constant offset du, dv in m/s) as a velocity raster."""
    grid = grid or truth_grid()
    X, Y = grid.cell_centres()
    return write_velocity_raster(str(path), grid, linear_u(X, Y) + du, linear_v(X, Y) + dv, metadata=metadata,
                                 mask=mask)


def write_raw_raster(path, arrays, names=(), metadata=None, grid=None):
    """A GeoTIFF written without RiverFlow's conventions (foreign or pixel-unit rasters)."""
    from osgeo import gdal

    grid = grid or truth_grid()
    ds = gdal.GetDriverByName("GTiff").Create(str(path), grid.width, grid.height, len(arrays), gdal.GDT_Float32)
    ds.SetGeoTransform(grid.geotransform)
    ds.SetProjection(grid.crs_wkt)
    if metadata:
        ds.SetMetadata(metadata)
    for i, arr in enumerate(arrays, start=1):
        band = ds.GetRasterBand(i)
        band.WriteArray(np.asarray(arr, dtype=np.float32))
        if i <= len(names):
            band.SetDescription(names[i - 1])
    ds = None
    return str(path)


def field_points(n=30, seed=3, margin=0.5):
    """``n`` points well inside the truth grid: (x, y) in UTM 34N and the true (u, v)."""
    rng = np.random.default_rng(seed)
    x = X0 + rng.uniform(margin, WIDTH * RES - margin, n)
    y = Y0 - rng.uniform(margin, HEIGHT * RES - margin, n)
    return x, y, linear_u(x, y), linear_v(x, y)


def write_points_gpkg(path, x, y, fields, epsg=4326, layer="measurements"):
    """Points (given in UTM 34N) written to a GeoPackage in ``epsg``; ``fields``: name -> values."""
    from osgeo import ogr, osr

    src = osr.SpatialReference()
    src.ImportFromEPSG(32634)
    dst = osr.SpatialReference()
    dst.ImportFromEPSG(epsg)
    for s in (src, dst):
        s.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
    ct = osr.CoordinateTransformation(src, dst)
    ds = ogr.GetDriverByName("GPKG").CreateDataSource(str(path))
    lyr = ds.CreateLayer(layer, dst, ogr.wkbPoint)
    for name, values in fields.items():
        kind = ogr.OFTString if isinstance(values[0], str) else ogr.OFTReal
        lyr.CreateField(ogr.FieldDefn(name, kind))
    for i in range(len(x)):
        feat = ogr.Feature(lyr.GetLayerDefn())
        px, py, _ = ct.TransformPoint(float(x[i]), float(y[i]))
        feat.SetGeometry(ogr.CreateGeometryFromWkt(f"POINT ({float(px)!r} {float(py)!r})"))
        for name, values in fields.items():
            val = values[i]
            if val is None or (isinstance(val, float) and not np.isfinite(val)):
                feat.SetFieldNull(name)
            else:
                feat.SetField(name, val if isinstance(val, str) else float(val))
        lyr.CreateFeature(feat)
    ds = None
    return str(path)


def speed_azimuth(u, v):
    speed = np.hypot(u, v)
    azimuth = np.degrees(np.arctan2(u, v)) % 360.0
    return speed, azimuth
