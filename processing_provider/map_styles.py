"""Styles fitted to the data: the speed ramp from the raster's own percentiles, a mesh's CRS from its
``.prj``, and the map picture (legend and scale bar) the demo writes.

The QML styles in resources/styles fix the look (colours, arrows, labels); the numbers a ramp spans
belong to each river: a fixed 0-2 m/s ramp paints a 0.2 m/s brook in one pale colour.
"""

import os

#: the speed ramp spans these percentiles of the raster's speed band
RAMP_PERCENTILES = (2.0, 98.0)


def speed_range(path, band=3, percentiles=RAMP_PERCENTILES):
    """(low, high) percentiles of a velocity raster's speed band over its valid cells; None when empty."""
    import numpy as np
    from osgeo import gdal

    ds = gdal.Open(path)
    if ds is None or ds.RasterCount < band:
        return None
    b = ds.GetRasterBand(band)
    values = b.ReadAsArray().astype(np.float64)
    nodata = b.GetNoDataValue()
    ok = np.isfinite(values) if nodata is None else (np.isfinite(values) & (values != nodata))
    if not ok.any():
        return None
    low, high = (float(v) for v in np.percentile(values[ok], percentiles))
    if high <= low:
        high = low + max(1e-3, 0.1 * abs(low))
    return low, high


def fit_speed_ramp(layer, path=None):
    """Rescale the pseudocolour ramp of a styled velocity layer to the raster's own speed percentiles.

    The colours and their relative positions stay those of the style; returns (low, high) or None.
    """
    renderer = layer.renderer()
    if renderer is None or renderer.type() != "singlebandpseudocolor":
        return None
    found = speed_range(path or layer.source().split("|")[0], renderer.band())
    if found is None:
        return None
    import math

    # whole centimetres per second: the legend reads 0.15-0.31, not 0.151885-0.308039
    low, high = math.floor(found[0] * 100.0) / 100.0, math.ceil(found[1] * 100.0) / 100.0
    shader = renderer.shader()
    function = shader.rasterShaderFunction()
    items = function.colorRampItemList()
    if not items:
        return None
    old_low, old_high = items[0].value, items[-1].value
    span = (old_high - old_low) or 1.0
    for item in items:
        item.value = low + (item.value - old_low) / span * (high - low)
        item.label = f"{item.value:.2f}"
    function.setColorRampItemList(items)
    function.setMinimumValue(low)
    function.setMaximumValue(high)
    renderer.setClassificationMin(low)
    renderer.setClassificationMax(high)
    # fixed limits: the style's own "cumulative cut of the visible area" would redraw the ramp from whatever
    # part of the river is on screen (and a project saved before any canvas drew it keeps 0-2 m/s)
    from qgis.core import Qgis, QgsRasterMinMaxOrigin

    origin = renderer.minMaxOrigin()
    # newer QGIS has the enum as Qgis.RasterRangeLimit (NotSet); on 3.44 the old name None_ resolves to
    # another enum's member and setLimits refuses it. 3.22 has only the old name.
    range_limit = getattr(Qgis, "RasterRangeLimit", None)
    origin.setLimits(range_limit.NotSet if range_limit is not None else QgsRasterMinMaxOrigin.None_)
    renderer.setMinMaxOrigin(origin)
    layer.triggerRepaint()
    return low, high


def mesh_crs(mesh_path, fallback=None):
    """The CRS of a mesh file from the ``.prj`` beside it (``mesh.slf`` -> ``mesh.prj``), else ``fallback``.

    QGIS 3.22 reads no CRS for 2DM and Selafin meshes (the layer comes up without one).
    """
    from qgis.core import QgsCoordinateReferenceSystem

    prj = os.path.splitext(mesh_path)[0] + ".prj"
    if os.path.exists(prj):
        crs = QgsCoordinateReferenceSystem.fromWkt(open(prj, encoding="utf-8").read().strip())
        if crs.isValid():
            return crs
    return fallback if fallback is not None else QgsCoordinateReferenceSystem()


def map_layout(project, layers, extent, title="RiverFlow", legend_layers=None):
    """A print layout of ``layers`` over ``extent``: the map, its legend (of ``legend_layers``, default all)
    and a scale bar in metres."""
    from qgis.core import (QgsLayoutItemLabel, QgsLayoutItemLegend, QgsLayoutItemMap, QgsLayoutItemScaleBar,
                           QgsLayoutPoint, QgsLayoutSize, QgsPrintLayout, QgsUnitTypes)
    from qgis.PyQt.QtGui import QFont

    layout = QgsPrintLayout(project)
    layout.initializeDefaults()
    page = layout.pageCollection().page(0)
    width_mm = 280.0
    map_w = 200.0
    map_h = map_w * extent.height() / max(extent.width(), 1e-9)
    page.setPageSize(QgsLayoutSize(width_mm, max(map_h + 30.0, 120.0), QgsUnitTypes.LayoutMillimeters))
    item = QgsLayoutItemMap(layout)
    item.attemptMove(QgsLayoutPoint(5, 15, QgsUnitTypes.LayoutMillimeters))
    item.attemptResize(QgsLayoutSize(map_w, map_h, QgsUnitTypes.LayoutMillimeters))
    item.setLayers(layers)
    item.setCrs(project.crs())
    item.setExtent(extent)
    item.setFrameEnabled(True)
    layout.addLayoutItem(item)
    label = QgsLayoutItemLabel(layout)
    label.setText(title)
    label.setFont(QFont("Sans", 14))
    label.attemptMove(QgsLayoutPoint(5, 3, QgsUnitTypes.LayoutMillimeters))
    label.attemptResize(QgsLayoutSize(map_w, 10, QgsUnitTypes.LayoutMillimeters))
    layout.addLayoutItem(label)
    legend = QgsLayoutItemLegend(layout)
    legend.setTitle("Legend")
    legend.setLinkedMap(item)
    legend.setAutoUpdateModel(False)
    root = legend.model().rootGroup()
    root.removeAllChildren()
    for layer in layers if legend_layers is None else legend_layers:
        root.addLayer(layer)
    legend.attemptMove(QgsLayoutPoint(map_w + 10, 15, QgsUnitTypes.LayoutMillimeters))
    layout.addLayoutItem(legend)
    bar = QgsLayoutItemScaleBar(layout)
    bar.setStyle("Single Box")
    bar.setLinkedMap(item)
    bar.applyDefaultSize()
    bar.setUnits(QgsUnitTypes.DistanceMeters)
    bar.setUnitLabel("m")
    bar.attemptMove(QgsLayoutPoint(8, 15 + map_h - 14, QgsUnitTypes.LayoutMillimeters))
    layout.addLayoutItem(bar)
    return layout


def export_png(layout, png, dpi=120):
    """Write ``layout`` as a PNG; True when written."""
    from osgeo import gdal
    from qgis.core import QgsLayoutExporter

    settings = QgsLayoutExporter.ImageExportSettings()
    settings.dpi = dpi
    settings.exportMetadata = False  # GDAL cannot write metadata into a finished PNG either
    # After writing the picture, QGIS opens it with GDAL in update mode to georeference it from the
    # layout's map. GDAL's PNG driver cannot update a file in place, so that step fails and prints
    # "ERROR 6" on stderr, though the picture is complete. The picture needs no georeference (the project
    # holds the layers), so GDAL is kept quiet for the export; the exporter's own result still says
    # whether the picture was written.
    gdal.PushErrorHandler("CPLQuietErrorHandler")
    try:
        return QgsLayoutExporter(layout).exportToImage(png, settings) == QgsLayoutExporter.Success
    finally:
        gdal.PopErrorHandler()
