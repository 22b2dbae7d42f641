"""Known-answer tests of the discharge engine (velocity-area method, ISO 748 mid-section)."""

import math

import numpy as np
import pytest

from discharge_fixtures import (ALPHA, E0, N0, WATER_LEVEL, parabolic_bed_points, parabolic_channel,
                                parabolic_exact_q, rectangular_bed_table, rectangular_channel)
from riverflow.engine.discharge.bed import BedProfile, bed_from_points
from riverflow.engine.discharge.gauging import BedSource, MonteCarlo, SectionInput, gauge_sections
from riverflow.engine.discharge.sections import DischargeSettings, SectionLine, wetted_stretches
from riverflow.engine.errors import RiverFlowError

#: the rectangular channel line: x = 0 .. 14 at y = N0 + 5 (walls at stations 2 and 12)
RECT_LINE = [(E0, N0 + 5.0), (E0 + 14.0, N0 + 5.0)]
RECT_Q = ALPHA * 1.2 * 1.0 * 10.0  # alpha * v * depth * width


def gauge(velocity, xy, bed, settings=None, mc=None, sid="s1", **kw):
    return gauge_sections(velocity, [SectionInput(sid, np.array(xy), **kw)], bed, WATER_LEVEL,
                          settings or DischargeSettings(), mc or MonteCarlo(samples=4000))[0]


def test_rectangular_channel_uniform_flow_gives_exact_discharge(tmp_path):
    vel = rectangular_channel(tmp_path / "v.tif")
    r = gauge(vel, RECT_LINE, BedSource(table=rectangular_bed_table(tmp_path / "bed.csv")))
    # 0.85 * 1.2 m/s * 1 m * 10 m = 10.2 m3/s; Float32 storage of 1.2 limits the match to ~1e-7
    assert r.discharge == pytest.approx(RECT_Q, rel=1e-6)
    assert r.area == pytest.approx(10.0, abs=1e-12)
    assert r.width == pytest.approx(10.0, abs=1e-12)
    assert r.mean_velocity == pytest.approx(ALPHA * 1.2, rel=1e-6)
    assert r.filled_fraction == 0.0
    # walls: the edge verticals carry the full 1 m depth over half panels
    assert r.stations[0] == 2.0 and r.stations[-1] == 12.0 and len(r.stations) == 21
    assert r.depth[0] == 1.0 and r.depth[-1] == 1.0
    assert r.panel_width[0] == 0.25 and r.panel_width[1] == 0.5


@pytest.mark.parametrize("exponent", [0.5, 1.0 / 6.0])
def test_parabolic_section_with_power_law_profile_within_one_percent(tmp_path, exponent):
    """v = V (d/D)^p over d = D (1 - (2x/B)^2): Q = alpha V D B/2 sqrt(pi) G(p+2)/G(p+2.5)."""
    vel = parabolic_channel(tmp_path / "v.tif", exponent)
    line = [(E0 - 2.0, N0 + 5.0), (E0 + 12.0, N0 + 5.0)]
    r = gauge(vel, line, BedSource(points=parabolic_bed_points(), max_offset=0.1))
    exact = parabolic_exact_q(exponent)
    assert abs(r.discharge / exact - 1.0) < 0.01
    assert r.width == pytest.approx(10.0, abs=1e-9)  # the parabola meets the water at x = 0 and 10
    assert r.area == pytest.approx(2.0 / 3.0 * 1.2 * 10.0, rel=0.01)  # 2/3 D B
    assert r.depth[0] == 0.0 and r.depth[-1] == 0.0


