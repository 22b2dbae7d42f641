"""Paper section 2.7 metrics, sampling and raster comparison against hand computations (no QGIS)."""

import math

import numpy as np
import pytest

from riverflow.engine.errors import RiverFlowError
from riverflow.engine.geotiff import Grid, VelocityRaster, write_velocity_raster
from riverflow.engine.validation import metrics as M
from riverflow.engine.validation.compare import compare_rasters, coverage_by_window, coverage_group_of
from riverflow.engine.validation.field import FieldMeasurements, validate_field
from riverflow.engine.validation.sampling import NO_DATA, OK, OUTSIDE, RADIUS, sample_velocity

from validation_fixtures import (RES, X0, Y0, field_points, linear_u, linear_v, truth_grid, write_raw_raster,
                                 write_truth)


# ---------------------------------------------------------------- metrics

def test_eq10_one_pixel_at_0012_m_per_px_and_017_s_is_00706_m_per_s():
    assert M.epe_phys(1.0, 0.012, 0.17) == pytest.approx(0.0706, abs=5e-5)
    assert M.PixelScale(0.012, 0.17).to_ms(1.0) == pytest.approx(0.070588, abs=1e-6)
    assert M.PixelScale(0.012, 0.17).to_pixels(0.070588235) == pytest.approx(1.0, abs=1e-8)


def test_eq9_endpoint_error_of_3_4_is_5_px():
    assert M.epe_px(3.0, 4.0, 0.0, 0.0) == pytest.approx(5.0)
    assert M.epe_px([1.0, 2.0], [1.0, 2.0], [1.0, 5.0], [1.0, -2.0]).tolist() == pytest.approx([0.0, 5.0])


def test_eq11_aae_with_plus_one_terms():
    # (1,0) vs (0,1): cos = 1 / sqrt(2 * 2) = 0.5 -> 60 degrees (the plain angle would be 90)
    assert M.aae_eq11(1, 0, 0, 1) == pytest.approx(60.0, abs=1e-9)
    # opposite unit vectors: cos = (-1 + 1) / 2 = 0 -> 90 degrees
    assert M.aae_eq11(1, 0, -1, 0) == pytest.approx(90.0, abs=1e-9)
    # equal vectors and zero vectors: 0 (the +1 keeps it defined)
    assert M.aae_eq11([3, 0], [4, 0], [3, 0], [4, 0]).tolist() == pytest.approx([0.0, 0.0], abs=1e-6)
    # (2,0) vs (0,0): cos = 1 / sqrt(5) -> 63.435 degrees
    assert M.aae_eq11(2, 0, 0, 0) == pytest.approx(math.degrees(math.acos(1 / math.sqrt(5))), abs=1e-9)


def test_plain_angle_between_directions():
    assert M.direction_angle(1, 0, 0, 1) == pytest.approx(90.0)
    assert M.direction_angle(1, 1, 1, 0) == pytest.approx(45.0)
    assert M.direction_angle(0.3, 0, -2, 0) == pytest.approx(180.0)
    # a zero vector has no direction: NaN, not 0
    assert np.isnan(M.direction_angle(0, 0, 1, 0))


def test_mape_terms_and_zero_reference():
    ape = M.absolute_percentage_error([1.1, 0.9, 0.5], [1.0, 1.0, 0.0])
    assert ape[:2].tolist() == pytest.approx([10.0, 10.0])
    assert np.isnan(ape[2])


def test_rmse_of_speed():
    assert M.rmse([1.0, 2.0], [1.0, 0.0]) == pytest.approx(math.sqrt(2.0))


def test_fl_outlier_needs_both_3px_and_5_percent():
    epe = np.array([4.0, 4.0, 2.0])
    ref_u = np.array([10.0, 100.0, 1.0])
    out = M.fl_outliers(epe, ref_u, np.zeros(3))
    # 4 px > 3 and > 0.5 px: outlier; 4 px < 5 % of 100 px: not; 2 px < 3 px: not
    assert out.tolist() == [True, False, False]


def test_azimuth_convention_u_is_s_sin_az_v_is_s_cos_az():
    u, v = M.direction_to_components([2.0, 2.0, math.sqrt(2)], [90.0, 0.0, 225.0])
    assert u.tolist() == pytest.approx([2.0, 0.0, -1.0], abs=1e-12)
    assert v.tolist() == pytest.approx([0.0, 2.0, -1.0], abs=1e-12)
    assert M.components_to_azimuth([0.0, -1.0], [-1.0, 0.0]).tolist() == pytest.approx([180.0, 270.0])


