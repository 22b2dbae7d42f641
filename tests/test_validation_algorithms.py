"""riverflow:validatefield and riverflow:comparerasters in QGIS: known answers, bad input, reports."""

import csv
import os
import re

import numpy as np
import pytest

from validation_fixtures import (X0, field_points, speed_azimuth, write_points_gpkg, write_raw_raster,
                                 write_truth)

SCALE_MD = {"RIVERFLOW_RESOLUTION": 0.012, "RIVERFLOW_DT": 0.17}


def _measurements(tmp_path, n=30, extra=None, outside=0):
    x, y, u, v = field_points(n)
    x = x.copy()
    x[:outside] = X0 - 5.0
    speed, az = speed_azimuth(u, v)
    fields = {"speed": speed, "azimuth": az, "u_east": u, "v_north": v, "label": [f"P{i}" for i in range(n)]}
    fields.update(extra or {})
    return write_points_gpkg(tmp_path / "points.gpkg", x, y, fields)


def _read_csv(path):
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def test_validatefield_speed_direction_in_wgs84_three_way(run_alg, tmp_path):
    """Points in EPSG:4326, rasters in UTM 34N; prediction = truth + 0.1 m/s east, reference = truth."""
    from qgis.core import NULL, QgsVectorLayer

    pts = _measurements(tmp_path, outside=2)
    pred = write_truth(tmp_path / "pred.tif", du=0.1, metadata=SCALE_MD)
    ref = write_truth(tmp_path / "ref.tif")
    out = run_alg("riverflow:validatefield", {
        "MEASUREMENTS": pts, "SPEED_FIELD": "speed", "DIRECTION_FIELD": "azimuth", "PREDICTION": pred,
        "REFERENCE": ref, "LOW_SPEED_PERCENTILE": 15, "OUTPUT": str(tmp_path / "val.gpkg"),
        "OUTPUT_REPORT": str(tmp_path / "report.html"), "OUTPUT_TABLE": str(tmp_path / "table.csv")})
    assert out["COUNT"] == 28 and out["SKIPPED"] == 2
    assert out["EPE_MEAN"] == pytest.approx(0.1, abs=1e-4)
    assert out["EPE_STD"] == pytest.approx(0.0, abs=1e-4)
    assert out["AAE_KIND"].startswith("AAE, Eq. 11")
    rows = _read_csv(tmp_path / "table.csv")
    by = {(r["comparison"], r["subset"]): r for r in rows}
    assert float(by[("Reference vs measured", "all points")]["epe_phys_mean_ms"]) == pytest.approx(0.0, abs=1e-4)
    assert float(by[("Prediction vs reference", "all points")]["epe_phys_mean_ms"]) == pytest.approx(0.1, abs=1e-4)
    filtered = by[("Prediction vs measured", "slowest 15 % removed")]
    assert int(filtered["count"]) == 28 - round(28 * 0.15)
    layer = QgsVectorLayer(out["OUTPUT"], "v", "ogr")
    feats = list(layer.getFeatures())
    assert len(feats) == 30
    ok = [f for f in feats if f["status"] == "ok"]
    assert len(ok) == 28
    assert max(abs(f["epe_ms"] - 0.1) for f in ok) < 1e-4
    assert max(abs(f["rm_epe_ms"]) for f in ok) < 1e-4
    skipped = [f for f in feats if f["status"] != "ok"]
    assert {f["status"] for f in skipped} == {"outside raster (prediction)"}
    # skipped points carry NULL, never a zero velocity or error
    assert all(f["pred_speed"] == NULL and f["epe_ms"] == NULL for f in skipped)
    assert layer.crs().authid() == "EPSG:32634"


