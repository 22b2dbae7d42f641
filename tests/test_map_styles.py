"""Styles fitted to the data (issue 23): the speed ramp from the raster's percentiles, the mesh CRS from its
.prj, the map picture with a legend and a scale bar."""

import os
import sys

import numpy as np
import pytest
from osgeo import osr

from conftest import REPO


def _wkt(epsg):
    srs = osr.SpatialReference()
    srs.ImportFromEPSG(epsg)
    return srs.ExportToWkt()


@pytest.fixture
def calm_velocity(tmp_path):
    """Speeds 0.10-0.30 m/s, evenly spread over 100 x 100 cells (east): a calm river, far below 2 m/s."""
    from riverflow.engine.geotiff import Grid, write_velocity_raster

    grid = Grid(500000.0, 6100000.0, 0.05, 100, 100, _wkt(3346))
    u = np.linspace(0.10, 0.30, 100 * 100).reshape(100, 100).astype(np.float32)
    path = str(tmp_path / "v.tif")
    write_velocity_raster(path, grid, u, np.zeros_like(u))
    return path


def test_the_speed_ramp_spans_the_rasters_2nd_to_98th_percentile(qgis_app, calm_velocity):
    """The shipped style spans 0-2 m/s; fitted it spans 0.10-0.30 m/s (2nd and 98th percentile of 0.1-0.3,
    0.104 and 0.296, widened to whole cm/s), its nine colours kept in their relative places."""
    from qgis.core import QgsRasterLayer

    from riverflow.processing_provider.map_styles import fit_speed_ramp

    layer = QgsRasterLayer(calm_velocity, "speed")
    layer.loadNamedStyle(os.path.join(REPO, "resources", "styles", "velocity_speed.qml"))
    before = [i.value for i in layer.renderer().shader().rasterShaderFunction().colorRampItemList()]
    low, high = fit_speed_ramp(layer)
    assert low == pytest.approx(0.10) and high == pytest.approx(0.30)
    items = layer.renderer().shader().rasterShaderFunction().colorRampItemList()
    assert items[0].value == pytest.approx(low) and items[-1].value == pytest.approx(high)
    assert len(items) == len(before) == 9
    # the fifth colour sat at 1.04 of 0-2 m/s: it now sits at the same share of the new span
    assert items[4].value == pytest.approx(low + (before[4] / 2.0) * (high - low))
    assert layer.renderer().classificationMax() == pytest.approx(high)
    from qgis.core import QgsRasterMinMaxOrigin

    assert layer.renderer().minMaxOrigin().limits() == QgsRasterMinMaxOrigin.None_  # kept, whatever the view


def test_a_mesh_takes_its_crs_from_the_prj_beside_it(qgis_app, tmp_path):
    from qgis.core import QgsCoordinateReferenceSystem

    from riverflow.processing_provider.map_styles import mesh_crs

    (tmp_path / "mesh.prj").write_text(_wkt(3346))
    assert mesh_crs(str(tmp_path / "mesh.slf")).authid() == "EPSG:3346"
    fallback = QgsCoordinateReferenceSystem("EPSG:32634")
    assert mesh_crs(str(tmp_path / "other.2dm"), fallback).authid() == "EPSG:32634"


def test_the_map_picture_has_a_legend_of_its_layers_and_a_scale_bar_in_metres(qgis_app, calm_velocity, tmp_path):
    from qgis.core import (QgsCoordinateReferenceSystem, QgsLayoutItemLegend, QgsLayoutItemScaleBar, QgsProject,
                           QgsRasterLayer, QgsRectangle)

    from riverflow.processing_provider.map_styles import export_png, map_layout

    project = QgsProject()
    project.setCrs(QgsCoordinateReferenceSystem("EPSG:3346"))
    layer = QgsRasterLayer(calm_velocity, "LSPIV velocity (m/s)")
    project.addMapLayer(layer)
    layout = map_layout(project, [layer], QgsRectangle(layer.extent()), "test")
    legends = [i for i in layout.items() if isinstance(i, QgsLayoutItemLegend)]
    bars = [i for i in layout.items() if isinstance(i, QgsLayoutItemScaleBar)]
    assert len(legends) == 1 and len(bars) == 1
    assert [n.layer().name() for n in legends[0].model().rootGroup().findLayers()] == ["LSPIV velocity (m/s)"]
    assert bars[0].unitLabel() == "m"
    png = str(tmp_path / "map.png")
    assert export_png(layout, png) and os.path.getsize(png) > 1000


_EXPORT_SCRIPT = """
import os, sys
sys.path.insert(0, sys.argv[1])
from package_link import import_checkout
import_checkout()
from qgis.core import QgsApplication, QgsProject, QgsRasterLayer, QgsRectangle
app = QgsApplication([], False)
app.initQgis()
from riverflow.processing_provider.map_styles import export_png, map_layout
project = QgsProject.instance()
layer = QgsRasterLayer(sys.argv[2], "velocity (m/s)")
project.addMapLayer(layer)
layout = map_layout(project, [layer], QgsRectangle(layer.extent()), "test")
print("written" if export_png(layout, sys.argv[3]) and os.path.getsize(sys.argv[3]) > 1000 else "failed")
"""


def test_the_map_picture_is_written_without_gdal_errors_on_the_console(calm_velocity, tmp_path):
    """A standalone QGIS, as the demo runs it, prints GDAL's errors on stderr. QGIS then tries to georeference
    the PNG in place, which GDAL's PNG driver refuses ("ERROR 6: ... does not support update access"),
    though the picture is complete. A user must not read an error where nothing went wrong."""
    import subprocess

    scripts = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "scripts")
    png = str(tmp_path / "map.png")
    env = dict(os.environ, QT_QPA_PLATFORM="offscreen")
    proc = subprocess.run([sys.executable, "-c", _EXPORT_SCRIPT, scripts, calm_velocity, png], env=env,
                          capture_output=True, text=True, timeout=120)
    assert proc.stdout.strip().endswith("written"), (proc.stdout, proc.stderr)
    assert "ERROR 6" not in proc.stderr and "update access" not in proc.stderr, proc.stderr