def test_summary_mean_std_and_eq11_on_pixels():
    scale = M.PixelScale(0.012, 0.17)
    one_px = scale.to_ms(1.0)
    ur = np.array([0.5, 0.5])
    vr = np.array([0.0, 0.0])
    # errors of 1 px and 3 px east: EPE_phys mean 2 px * R/dT, population std 1 px * R/dT
    errors = M.vector_errors(ur + np.array([1.0, 3.0]) * one_px, vr, ur, vr, scale)
    s = M.summarize(errors)
    assert s.count == 2
    assert s.epe_mean == pytest.approx(2 * one_px)
    assert s.epe_std == pytest.approx(one_px)
    assert s.epe_px_mean == pytest.approx(2.0)
    assert s.aae_kind == M.AAE_EQ11
    # collinear vectors: plain angle 0; Eq. 11 is not 0 for different lengths (+1 terms)
    assert s.angle_mean == pytest.approx(0.0, abs=1e-9)
    ref_px = scale.to_pixels(0.5)
    expected = np.mean([M.aae_eq11(ref_px + d, 0, ref_px, 0) for d in (1.0, 3.0)])
    assert s.aae_mean == pytest.approx(expected)
    # 3 px > 3 px is false: no FL outlier at exactly 3 px
    assert s.fl_pct == pytest.approx(0.0)
    without_scale = M.summarize(M.vector_errors(ur + [one_px, 3 * one_px], vr, ur, vr))
    assert without_scale.aae_kind == M.PLAIN_ANGLE and without_scale.aae11_mean is None
    assert without_scale.fl_pct is None


@pytest.mark.parametrize("n, percentile, removed", [(100, 15, 15), (200, 15, 30), (40, 15, 6), (7, 0, 0)])
def test_low_speed_filter_removes_exactly_the_stated_share(n, percentile, removed):
    rng = np.random.default_rng(n)
    speed = rng.uniform(0.1, 2.0, n)
    keep, threshold = M.low_speed_keep(speed, percentile)
    assert int((~keep).sum()) == removed
    assert speed[~keep].max(initial=-1) <= threshold <= speed[keep].min()


def test_low_speed_filter_with_ties_still_removes_the_share():
    keep, threshold = M.low_speed_keep(np.full(20, 0.3), 15)
    assert int((~keep).sum()) == 3
    assert threshold == pytest.approx(0.3)


def test_low_speed_filter_summary_counts_and_threshold():
    ur = np.linspace(0.1, 1.0, 20)
    errors = M.vector_errors(ur + 0.05, np.zeros(20), ur, np.zeros(20))
    full, filtered, keep = M.summarize_with_low_speed_removed(errors, 15)
    assert (full.count, filtered.count, filtered.removed) == (20, 17, 3)
    assert filtered.speed_threshold == pytest.approx(ur[3])
    # MAPE over the kept points only: mean of 0.05 / ur[3:]
    assert filtered.mape == pytest.approx(np.mean(5.0 / ur[3:]))


# ---------------------------------------------------------------- sampling

def _truth_raster():
    grid = truth_grid()
    X, Y = grid.cell_centres()
    return VelocityRaster(grid, linear_u(X, Y), linear_v(X, Y))


def test_bilinear_sampling_of_a_linear_raster_is_exact():
    raster = _truth_raster()
    x, y, u, v = field_points(50)
    s = sample_velocity(raster, x, y)
    assert (s.status == OK).all()
    assert np.abs(s.u - u).max() < 1e-9
    assert np.abs(s.v - v).max() < 1e-9


def test_points_outside_are_reported_not_zero():
    raster = _truth_raster()
    s = sample_velocity(raster, [X0 - 1.0, X0 + 5.0, X0 + 50.0], [Y0 - 5.0, Y0 + 3.0, Y0 - 5.0])
    assert s.status.tolist() == [OUTSIDE, OUTSIDE, OUTSIDE]
    assert np.isnan(s.u).all() and np.isnan(s.v).all()


def test_point_surrounded_by_nodata_has_no_data():
    raster = _truth_raster()
    raster.u[50:60, 50:60] = np.nan
    raster.v[50:60, 50:60] = np.nan
    x, y = X0 + 55 * RES, Y0 - 55 * RES
    s = sample_velocity(raster, [x, X0 + 49.6 * RES], [y, Y0 - 55.5 * RES])
    assert s.status[0] == NO_DATA and np.isnan(s.u[0])
    # 0.1 cell from the valid column 49: its weight 0.9 > 0.5, value of the nearest valid cells
    assert s.status[1] == OK
    assert s.u[1] == pytest.approx(linear_u(X0 + 49.5 * RES, Y0 - 55.5 * RES), abs=1e-9)