def test_validatefield_u_v_fields_and_plain_angle_without_dt(run_alg, tmp_path):
    pts = _measurements(tmp_path)
    # prediction rotated by 10 degrees clockwise: plain angle exactly 10 at every point
    from validation_fixtures import linear_u, linear_v, truth_grid
    from riverflow.engine.geotiff import write_velocity_raster

    grid = truth_grid()
    X, Y = grid.cell_centres()
    u, v = linear_u(X, Y), linear_v(X, Y)
    a = np.radians(10.0)
    pred = write_velocity_raster(str(tmp_path / "rot.tif"), grid, u * np.cos(a) + v * np.sin(a),
                                 -u * np.sin(a) + v * np.cos(a))
    out = run_alg("riverflow:validatefield", {
        "MEASUREMENTS": pts, "U_FIELD": "u_east", "V_FIELD": "v_north", "PREDICTION": pred,
        "OUTPUT": "TEMPORARY_OUTPUT", "OUTPUT_REPORT": str(tmp_path / "r.html")})
    assert out["AAE_KIND"] == "angle between the two flow directions"
    assert out["AAE_MEAN"] == pytest.approx(10.0, abs=1e-3)
    assert out["MAPE"] == pytest.approx(0.0, abs=1e-3)
    assert out["FL_PCT"] is None
    html = open(tmp_path / "r.html", encoding="utf-8").read()
    assert "plain angle between the flow directions" in html


def test_validatefield_mean_in_radius(run_alg, tmp_path):
    pts = _measurements(tmp_path)
    pred = write_truth(tmp_path / "pred.tif", dv=-0.2)
    out = run_alg("riverflow:validatefield", {
        "MEASUREMENTS": pts, "SPEED_FIELD": "speed", "DIRECTION_FIELD": "azimuth", "PREDICTION": pred,
        "SAMPLING": 1, "SAMPLING_RADIUS": 0.3, "OUTPUT": "TEMPORARY_OUTPUT"})
    # the mean over a disk of a linear field differs from the point value only by the disk's asymmetry on
    # the grid (< 0.05 cell): the 0.2 m/s offset is recovered within 1 mm/s
    assert out["EPE_MEAN"] == pytest.approx(0.2, abs=1e-3)


def _expect_error(run_alg, params, pattern):
    from qgis.core import QgsProcessingException

    with pytest.raises(QgsProcessingException) as info:
        run_alg("riverflow:validatefield", params)
    assert re.search(pattern, str(info.value)), str(info.value)
    return str(info.value)


def test_missing_field_names_the_fields_found(run_alg, tmp_path):
    pts = _measurements(tmp_path)
    pred = write_truth(tmp_path / "pred.tif")
    report = tmp_path / "never.html"
    _expect_error(run_alg, {"MEASUREMENTS": pts, "SPEED_FIELD": "velocity", "DIRECTION_FIELD": "azimuth",
                            "PREDICTION": pred, "OUTPUT": "TEMPORARY_OUTPUT", "OUTPUT_REPORT": str(report)},
                  r"SPEED_FIELD 'velocity' is not a field.*Fields found: .*speed \(Real\).*azimuth")
    assert not report.exists()


def test_non_numeric_field_is_refused(run_alg, tmp_path):
    pts = _measurements(tmp_path)
    pred = write_truth(tmp_path / "pred.tif")
    _expect_error(run_alg, {"MEASUREMENTS": pts, "SPEED_FIELD": "label", "DIRECTION_FIELD": "azimuth",
                            "PREDICTION": pred, "OUTPUT": "TEMPORARY_OUTPUT"},
                  r"SPEED_FIELD 'label' is a String field, not a number.*numeric fields found: .*speed")


def test_no_fields_given_lists_the_fields(run_alg, tmp_path):
    pts = _measurements(tmp_path)
    pred = write_truth(tmp_path / "pred.tif")
    _expect_error(run_alg, {"MEASUREMENTS": pts, "PREDICTION": pred, "OUTPUT": "TEMPORARY_OUTPUT"},
                  r"No measurement fields given.*Fields found in MEASUREMENTS: .*u_east")


def test_direction_out_of_range_is_refused(run_alg, tmp_path):
    n = 30
    bad = list(speed_azimuth(*field_points(n)[2:])[1])
    bad[4] = 365.0
    pts = _measurements(tmp_path, extra={"azimuth": np.array(bad)})
    pred = write_truth(tmp_path / "pred.tif")
    _expect_error(run_alg, {"MEASUREMENTS": pts, "SPEED_FIELD": "speed", "DIRECTION_FIELD": "azimuth",
                            "PREDICTION": pred, "OUTPUT": "TEMPORARY_OUTPUT"},
                  r"1 direction\(s\) in azimuth are outside \[0, 360\)")


