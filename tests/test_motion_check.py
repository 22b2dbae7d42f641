"""The motion check (issue 23): every method's result is compared with how far the water surface moves.

The calm survey of the issue (``syntheticsurvey PRESET=1 SEED=7``: 0.2 m/s at 30 fps and 0.015 m/px, the bed
visible through calm clear water) read 0.012 m/s with LSPIV where the truth is 0.228, and 0.114 with DIS, with
no warning. Here the same preset and seed on a narrower reach and a smaller picture (640 x 400 px, 3 s; the
water looks the same in pixels: tracer sizes, bed, 0.55 px per frame) reproduce the failure at the stride the
issue used (5), and show what the defaults (FRAME_STRIDE 0, auto) now do.
"""

import json
import os

import numpy as np
import pytest

from riverflow.engine.progress import Progress
from riverflow.engine.velocity import run as velocity_run
from riverflow.engine.velocity.run import estimate_velocity, motion_messages
from riverflow.engine.velocity.stride import MotionProbe
from velocity_fixtures import moving_frames, write_stack

CALM_NARROW = dict(image_width=640, image_height=400, duration=3.0, width=3.0, gcp_size=0.3, reach_length=20.0,
                   meander_amplitude=0.4, meander_wavelength=18.0, bank_width=3.0)


@pytest.fixture(scope="module")
def calm_stack(tmp_path_factory):
    """The calm survey, seed 7, narrowed: a 390 x 315 px gray frame stack over the middle of the water."""
    from riverflow.engine.georeference.run import georeference_video
    from riverflow.engine.synthetic.survey import create_survey

    folder = str(tmp_path_factory.mktemp("calm") / "calm_7")
    create_survey(folder, preset="calm", seed=7, **CALM_NARROW)
    meta = json.load(open(os.path.join(folder, "survey.json")))
    x0, y0, x1, y1 = meta["recommended_extent"]
    cx, cy, hw, hh = (x0 + x1) / 2, (y0 + y1) / 2, 0.275 * (x1 - x0), 0.275 * (y1 - y0)
    stack = os.path.join(folder, "frames.tif")
    georeference_video(os.path.join(folder, "video.mp4"), os.path.join(folder, "gcps.csv"), stack,
                       camera_path=os.path.join(folder, "camera.json"), water_level=meta["water_level"],
                       resolution=meta["recommended_resolution"], extent=(cx - hw, cy - hh, cx + hw, cy + hh),
                       grayscale=True)
    return folder, stack


def along_flow_ratio(velocity_path, truth_path):
    """Median over the cells of (velocity along the true direction) / true speed."""
    from osgeo import gdal

    from riverflow.engine.geotiff import read_velocity_raster

    v = read_velocity_raster(velocity_path)
    g = v.grid
    truth = gdal.Warp("", truth_path, format="MEM", xRes=g.res, yRes=g.res, resampleAlg="bilinear",
                      outputBounds=(g.x0, g.y0 - g.res * g.height, g.x0 + g.res * g.width, g.y0))
    tu, tv = (truth.GetRasterBand(b).ReadAsArray() for b in (1, 2))
    nodata = truth.GetRasterBand(1).GetNoDataValue()
    ts = np.hypot(tu, tv)
    ok = (tu != nodata) & (ts > 0.02) & np.isfinite(v.u) & np.isfinite(v.v)
    return float(np.median((v.u[ok] * tu[ok] + v.v[ok] * tv[ok]) / ts[ok] ** 2))


def water_mask(folder, stack):
    """The survey's water polygon on the stack's grid (the model's water_mask)."""
    from osgeo import ogr

    from riverflow.engine.geotiff import read_grid
    from riverflow.engine.velocity.water_mask import rasterize_polygons

    ds = ogr.Open(os.path.join(folder, "areas.gpkg"))
    wkts = [f.GetGeometryRef().ExportToWkt() for f in ds.GetLayerByName("water")]
    return rasterize_polygons(read_grid(stack), wkts)


