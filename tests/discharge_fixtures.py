"""Known-truth channels for the discharge tests: velocity rasters, sections, bed data.

Coordinates are in metres of EPSG:32634 (UTM 34N, Lithuania) around
(500000, 6100000); the river flows north unless a test turns it.
"""

import math

import numpy as np

from riverflow.engine.geotiff import Grid, write_velocity_raster

E0, N0 = 500000.0, 6100000.0
WATER_LEVEL = 100.0
ALPHA = 0.85


def utm34_wkt():
    from osgeo import osr

    ref = osr.SpatialReference()
    ref.ImportFromEPSG(32634)
    return ref.ExportToWkt()


def rectangular_channel(path, speed=1.2, azimuth=0.0, x_cover=(-2.0, 16.0), speed_std=None, hole=None):
    """Uniform flow of ``speed`` towards ``azimuth`` over x in ``x_cover`` (metres east of E0).

    The channel (see :func:`rectangular_bed_table`) has vertical walls at x = 2 and x = 12
    and a flat bed 1 m under the water. ``hole`` = (x_from, x_to) blanks a strip.
    """
    res = 0.05
    grid = Grid(E0 + x_cover[0], N0 + 10.0, res, int(round((x_cover[1] - x_cover[0]) / res)), 400, utm34_wkt())
    X, _ = grid.cell_centres()
    a = math.radians(azimuth)
    u = np.full(grid.shape, speed * math.sin(a))
    v = np.full(grid.shape, speed * math.cos(a))
    if hole is not None:
        blank = (X >= E0 + hole[0]) & (X <= E0 + hole[1])
        u[blank] = np.nan
        v[blank] = np.nan
    extra = {"speed_std": np.full(grid.shape, speed_std)} if speed_std is not None else None
    write_velocity_raster(str(path), grid, u, v, extra_bands=extra)
    return str(path)


def rectangular_bed_table(path, section_id=None):
    """Walls at stations 2 and 12 of a line starting at x = 0: bed 1 m under WATER_LEVEL between them."""
    rows = [(0, 101), (2, 101), (2, 99), (12, 99), (12, 101), (14, 101)]
    with open(path, "w") as f:
        f.write("section_id,station,elevation\n" if section_id is not None else "station,elevation\n")
        for s, z in rows:
            f.write((f"{section_id}," if section_id is not None else "") + f"{s},{z}\n")
    return str(path)


PARABOLA_B, PARABOLA_D, PARABOLA_V = 10.0, 1.2, 1.5


def parabolic_depth(x):
    """Depth of the parabolic section: D (1 - (2 (x - 5) / B)^2), wet for x in 0..10."""
    return PARABOLA_D * np.clip(1.0 - (2.0 * (np.asarray(x) - 5.0) / PARABOLA_B) ** 2, 0.0, None)


def parabolic_channel(path, exponent, x_measured=None):
    """Surface speed V (d / D)^exponent northwards; ``x_measured`` = (from, to) keeps only that strip."""
    res = 0.05
    grid = Grid(E0 - 2.0, N0 + 10.0, res, 280, 400, utm34_wkt())
    X, _ = grid.cell_centres()
    v = PARABOLA_V * (parabolic_depth(X - E0) / PARABOLA_D) ** exponent
    if x_measured is not None:
        v = np.where((X - E0 >= x_measured[0]) & (X - E0 <= x_measured[1]), v, np.nan)
    write_velocity_raster(str(path), grid, np.zeros(grid.shape), v)
    return str(path)


def parabolic_exact_q(exponent, alpha=ALPHA):
    """alpha * integral of V (d/D)^p d over the width: alpha V D B/2 * sqrt(pi) Gamma(p+2) / Gamma(p+2.5)."""
    p = exponent
    return (alpha * PARABOLA_V * PARABOLA_D * PARABOLA_B / 2.0
            * math.sqrt(math.pi) * math.gamma(p + 2.0) / math.gamma(p + 2.5))


def parabolic_bed_points(spacing=0.25):
    """Survey points (x, y, z) along the section line y = N0 + 5, x from -2 to 12."""
    x = np.arange(-2.0, 12.0 + 1e-9, spacing)
    # the same parabola continues up the banks, above the water level
    z = WATER_LEVEL - PARABOLA_D * (1.0 - (2.0 * (x - 5.0) / PARABOLA_B) ** 2)
    return np.stack([E0 + x, np.full_like(x, N0 + 5.0), z], axis=1)


def line_layer(lines, crs="EPSG:32634", fields=None, gpkg=None):
    """Memory (or GeoPackage when ``gpkg`` is a path) line layer; ``lines`` = [(xy list, {field: value})]."""
    from qgis.core import QgsFeature, QgsField, QgsGeometry, QgsPointXY, QgsVectorFileWriter, QgsVectorLayer

    from riverflow.processing_provider.field_types import DOUBLE, STRING

    layer = QgsVectorLayer(f"LineString?crs={crs}", "sections", "memory")
    pr = layer.dataProvider()
    pr.addAttributes([QgsField(n, DOUBLE if t == float else STRING)
                      for n, t in (fields or {}).items()])
    layer.updateFields()
    for xy, attrs in lines:
        f = QgsFeature(layer.fields())
        f.setGeometry(QgsGeometry.fromPolylineXY([QgsPointXY(x, y) for x, y in xy]))
        for k, v in (attrs or {}).items():
            f[k] = v
        pr.addFeature(f)
    if gpkg is None:
        return layer
    opts = QgsVectorFileWriter.SaveVectorOptions()
    opts.driverName = "GPKG"
    err = QgsVectorFileWriter.writeAsVectorFormatV2(layer, str(gpkg), layer.transformContext(), opts)
    assert err[0] == QgsVectorFileWriter.NoError, err
    return str(gpkg)


def point_layer(xyz, crs="EPSG:32634", with_z=False):
    """Memory point layer of bed points: elevation in field ``bed_z`` (or as Z)."""
    from qgis.core import QgsFeature, QgsField, QgsGeometry, QgsPoint, QgsPointXY, QgsVectorLayer

    from riverflow.processing_provider.field_types import DOUBLE

    layer = QgsVectorLayer(f"{'PointZ' if with_z else 'Point'}?crs={crs}", "bed", "memory")
    pr = layer.dataProvider()
    pr.addAttributes([QgsField("bed_z", DOUBLE)])
    layer.updateFields()
    for x, y, z in xyz:
        f = QgsFeature(layer.fields())
        f.setGeometry(QgsGeometry(QgsPoint(x, y, z)) if with_z else QgsGeometry.fromPointXY(QgsPointXY(x, y)))
        f["bed_z"] = float(z)
        pr.addFeature(f)
    return layer