def test_velocity_index_fill_recovers_a_two_thirds_power_law(tmp_path):
    """With v = V (d/D)^(2/3) the index v/d^(2/3) is constant, so filling the banks is exact."""
    vel = parabolic_channel(tmp_path / "v.tif", 2.0 / 3.0, x_measured=(1.8, 8.2))
    line = [(E0 - 2.0, N0 + 5.0), (E0 + 12.0, N0 + 5.0)]
    r = gauge(vel, line, BedSource(points=parabolic_bed_points(), max_offset=0.1))
    exact = parabolic_exact_q(2.0 / 3.0)
    assert abs(r.discharge / exact - 1.0) < 0.01
    # verticals at x = 0.5 .. 1.5 and 8.5 .. 9.5 lack velocity; their mid-section panels span
    # x < 1.75 and x > 8.25: the filled share is that of the true unit discharge there
    x = np.linspace(0, 10, 200001)
    d = 1.2 * (1 - (2 * (x - 5) / 10) ** 2)
    q = d * d ** (2 / 3)
    outside = (x < 1.75) | (x > 8.25)
    assert r.filled_fraction == pytest.approx(q[outside].sum() / q.sum(), abs=0.005)
    assert r.filled[r.depth > 0].sum() == 6  # stations 2.5-3.5 and 10.5-11.5, no velocity there


def test_section_partly_outside_the_raster_reports_the_filled_share(tmp_path):
    # raster ends at x = 9.25: stations 9.5 .. 12 (stations 9.5..12 m) carry 2.75 of the 10 m of panels
    vel = rectangular_channel(tmp_path / "v.tif", x_cover=(-2.0, 9.25))
    r = gauge(vel, RECT_LINE, BedSource(table=rectangular_bed_table(tmp_path / "bed.csv")))
    assert r.filled_fraction == pytest.approx(0.275, abs=1e-9)
    assert r.discharge == pytest.approx(RECT_Q, rel=1e-6)  # flat bed: the index fill is exact
    assert any("stations 9.50-12.00 m" in w and "27.5 %" in w for w in r.warnings)
    assert r.filled[r.stations > 9.3].all() and not r.filled[r.stations < 9.2].any()


@pytest.mark.parametrize("azimuth", [0.0, 30.0, 180.0, 210.0, -60.0])
def test_flow_across_the_line_from_either_side_gives_positive_discharge(tmp_path, azimuth):
    vel = rectangular_channel(tmp_path / "v.tif", azimuth=azimuth)
    bed = BedSource(table=rectangular_bed_table(tmp_path / "bed.csv"))
    forward = gauge(vel, RECT_LINE, bed)
    # the same line drawn from the other bank: stations run the other way, walls at 2 and 12 again
    backward = gauge(vel, RECT_LINE[::-1], bed)
    expected = RECT_Q * abs(math.cos(math.radians(azimuth)))  # only the normal component crosses
    assert forward.discharge == pytest.approx(expected, rel=1e-6)
    assert backward.discharge == pytest.approx(expected, rel=1e-6)
    assert {forward.drawn_from, backward.drawn_from} == {"left bank", "right bank"}
    # line drawn west to east; flow with a northward component has the west bank on its left
    assert forward.drawn_from == ("left bank" if math.cos(math.radians(azimuth)) > 0 else "right bank")
    # the flow meets the section normal at the acute angle between flow and north
    assert forward.flow_angle == pytest.approx(math.degrees(math.acos(abs(math.cos(math.radians(azimuth))))),
                                               abs=1e-4)


def test_section_that_does_not_cross_the_water_names_the_section(tmp_path):
    vel = rectangular_channel(tmp_path / "v.tif")
    table = rectangular_bed_table(tmp_path / "bed.csv")
    far = [(E0 + 200.0, N0 + 5.0), (E0 + 214.0, N0 + 5.0)]
    with pytest.raises(RiverFlowError, match=r"Section s1 .*outside the velocity raster.*does not cross the water"):
        gauge(vel, far, BedSource(table=table))
    # inside the raster extent but where the raster has no data (e.g. on the bank): no velocity anywhere
    dry = rectangular_channel(tmp_path / "v2.tif", hole=(-3.0, 20.0))
    with pytest.raises(RiverFlowError, match=r"no velocity at any of its 21 wetted stations \(stations 2.00-12.00 m"):
        gauge(dry, RECT_LINE, BedSource(table=table))