def run(stack, method, stride, tmp_path):
    logs = []
    out = str(tmp_path / f"{method}_{stride}.tif")
    mask = water_mask(os.path.dirname(stack), stack)
    result = estimate_velocity(stack, method, out, frame_stride=stride, mask=mask,
                               progress=Progress(info=logs.append))
    return result, out, logs


@pytest.mark.parametrize("method", ["lspiv", "dis"])
def test_calm_survey_at_the_defaults_reads_within_10_percent_of_the_truth_or_warns(calm_stack, method, tmp_path):
    """FRAME_STRIDE 0 (auto): the probe finds the static pull of the bed at short strides and lengthens the
    stride (11-12 here, ~6-7 px); measured: LSPIV 0.95, DIS 0.96 of the true along-flow speed."""
    folder, stack = calm_stack
    result, out, logs = run(stack, method, 0, tmp_path)
    ratio = along_flow_ratio(out, os.path.join(folder, "true_velocity.tif"))
    warned = [m for m in logs if m.startswith("Warning:") and "does not move with the water" in m]
    assert abs(ratio - 1.0) <= 0.10 or warned, (ratio, logs)
    assert abs(ratio - 1.0) <= 0.10  # and, since the issue, it does read within 10 %
    assert result.frame_stride >= 9  # the 4 px (LSPIV) or 2 px (DIS) target alone would give 7 or 3
    assert result.stride_reason.startswith("auto: ")
    from osgeo import gdal

    meta = gdal.Open(out).GetMetadata()
    assert meta["RIVERFLOW_FRAME_STRIDE"] == str(result.frame_stride)
    assert meta["RIVERFLOW_FRAME_STRIDE_REASON"] == result.stride_reason
    assert "stride" in meta["RIVERFLOW_MOTION_PROBE"]
    assert meta["RIVERFLOW_WARNINGS"] == "\n".join(result.warnings)


@pytest.mark.parametrize("method,at_most", [("lspiv", 0.6), ("dis", 0.75)])
def test_calm_survey_at_the_issues_stride_reads_low_and_says_so(calm_stack, method, at_most, tmp_path):
    """FRAME_STRIDE 5 (the issue's): the bed pulls both methods down (measured: LSPIV 0.37, DIS 0.59 of the
    truth; before the peak-ratio fix LSPIV kept 1 % of its vectors, those locked at 0.1 px); the run says the
    result moves less than the surface, and the stride that would help."""
    folder, stack = calm_stack
    result, out, logs = run(stack, method, 5, tmp_path)
    assert along_flow_ratio(out, os.path.join(folder, "true_velocity.tif")) < at_most
    assert result.motion_ratio < 0.9
    (warning,) = [m for m in logs if m.startswith("Warning: the result moves")]
    assert "does not move with the water" in warning and "% low" in warning
    assert any(m.startswith("Warning: at FRAME_STRIDE 5 the quick DIS probe reads") for m in logs)
    assert warning in result.warnings


class _Readings:
    """A stand-in probe tile: DIS readings from a formula of the stride."""

    def __init__(self, reading):
        self.displacement = reading
        self.water = None


def test_a_displacement_that_does_not_grow_with_the_stride_is_frozen():
    """Surface motion of 0.5 px per frame reads 1.0 px at stride 2 and 2.0 px at stride 4 (scaling 1); a lock
    onto the bed reads 0.30 px at both (scaling 0.5)."""
    moving = MotionProbe(_Readings(lambda s: 0.5 * s), (2, 4), (1.0, 2.0))
    assert moving.scaling == pytest.approx(1.0) and not moving.frozen
    assert moving.per_frame == pytest.approx(0.5) and moving.expected(10) == pytest.approx(5.0)
    assert moving.pull_share(10) == pytest.approx(0.0)
    locked = MotionProbe(_Readings(lambda s: 0.3), (2, 4), (0.3, 0.3))
    assert locked.scaling == pytest.approx(0.5) and locked.frozen
    assert velocity_run.frozen_message(locked).startswith("Warning: the texture in view moves hardly further")