def test_field_validation_and_discharge_sections_sample_a_raster_by_one_rule():
    """The engine's one bilinear rule (engine/raster_sampling.py), read through both of its callers at
    points inside, between the outer cell centres and the edge (the edge cell holds: 0.3 cell beyond
    the first centre reads cell 0 exactly), off the raster and next to nodata: the same numbers."""
    from riverflow.engine.discharge.sections import sample_velocity as section_sample

    raster = _truth_raster()
    raster.u[50:60, 50:60] = np.nan
    raster.v[50:60, 50:60] = np.nan
    h, w = raster.grid.shape
    rng = np.random.default_rng(3)
    cols = np.concatenate([rng.uniform(-1.0, w + 1.0, 400), [0.2, w - 0.2, 49.6, 55.0]])
    rows = np.concatenate([rng.uniform(-1.0, h + 1.0, 400), [10.5, 20.5, 55.5, 55.0]])
    x, y = X0 + cols * RES, Y0 - rows * RES
    a = sample_velocity(raster, x, y)
    bu, bv, _ = section_sample(raster, np.column_stack([x, y]))
    np.testing.assert_array_equal(np.isnan(a.u), np.isnan(bu))
    np.testing.assert_allclose(a.u, bu, rtol=0, atol=1e-12, equal_nan=True)
    np.testing.assert_allclose(a.v, bv, rtol=0, atol=1e-12, equal_nan=True)
    # the edge holds: 0.3 cell left of the first centre of row 10 is that cell's own value
    assert a.u[-4] == pytest.approx(raster.u[10, 0], abs=1e-12)
    assert a.u[-3] == pytest.approx(raster.u[20, w - 1], abs=1e-12)
    # off the raster: no value from either
    off = (cols < 0) | (cols > w) | (rows < 0) | (rows > h)
    assert np.isnan(a.u[off]).all() and np.isnan(bu[off]).all()
    assert np.isfinite(a.u[~off & (np.abs(cols - 55) > 7) & (np.abs(rows - 55) > 7)]).all()


def test_mean_in_radius_counts_13_cells_and_keeps_a_linear_field():
    grid = Grid(0.0, 10.0, 0.5, 20, 20)
    X, Y = grid.cell_centres()
    raster = VelocityRaster(grid, 0.2 + 0.1 * X, 0.05 * Y)
    # a cell centre; cells within 1.0 m at 0.5 m spacing: i^2 + j^2 <= 4 -> 13 cells
    s = sample_velocity(raster, [5.25], [4.75], RADIUS, radius=1.0)
    assert s.cells[0] == 13
    assert s.u[0] == pytest.approx(0.2 + 0.1 * 5.25)
    assert s.v[0] == pytest.approx(0.05 * 4.75)


# ---------------------------------------------------------------- field engine

def test_field_validation_recovers_a_known_offset_with_three_way_table(tmp_path):
    pred = write_truth(tmp_path / "pred.tif", du=0.1, metadata={"RIVERFLOW_RESOLUTION": 0.012,
                                                                "RIVERFLOW_DT": 0.17})
    ref = write_truth(tmp_path / "ref.tif")
    x, y, u, v = field_points(40)
    x[0] = X0 - 3.0  # outside
    m = FieldMeasurements(x, y, u, v, list(range(40)))
    result = validate_field(m, pred, ref, percentile=15)
    labels = [p.label for p in result.pairs]
    assert labels == ["Prediction vs measured", "Reference vs measured", "Prediction vs reference"]
    main, ref_meas, ref_pred = (p.full for p in result.pairs)
    assert main.count == 39 and result.skipped() == {"outside raster (prediction)": 1}
    assert main.epe_mean == pytest.approx(0.1, abs=1e-6) and main.epe_std == pytest.approx(0.0, abs=1e-6)
    assert ref_meas.epe_mean == pytest.approx(0.0, abs=1e-6)
    assert ref_pred.epe_mean == pytest.approx(0.1, abs=1e-6)
    # 0.1 m/s at 0.012 m/px and 0.17 s is 1.4167 px
    assert main.epe_px_mean == pytest.approx(0.1 * 0.17 / 0.012, abs=1e-5)
    assert main.aae_kind == M.AAE_EQ11
    assert result.pairs[0].filtered.count == 39 - round(39 * 0.15)


def test_directions_outside_0_360_are_refused():
    with pytest.raises(RiverFlowError, match=r"outside \[0, 360\).*points 1, 2"):
        FieldMeasurements.from_speed_direction([0, 0, 0], [0, 0, 0], [1, 1, 1], [10, 360, -5], [0, 1, 2],
                                               "speed", "azimuth")


