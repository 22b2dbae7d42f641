"""riverflow:georeferencevideo in QGIS Processing (in-process and through qgis_process --json)."""

import os

import numpy as np
import pytest

from georeference_scenes import nadir_scene, ortho_grid, phase_shift
from riverflow.engine.geotiff import FrameStack


@pytest.fixture(scope="module")
def survey(tmp_path_factory):
    scene = nadir_scene()
    d = tmp_path_factory.mktemp("alg")
    from riverflow.engine.video import write_video

    video = write_video(str(d / "clip.avi"), (scene.render(k / 25) for k in range(4)), 25)
    return {"scene": scene, "video": video, "points": scene.write_gcps(str(d), "points"),
            "camera": scene.camera.to_json(str(d / "camera.json")), "dir": d}


def _extent(scene):
    xmin, ymin, xmax, ymax = ortho_grid(scene).extent
    return f"{xmin},{xmax},{ymin},{ymax} [EPSG:3346]"


def test_algorithm_writes_stack_gcp_residuals_and_footprint(run_alg, survey, tmp_path):
    from qgis.core import QgsVectorLayer

    scene = survey["scene"]
    res = run_alg("riverflow:georeferencevideo", {
        "INPUT": survey["video"], "GCPS": survey["points"], "CAMERA": survey["camera"], "RESOLUTION": 0.02,
        "EXTENT": _extent(scene), "STABILIZE": False, "OUTPUT": str(tmp_path / "stack.tif"),
        "OUTPUT_GCPS": str(tmp_path / "gcps.gpkg"), "OUTPUT_FOOTPRINT": str(tmp_path / "footprint.gpkg")})
    assert res["FRAMES"] == 4 and res["FPS"] == 25.0
    assert res["RMSE_PX"] < 0.3 and res["RMSE_M"] < 0.005
    stack = FrameStack(res["OUTPUT"])
    assert stack.grid.res == 0.02 and stack.frame_count == 4
    true = scene.true_ortho(stack.grid)
    img = stack.read_frame(0)[..., 0].astype(float)
    dx, dy, ncc = phase_shift(true, img, img > 0)
    assert np.hypot(dx, dy) < 0.5 and ncc > 0.9

    gcps = QgsVectorLayer(res["OUTPUT_GCPS"], "gcps", "ogr")
    assert gcps.featureCount() == len(scene.gcps)
    r_px = np.array([f["residual_px"] for f in gcps.getFeatures()])
    assert abs(np.sqrt(np.mean(r_px**2)) - res["RMSE_PX"]) < 1e-9
    assert gcps.crs().authid() == "EPSG:3346"

    fp = QgsVectorLayer(res["OUTPUT_FOOTPRINT"], "fp", "ogr")
    area = next(fp.getFeatures()).geometry().area()
    g = stack.grid
    # the whole extent is seen: footprint = grid area less half a cell all round
    full = g.width * g.height * g.res**2
    assert 0.97 * full < area <= full


def test_water_mask_layer_is_accepted_and_geographic_crs_refused(run_alg, survey, tmp_path):
    from qgis.core import QgsFeature, QgsGeometry, QgsPointXY, QgsProcessingException, QgsVectorLayer

    scene = survey["scene"]
    water = QgsVectorLayer("Polygon?crs=EPSG:3346", "water", "memory")
    f = QgsFeature()
    f.setGeometry(QgsGeometry.fromPolygonXY([[QgsPointXY(*p) for p in scene.water_polygon(0.1)]]))
    water.dataProvider().addFeatures([f])
    res = run_alg("riverflow:georeferencevideo", {
        "INPUT": survey["video"], "GCPS": survey["points"], "CAMERA": survey["camera"], "RESOLUTION": 0.02,
        "EXTENT": _extent(scene), "STABILIZE": True, "WATER_MASK": water, "GRAYSCALE": True,
        "OUTPUT": str(tmp_path / "stack.tif")})
    assert res["FRAMES"] == 4 and FrameStack(res["OUTPUT"]).channels == 1
    with pytest.raises(QgsProcessingException, match="geographic"):
        run_alg("riverflow:georeferencevideo", {
            "INPUT": survey["video"], "GCPS": survey["points"], "CRS": "EPSG:4326",
            "OUTPUT": str(tmp_path / "geo.tif")})
    assert not os.path.exists(tmp_path / "geo.tif")


@pytest.mark.qgis_process
def test_qgis_process_json_reports_rmse_and_frames(qgis_process, survey, tmp_path):
    scene = survey["scene"]
    out = tmp_path / "stack.tif"
    result = qgis_process("riverflow:georeferencevideo", {
        "INPUT": survey["video"], "GCPS": survey["points"], "CAMERA": survey["camera"], "RESOLUTION": 0.02,
        "EXTENT": _extent(scene), "END_FRAME": 2, "OUTPUT": str(out)})
    results = result["results"]
    assert int(results["FRAMES"]) == 3 and float(results["FPS"]) == 25.0
    assert float(results["RMSE_PX"]) < 0.3
    assert FrameStack(str(out)).frame_count == 3