def test_a_static_pull_that_weighs_less_at_longer_strides_lengthens_the_auto_stride():
    """0.5 px per frame, every reading 0.8 px short (a fixed pull): the probe's long stride (20: 9.2 px) gives
    0.46 px per frame. DIS aims at 2 px (stride 4), where it reads 1.2 of 1.84 px (35 % less), and is
    lengthened by halves, 6 (20 %), 9 (11 %), to 14 (4 %, 6.4 px, within the 8 px DIS reads well)."""
    from riverflow.engine.velocity.stride import choose_stride

    probe = MotionProbe(_Readings(lambda s: 0.5 * s - 0.8), (10, 20), (4.2, 9.2))
    assert probe.per_frame == pytest.approx(0.46)
    stride, reason = choose_stride(probe, 2.0, 200, 2, 8.0)
    assert stride == 14 and probe.pull_share(14) <= 0.10
    assert "something static pulled it down" in reason
    # a method that reads at most 4 px per stride stops where the next step would pass it
    stride, _ = choose_stride(probe, 2.0, 200, 2, 4.0)
    assert stride == 6


class _FastReadings(_Readings):
    """A stand-in probe tile whose fast water (the probe's 90th percentile) moves ``fast`` x the median."""

    def __init__(self, per_frame, fast):
        super().__init__(lambda s: per_frame * s)
        self.fast = {s: fast * per_frame * s for s in range(1, 64)}


def test_the_auto_stride_keeps_the_fast_water_within_what_the_method_reads_well():
    """Navizence-like white water: 1.1 px per frame over the water, 2.5 px in its fastest tenth. Aiming the
    median at 3 px asks for stride 3, where that tenth would move 7.5 px; a method reading up to 5.3 px
    (the bundled network's 8 px at NETWORK_SCALE 1.5) gets stride 2 (5.0 px), and says why. Where the fast
    water is slow enough, or unmeasured, the median's stride stands."""
    from riverflow.engine.velocity.stride import choose_stride

    probe = MotionProbe(_FastReadings(1.1, 2.5 / 1.1), (3, 6), (3.3, 6.6))
    assert probe.fast_per_frame == pytest.approx(2.5)
    stride, reason = choose_stride(probe, 3.0, 100, 6, 8.0 / 1.5)
    assert stride == 2 and "fastest 10 % of the water moves about 5.0 px per stride" in reason
    assert choose_stride(probe, 3.0, 100, 6, 8.0)[0] == 3  # 7.5 px is within 8
    unmeasured = MotionProbe(_Readings(lambda s: 1.1 * s), (3, 6), (3.3, 6.6))
    assert unmeasured.fast_per_frame != unmeasured.fast_per_frame  # NaN
    assert choose_stride(unmeasured, 3.0, 100, 6, 8.0 / 1.5)[0] == 3
    # never below stride 1, however fast
    assert choose_stride(MotionProbe(_FastReadings(3.0, 4.0), (1, 2), (3.0, 6.0)), 3.0, 100, 6, 5.3)[0] == 1


def test_a_networks_trained_range_counts_in_the_pixels_it_sees():
    """The bundled weights learnt up to 8 px per stride; at NETWORK_SCALE 1.5 they see each stack pixel as
    1.5, so FRAME_STRIDE auto keeps them within 5.3 stack px; a classical method keeps its own limit."""
    from types import SimpleNamespace

    from riverflow.models.flow_methods import SHIPPED_TRAINED_DISPLACEMENT

    network = SimpleNamespace(trained_displacement=SHIPPED_TRAINED_DISPLACEMENT, scale=1.5, largest_displacement=8.0)
    assert velocity_run._largest_displacement(network) == pytest.approx(8.0 / 1.5)
    assert velocity_run._largest_displacement(SimpleNamespace(trained_displacement=None, largest_displacement=8.0)) == 8.0


def test_the_motion_warning_speaks_of_the_water_and_says_what_to_try():
    probe = MotionProbe(_Readings(lambda s: 0.44 * s), (5, 10), (2.2, 4.4))
    ok = motion_messages(1.02, probe, 5, "LSPIV")
    assert len(ok) == 1 and ok[0].startswith("Motion check: LSPIV moves 2.24 px per stride")
    line, warning = motion_messages(0.13 / 2.2, probe, 5, "LSPIV")
    assert warning.startswith("Warning: the result moves 0.13 px per stride where the surface moves about 2.20 px")
    assert "does not move with the water" in warning and "FRAME_STRIDE 0 (auto)" in warning