def test_all_points_outside_the_raster_is_an_error_naming_the_extent(tmp_path):
    pred = write_truth(tmp_path / "pred.tif")
    m = FieldMeasurements(np.array([X0 + 500.0, X0 + 600.0]), np.array([Y0, Y0]), np.ones(2), np.zeros(2), [1, 2])
    with pytest.raises(RiverFlowError, match=r"None of the 2 measurement points lies inside.*x 500000\.00\.\."):
        validate_field(m, pred)


# ---------------------------------------------------------------- units

def test_pixel_displacement_raster_is_refused_by_band_names(tmp_path):
    path = write_raw_raster(tmp_path / "flow.tif", [np.ones((150, 200)), np.ones((150, 200))], ("dx", "dy"))
    m = FieldMeasurements(*field_points(3), [1, 2, 3])
    with pytest.raises(RiverFlowError, match="pixel displacements"):
        validate_field(m, path)


def test_raster_without_units_metadata_is_refused_with_the_fix(tmp_path):
    path = write_raw_raster(tmp_path / "anon.tif", [np.ones((150, 200)), np.ones((150, 200))])
    with pytest.raises(RiverFlowError, match="no RIVERFLOW_UNITS.*gdal_edit.py -mo RIVERFLOW_UNITS=m/s"):
        compare_rasters(path, write_truth(tmp_path / "ref.tif"))


def test_raster_in_pixel_units_metadata_is_refused(tmp_path):
    path = write_raw_raster(tmp_path / "px.tif", [np.ones((150, 200)), np.ones((150, 200))], ("u", "v"),
                            {"RIVERFLOW_UNITS": "px"})
    with pytest.raises(RiverFlowError, match="not m/s"):
        compare_rasters(path, write_truth(tmp_path / "ref.tif"))


def test_foreign_raster_with_u_v_band_names_is_accepted_with_a_note(tmp_path):
    grid = truth_grid()
    X, Y = grid.cell_centres()
    path = write_raw_raster(tmp_path / "fem.tif", [linear_u(X, Y), linear_v(X, Y)], ("u", "v"))
    result = compare_rasters(write_truth(tmp_path / "pred.tif"), path)
    assert result.full.epe_mean == pytest.approx(0.0, abs=1e-6)
    assert any("no RIVERFLOW_UNITS" in n for n in result.notes)


# ---------------------------------------------------------------- raster comparison

def test_coverage_groups_follow_table5_edges():
    cov = np.array([0.0, 0.3, 0.6, 0.7, 0.8, 0.81, 1.0])
    assert coverage_group_of(cov).tolist() == [None, "<60%", "60-80%", "60-80%", "60-80%", ">80%", ">80%"]


def test_coverage_grouping_counts_windows_and_cells(tmp_path):
    # 2 x 3 windows of 64 px with valid shares 0.5, 0.75, 0.9375 / 1.0, 0.25, 0 (empty)
    grid = Grid(X0, Y0, RES, 192, 128, truth_grid().crs_wkt)
    mask = np.zeros(grid.shape, dtype=bool)
    rows_valid = {(0, 0): 32, (0, 1): 48, (0, 2): 60, (1, 0): 64, (1, 1): 16, (1, 2): 0}
    for (br, bc), n in rows_valid.items():
        mask[br * 64:br * 64 + n, bc * 64:(bc + 1) * 64] = True
    coverage, _ = coverage_by_window(mask, 64)
    assert coverage.ravel().tolist() == pytest.approx([0.5, 0.75, 0.9375, 1.0, 0.25, 0.0])
    pred = write_truth(tmp_path / "pred.tif", grid, dv=0.1, mask=mask)
    ref = write_truth(tmp_path / "ref.tif", grid)
    result = compare_rasters(pred, ref, window=64, percentile=15)
    groups = {label: (windows, full.count, full.epe_mean) for label, windows, full, _ in result.groups}
    assert groups["<60%"][:2] == (2, (32 + 16) * 64)
    assert groups["60-80%"][:2] == (1, 48 * 64)
    assert groups[">80%"][:2] == (2, (60 + 64) * 64)
    for _, _, epe in groups.values():
        assert epe == pytest.approx(0.1, abs=1e-6)
    assert result.full.count == (32 + 48 + 60 + 64 + 16) * 64
    # filtered groups share the raster-wide threshold and together remove exactly the share
    removed = sum(f.removed for _, _, _, f in result.groups)
    assert removed == result.filtered.removed == round(result.full.count * 0.15)


