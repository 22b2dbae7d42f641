"""riverflow:discharge through QGIS Processing (in-process and qgis_process)."""

import csv

import pytest

from discharge_fixtures import (ALPHA, E0, N0, WATER_LEVEL, line_layer, parabolic_bed_points, parabolic_channel,
                                parabolic_exact_q, point_layer, rectangular_bed_table, rectangular_channel)

RECT_LINE = [(E0, N0 + 5.0), (E0 + 14.0, N0 + 5.0)]
RECT_Q = ALPHA * 1.2 * 1.0 * 10.0


def _params(velocity, sections, tmp_path, **extra):
    p = {"VELOCITY": velocity, "SECTIONS": sections, "WATER_LEVEL": WATER_LEVEL,
         "OUTPUT_PROFILE": "TEMPORARY_OUTPUT", "OUTPUT_TABLE": str(tmp_path / "q.csv"),
         "OUTPUT_REPORT": str(tmp_path / "q.html"), "MC_SAMPLES": 2000}
    p.update(extra)
    return p


def test_two_sections_give_one_row_each_and_the_profile_layer(run_alg, tmp_path):
    vel = rectangular_channel(tmp_path / "v.tif", speed_std=0.05)
    lines = line_layer([(RECT_LINE, {"name": "upper", "alpha": None}),
                        (RECT_LINE[::-1], {"name": "lower", "alpha": 0.9})],
                       fields={"name": str, "alpha": float})
    res = run_alg("riverflow:discharge", _params(vel, lines, tmp_path, ID_FIELD="name", ALPHA_FIELD="alpha",
                                                 BED_TABLE=rectangular_bed_table(tmp_path / "bed.csv")))
    assert res["DISCHARGE"] == pytest.approx(RECT_Q, rel=1e-6)
    assert res["AREA"] == pytest.approx(10.0) and res["WIDTH"] == pytest.approx(10.0)
    assert res["MEAN_VELOCITY"] == pytest.approx(1.02, rel=1e-6)
    assert res["FILLED_FRACTION"] == 0.0
    assert res["DISCHARGE_LOW"] < RECT_Q < res["DISCHARGE_HIGH"]
    with open(tmp_path / "q.csv") as f:
        rows = list(csv.DictReader(f))
    assert [r["section_id"] for r in rows] == ["upper", "lower"]
    # the second line, drawn from the other bank with alpha 0.9, still positive: 0.9 * 1.2 * 10
    assert float(rows[1]["discharge"]) == pytest.approx(10.8, rel=1e-6)
    assert {rows[0]["drawn_from"], rows[1]["drawn_from"]} == {"left bank", "right bank"}
    profile = res["OUTPUT_PROFILE"]
    feats = list(profile.getFeatures())
    assert len(feats) == 42  # 21 verticals (walls at 2 and 12, every 0.5 m) per section
    upper = [f for f in feats if f["section_id"] == "upper"]
    q = sum(f["unit_q"] * f["panel_width"] for f in upper)
    assert q == pytest.approx(RECT_Q, rel=1e-6)
    assert all(f["depth"] == pytest.approx(1.0) and f["filled"] == 0 for f in upper)
    assert upper[3].geometry().asPoint().x() == pytest.approx(E0 + 3.5)
    report = (tmp_path / "q.html").read_text()
    assert report.count("data:image/png;base64,") == 2
    assert "5-95 % interval from 2000 Monte Carlo samples (seed 0)" in report


def test_section_in_another_crs_is_transformed_and_gives_the_same_discharge(run_alg, tmp_path):
    from qgis.core import QgsCoordinateReferenceSystem, QgsCoordinateTransform, QgsPointXY, QgsProject

    vel = parabolic_channel(tmp_path / "v.tif", 0.5)
    line = [(E0 - 2.0, N0 + 5.0), (E0 + 12.0, N0 + 5.0)]
    tr = QgsCoordinateTransform(QgsCoordinateReferenceSystem("EPSG:32634"),
                                QgsCoordinateReferenceSystem("EPSG:4326"), QgsProject.instance())
    wgs = [(p.x(), p.y()) for p in (tr.transform(QgsPointXY(x, y)) for x, y in line)]
    bed = point_layer(parabolic_bed_points())
    kw = {"BATHYMETRY": bed, "ELEVATION_FIELD": "bed_z", "BED_SEARCH_DISTANCE": 0.1}
    native = run_alg("riverflow:discharge", _params(vel, line_layer([(line, {})]), tmp_path, **kw))
    other = run_alg("riverflow:discharge", _params(vel, line_layer([(wgs, {})], crs="EPSG:4326"), tmp_path, **kw))
    assert other["DISCHARGE"] == pytest.approx(native["DISCHARGE"], rel=1e-6)
    assert other["AREA"] == pytest.approx(native["AREA"], rel=1e-6)
    assert abs(native["DISCHARGE"] / parabolic_exact_q(0.5) - 1) < 0.01


