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


def test_compress_stack_off_reaches_the_file_and_keeps_the_pixels(run_alg, survey, tmp_path):
    """COMPRESS_STACK from the toolbox to the GeoTIFF: off writes an uncompressed stack with the same
    pixels, frame for frame, as the default ZSTD stack."""
    from osgeo import gdal

    common = {"INPUT": survey["video"], "GCPS": survey["points"], "CAMERA": survey["camera"], "RESOLUTION": 0.02,
              "EXTENT": _extent(survey["scene"]), "STABILIZE": False}
    packed = run_alg("riverflow:georeferencevideo", dict(common, OUTPUT=str(tmp_path / "zstd.tif")))["OUTPUT"]
    raw = run_alg("riverflow:georeferencevideo", dict(common, COMPRESS_STACK=False,
                                                      OUTPUT=str(tmp_path / "raw.tif")))["OUTPUT"]
    structure = {p: gdal.Open(p).GetMetadata("IMAGE_STRUCTURE") for p in (packed, raw)}
    assert structure[packed].get("COMPRESSION") == "ZSTD" and "COMPRESSION" not in structure[raw]
    a, b = FrameStack(packed), FrameStack(raw)
    assert a.frame_count == b.frame_count == 4
    for k in range(4):
        assert np.array_equal(a.read_frame(k), b.read_frame(k))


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


# ----------------------------------------------------------------------
# Issue 17 inputs and the issue 18 quality gate, through the toolbox
# ----------------------------------------------------------------------

def _points_with_crs_line(survey, tmp_path, crs_line):
    lines = open(survey["points"], encoding="utf-8").read().splitlines()
    body = [ln for ln in lines if not ln.startswith("#")]
    path = tmp_path / "gcps.points"
    path.write_text("\n".join([f"#CRS: {crs_line}"] + body) + "\n")
    return str(path)


@pytest.mark.parametrize("crs_line", ["EPSG:3346", "urn:ogc:def:crs:EPSG::3346", "WKT"])
def test_gcp_crs_line_as_epsg_authid_or_wkt_with_extent(run_alg, survey, tmp_path, crs_line):
    """'#CRS: EPSG:3346' with EXTENT used to end in a raw TypeError (parameterAsExtent got None as its CRS)."""
    from georeference_scenes import epsg_wkt
    from qgis.core import QgsCoordinateReferenceSystem, QgsVectorLayer

    scene = survey["scene"]
    points = _points_with_crs_line(survey, tmp_path, epsg_wkt(3346) if crs_line == "WKT" else crs_line)
    res = run_alg("riverflow:georeferencevideo", {
        "INPUT": survey["video"], "GCPS": points, "CAMERA": survey["camera"], "RESOLUTION": 0.02,
        "EXTENT": _extent(scene), "STABILIZE": False, "END_FRAME": 1, "OUTPUT": str(tmp_path / "stack.tif"),
        "OUTPUT_GCPS": str(tmp_path / "gcps.gpkg")})
    stack = FrameStack(res["OUTPUT"])
    assert QgsCoordinateReferenceSystem.fromWkt(stack.grid.crs_wkt).authid() == "EPSG:3346"
    xmin, ymin, xmax, ymax = ortho_grid(scene).extent
    assert abs(stack.grid.x0 - xmin) < 0.02 and abs(stack.grid.y0 - ymax) < 0.02
    assert QgsVectorLayer(res["OUTPUT_GCPS"], "g", "ogr").crs().authid() == "EPSG:3346"


def test_fps_overrides_the_container_and_sequences_need_it(run_alg, survey, tmp_path):
    import cv2
    from qgis.core import QgsProcessingException

    scene = survey["scene"]
    common = {"GCPS": survey["points"], "CAMERA": survey["camera"], "RESOLUTION": 0.02, "EXTENT": _extent(scene),
              "STABILIZE": False}
    res = run_alg("riverflow:georeferencevideo", dict(common, INPUT=survey["video"], FPS=10,
                                                      OUTPUT=str(tmp_path / "a.tif")))
    assert res["FPS"] == 10.0 and FrameStack(res["OUTPUT"]).fps == 10.0  # the clip states 25
    seq = tmp_path / "seq"
    seq.mkdir()
    for k in range(4):  # every second frame of a 25 frames/s recording
        cv2.imwrite(str(seq / f"{2 * k:010d}.png"), scene.render(2 * k / 25))
    with pytest.raises(QgsProcessingException, match="carries no frame rate: give FPS"):
        run_alg("riverflow:georeferencevideo", dict(common, INPUT=str(seq / "0000000000.png"),
                                                    OUTPUT=str(tmp_path / "b.tif")))
    res = run_alg("riverflow:georeferencevideo", dict(common, INPUT=str(seq / "0000000000.png"), FPS=25,
                                                      OUTPUT=str(tmp_path / "b.tif")))
    assert (res["FRAMES"], res["FPS"]) == (4, 12.5)
    assert FrameStack(res["OUTPUT"]).metadata["RIVERFLOW_FPS"] == "12.5"


