"""riverflow:velocityprofile: stations, bilinear samples and the downstream normal speed on analytic fields.

Fields (EPSG:32634 metres around E0, N0, cells 0.05 m):
* uniform u = 1, v = 0.5 m/s;
* a parabolic channel, v = V (1 - (2 (x - 5) / B)^2) northwards for x in 0..10 m, no data outside:
  bilinear interpolation of a parabola errs by at most h^2/8 |v''| = 3.75e-5 m/s between cell centres.
"""

import csv
import math

import numpy as np
import pytest

from discharge_fixtures import E0, N0, line_layer, rectangular_channel, utm34_wkt
from riverflow.engine.discharge.profile import profile_stations, velocity_profile
from riverflow.engine.discharge.sections import SectionLine
from riverflow.engine.geotiff import Grid, VelocityRaster, write_velocity_raster

RES = 0.05
V_MAX, WIDTH = 1.5, 10.0


def parabola(x):
    return V_MAX * (1.0 - (2.0 * (np.asarray(x) - 5.0) / WIDTH) ** 2)


def uniform_grid():
    return Grid(E0 - 2.0, N0 + 12.0, RES, 360, 280, utm34_wkt())


def uniform_raster(path=None, u=1.0, v=0.5, speed_std=None):
    grid = uniform_grid()
    U, V = np.full(grid.shape, u), np.full(grid.shape, v)
    if path is None:
        return VelocityRaster(grid, U, V)
    extra = {"speed_std": np.full(grid.shape, speed_std)} if speed_std is not None else None
    return write_velocity_raster(str(path), grid, U, V, extra_bands=extra)


def parabolic_raster(path):
    """The channel x in 0..10 m east of E0 exactly (200 cells), rows N0 .. N0 + 10."""
    grid = Grid(E0, N0 + 10.0, RES, 200, 200, utm34_wkt())
    X, _ = grid.cell_centres()
    return write_velocity_raster(str(path), grid, np.zeros(grid.shape), parabola(X - E0))


# ---------------------------------------------------------------------------------------------- engine


def test_stations_every_spacing_from_the_first_vertex_and_the_end():
    assert profile_stations(10.0, 0.25).tolist() == pytest.approx([0.25 * k for k in range(41)])
    s = profile_stations(10.0, 0.3)
    assert len(s) == 35 and s[-2] == pytest.approx(9.9) and s[-1] == 10.0


def test_oblique_line_in_uniform_flow_gives_the_analytic_normal_speed_from_either_bank():
    raster = uniform_raster()
    # 10 m long, tangent (0.6, 0.8): right-hand normal (0.8, -0.6), (1, 0.5) . normal = 0.5 m/s
    xy = [(E0, N0), (E0 + 6.0, N0 + 8.0)]
    fwd = velocity_profile(raster, SectionLine("a", xy), 0.25)
    back = velocity_profile(raster, SectionLine("b", xy[::-1]), 0.25)
    assert len(fwd.stations) == 41
    assert np.hypot(*np.diff(fwd.xy, axis=0).T) == pytest.approx(np.full(40, 0.25), abs=1e-9)
    assert fwd.u == pytest.approx(np.ones(41), abs=1e-12) and fwd.v == pytest.approx(np.full(41, 0.5), abs=1e-12)
    assert fwd.speed == pytest.approx(np.full(41, math.hypot(1.0, 0.5)), abs=1e-12)
    assert fwd.normal_speed == pytest.approx(np.full(41, 0.5), abs=1e-12)
    assert back.normal_speed == pytest.approx(np.full(41, 0.5), abs=1e-12)
    assert {fwd.drawn_from, back.drawn_from} == {"right bank", "left bank"}
    assert fwd.normal_azimuth == pytest.approx(math.degrees(math.atan2(0.8, -0.6)))
    assert fwd.direction == pytest.approx(np.full(41, math.degrees(math.atan2(1.0, 0.5))))


# ------------------------------------------------------------------------------------------ algorithm


def _params(velocity, lines, tmp_path, **extra):
    p = {"VELOCITY": velocity, "LINES": lines, "SPACING": 0.25, "OUTPUT": "TEMPORARY_OUTPUT",
         "OUTPUT_TABLE": str(tmp_path / "profile.csv"), "OUTPUT_REPORT": str(tmp_path / "profile.html")}
    p.update(extra)
    return p


