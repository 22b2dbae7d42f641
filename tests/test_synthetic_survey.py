"""The survey folder: every file is there, opens in QGIS with the right CRS and agrees with the truth."""

import csv
import json
import os

import numpy as np
import pytest

from riverflow.engine.errors import Cancelled, RiverFlowError
from riverflow.engine.progress import Progress
from riverflow.engine.synthetic import build_world, create_survey

NAMES = ["video.mp4", "gcps.points", "gcps.csv", "camera.json", "camera_track.csv", "mesh.2dm", "mesh.prj",
         "mesh_velocity.dat", "mesh.slf", "comsol_export.txt", "field_points.gpkg", "field_points.csv",
         "true_velocity.tif", "areas.gpkg", "survey.json", "README.md", "sections.gpkg", "bathymetry.gpkg"]


@pytest.fixture(scope="module")
def survey(tmp_path_factory):
    folder = tmp_path_factory.mktemp("syn") / "small_seed3"
    files = create_survey(str(folder), "small", seed=3)
    with open(files.survey_json) as f:
        meta = json.load(f)
    return files, meta, build_world("small", seed=3, with_renderer=False)


def test_every_promised_file_is_written(survey):
    files, meta, _ = survey
    assert sorted(os.listdir(files.folder)) == sorted(NAMES)
    assert meta["crs"] == "EPSG:3346" and meta["frame_count"] == 12 and meta["fps"] == 10


def test_video_reads_back_with_every_frame(survey):
    import cv2

    files, meta, _ = survey
    cap = cv2.VideoCapture(files.video)
    n = 0
    while True:
        ok, frame = cap.read()
        if not ok:
            break
        assert frame.shape == (meta["image_height"], meta["image_width"], 3)
        n += 1
    assert n == meta["frame_count"]


def test_gcp_files_agree_with_the_camera_and_each_other(survey):
    import cv2

    files, meta, world = survey
    with open(files.gcps_points) as f:
        lines = f.read().splitlines()
    assert lines[0].startswith("#CRS: PROJCS[") and "3346" in lines[0]
    assert lines[1] == "mapX,mapY,sourceX,sourceY,enable,dX,dY,residual"
    pts = np.array([[float(v) for v in ln.split(",")[:4]] for ln in lines[2:]])
    with open(files.gcps_csv) as f:
        assert f.readline().startswith("#CRS: PROJCS[")
        rows = list(csv.DictReader(f))
    xyz = np.array([[float(r["x"]), float(r["y"]), float(r["z"])] for r in rows])
    pix = np.array([[float(r["col"]), float(r["row"])] for r in rows])
    np.testing.assert_allclose(pts[:, :2], xyz[:, :2], atol=1e-4)
    # .points counts from the top-left pixel corner (QGIS Georeferencer), the CSV from its centre
    np.testing.assert_allclose(pts[:, 2], pix[:, 0] + 0.5, atol=1e-4)
    np.testing.assert_allclose(pts[:, 3], -(pix[:, 1] + 0.5), atol=1e-4)   # sourceY is minus the row
    # camera.json + the pose in survey.json reproject the GCPs onto their listed pixels
    with open(files.camera) as f:
        cam = json.load(f)
    K = np.array(cam["camera_matrix"])
    dist = np.array(cam["dist_coeffs"])
    assert len(dist) == 5 and cam["image_width"] == 256 and cam["image_height"] == 160
    rvec = np.array(meta["camera"]["rvec"])
    C = np.array(meta["camera"]["centre"])
    proj, _ = cv2.projectPoints((xyz - C).reshape(-1, 1, 3), rvec, np.zeros(3), K, dist)
    assert np.max(np.hypot(*(proj.reshape(-1, 2) - pix).T)) < 0.01
    # GCPs are on the banks (bank top elevation), never in the water
    assert np.allclose(xyz[:, 2], meta["bank_elevation"])
    assert not world.reach.in_channel(xyz[:, 0], xyz[:, 1]).any()