def test_reference_on_another_grid_is_resampled_before_comparing(tmp_path):
    pred = write_truth(tmp_path / "pred.tif", dv=0.05)
    # a coarser reference covering more than the prediction
    coarse = truth_grid(res=0.25, width=100, height=80, x0=X0 - 2.0, y0=Y0 + 2.0)
    ref = write_truth(tmp_path / "ref.tif", coarse)
    result = compare_rasters(pred, ref)
    # bilinear resampling of a linear field is exact: only the 0.05 m/s offset remains
    assert result.full.count == 200 * 150
    assert result.full.epe_mean == pytest.approx(0.05, abs=1e-5)
    assert any("resampled" in n for n in result.notes)


def test_rasters_that_do_not_overlap_are_refused(tmp_path):
    pred = write_truth(tmp_path / "pred.tif")
    far = write_truth(tmp_path / "far.tif", truth_grid(x0=X0 + 1000.0))
    with pytest.raises(RiverFlowError, match="do not overlap.*x 500000.00..500020.00"):
        compare_rasters(pred, far)


def test_points_without_a_measured_value_are_skipped_and_named(tmp_path):
    pred = write_truth(tmp_path / "pred.tif")
    x, y, u, v = field_points(5)
    u = u.copy()
    u[2] = np.nan  # NULL in the layer
    result = validate_field(FieldMeasurements(x, y, u, v, ["a", "b", "c", "d", "e"]), pred)
    assert result.main.full.count == 4
    assert result.skipped() == {"no measurement": 1}
    assert result.status[2] == "no measurement"


def test_reference_in_another_crs_is_reprojected_and_its_vectors_rotated(tmp_path):
    """UTM 34N prediction vs a UTM 33N reference of the same uniform flow: grid norths differ by ~2.4 deg."""
    pyproj = pytest.importorskip("pyproj")
    from osgeo import osr

    from riverflow.engine.geotiff import write_velocity_raster

    wkt33 = osr.SpatialReference()
    wkt33.ImportFromEPSG(32633)
    pgrid = Grid(300000.0, 6000100.0, 0.1, 200, 150, truth_grid().crs_wkt)
    pred = write_velocity_raster(str(tmp_path / "p.tif"), pgrid, np.full(pgrid.shape, 0.3), np.full(pgrid.shape, 0.4))
    to33 = pyproj.Transformer.from_crs(32634, 32633, always_xy=True)
    cx, cy = 300010.0, 6000092.5
    x0, y0 = to33.transform(cx, cy)
    x1, y1 = to33.transform(cx, cy + 10.0)
    rot = math.atan2(x1 - x0, y1 - y0)  # azimuth of 34N grid north on the 33N grid
    assert abs(math.degrees(rot)) > 2.0
    speed, az = 0.5, math.atan2(0.3, 0.4) + rot
    rgrid = Grid(x0 - 15.0, y0 + 15.0, 0.1, 300, 300, wkt33.ExportToWkt())
    ref = write_velocity_raster(str(tmp_path / "r.tif"), rgrid, np.full(rgrid.shape, speed * math.sin(az)),
                                np.full(rgrid.shape, speed * math.cos(az)))
    result = compare_rasters(pred, ref)
    assert result.full.count == 200 * 150
    assert result.full.epe_mean < 2e-4  # unrotated it would be 0.5 m/s * 2.4 deg = 0.02 m/s
    x, y, _, _ = field_points(8)
    x = x - X0 + 300000.0
    field = validate_field(FieldMeasurements(x, y, np.full(8, 0.3), np.full(8, 0.4), list(range(8))), pred, ref)
    assert field.pairs[1].full.count == 8
    assert field.pairs[1].full.epe_mean < 2e-4


def test_min_valid_fraction_skips_points_behind_poorly_covered_estimates(tmp_path):
    grid = truth_grid()
    X, Y = grid.cell_centres()
    fraction = np.where(X < X0 + 10.0, 0.4, 0.9)  # left half poorly covered
    pred = write_velocity_raster(str(tmp_path / "p.tif"), grid, linear_u(X, Y), linear_v(X, Y),
                                 extra_bands={"valid_fraction": fraction})
    x = np.array([X0 + 3.0, X0 + 6.0, X0 + 14.0, X0 + 17.0])
    y = np.full(4, Y0 - 7.0)
    m = FieldMeasurements(x, y, linear_u(x, y), linear_v(x, y), ["a", "b", "c", "d"])
    result = validate_field(m, pred, min_valid_fraction=0.6)
    assert result.main.full.count == 2
    assert result.skipped() == {"valid fraction below 0.6 (prediction)": 2}
    with pytest.raises(RiverFlowError, match="no 'valid_fraction' band"):
        validate_field(m, write_truth(tmp_path / "plain.tif"), min_valid_fraction=0.6)