def test_all_points_outside_the_raster(run_alg, tmp_path):
    pts = _measurements(tmp_path, outside=30)
    pred = write_truth(tmp_path / "pred.tif")
    _expect_error(run_alg, {"MEASUREMENTS": pts, "SPEED_FIELD": "speed", "DIRECTION_FIELD": "azimuth",
                            "PREDICTION": pred, "OUTPUT": "TEMPORARY_OUTPUT"},
                  r"None of the 30 measurement points lies inside the prediction raster")


def test_prediction_in_pixels_is_refused(run_alg, tmp_path):
    pts = _measurements(tmp_path)
    flow = write_raw_raster(tmp_path / "flow.tif", [np.full((150, 200), 4.0), np.full((150, 200), -2.0)])
    _expect_error(run_alg, {"MEASUREMENTS": pts, "SPEED_FIELD": "speed", "DIRECTION_FIELD": "azimuth",
                            "PREDICTION": flow, "OUTPUT": "TEMPORARY_OUTPUT"},
                  r"does not say its units.*RIVERFLOW_UNITS.*pixel displacements")


def test_comparerasters_report_and_table(run_alg, tmp_path):
    pred = write_truth(tmp_path / "pred.tif", du=0.1, metadata=SCALE_MD)
    ref = write_truth(tmp_path / "ref.tif")
    out = run_alg("riverflow:comparerasters", {
        "PREDICTION": pred, "REFERENCE": ref, "WINDOW": 64, "LOW_SPEED_PERCENTILE": 15,
        "OUTPUT_TABLE": str(tmp_path / "t.csv"), "OUTPUT_REPORT": str(tmp_path / "r.html")})
    assert out["COUNT"] == 200 * 150
    assert out["EPE_MEAN"] == pytest.approx(0.1, abs=1e-5)
    # 0.1 m/s = 1.417 px < 3 px: no FL outlier
    assert out["FL_PCT"] == pytest.approx(0.0)
    rows = _read_csv(tmp_path / "t.csv")
    assert [r["coverage_group"] for r in rows] == ["", "", "<60%", "<60%", "60-80%", "60-80%", ">80%", ">80%"]
    # 200 x 150 px in 64 px windows: 4 x 3 windows; the edge ones are partial but full of data
    assert int(rows[6]["windows"]) == 12
    html = open(tmp_path / "r.html", encoding="utf-8").read()
    assert html.count("data:image/png;base64,") == 3
    # offline: no scripts, no external resources
    assert "<script" not in html and "src=\"http" not in html and "<link" not in html
    headline = html.index("EPE_phys")
    assert headline < html.index("What the numbers mean") < html.index("Table 5") < html.index("<img")
    assert "Eq. 11 on pixel displacements" in html


@pytest.mark.qgis_process
def test_validatefield_through_qgis_process(qgis_process, tmp_path):
    pts = _measurements(tmp_path, outside=1)
    pred = write_truth(tmp_path / "pred.tif", dv=0.05, metadata=SCALE_MD)
    out = qgis_process("riverflow:validatefield", {
        "MEASUREMENTS": pts, "SPEED_FIELD": "speed", "DIRECTION_FIELD": "azimuth", "PREDICTION": pred,
        "OUTPUT": str(tmp_path / "out.gpkg"), "OUTPUT_REPORT": str(tmp_path / "rep.html"),
        "OUTPUT_TABLE": str(tmp_path / "tab.csv")})
    results = out["results"]
    assert results["COUNT"] == 29 and results["SKIPPED"] == 1
    assert results["EPE_MEAN"] == pytest.approx(0.05, abs=1e-4)
    assert os.path.exists(tmp_path / "rep.html") and os.path.exists(tmp_path / "tab.csv")