def test_truth_raster_holds_the_field_in_water_and_nodata_elsewhere(survey):
    from riverflow.engine.geotiff import read_velocity_raster

    files, meta, world = survey
    vr = read_velocity_raster(files.true_velocity)
    assert "3346" in vr.grid.crs_wkt and vr.grid.res == meta["recommended_resolution"]
    X, Y = vr.grid.cell_centres()
    water = world.reach.in_water(X, Y)
    assert np.array_equal(vr.valid, water)
    u, v = world.flow.velocity(X[water], Y[water])
    assert np.max(np.abs(vr.u[water] - u)) < 1e-6 and np.max(np.abs(vr.v[water] - v)) < 1e-6
    # the water flows along the reach axis (INTERFACE: u east, v north; azimuth clockwise from north)
    az = np.degrees(np.arctan2(np.nanmean(vr.u), np.nanmean(vr.v))) % 360
    assert abs(az - meta["parameters"]["axis_azimuth"]) < 10
    assert abs(np.nanmean(vr.speed) - meta["flow"]["mean_speed"]) < 1e-6


def test_field_points_lie_in_the_water_and_match_the_truth_within_the_noise(survey):
    from osgeo import ogr

    files, meta, world = survey
    ds = ogr.Open(files.field_points)
    layer = ds.GetLayerByName("field_points")
    assert layer.GetSpatialRef().GetAuthorityCode(None) == "3346"
    areas = ogr.Open(files.areas)
    water_feature = areas.GetLayerByName("water").GetNextFeature()   # keep: OGR frees its geometry with it
    water = water_feature.GetGeometryRef().Clone()
    assert {areas.GetLayer(i).GetName() for i in range(areas.GetLayerCount())} == {"water", "banks", "boulders"}
    n = 0
    sp = meta["parameters"]["field_speed_noise"]
    sd = meta["parameters"]["field_direction_noise"]
    speed_err, dir_err = [], []
    for feat in layer:
        g = feat.GetGeometryRef()
        assert water.Contains(g)
        tu, tv = world.flow.velocity(np.array([g.GetX()]), np.array([g.GetY()]))
        assert abs(feat["true_speed"] - np.hypot(tu, tv)[0]) < 1e-9
        speed_err.append(feat["speed"] - feat["true_speed"])
        dir_err.append((feat["direction"] - feat["true_direction"] + 180) % 360 - 180)
        assert abs(np.hypot(feat["u"], feat["v"]) - feat["speed"]) < 1e-9
        n += 1
    assert n == meta["field_points"]["count"] == 12
    assert np.max(np.abs(speed_err)) < 4 * sp and np.max(np.abs(dir_err)) < 4 * sd
    assert 0.3 * sp < np.std(speed_err) < 2.5 * sp   # the noise is really there


def test_mesh_loads_in_qgis_as_a_mesh_with_a_vector_dataset_group(survey, qgis_app):
    from qgis.core import QgsMeshDatasetIndex, QgsMeshLayer

    from riverflow.engine.mesh_formats import read_2dm

    files, meta, world = survey
    nodes, faces = read_2dm(files.mesh_2dm)[:2]
    layer = QgsMeshLayer(files.mesh_2dm, "mesh", "mdal")
    assert layer.isValid()
    # MDAL (QGIS 3.22) does not read the .prj beside a 2DM; the .prj names the CRS for the user
    with open(os.path.join(files.folder, "mesh.prj")) as f:
        assert '"EPSG","3346"' in f.read()
    assert layer.dataProvider().addDataset(files.mesh_dat)
    groups = [layer.dataProvider().datasetGroupMetadata(i) for i in range(layer.dataProvider().datasetGroupCount())]
    vec = [i for i, g in enumerate(groups) if g.isVector()]
    assert len(vec) == 1 and groups[vec[0]].name() == "velocity"
    # a node value read through MDAL equals truth + model error written
    k = int(np.argmax(np.hypot(*world.flow.velocity(nodes[:, 0], nodes[:, 1]))))
    val = layer.dataProvider().datasetValue(QgsMeshDatasetIndex(vec[0], 0), k)
    u, v = world.flow.velocity(nodes[k:k + 1, 0], nodes[k:k + 1, 1])
    ratio = np.hypot(val.x(), val.y()) / np.hypot(u[0], v[0])
    assert 1.0 <= ratio <= 1.0 + meta["parameters"]["fem_bias"] + 1e-9   # bias 0.2..1.0 x fem_bias
    ang = np.degrees(np.arctan2(val.y(), val.x()) - np.arctan2(v[0], u[0]))
    assert abs(ang) <= meta["parameters"]["fem_rotation"] + 1e-6
    slf = QgsMeshLayer(files.mesh_selafin, "selafin", "mdal")
    assert slf.isValid()
    assert slf.dataProvider().vertexCount() == len(nodes) == meta["fem_mesh"]["nodes"]
    assert slf.dataProvider().faceCount() == meta["fem_mesh"]["triangles"]
    names = [slf.dataProvider().datasetGroupMetadata(i).name().lower()
             for i in range(slf.dataProvider().datasetGroupCount())
             if slf.dataProvider().datasetGroupMetadata(i).isVector()]
    assert any("velocity" in n for n in names)
    # over all nodes the model error stays within its stated bounds
    assert 0 < meta["fem_mesh"]["bias_mean_pct"] <= 100 * meta["parameters"]["fem_bias"]
    assert meta["fem_mesh"]["rotation_abs_max_deg"] <= meta["parameters"]["fem_rotation"] + 1e-9