def test_bed_above_the_water_level_everywhere_is_refused(tmp_path):
    vel = rectangular_channel(tmp_path / "v.tif")
    high = tmp_path / "high.csv"
    high.write_text("station,elevation\n0,100.5\n7,100.2\n14,100.6\n")
    with pytest.raises(RiverFlowError, match=r"does not cross the water: its bed .* between 100.200 and 100.600 m, "
                                             r"at or above the water level 100.000 m"):
        gauge(vel, RECT_LINE, BedSource(table=str(high)))


def test_missing_velocity_says_which_stations_and_where(tmp_path):
    # a glare strip x = 5.8 .. 7.2 (stations 6.0 .. 7.0) without velocity: interpolated, and named
    vel = rectangular_channel(tmp_path / "v.tif", hole=(5.8, 7.2))
    r = gauge(vel, RECT_LINE, BedSource(table=rectangular_bed_table(tmp_path / "bed.csv")))
    assert r.discharge == pytest.approx(RECT_Q, rel=1e-6)
    assert r.filled_fraction == pytest.approx(1.5 / 10.0, abs=1e-9)
    msg = " ".join(r.warnings)
    assert "stations 6.00-7.00 m ((500006.00, 6100005.00) to (500007.00, 6100005.00))" in msg
    # too much filled: refused, with the same places named
    wide = rectangular_channel(tmp_path / "v2.tif", x_cover=(-2.0, 5.25))
    with pytest.raises(RiverFlowError, match=r"67.5 % of the discharge would be filled.*stations 5.50-12.00 m "
                                             r"\(\(500005.50, 6100005.00\) to \(500012.00, 6100005.00\)\)"):
        gauge(wide, RECT_LINE, BedSource(table=rectangular_bed_table(tmp_path / "bed.csv")))


def test_interval_from_alpha_range_only_is_the_uniform_quantiles(tmp_path):
    vel = rectangular_channel(tmp_path / "v.tif")
    r = gauge(vel, RECT_LINE, BedSource(table=rectangular_bed_table(tmp_path / "bed.csv")),
              mc=MonteCarlo(samples=20000, seed=3))
    # alpha uniform in 0.8..0.9: 5 % and 95 % quantiles at 0.805 and 0.895
    assert r.interval.low == pytest.approx(RECT_Q * 0.805 / 0.85, rel=2e-3)
    assert r.interval.high == pytest.approx(RECT_Q * 0.895 / 0.85, rel=2e-3)
    assert "no speed_std band" in r.interval.sources
    # and the user is told, in the section's warnings, that velocity error is not in the interval
    assert any("covers the alpha range only" in w for w in r.warnings)


def test_interval_from_speed_std_is_normal_with_common_error(tmp_path):
    vel = rectangular_channel(tmp_path / "v.tif", speed_std=0.1)
    settings = DischargeSettings(alpha_min=ALPHA, alpha_max=ALPHA)
    r = gauge(vel, RECT_LINE, BedSource(table=rectangular_bed_table(tmp_path / "bed.csv")), settings=settings,
              mc=MonteCarlo(samples=20000, seed=1, correlation=1.0))
    # a common 0.1 m/s error on 1.2 m/s: Q * (1 -+ 1.645 * 0.1 / 1.2)
    assert r.interval.low == pytest.approx(RECT_Q * (1 - 1.645 * 0.1 / 1.2), rel=0.01)
    assert r.interval.high == pytest.approx(RECT_Q * (1 + 1.645 * 0.1 / 1.2), rel=0.01)
    assert not any("alpha range only" in w for w in r.warnings)
    # independent errors on 21 stations average out: the band narrows by about sqrt(sum w^2) / sum w
    r0 = gauge(vel, RECT_LINE, BedSource(table=rectangular_bed_table(tmp_path / "bed.csv")), settings=settings,
               mc=MonteCarlo(samples=20000, seed=1, correlation=0.0))
    w = r0.panel_width
    shrink = math.sqrt((w ** 2).sum()) / w.sum()
    assert (r0.interval.high - r0.interval.low) / (r.interval.high - r.interval.low) == pytest.approx(shrink, rel=0.03)