def test_directions_are_rotated_into_the_raster_grid(run_alg, tmp_path):
    """Far from the UTM central meridian grid north differs from true north (here by > 2 degrees):
    true azimuths measured in EPSG:4326 must be rotated, or a 0.5 m/s flow shows a 0.02 m/s error."""
    pyproj = pytest.importorskip("pyproj")
    from riverflow.engine.geotiff import Grid, write_velocity_raster
    from validation_fixtures import utm34_wkt

    grid = Grid(300000.0, 6000100.0, 0.1, 200, 150, utm34_wkt())
    pred = write_velocity_raster(str(tmp_path / "const.tif"), grid, np.full(grid.shape, 0.3),
                                 np.full(grid.shape, 0.4))
    rng = np.random.default_rng(5)
    x = 300000.0 + rng.uniform(1, 19, 12)
    y = 6000100.0 - rng.uniform(1, 14, 12)
    to_geo = pyproj.Transformer.from_crs(32634, 4326, always_xy=True)
    lon0, lat0 = to_geo.transform(x, y)
    lon1, lat1 = to_geo.transform(x, y + 10.0)
    grid_north_true_az, _, _ = pyproj.Geod(ellps="WGS84").inv(lon0, lat0, lon1, lat1)
    assert np.abs(grid_north_true_az).min() > 2.0
    grid_az = np.degrees(np.arctan2(0.3, 0.4))
    true_az = (grid_az + grid_north_true_az) % 360.0
    pts = write_points_gpkg(tmp_path / "geo.gpkg", x, y, {"speed": np.full(12, 0.5), "azimuth": true_az})
    out = run_alg("riverflow:validatefield", {
        "MEASUREMENTS": pts, "SPEED_FIELD": "speed", "DIRECTION_FIELD": "azimuth", "PREDICTION": pred,
        "OUTPUT": "TEMPORARY_OUTPUT"})
    assert out["COUNT"] == 12
    assert out["EPE_MEAN"] < 2e-4
    assert out["AAE_MEAN"] < 0.02


def test_cancel_leaves_no_report_or_table(run_alg, tmp_path):
    from qgis.core import QgsProcessingException, QgsProcessingFeedback

    pred = write_truth(tmp_path / "pred.tif", du=0.1)
    ref = write_truth(tmp_path / "ref.tif")
    feedback = QgsProcessingFeedback()
    feedback.cancel()
    with pytest.raises(QgsProcessingException, match="Cancelled"):
        run_alg("riverflow:comparerasters", {
            "PREDICTION": pred, "REFERENCE": ref, "OUTPUT_TABLE": str(tmp_path / "t.csv"),
            "OUTPUT_REPORT": str(tmp_path / "r.html")}, feedback=feedback)
    assert sorted(os.listdir(tmp_path)) == ["pred.tif", "ref.tif"]


def test_error_style_colours_points_by_epe_and_greys_skipped(run_alg, tmp_path):
    from qgis.core import QgsExpressionContext, QgsExpressionContextUtils, QgsRenderContext, QgsVectorLayer

    from riverflow.processing_provider.base import style_path

    pts = _measurements(tmp_path, outside=1)
    pred = write_truth(tmp_path / "pred.tif", du=0.15)
    out = run_alg("riverflow:validatefield", {
        "MEASUREMENTS": pts, "SPEED_FIELD": "speed", "DIRECTION_FIELD": "azimuth", "PREDICTION": pred,
        "OUTPUT": str(tmp_path / "styled.gpkg")})
    layer = QgsVectorLayer(out["OUTPUT"], "v", "ogr")
    _, ok = layer.loadNamedStyle(style_path("field_points_error.qml"))
    assert ok and layer.renderer().type() == "RuleRenderer"
    rules = layer.renderer().rootRule().children()
    ctx = QgsRenderContext()
    ctx.setExpressionContext(QgsExpressionContext(QgsExpressionContextUtils.globalProjectLayerScopes(layer)))
    labels = {}
    for feat in layer.getFeatures():
        ctx.expressionContext().setFeature(feat)
        matched = [r.label() for r in rules if r.isFilterOK(feat, ctx)]
        labels.setdefault(feat["status"], set()).update(matched)
    assert labels["ok"] == {"0.10 - 0.20 m/s"}  # every ok point has EPE 0.15 m/s
    assert labels["outside raster (prediction)"] == {"skipped (outside data)"}