def test_mesh_covers_only_water_and_is_denser_at_the_banks(survey):
    from riverflow.engine.mesh_formats import read_2dm

    files, meta, world = survey
    nodes, faces = read_2dm(files.mesh_2dm)[:2]
    cen = nodes[faces[:, :3]][:, :, :2].mean(axis=1)
    assert world.reach.in_water(cen[:, 0], cen[:, 1]).all()
    a = nodes[faces[:, :3], :2]
    size = np.sqrt(np.abs(np.cross(a[:, 1] - a[:, 0], a[:, 2] - a[:, 0])))   # ~ edge length
    eta, _ = world.reach.eta(cen[:, 0], cen[:, 1])
    far = np.min([np.hypot(cen[:, 0] - b.x, cen[:, 1] - b.y) - b.radius for b in world.reach.boulders], axis=0) > 1.0
    near_rock = np.min([np.hypot(cen[:, 0] - b.x, cen[:, 1] - b.y) - b.radius for b in world.reach.boulders],
                       axis=0) < 0.1
    mid = np.median(size[far & (np.abs(eta) < 0.3)])
    assert np.median(size[far & (np.abs(eta) > 0.85)]) < 0.6 * mid
    assert np.median(size[near_rock]) < 0.6 * mid
    # nodes carry the bed elevation: below the water level, deepest ~ max_depth
    depth = meta["water_level"] - nodes[:, 2]
    assert depth.min() >= -1e-9 and abs(depth.max() - meta["parameters"]["max_depth"]) < 0.05


def test_a_cancelled_survey_leaves_nothing(tmp_path):
    calls = {"n": 0}

    def cancelled():
        calls["n"] += 1
        return calls["n"] > 10

    target = tmp_path / "survey"
    with pytest.raises(Cancelled):
        create_survey(str(target), "small", seed=1, progress=Progress(None, cancelled))
    assert not target.exists() and os.listdir(tmp_path) == []


def test_a_folder_with_other_files_is_not_replaced(tmp_path):
    (tmp_path / "thesis.docx").write_text("precious")
    with pytest.raises(RiverFlowError, match="not empty"):
        create_survey(str(tmp_path), "small", seed=1)
    assert (tmp_path / "thesis.docx").read_text() == "precious"


def test_same_seed_gives_identical_survey_files(survey, tmp_path):
    files, _, _ = survey
    again = create_survey(str(tmp_path / "again"), "small", seed=3)
    for name in ("gcps.points", "gcps.csv", "comsol_export.txt", "field_points.csv", "mesh.2dm",
                 "mesh_velocity.dat", "mesh.slf", "camera_track.csv"):
        with open(os.path.join(files.folder, name), "rb") as a, open(os.path.join(again.folder, name), "rb") as b:
            assert a.read() == b.read(), name
    from riverflow.engine.geotiff import read_velocity_raster

    a, b = read_velocity_raster(files.true_velocity), read_velocity_raster(again.true_velocity)
    assert np.array_equal(np.nan_to_num(a.u), np.nan_to_num(b.u))


