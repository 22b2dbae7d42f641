"""riverflow:extractpatches from the toolbox: layers in, dataset folder + instance points out."""

import numpy as np
import pytest

from riverflow.engine.patches import dataset_format

from patches_fixtures import RES, X0, Y0, write_translating_stack, write_uniform_velocity


def _zone_layer_wgs84(col0, row0, col1, row1):
    """The stack-pixel box as a polygon layer in EPSG:4326 (another CRS than the stack's)."""
    from qgis.core import (QgsCoordinateReferenceSystem, QgsCoordinateTransform, QgsFeature, QgsGeometry,
                           QgsProject, QgsVectorLayer)

    xa, xb = X0 + col0 * RES, X0 + col1 * RES
    ya, yb = Y0 - row1 * RES, Y0 - row0 * RES
    geom = QgsGeometry.fromWkt(f"POLYGON(({xa} {ya},{xb} {ya},{xb} {yb},{xa} {yb},{xa} {ya}))")
    tr = QgsCoordinateTransform(QgsCoordinateReferenceSystem("EPSG:32634"),
                                QgsCoordinateReferenceSystem("EPSG:4326"), QgsProject.instance())
    geom.transform(tr)
    layer = QgsVectorLayer("Polygon?crs=EPSG:4326", "zone", "memory")
    feat = QgsFeature()
    feat.setGeometry(geom)
    layer.dataProvider().addFeatures([feat])
    return layer


def test_extractpatches_algorithm_writes_eq8_instances_inside_transformed_zone(run_alg, tmp_path):
    stack = write_translating_stack(str(tmp_path / "stack.tif"), frames=12)
    ref = write_uniform_velocity(str(tmp_path / "ref.tif"))
    zone = _zone_layer_wgs84(100, 80, 300, 220)
    out = tmp_path / "dataset"
    res = run_alg("riverflow:extractpatches", {
        "FRAMES": stack, "REFERENCE_FLOW": ref, "ZONE": zone, "POINTS": 4, "RESOLUTIONS": "0.010,0.015",
        "STRIDES": "2,3", "SEQUENCE_LENGTH": 4, "PATCH_SIZE": 32, "ROTATE": True, "SEED": 5,
        "SURVEY_ID": "reach-A", "OUTPUT_DIR": str(out), "OUTPUT_POINTS": "memory:"})
    assert res["COUNT"] == 4 * 2 * 2
    rows = dataset_format.read_index(str(out))
    assert len(rows) == 16 and {r["survey_id"] for r in rows} == {"reach-A"}
    # the WGS84 zone came back onto the stack grid: every target inside the box (1 cm tolerance)
    xs = np.array([r["x"] for r in rows])
    ys = np.array([r["y"] for r in rows])
    assert xs.min() >= X0 + 100 * RES - 0.01 and xs.max() <= X0 + 300 * RES + 0.01
    assert ys.min() >= Y0 - 220 * RES - 0.01 and ys.max() <= Y0 - 80 * RES + 0.01
    from qgis.core import QgsProcessingUtils, QgsProcessingContext

    layer = res["OUTPUT_POINTS"]
    if isinstance(layer, str):
        layer = QgsProcessingUtils.mapLayerFromString(layer, QgsProcessingContext())
    assert layer is not None and layer.featureCount() == 16
    names = [f.name() for f in layer.fields()]
    for field in ("resolution", "stride", "rotation", "valid_fraction", "survey_id"):
        assert field in names
    feats = sorted(layer.getFeatures(), key=lambda f: f["id"])
    assert [f["stride"] for f in feats] == [r["stride"] for r in rows]
    assert [round(f["rotation"], 6) for f in feats] == [r["rotation_deg"] for r in rows]
    assert layer.crs().authid() == "EPSG:32634"


def test_extractpatches_algorithm_reports_a_too_large_stride(run_alg, tmp_path):
    from qgis.core import QgsProcessingException

    stack = write_translating_stack(str(tmp_path / "stack.tif"), frames=6)
    ref = write_uniform_velocity(str(tmp_path / "ref.tif"))
    out = tmp_path / "dataset"
    with pytest.raises(QgsProcessingException, match="= 28 frames, but the frame stack has 6"):
        run_alg("riverflow:extractpatches", {
            "FRAMES": stack, "REFERENCE_FLOW": ref, "ZONE": _zone_layer_wgs84(100, 80, 300, 220),
            "STRIDES": "3", "SEQUENCE_LENGTH": 10, "PATCH_SIZE": 32, "OUTPUT_DIR": str(out),
            "OUTPUT_POINTS": "memory:"})
    assert not out.exists()


@pytest.mark.qgis_process
def test_extractpatches_from_qgis_process(qgis_process, tmp_path):
    import json

    from patches_fixtures import grid_box_wkt

    stack = write_translating_stack(str(tmp_path / "stack.tif"), frames=8)
    ref = write_uniform_velocity(str(tmp_path / "ref.tif"))
    from osgeo import ogr

    geom = json.loads(ogr.CreateGeometryFromWkt(grid_box_wkt(100, 80, 300, 220)).ExportToJson())
    zone = tmp_path / "zone.geojson"
    zone.write_text(json.dumps({"type": "FeatureCollection",
                                "crs": {"type": "name", "properties": {"name": "urn:ogc:def:crs:EPSG::32634"}},
                                "features": [{"type": "Feature", "properties": {}, "geometry": geom}]}))
    out = tmp_path / "ds"
    res = qgis_process("riverflow:extractpatches", {
        "FRAMES": stack, "REFERENCE_FLOW": ref, "ZONE": str(zone), "POINTS": 3, "RESOLUTIONS": "0.01,0.02",
        "STRIDES": "2", "SEQUENCE_LENGTH": 4, "PATCH_SIZE": 32, "OUTPUT_DIR": str(out),
        "OUTPUT_POINTS": str(tmp_path / "points.gpkg")})
    assert res["results"]["COUNT"] == 6
    assert len(dataset_format.read_index(str(out))) == 6