def test_same_seed_same_interval(tmp_path):
    vel = rectangular_channel(tmp_path / "v.tif", speed_std=0.2)
    bed = BedSource(table=rectangular_bed_table(tmp_path / "bed.csv"))
    a = gauge(vel, RECT_LINE, bed, mc=MonteCarlo(samples=500, seed=7)).interval
    b = gauge(vel, RECT_LINE, bed, mc=MonteCarlo(samples=500, seed=7)).interval
    assert (a.low, a.high) == (b.low, b.high)


def test_per_section_alpha_scales_discharge_and_range(tmp_path):
    vel = rectangular_channel(tmp_path / "v.tif")
    r = gauge(vel, RECT_LINE, BedSource(table=rectangular_bed_table(tmp_path / "bed.csv")), alpha=0.9)
    assert r.discharge == pytest.approx(0.9 * 1.2 * 10.0, rel=1e-6)
    assert r.alpha_range == pytest.approx((0.9 * 0.8 / 0.85, 0.9 * 0.9 / 0.85))


def test_bed_points_are_projected_on_the_line():
    line = SectionLine("a", [(0, 0), (10, 0), (10, 10)])  # an L-shaped section: 20 m
    s, off = line.project(np.array([[4.0, 0.3], [10.2, 5.0], [12.0, -3.0]]))
    assert s == pytest.approx([4.0, 15.0, 10.0])
    assert off == pytest.approx([0.3, 0.2, math.hypot(2.0, 3.0)])
    with pytest.raises(RiverFlowError, match=r"Only 1 of the 2 .*within 0.5 m of section a.*nearest are 0.30, 3.61"):
        bed_from_points(line, np.array([[4.0, 0.3, 1.0], [12.0, -3.0, 2.0]]), 0.5)


def test_sloping_banks_meet_the_water_where_the_bed_crosses_it():
    # bed 101 at 0, 99 at 4, 99 at 6, 101 at 10 under water at 100: edges at 2 and 8
    bed = BedProfile([0, 4, 6, 10], [101, 99, 99, 101])
    (a, b, da, db), = wetted_stretches(bed, 100.0)
    assert (a, b, da, db) == pytest.approx((2.0, 8.0, 0.0, 0.0))
    # an island (bed above water between 4.5 and 5.5) makes two stretches
    island = BedProfile([0, 4, 4.5, 5.5, 6, 10], [101, 99, 100.5, 100.5, 99, 101])
    assert len(wetted_stretches(island, 100.0)) == 2


def test_trapezoid_from_a_dem_gives_the_exact_discharge(tmp_path):
    """A DEM of a trapezoid (bottom 6 m, banks 1:2, depth 1 m) under uniform flow."""
    from osgeo import gdal

    from discharge_fixtures import utm34_wkt

    # cell centres on every 0.1 m from x = -2, so the kinks at x = 0, 4, 10, 14 sit on centres
    res = 0.1
    nx, ny = 162, 100
    x = -2.05 + (np.arange(nx) + 0.5) * res
    # bottom 99 from x = 4 to 10, banks rising 0.5 m per m to 101 at x = 0 and 14
    z = np.clip(99.0 + np.maximum(np.maximum(4.0 - x, x - 10.0), 0.0) * 0.5, None, 101.0)
    dem = tmp_path / "dem.tif"
    ds = gdal.GetDriverByName("GTiff").Create(str(dem), nx, ny, 1, gdal.GDT_Float64)
    ds.SetGeoTransform((E0 - 2.05, res, 0, N0 + 10.0, 0, -res))
    ds.SetProjection(utm34_wkt())
    ds.GetRasterBand(1).WriteArray(np.tile(z, (ny, 1)))
    ds = None
    vel = rectangular_channel(tmp_path / "v.tif")
    r = gauge(vel, RECT_LINE, BedSource(dem=str(dem), crs_wkt=utm34_wkt()))
    # water's edges at x = 2 and 12: area = 6*1 + 2 * (2*1/2) = 8 m2; Q = 0.85 * 1.2 * 8
    assert r.width == pytest.approx(10.0, abs=1e-6)
    assert r.area == pytest.approx(8.0, rel=1e-6)
    assert r.discharge == pytest.approx(ALPHA * 1.2 * 8.0, rel=1e-6)