@pytest.mark.qgis_process
def test_qgis_process_writes_a_small_survey(qgis_process, tmp_path):
    out = tmp_path / "qp"
    res = qgis_process("riverflow:syntheticsurvey", {"PRESET": 0, "SEED": 2, "OUTPUT_DIR": str(out)})
    results = res["results"]
    assert sorted(os.listdir(out)) == sorted(NAMES)
    assert results["WATER_LEVEL"] == 100.0 and results["RESOLUTION"] == 0.05
    with open(out / "survey.json") as f:
        meta = json.load(f)
    assert meta["preset"] == "small" and meta["seed"] == 2 and meta["parameters"]["fem_error"] is True


def test_command_line_runs_the_same_engine(survey, tmp_path):
    import subprocess
    import sys

    from conftest import PKGROOT

    out = tmp_path / "cli"
    proc = subprocess.run([sys.executable, "-m", "riverflow.engine.synthetic", "--preset", "small", "--seed", "3",
                           "--output", str(out), "--set", "duration=0.3", "--set", "texture_style=foam"],
                          capture_output=True, text=True, timeout=120, env=dict(os.environ, PYTHONPATH=PKGROOT))
    assert proc.returncode == 0, proc.stderr
    with open(out / "survey.json") as f:
        meta = json.load(f)
    assert meta["frame_count"] == 3 and meta["parameters"]["texture_style"] == "foam"
    # same seed, same river and camera as the survey made through create_survey (only the look differs)
    with open(out / "gcps.csv") as a, open(survey[0].gcps_csv) as b:
        assert a.read() == b.read()
    bad = subprocess.run([sys.executable, "-m", "riverflow.engine.synthetic", "--output", str(tmp_path / "x"),
                          "--set", "tilt=89"], capture_output=True, text=True, timeout=120,
                         env=dict(os.environ, PYTHONPATH=PKGROOT))
    assert bad.returncode == 1 and "tilt=89.0 is outside the supported range" in bad.stderr
    assert not (tmp_path / "x").exists()


def test_the_compressed_video_carries_the_true_motion(survey):
    """Farneback optical flow on the decoded mp4 recovers the true pixel motion (end to end)."""
    import cv2

    files, meta, world = survey
    cap = cv2.VideoCapture(files.video)
    frames = []
    while True:
        ok, f = cap.read()
        if not ok:
            break
        frames.append(cv2.cvtColor(f, cv2.COLOR_BGR2GRAY))
    with open(files.camera_track) as f:
        track = [np.array([float(r["jitter_rx"]), float(r["jitter_ry"]), float(r["jitter_rz"])])
                 for r in csv.DictReader(f)]
    p = world.params
    cam0 = world.camera
    cols, rows = np.meshgrid(np.arange(cam0.width), np.arange(cam0.height))
    pix = np.column_stack([cols.ravel(), rows.ravel()]).astype(float)
    epe, motion = [], []
    for k in range(len(frames) - 1):
        a, b = cam0.rotated(track[k]), cam0.rotated(track[k + 1])   # the true camera of each frame
        X, Y = a.rays_to_plane(a.normalised_rays(pix[:, 0], pix[:, 1]), p.water_level)
        eta, _ = world.reach.eta(X, Y)
        water = (np.abs(eta) < 0.7) & ~world.reach.in_emergent_boulder(X, Y, margin=0.4)
        Xb, Yb = world.flow.advect(X, Y, 1.0 / p.fps)
        true = b.project(np.column_stack([Xb, Yb, np.full(len(Xb), p.water_level)])) - pix
        flow = cv2.calcOpticalFlowFarneback(frames[k], frames[k + 1], None, 0.5, 3, 15, 5, 7, 1.5, 0)
        epe.append(np.median(np.hypot(*(flow.reshape(-1, 2) - true)[water].T)))
        motion.append(np.median(np.hypot(*true[water].T)))
    # ~1 px per frame of motion, recovered to a few tenths of a pixel through noise, jitter and mp4v
    assert np.mean(motion) > 0.7
    assert np.mean(epe) < 0.4 and np.mean(epe) < 0.4 * np.mean(motion)