def test_parabolic_channel_profile_equals_the_analytic_one(run_alg, tmp_path):
    from qgis.core import NULL

    vel = parabolic_raster(tmp_path / "v.tif")
    # drawn west to east from 1 m outside the water to 1 m beyond it: 12 m, stations every 0.25 m
    line = [(E0 - 1.0, N0 + 5.0), (E0 + 11.0, N0 + 5.0)]
    res = run_alg("riverflow:velocityprofile", _params(vel, line_layer([(line, {"name": "XS1"})],
                                                                        fields={"name": str}), tmp_path,
                                                        ID_FIELD="name"))
    feats = sorted(res["OUTPUT"].getFeatures(), key=lambda f: f["station"])
    assert len(feats) == 49
    station = np.array([f["station"] for f in feats])
    assert station == pytest.approx(0.25 * np.arange(49))
    x = np.array([f.geometry().asPoint().x() for f in feats]) - E0
    assert x == pytest.approx(station - 1.0, abs=1e-6)
    assert {f["line_id"] for f in feats} == {"XS1"}
    inside = (x > 0.025) & (x < 9.975)
    vn = np.array([f["normal_speed"] for f in feats], dtype=object)
    speed = np.array([f["speed"] for f in feats], dtype=object)
    # flow north across a line drawn east: the downstream normal is north, normal_speed = +v
    assert np.array(vn[inside], float) == pytest.approx(parabola(x[inside]), abs=1e-4)
    assert np.array(speed[inside], float) == pytest.approx(parabola(x[inside]), abs=1e-4)
    assert all(f["u"] == pytest.approx(0.0, abs=1e-12) for f, ok in zip(feats, inside) if ok)
    # outside the water: no data (NULL), never zero
    dry = (x < -0.01) | (x > 10.01)
    assert dry.sum() == 8
    assert all(f["normal_speed"] == NULL and f["speed"] == NULL and f["u"] == NULL for f, d in zip(feats, dry) if d)
    peak = feats[int(np.argmin(abs(x - 5.0)))]
    assert peak["speed"] == pytest.approx(V_MAX, abs=1e-3) and peak["direction"] == pytest.approx(0.0, abs=1e-6)
    with open(tmp_path / "profile.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 49 and rows[0]["normal_speed"] == "" and rows[0]["speed_std"] == ""
    assert float(rows[24]["station"]) == 6.0
    assert float(rows[24]["normal_speed"]) == pytest.approx(float(parabola(5.0)), abs=1e-4)
    report = (tmp_path / "profile.html").read_text()
    assert report.count("data:image/png;base64,") == 1
    assert "drawn from the left bank" in report


def test_line_in_another_crs_and_reversed_gives_the_same_profile(run_alg, tmp_path):
    from qgis.core import QgsCoordinateReferenceSystem, QgsCoordinateTransform, QgsPointXY, QgsProject

    vel = uniform_raster(tmp_path / "v.tif", speed_std=0.05)
    line = [(E0, N0), (E0 + 6.0, N0 + 8.0)]
    tr = QgsCoordinateTransform(QgsCoordinateReferenceSystem("EPSG:32634"),
                                QgsCoordinateReferenceSystem("EPSG:4326"), QgsProject.instance())
    wgs = [(p.x(), p.y()) for p in (tr.transform(QgsPointXY(x, y)) for x, y in line[::-1])]
    native = run_alg("riverflow:velocityprofile", _params(vel, line_layer([(line, {})]), tmp_path, SPACING=0.5))
    other = run_alg("riverflow:velocityprofile",
                    _params(vel, line_layer([(wgs, {})], crs="EPSG:4326"), tmp_path, SPACING=0.5))
    assert other["OUTPUT"].crs().authid() == "EPSG:32634"
    runs = [sorted(r["OUTPUT"].getFeatures(), key=lambda f: f["station"]) for r in (native, other)]
    for fs in runs:
        assert len(fs) == 21
        assert [f["station"] for f in fs] == pytest.approx([0.5 * k for k in range(21)], abs=1e-6)
        assert [f["normal_speed"] for f in fs] == pytest.approx([0.5] * 21, abs=1e-9)
        assert [f["speed_std"] for f in fs] == pytest.approx([0.05] * 21, abs=1e-7)
    # the transformed line was drawn from the other end: its station 0 is the native line's end
    first = [(fs[0].geometry().asPoint().x() - E0, fs[0].geometry().asPoint().y() - N0) for fs in runs]
    assert first[0] == pytest.approx((0.0, 0.0), abs=1e-6) and first[1] == pytest.approx((6.0, 8.0), abs=1e-6)


def test_line_outside_the_raster_is_refused_and_nothing_is_written(run_alg, tmp_path):
    from qgis.core import QgsProcessingException

    vel = rectangular_channel(tmp_path / "v.tif")
    far = line_layer([([(E0 + 100.0, N0), (E0 + 110.0, N0)], {})])
    with pytest.raises(QgsProcessingException, match="outside the velocity raster"):
        run_alg("riverflow:velocityprofile", _params(vel, far, tmp_path))
    with pytest.raises(QgsProcessingException, match="SPACING must be a positive|SPACING"):
        run_alg("riverflow:velocityprofile", _params(vel, line_layer([([(E0, N0 + 5), (E0 + 5, N0 + 5)], {})]),
                                                     tmp_path, SPACING=0.0))
    assert not (tmp_path / "profile.csv").exists() and not (tmp_path / "profile.html").exists()
    assert not [p for p in tmp_path.iterdir() if ".partial-" in p.name]


def test_cancel_writes_nothing(run_alg, tmp_path):
    from qgis.core import QgsProcessingException, QgsProcessingFeedback

    vel = uniform_raster(tmp_path / "v.tif")
    feedback = QgsProcessingFeedback()
    feedback.progressChanged.connect(lambda pct: feedback.cancel() if pct > 10 else None)
    lines = line_layer([([(E0, N0), (E0 + 6.0, N0 + 8.0)], {}), ([(E0, N0 + 1), (E0 + 6.0, N0 + 9.0)], {})])
    with pytest.raises(QgsProcessingException, match="Cancelled by the user; no output was written"):
        run_alg("riverflow:velocityprofile", _params(vel, lines, tmp_path), feedback=feedback)
    assert not (tmp_path / "profile.csv").exists() and not (tmp_path / "profile.html").exists()


def test_normal_speed_is_discharges_v_normal_on_the_same_line(run_alg, tmp_path):
    from discharge_fixtures import WATER_LEVEL, rectangular_bed_table

    # flow 1.2 m/s towards azimuth 30 deg across a line drawn east to west: downstream normal north, 1.2 cos 30
    vel = rectangular_channel(tmp_path / "v.tif", speed=1.2, azimuth=30.0)
    line = line_layer([([(E0 + 14.0, N0 + 5.0), (E0, N0 + 5.0)], {})])
    q = run_alg("riverflow:discharge", {"VELOCITY": vel, "SECTIONS": line, "WATER_LEVEL": WATER_LEVEL,
                                        "BED_TABLE": rectangular_bed_table(tmp_path / "bed.csv"),
                                        "STATION_SPACING": 0.5, "OUTPUT_PROFILE": "TEMPORARY_OUTPUT"})
    prof = run_alg("riverflow:velocityprofile", _params(vel, line, tmp_path, SPACING=0.5))
    vn_profile = {round(f["station"], 6): f["normal_speed"] for f in prof["OUTPUT"].getFeatures()}
    vn_discharge = {round(f["station"], 6): f["v_normal"] for f in q["OUTPUT_PROFILE"].getFeatures()}
    common = sorted(set(vn_profile) & set(vn_discharge))
    assert len(common) == 21  # the verticals 2..12 m
    assert [vn_profile[s] for s in common] == pytest.approx([vn_discharge[s] for s in common], abs=1e-12)
    assert vn_profile[common[0]] == pytest.approx(1.2 * math.cos(math.radians(30.0)), abs=1e-6)


@pytest.mark.qgis_process
def test_qgis_process_writes_the_uniform_profile(qgis_process, tmp_path):
    vel = uniform_raster(tmp_path / "v.tif")
    gpkg = line_layer([([(E0, N0), (E0 + 6.0, N0 + 8.0)], {"name": "A"})], fields={"name": str},
                      gpkg=tmp_path / "lines.gpkg")
    qgis_process("riverflow:velocityprofile", {
        "VELOCITY": vel, "LINES": gpkg, "ID_FIELD": "name", "SPACING": 2.5,
        "OUTPUT": str(tmp_path / "stations.gpkg"), "OUTPUT_TABLE": str(tmp_path / "p.csv"),
        "OUTPUT_REPORT": str(tmp_path / "p.html")})
    with open(tmp_path / "p.csv") as f:
        rows = list(csv.DictReader(f))
    assert [float(r["station"]) for r in rows] == [0.0, 2.5, 5.0, 7.5, 10.0]
    assert {r["line_id"] for r in rows} == {"A"}
    assert [float(r["normal_speed"]) for r in rows] == pytest.approx([0.5] * 5, abs=1e-9)
    assert (tmp_path / "stations.gpkg").exists() and (tmp_path / "p.html").exists()