def test_end_of_bed_data_under_water_is_a_wall_with_a_warning(tmp_path):
    vel = rectangular_channel(tmp_path / "v.tif")
    short = tmp_path / "short.csv"
    short.write_text("station,elevation\n2,99\n12,99\n")  # no banks surveyed
    r = gauge(vel, RECT_LINE, BedSource(table=str(short)))
    assert r.discharge == pytest.approx(RECT_Q, rel=1e-6)
    assert sum("vertical wall" in w for w in r.warnings) == 2


def test_bad_settings_name_the_parameter(tmp_path):
    vel = rectangular_channel(tmp_path / "v.tif")
    bed = BedSource(table=rectangular_bed_table(tmp_path / "bed.csv"))
    with pytest.raises(RiverFlowError, match="ALPHA_MIN 0.9 <= ALPHA 0.85"):
        gauge(vel, RECT_LINE, bed, settings=DischargeSettings(alpha_min=0.9, alpha_max=0.95))
    with pytest.raises(RiverFlowError, match="exactly one bed source"):
        gauge(vel, RECT_LINE, BedSource(table=bed.table, dem="x.tif"))


def test_only_the_window_under_the_sections_is_read_with_its_bands(tmp_path):
    from riverflow.engine.discharge.sections import read_velocity_near
    from riverflow.engine.geotiff import read_velocity_raster

    path = rectangular_channel(tmp_path / "v.tif", speed_std=0.07, azimuth=30.0)
    full = read_velocity_raster(path)
    win = read_velocity_near(path, E0 + 3.0, N0 + 4.0, E0 + 5.0, N0 + 6.0, margin=2)
    assert win.grid.shape == (44, 44)  # 2 m at 0.05 m plus 2 cells each side
    col, row = full.grid.map_to_pixel(win.grid.x0 + 0.025, win.grid.y0 - 0.025)
    assert win.u[0, 0] == full.u[int(row), int(col)]
    assert np.allclose(win.bands["speed_std"], 0.07)
    assert np.allclose(win.v, 1.2 * math.cos(math.radians(30.0)), atol=1e-6)
    assert read_velocity_near(path, E0 + 500, N0, E0 + 510, N0 + 1) is None


def test_dem_in_another_crs_is_sampled_at_the_transformed_stations(tmp_path):
    """The same trapezoid DEM written in EPSG:3346 (LKS94) gives the same area."""
    from osgeo import gdal

    from discharge_fixtures import utm34_wkt

    res = 0.1
    src = tmp_path / "dem_utm.tif"
    nx, ny = 162, 100
    x = -2.05 + (np.arange(nx) + 0.5) * res
    z = np.clip(99.0 + np.maximum(np.maximum(4.0 - x, x - 10.0), 0.0) * 0.5, None, 101.0)
    ds = gdal.GetDriverByName("GTiff").Create(str(src), nx, ny, 1, gdal.GDT_Float64)
    ds.SetGeoTransform((E0 - 2.05, res, 0, N0 + 10.0, 0, -res))
    ds.SetProjection(utm34_wkt())
    ds.GetRasterBand(1).WriteArray(np.tile(z, (ny, 1)))
    ds = None
    lks = tmp_path / "dem_lks.tif"
    gdal.Warp(str(lks), str(src), dstSRS="EPSG:3346", xRes=0.02, yRes=0.02, resampleAlg="bilinear")
    vel = rectangular_channel(tmp_path / "v.tif")
    r = gauge(vel, RECT_LINE, BedSource(dem=str(lks), crs_wkt=utm34_wkt()))
    # warping resamples the banks' kinks: area within 0.5 % of 8 m2
    assert r.area == pytest.approx(8.0, rel=5e-3)
    assert r.width == pytest.approx(10.0, abs=0.02)