class _RawReadings(_Readings):
    """A stand-in probe tile that read the frames as they are (no temporal background)."""

    raw = True


def test_a_probe_pulled_low_itself_makes_the_motion_check_a_bound():
    """A probe on raw frames whose reading grows faster than the stride (2.0 px at stride 5, 4.6 at 10:
    15 % faster) is pulled low itself: a result 1.30 times its reading read *up to* 30 % high, one 0.5
    times it *at least* 50 % low. A probe that removed the background keeps its plain verdicts."""
    pulled = MotionProbe(_RawReadings(lambda s: 0.46 * s), (5, 10), (2.0, 4.6))
    assert pulled.pulled and pulled.scaling == pytest.approx(1.15)
    _, high = motion_messages(1.30, pulled, 5, "DIS")
    assert "read up to 30 % high" in high and "The probe itself reads low on these frames" in high
    assert "grew 15 % faster than the stride" in high and "Do not use it" not in high
    _, low = motion_messages(0.5, pulled, 5, "DIS")
    assert "read at least 50 % low" in low
    plain = MotionProbe(_Readings(lambda s: 0.46 * s), (5, 10), (2.0, 4.6))  # background removed
    assert not plain.pulled
    _, high = motion_messages(1.30, plain, 5, "DIS")
    assert "read about 30 % high. Do not use it for a discharge" in high
    steady = MotionProbe(_RawReadings(lambda s: 0.44 * s), (5, 10), (2.2, 4.4))  # grows with the stride
    assert not steady.pulled


def test_on_a_short_clip_over_a_static_bed_the_stated_bound_holds(tmp_path):
    """0.2 px per frame east seen through a 40 % static bed, 40 frames: the pattern travels 8 px, too little
    for the probe's temporal background, and the bed pulls the probe's raw reading (stride 15 / 30: it grows
    faster than the stride). DIS at stride 10 after its median background reads 1.26 of the truth (the
    median still holds part of the pattern); the check says up to 36 % high and that the probe reads low:
    the true excess lies within the bound it states."""
    import re

    from velocity_fixtures import texture

    from riverflow.engine.geotiff import read_velocity_raster

    bed = texture((128, 128), seed=5, grain=2.0)
    write_stack(tmp_path / "s.tif", moving_frames((128, 128), 40, 0.2, 0.0, seed=3, static=bed, static_weight=0.4),
                res=0.01, fps=25.0)
    logs = []
    res = estimate_velocity(str(tmp_path / "s.tif"), "dis", str(tmp_path / "v.tif"), frame_stride=10,
                            progress=Progress(info=logs.append))
    truth = 0.2 * 0.01 * 25.0
    excess = float(np.nanmedian(read_velocity_raster(str(tmp_path / "v.tif")).u)) / truth - 1.0
    (warning,) = [m for m in logs if m.startswith("Warning: the result moves")]
    assert "The probe itself reads low on these frames" in warning
    bound = float(re.search(r"read up to (\d+) % high", warning).group(1)) / 100.0
    assert res.motion_ratio == pytest.approx(1.0 + bound, abs=0.006)
    assert 0.15 < excess <= bound  # it does read high, and by no more than the check says


def test_a_texture_moving_with_the_water_passes_the_check_at_any_given_stride(tmp_path):
    """1.0 px per frame east, background none: stride 3 reads 3 px, as the probe; no warning."""
    write_stack(tmp_path / "s.tif", moving_frames((128, 128), 30, 1.0, 0.0, seed=5), res=0.01, fps=25.0)
    logs = []
    res = estimate_velocity(str(tmp_path / "s.tif"), "dis", str(tmp_path / "v.tif"), frame_stride=3,
                            background="none", progress=Progress(info=logs.append))
    assert res.motion_ratio == pytest.approx(1.0, abs=0.05)
    assert not [m for m in logs if m.startswith("Warning")], logs
