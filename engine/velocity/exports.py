"""Velocity results in the forms other tools read: CSV vectors and CF-1.8 NetCDF.

pyorc and xarray users work with NetCDF grids (``x``, ``y`` coordinates,
variables with units and a ``grid_mapping``); spreadsheets and RIVeR-style
workflows take a table of vectors. Both are written atomically.
"""

import csv
import math

import numpy as np

from ..atomic import atomic_path
from ..errors import RiverFlowError

#: CSV columns, in the order of the toolbox contract (INTERFACE.md)
CSV_COLUMNS = ("x", "y", "u", "v", "speed", "direction", "speed_std", "valid_fraction")


def write_vectors_csv(path, vectors, crs_wkt):
    """The arrow points as CSV: a ``# CRS:`` header line (WKT), then CSV_COLUMNS; empty cell = no value."""
    n = len(vectors["x"])
    with atomic_path(path) as tmp:
        with open(tmp, "w", newline="", encoding="utf-8") as f:
            f.write(f"# CRS: {' '.join(str(crs_wkt or '').split())}\n")
            writer = csv.writer(f)
            writer.writerow(CSV_COLUMNS)
            for i in range(n):
                row = []
                for name in CSV_COLUMNS:
                    value = float(vectors[name][i])
                    row.append("" if not math.isfinite(value) else f"{value:.6g}" if name not in ("x", "y")
                               else f"{value:.3f}")
                writer.writerow(row)


#: NetCDF variables: band name in the velocity raster -> (long_name, units)
NETCDF_VARIABLES = {
    "u": ("surface velocity towards east", "m s-1"),
    "v": ("surface velocity towards north", "m s-1"),
    "speed": ("surface speed", "m s-1"),
    "speed_std": ("standard deviation of the speed over time windows", "m s-1"),
    "valid_fraction": ("share of time windows with a value", "1"),
}


def write_velocity_netcdf(path, raster_path, metadata=None):
    """The velocity raster at ``raster_path`` as CF-1.8 NetCDF (GDAL's multidimensional API).

    Coordinates ``x`` and ``y`` are the cell centres (metres of the CRS, ``y`` north-down as
    the raster's rows); every band becomes a variable of that name with ``units``,
    ``long_name``, ``_FillValue`` -9999 and the CRS as ``grid_mapping``.
    """
    from osgeo import gdal, osr

    gdal.UseExceptions()
    driver = gdal.GetDriverByName("netCDF")
    if driver is None or driver.GetMetadataItem("DCAP_MULTIDIM_RASTER") != "YES":
        raise RiverFlowError("OUTPUT_NETCDF needs GDAL's netCDF driver (with multidimensional support), which this "
                             "GDAL lacks. Install GDAL 3.1 or newer with netCDF, or leave OUTPUT_NETCDF empty.")
    src = gdal.Open(raster_path)
    x0, dx, _, y0, _, dy = src.GetGeoTransform()
    w, h = src.RasterXSize, src.RasterYSize
    srs = osr.SpatialReference()
    if src.GetProjection():
        srs.ImportFromWkt(src.GetProjection())
    with atomic_path(path) as tmp:
        out = driver.CreateMultiDimensional(tmp)
        root = out.GetRootGroup()
        _string_attribute(root, "Conventions", "CF-1.8")
        _string_attribute(root, "title", "RiverFlow surface velocity")
        for key, value in sorted((metadata or {}).items()):
            _string_attribute(root, key.lower(), str(value))
        dim_y = root.CreateDimension("y", gdal.DIM_TYPE_HORIZONTAL_Y, None, h)
        dim_x = root.CreateDimension("x", gdal.DIM_TYPE_HORIZONTAL_X, None, w)
        for name, dim, values in (("x", dim_x, x0 + dx * (np.arange(w) + 0.5)),
                                  ("y", dim_y, y0 + dy * (np.arange(h) + 0.5))):
            coord = root.CreateMDArray(name, [dim], gdal.ExtendedDataType.Create(gdal.GDT_Float64))
            coord.Write(values.astype(np.float64))
            _string_attribute(coord, "standard_name", "projection_x_coordinate" if name == "x"
                              else "projection_y_coordinate")
            _string_attribute(coord, "units", "m" if not srs.IsGeographic() else
                              ("degrees_east" if name == "x" else "degrees_north"))
        for b in range(1, src.RasterCount + 1):
            band = src.GetRasterBand(b)
            name = band.GetDescription() or f"band{b}"
            long_name, units = NETCDF_VARIABLES.get(name, (name, ""))
            var = root.CreateMDArray(name, [dim_y, dim_x], gdal.ExtendedDataType.Create(gdal.GDT_Float32))
            var.SetNoDataValueDouble(-9999.0)
            var.Write(band.ReadAsArray().astype(np.float32))
            _string_attribute(var, "long_name", long_name)
            if units:
                _string_attribute(var, "units", units)
            if src.GetProjection():
                var.SetSpatialRef(srs)
        out = None  # close: the file is complete only now


def _string_attribute(obj, name, value):
    from osgeo import gdal

    attr = obj.CreateAttribute(name, [], gdal.ExtendedDataType.CreateString())
    attr.Write(value)