def test_homography_with_aoi_layer_and_no_gcps(run_alg, survey, tmp_path):
    from qgis.core import QgsFeature, QgsGeometry, QgsPointXY, QgsVectorLayer

    from test_georeference_inputs import true_pixel_to_map, write_homography

    scene = survey["scene"]
    h = write_homography(str(tmp_path / "transformation.json"), true_pixel_to_map(scene))
    xmin, ymin, xmax, ymax = ortho_grid(scene).extent
    aoi = QgsVectorLayer("Polygon?crs=EPSG:3346", "aoi", "memory")
    f = QgsFeature()
    f.setGeometry(QgsGeometry.fromPolygonXY([[QgsPointXY(xmin, ymin), QgsPointXY(xmax, ymin),
                                              QgsPointXY(xmin, ymax)]]))
    aoi.dataProvider().addFeatures([f])
    res = run_alg("riverflow:georeferencevideo", {
        "INPUT": survey["video"], "HOMOGRAPHY": h, "CAMERA": survey["camera"], "CRS": "EPSG:3346", "AOI": aoi,
        "RESOLUTION": 0.02, "STABILIZE": False, "END_FRAME": 1, "OUTPUT": str(tmp_path / "stack.tif")})
    stack = FrameStack(res["OUTPUT"])
    assert abs(stack.grid.x0 - xmin) < 0.02 and abs(stack.grid.y0 - ymax) < 0.02
    frame = stack.read_frame(0)[..., 0]
    assert 0.48 < (frame > 0).mean() < 0.52  # the triangle: half of its bounding box
    assert res["RMSE_PX"] != res["RMSE_PX"]  # NaN: no GCPs to check


def test_pyorc_camera_configuration_replaces_gcps_crs_and_water_level(run_alg, tmp_path):
    from georeference_scenes import oblique_scene

    from test_georeference_inputs import pyorc_config

    scene = oblique_scene()
    first = scene.write_frames(str(tmp_path / "seq"), 2)
    xmin, ymin, xmax, ymax = ortho_grid(scene).extent
    bbox = f"POLYGON (({xmin} {ymin}, {xmax} {ymin}, {xmax} {ymax}, {xmin} {ymax}, {xmin} {ymin}))"
    config = pyorc_config(scene, str(tmp_path / "pyorc.json"), bbox=bbox)
    res = run_alg("riverflow:georeferencevideo", {
        "INPUT": first, "FPS": 25, "CAMERA": config, "RESOLUTION": 0.02, "STABILIZE": False,
        "OUTPUT": str(tmp_path / "stack.tif")})
    stack = FrameStack(res["OUTPUT"])
    assert stack.metadata["RIVERFLOW_GEOREFERENCE"] == "pose" and stack.metadata["RIVERFLOW_WATER_LEVEL"] == "100.0"
    assert res["RMSE_PX"] < 0.3 and "3346" in stack.grid.crs_wkt
    assert abs(stack.grid.x0 - xmin) < 0.02 and abs(stack.grid.y0 - ymax) < 0.02


def test_quality_gate_refuses_rmse_above_max_rmse_px_and_degrees_under_a_projected_crs(run_alg, survey, tmp_path):
    from qgis.core import QgsProcessingException

    from riverflow.engine.georeference.gcps import read_gcps

    params = {"INPUT": survey["video"], "GCPS": survey["points"], "CAMERA": survey["camera"], "RESOLUTION": 0.02,
              "EXTENT": _extent(survey["scene"]), "STABILIZE": False, "MAX_RMSE_PX": 0.05,
              "OUTPUT": str(tmp_path / "stack.tif")}
    with pytest.raises(QgsProcessingException,
                       match=r"above MAX_RMSE_PX 0\.05 px.*Largest residuals in gcps\.points: GCP \d"):
        run_alg("riverflow:georeferencevideo", params)
    # the same GCPs with x, y in degrees under '#CRS: EPSG:3346': refused, not a 1 x 1 px stack with exit 0
    g = read_gcps(survey["points"])
    rows = "\n".join(f"{float(23.5 + (x - 583000) * 1.6e-5)!r},{float(55.0 + (y - 6100000) * 9e-6)!r},"
                     f"{float(c + 0.5)!r},{float(-(r + 0.5))!r},1,0,0,0"
                     for (x, y, _), (c, r) in zip(g.world, g.pixels))
    degrees = tmp_path / "degrees.points"
    degrees.write_text("#CRS: EPSG:3346\nmapX,mapY,sourceX,sourceY,enable,dX,dY,residual\n" + rows + "\n")
    with pytest.raises(QgsProcessingException, match="look like longitude/latitude in degrees"):
        run_alg("riverflow:georeferencevideo", {"INPUT": survey["video"], "GCPS": str(degrees),
                                                "CAMERA": survey["camera"], "OUTPUT": str(tmp_path / "deg.tif")})
    assert not os.path.exists(tmp_path / "stack.tif") and not os.path.exists(tmp_path / "deg.tif")


def test_help_describes_every_parameter(riverflow_provider):
    alg = riverflow_provider.algorithm("georeferencevideo")
    text = alg.shortHelpString()
    # plain text (issue 23: readable in qgis_process help too): one "- NAME ..." line per parameter
    lines = text.split("\n")
    missing = [p.name() for p in alg.parameterDefinitions()
               if not any(line.startswith(f"- {p.name()}") or f", {p.name()}" in line for line in lines)]
    assert not missing, missing