def test_bed_points_with_z_and_no_elevation_field(run_alg, tmp_path):
    vel = parabolic_channel(tmp_path / "v.tif", 0.5)
    line = [(E0 - 2.0, N0 + 5.0), (E0 + 12.0, N0 + 5.0)]
    res = run_alg("riverflow:discharge", _params(vel, line_layer([(line, {})]), tmp_path,
                                                 BATHYMETRY=point_layer(parabolic_bed_points(), with_z=True),
                                                 BED_SEARCH_DISTANCE=0.1))
    assert abs(res["DISCHARGE"] / parabolic_exact_q(0.5) - 1) < 0.01


def test_bad_inputs_leave_no_output_and_say_why(run_alg, tmp_path):
    from qgis.core import QgsProcessingException

    vel = rectangular_channel(tmp_path / "v.tif")
    table = rectangular_bed_table(tmp_path / "bed.csv")
    lines = line_layer([(RECT_LINE, {})])
    with pytest.raises(QgsProcessingException, match="exactly one bed source.*got none"):
        run_alg("riverflow:discharge", _params(vel, lines, tmp_path))
    high = tmp_path / "high.csv"
    high.write_text("station,elevation\n0,101\n14,101\n")
    with pytest.raises(QgsProcessingException, match="does not cross the water"):
        run_alg("riverflow:discharge", _params(vel, lines, tmp_path, BED_TABLE=str(high)))
    half = rectangular_channel(tmp_path / "half.tif", x_cover=(-2.0, 5.25))
    with pytest.raises(QgsProcessingException, match=r"Velocity is missing at stations 5.50-12.00 m"):
        run_alg("riverflow:discharge", _params(half, lines, tmp_path, BED_TABLE=table))
    assert not (tmp_path / "q.csv").exists() and not (tmp_path / "q.html").exists()
    assert not [p for p in tmp_path.iterdir() if ".partial-" in p.name]


@pytest.mark.qgis_process
def test_qgis_process_gives_the_rectangular_discharge(qgis_process, tmp_path):
    vel = rectangular_channel(tmp_path / "v.tif")
    gpkg = line_layer([(RECT_LINE, {"sid": "A"})], fields={"sid": str}, gpkg=tmp_path / "sections.gpkg")
    out = qgis_process("riverflow:discharge", {
        "VELOCITY": vel, "SECTIONS": gpkg, "ID_FIELD": "sid",
        "BED_TABLE": rectangular_bed_table(tmp_path / "bed.csv", section_id="A"),
        "WATER_LEVEL": WATER_LEVEL, "OUTPUT_PROFILE": str(tmp_path / "profile.gpkg"),
        "OUTPUT_TABLE": str(tmp_path / "q.csv"), "OUTPUT_REPORT": str(tmp_path / "q.html")})
    results = out["results"]
    assert results["DISCHARGE"] == pytest.approx(RECT_Q, rel=1e-6)
    assert results["FILLED_FRACTION"] == 0.0
    assert results["DISCHARGE_LOW"] == pytest.approx(RECT_Q * 0.805 / 0.85, rel=5e-3)
    with open(tmp_path / "q.csv") as f:
        assert float(next(csv.DictReader(f))["discharge"]) == pytest.approx(RECT_Q, rel=1e-6)


def test_cancel_during_the_run_writes_nothing(run_alg, tmp_path):
    from qgis.core import QgsProcessingException, QgsProcessingFeedback

    vel = rectangular_channel(tmp_path / "v.tif")
    feedback = QgsProcessingFeedback()
    feedback.progressChanged.connect(lambda pct: feedback.cancel() if pct > 10 else None)
    lines = line_layer([(RECT_LINE, {}), (RECT_LINE[::-1], {})])
    with pytest.raises(QgsProcessingException, match="Cancelled by the user; no output was written"):
        run_alg("riverflow:discharge", _params(vel, lines, tmp_path, BED_TABLE=rectangular_bed_table(
            tmp_path / "bed.csv")), feedback=feedback)
    assert not (tmp_path / "q.csv").exists() and not (tmp_path / "q.html").exists()


def test_per_section_water_level_and_refused_geometries(run_alg, tmp_path):
    from qgis.core import QgsProcessingException

    vel = rectangular_channel(tmp_path / "v.tif")
    table = rectangular_bed_table(tmp_path / "bed.csv")
    # water 0.5 m lower: depth 0.5 m between the walls, Q halves
    lines = line_layer([(RECT_LINE, {"wl": 99.5})], fields={"wl": float})
    res = run_alg("riverflow:discharge", _params(vel, lines, tmp_path, BED_TABLE=table, WATER_LEVEL_FIELD="wl"))
    assert res["DISCHARGE"] == pytest.approx(RECT_Q / 2, rel=1e-6)
    assert res["AREA"] == pytest.approx(5.0)
    # a section in a geographic raster CRS cannot be measured in metres
    from osgeo import gdal

    geo = str(tmp_path / "geo.tif")
    gdal.Warp(geo, vel, dstSRS="EPSG:4326")
    with pytest.raises(QgsProcessingException, match=r"geographic CRS \(EPSG:4326\).*Reproject the raster"):
        run_alg("riverflow:discharge", _params(geo, line_layer([(RECT_LINE, {})]), tmp_path, BED_TABLE=table))
