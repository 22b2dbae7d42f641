"""riverflow:estimatevelocity: known-answer tests on frame stacks with exact motion.

Truth: a texture moved by a known displacement per stack frame
(``velocity_fixtures``); pixels to m/s by Eq. 10, ``u = dx*R/dT``,
``v = -dy*R/dT``, ``dT = stride/fps``.
"""

import os
import sys
import types
import warnings

import numpy as np
import pytest

from riverflow.engine.errors import RiverFlowError
from riverflow.engine.geotiff import read_velocity_raster
from riverflow.engine.velocity import lspiv, tiling
from riverflow.engine.velocity.run import estimate_velocity
import riverflow.models.flow_methods  # noqa: E402,F401 (registers MF-RAFT and RAFT with the engine)
from riverflow.engine.velocity.vectors import azimuth, vector_points
from riverflow.engine.units import pixels_to_velocity
from riverflow.engine.velocity.windows import combine_windows, nanmedian_over_windows, time_windows

from velocity_fixtures import (C2_WEIGHTS, best_whole_pixel_shift, median_epe_against_truth, moving_frames,
                               shear_field, synthetic_survey_stack, texture, write_stack)

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


# ---------------------------------------------------------------- Eq. 10, windows

def test_eq10_one_pixel_at_0012_m_per_px_and_017_s_is_00706_m_per_s():
    u, v = pixels_to_velocity(1.0, 0.0, 0.012, 0.17)
    assert u == pytest.approx(0.0706, abs=5e-5)
    # dy down (south) is a negative north component
    u, v = pixels_to_velocity(0.0, 2.0, 0.01, 0.2)
    assert (u, v) == (0.0, pytest.approx(-0.1))


def test_windows_cover_the_stack_and_say_how_many_frames_one_needs():
    assert time_windows(46, 10, 5) == [tuple(range(0, 46, 5))]
    assert time_windows(31, 2, 5) == [(0, 5), (5, 10), (10, 15), (15, 20), (20, 25), (25, 30)]
    with pytest.raises(RiverFlowError, match=r"needs 46 frames"):
        time_windows(45, 10, 5)


def test_median_over_windows_ignores_one_spoilt_window_and_reports_spread():
    good = np.ones((4, 2, 3, 3), dtype=np.float32)
    good[:, 1] = 0.0
    good[3] = 50.0  # one window ruined by glare
    good[2, :, 0, 0] = np.nan
    dx, dy, std, valid = combine_windows(good)
    assert np.allclose(dx, 1.0) and np.allclose(dy, 0.0)
    assert valid[0, 0] == pytest.approx(0.75) and valid[1, 1] == 1.0
    assert std[1, 1] == pytest.approx(np.std([1, 1, 1, np.hypot(50, 50)]), rel=1e-5)


@pytest.mark.parametrize("windows", [1, 2, 5, 24])
def test_the_median_over_windows_is_numpys_nanmedian_bit_for_bit(windows):
    """The fast median gives NumPy's nanmedian's bits: odd and even counts of finite values, cells
    with none (NaN), infinities, ties, float32 and float64. (A zero may come out with the other sign
    where windows hold both -0.0 and 0.0, which sort as equals: the ties row has such cells.)"""
    rng = np.random.default_rng(windows)
    for dtype in (np.float32, np.float64):
        a = rng.standard_normal((windows, 2, 40, 30)).astype(dtype)
        a[rng.random(a.shape) < 0.3] = np.nan
        a[:, :, :4, :4] = np.nan  # no window gives a value
        a[: (windows + 1) // 2, :, 5, 5] = np.inf
        a[:, :, 6, 6] = 0.25  # every window the same
        a[:, :, 7, :] = np.round(a[:, :, 7, :])  # ties
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            expected = np.nanmedian(a, axis=0)
        got = nanmedian_over_windows(a)
        assert got.dtype == expected.dtype and got.shape == expected.shape
        assert np.array_equal(np.isnan(got), np.isnan(expected))
        nonzero = ~np.isnan(expected) & (expected != 0)
        assert np.array_equal(got[nonzero].view(np.uint8), expected[nonzero].view(np.uint8))
        assert (got[expected == 0] == 0).all()
        assert np.isnan(got[:, :4, :4]).all() and (got[:, 6, 6] == dtype(0.25)).all()


def test_azimuth_is_clockwise_from_north_towards():
    assert azimuth(np.array([0.0, 1.0, 0.0, -1.0]), np.array([1.0, 0.0, -1.0, 0.0])).tolist() == [0, 90, 180, 270]


# ---------------------------------------------------------------- methods on known motion

# m/s: 0.003 = 0.025 px per stride; LSPIV's Gaussian peak fit has a peak-locking bias of ~0.03 px;
# DIS (same MEDIUM preset parameters): OpenCV 4.6 (Debian 12) reads u 0.2891, v 0.1776, OpenCV 4.10
# (Debian 13, unstable) 0.2910 and 0.1753, 0.039 px per stride off in v: 0.005 (0.042 px) holds both
@pytest.mark.parametrize("method,tol", [("farneback", 0.003), ("dis", 0.005), ("lspiv", 0.005)])
def test_uniform_subpixel_shift_gives_eq10_velocity(tmp_path, method, tol):
    """0.8 px right and 0.5 px up per frame, stride 3 at 30 fps, 0.012 m/px:
    u = 0.8*3*0.012/0.1 = 0.288 m/s, v = +0.5*3*0.012/0.1 = 0.180 m/s."""
    frames = moving_frames((128, 160), 13, 0.8, -0.5)
    write_stack(tmp_path / "s.tif", frames, res=0.012, fps=30.0)
    res = estimate_velocity(str(tmp_path / "s.tif"), method, str(tmp_path / "v.tif"), frame_stride=3,
                            background="none")
    vel = read_velocity_raster(str(tmp_path / "v.tif"))
    assert res.windows == 4 and res.dt == pytest.approx(0.1)
    inner = (slice(24, -24), slice(24, -24))
    assert np.nanmedian(vel.u[inner]) == pytest.approx(0.288, abs=tol)
    assert np.nanmedian(vel.v[inner]) == pytest.approx(0.180, abs=tol)
    assert vel.metadata["RIVERFLOW_DT"] == repr(0.1)


# honest bounds on the mean end-point error (px per stride) for a 0.9..3.6 px/stride channel
# profile (measured: Farneback 0.034, DIS 0.046, LSPIV 0.081 px)
FIELD_BOUNDS = {"farneback": 0.06, "dis": 0.07, "lspiv": 0.12}


@pytest.mark.parametrize("method", sorted(FIELD_BOUNDS))
def test_each_classical_method_recovers_a_smooth_channel_profile(tmp_path, method):
    shape, stride, fps, res = (192, 256), 3, 25.0, 0.01
    dx, dy = shear_field(shape)
    write_stack(tmp_path / "s.tif", moving_frames(shape, 16, dx, dy), res=res, fps=fps)
    estimate_velocity(str(tmp_path / "s.tif"), method, str(tmp_path / "v.tif"), frame_stride=stride,
                      background="none")
    vel = read_velocity_raster(str(tmp_path / "v.tif"))
    dt = stride / fps
    epe_px = np.hypot(vel.u - dx * stride * res / dt, vel.v + dy * stride * res / dt) * dt / res
    inner = epe_px[20:-20, 20:-20]
    assert np.isfinite(inner).mean() > 0.9
    assert np.nanmean(inner) < FIELD_BOUNDS[method]
    # the profile is there: mid-channel runs about 4x faster than the edges (1.2 vs 0.3 px/frame)
    speed = np.hypot(vel.u, vel.v)
    assert np.nanmedian(speed[90:102, 122:134]) == pytest.approx(1.2 * 3 * res / dt, rel=0.05)


def test_background_subtraction_removes_a_static_bed_that_pulls_speed_to_zero(tmp_path):
    """Texture moving 1 px/frame seen through 60 % static bed: without subtraction
    Farneback reports about a third of the speed; with the temporal median, within 1 %."""
    bed = texture((128, 128), seed=5, grain=2.0)
    write_stack(tmp_path / "s.tif", moving_frames((128, 128), 41, 1.0, 0.0, static=bed, static_weight=0.6))
    got = {}
    for background in ("none", "median"):
        estimate_velocity(str(tmp_path / "s.tif"), "farneback", str(tmp_path / f"{background}.tif"),
                          frame_stride=2, background=background)
        vel = read_velocity_raster(str(tmp_path / f"{background}.tif"))
        got[background] = np.nanmedian(vel.u[16:-16, 16:-16]) * (2 / 25.0) / 0.01  # px per stride
    assert got["none"] < 1.0
    assert got["median"] == pytest.approx(2.0, abs=0.02)


def test_lspiv_gaussian_peak_fit_recovers_fraction_of_a_pixel():
    frames = moving_frames((160, 160), 2, 2.3, -1.7)
    flow = lspiv.correlate_window(frames)
    assert np.nanmedian(flow[0]) == pytest.approx(2.3, abs=0.05)
    assert np.nanmedian(flow[1]) == pytest.approx(-1.7, abs=0.05)


def test_median_test_rejects_a_planted_outlier_and_keeps_a_smooth_gradient():
    dx = np.tile(np.linspace(0.0, 2.0, 9), (9, 1))
    dy = np.zeros_like(dx)
    dx[4, 4] += 3.0
    out = lspiv.normalised_median_outliers(dx, dy)
    # on the grid's edge a gradient looks one-sided to the test (as in every PIV code): interior only
    assert out[4, 4] and out[1:-1, 1:-1].sum() == 1


# ---------------------------------------------------------------- space: tiles, mask, nodata

def test_tiles_cover_the_raster_with_full_size_tiles_and_blend_weights_sum_positive():
    tiles = tiling.plan_tiles((300, 700), 256, 64)
    assert {(t.rows, t.cols) for t in tiles} == {(256, 256)}
    cover = np.zeros((300, 700))
    blender = tiling.TileBlender((300, 700), ["a"], 64)
    for t in tiles:
        cover[t.slices] += tiling.blend_weights(t, 64)
        blender.add(t, {"a": np.full((t.rows, t.cols), 3.0)})
    assert cover.min() > 0.2
    assert np.allclose(blender.result("a"), 3.0)


def test_tiling_gives_the_one_tile_result_and_a_uniform_flow_shows_no_seam(tmp_path):
    frames = moving_frames((200, 240), 7, 1.3, 0.6)
    write_stack(tmp_path / "s.tif", frames)
    vel = {}
    for tile_size, overlap in ((256, 32), (96, 32), (96, 0)):
        estimate_velocity(str(tmp_path / "s.tif"), "farneback", str(tmp_path / f"t{tile_size}_{overlap}.tif"),
                          frame_stride=2, background="none", tile_size=tile_size, tile_overlap=overlap)
        vel[tile_size, overlap] = read_velocity_raster(str(tmp_path / f"t{tile_size}_{overlap}.tif"))
    one, many = vel[256, 32], vel[96, 32]
    inner = (slice(8, -8), slice(8, -8))
    # same result where both fit: within 0.003 m/s (0.024 px per stride) everywhere inside
    assert np.nanmax(np.abs(many.u - one.u)[inner]) < 0.003
    assert np.nanmax(np.abs(many.v - one.v)[inner]) < 0.003

    def largest_jump(raster):  # between neighbouring columns of the mean u profile (m/s)
        return np.abs(np.diff(np.nanmean(raster.u[inner], axis=0))).max()

    # no seam: blended tiles (boundaries at columns 64..176) are as smooth as one tile (measured 0.0007 vs
    # 0.0006 m/s), while abutting tiles without overlap show their seams (measured 0.0043 m/s)
    assert largest_jump(many) < max(1.5 * largest_jump(one), 0.001)
    assert largest_jump(vel[96, 0]) > 3 * largest_jump(many)
    assert np.nanmean(many.u[inner]) == pytest.approx(1.3 * 2 * 0.01 / (2 / 25.0), rel=0.02)


def test_mask_limits_output_and_skips_tiles_without_water(tmp_path):
    frames = moving_frames((128, 384), 5, 1.0, 0.0)
    write_stack(tmp_path / "s.tif", frames)
    mask = np.zeros((128, 384), dtype=bool)
    mask[20:100, 10:100] = True
    res = estimate_velocity(str(tmp_path / "s.tif"), "dis", str(tmp_path / "v.tif"), frame_stride=2,
                            background="none", mask=mask, tile_size=128, tile_overlap=16)
    vel = read_velocity_raster(str(tmp_path / "v.tif"))
    assert np.isfinite(vel.u[mask]).all() and not np.isfinite(vel.u[~mask]).any()
    assert res.tiles == 1  # 4 tiles across (starts 0, 112, 224, 256), only the first holds water
    assert np.nanmedian(vel.u) == pytest.approx(0.25, rel=0.01)
    xs, ys = res.vectors["x"], res.vectors["y"]
    col, row = vel.grid.map_to_pixel(xs, ys)
    assert mask[row.astype(int), col.astype(int)].all() and len(xs) > 0


def test_nodata_in_gives_nodata_out(tmp_path):
    frames = moving_frames((128, 160), 5, 1.0, 0.5)
    frames[:, :, :40] = 0  # outside the ortho footprint, as georeferencing writes it
    write_stack(tmp_path / "s.tif", frames, nodata=0)
    estimate_velocity(str(tmp_path / "s.tif"), "farneback", str(tmp_path / "v.tif"), frame_stride=2,
                      background="none")
    vel = read_velocity_raster(str(tmp_path / "v.tif"))
    assert not np.isfinite(vel.u[:, :40]).any()
    assert np.isfinite(vel.u[:, 40:]).all()
    assert np.nanmedian(vel.u[:, 70:]) == pytest.approx(0.25, rel=0.02)


def test_an_undeclared_black_fill_is_warned_about(tmp_path):
    """A stack written by another tool, 0 outside the view but no nodata declared: the fill
    counts as data (nothing is guessed away), and the log says how much and what to do."""
    from riverflow.engine.progress import Progress

    def fill_warnings(frames, **kw):
        write_stack(tmp_path / "s.tif", frames, **kw)
        infos = []
        estimate_velocity(str(tmp_path / "s.tif"), "farneback", str(tmp_path / "v.tif"), frame_stride=2,
                          background="none", progress=Progress(info=infos.append))
        return [m for m in infos if "declares no nodata" in m]

    frames = moving_frames((128, 160), 5, 1.0, 0.5)
    assert fill_warnings(frames) == []  # no black fill: nothing to say
    frames[:, :, :40] = 0  # a quarter of the columns
    (warning,) = fill_warnings(frames)
    assert "25.0 %" in warning and "gdal_edit.py -a_nodata 0" in warning and "MASK" in warning
    assert fill_warnings(frames, nodata=0) == []  # declared: it is nodata, as test_nodata_in_gives_nodata_out


def test_displacement_advice_names_the_stride_that_fits_the_method():
    from riverflow.engine.velocity.run import displacement_advice as advice_of
    from riverflow.models.flow_methods import SHIPPED_TRAINED_DISPLACEMENT

    def displacement_advice(method, dx, dy, stride, search=None, bundled_weights=True):
        """The advice a run of ``method`` gives (the networks with the shipped weights' range)."""
        trained = SHIPPED_TRAINED_DISPLACEMENT if method in ("mf-raft", "raft") and bundled_weights else None
        return advice_of(dx, dy, stride, trained, search if method == "lspiv" else None)

    def advice(method, dx, stride=1, dy=0.0, search=None):
        dx = np.full((20, 20), dx, dtype=np.float64)
        dx[0, :5] = np.nan  # no flow found there: ignored
        return displacement_advice(method, dx, np.full((20, 20), dy), stride, search)

    assert advice("mf-raft", 1.4) == ["Displacement per stride over the water: median 1.40 px, "
                                      "95th percentile 1.40 px."]
    # 0.1 px per stride: 30 strides give the 3 px the networks read best
    (_, low) = advice("mf-raft", 0.1)
    assert "below the 0.3 px" in low and "Raise FRAME_STRIDE (about 30 would give 3 px" in low
    (_, high) = advice("raft", 10.0, stride=5)
    assert "beyond the 8 px" in high and "Lower FRAME_STRIDE (about 4)" in high
    # the range is in the pixels the network sees: at NETWORK_SCALE 1.5, 6 stack px are 9 of its pixels
    assert len(advice_of(np.full((4, 4), 6.0), np.zeros((4, 4)), 2, SHIPPED_TRAINED_DISPLACEMENT)) == 1
    (_, seen) = advice_of(np.full((4, 4), 6.0), np.zeros((4, 4)), 2, SHIPPED_TRAINED_DISPLACEMENT, scale=1.5)
    assert "beyond the 8 px" in seen and "5.3 px of this stack at NETWORK_SCALE 1.5" in seen
    assert "Lower FRAME_STRIDE (about 1)" in seen
    # the range is the shipped weights': other weights get the report only
    assert len(displacement_advice("mf-raft", np.full((4, 4), 0.1), np.zeros((4, 4)), 1,
                                   bundled_weights=False)) == 1
    # the classical methods have no training range
    assert len(advice("farneback", 0.1)) == len(advice("dis", 10.0)) == 1
    # LSPIV: the search area bounds each component: 7 px of 8 warns, 3 px or a 5/5 diagonal (7.1 px) does not
    (_, lspiv_warning) = advice("lspiv", 7.0, search=8)
    assert "7.0 px per stride along x or y" in lspiv_warning and "Raise PIV_SEARCH" in lspiv_warning
    assert len(advice("lspiv", 3.0, search=8)) == len(advice("lspiv", 5.0, dy=5.0, search=8)) == 1
    assert displacement_advice("mf-raft", np.full((3, 3), np.nan), np.full((3, 3), np.nan), 1) == []


def test_the_log_reports_the_displacement_found_over_the_water(tmp_path):
    """A uniform 1.0 px / frame shift read by Farneback at stride 2: 2.00 px per stride in the log."""
    from riverflow.engine.progress import Progress

    write_stack(tmp_path / "s.tif", moving_frames((96, 128), 5, 1.0, 0.0))
    infos = []
    estimate_velocity(str(tmp_path / "s.tif"), "farneback", str(tmp_path / "v.tif"), frame_stride=2,
                      background="none", progress=Progress(info=infos.append))
    (line,) = [m for m in infos if m.startswith("Displacement per stride")]
    assert "median 2.00 px" in line and "over the whole stack (no MASK)" in line, line


def test_the_training_range_warning_is_for_the_shipped_weights_only(tmp_path):
    pytest.importorskip("torch")
    import shutil

    from riverflow.models.flow_methods import NetworkFlow
    from riverflow.models.inference import default_model_path

    if not os.path.isfile(default_model_path() or ""):
        pytest.skip("bundled MF-RAFT weights not in this checkout")
    assert NetworkFlow(None, "cpu", 12).shipped and NetworkFlow(None, "cpu", 12, pairwise=True).shipped
    assert NetworkFlow(default_model_path(), "cpu", 12).shipped
    mine = shutil.copy(default_model_path(), tmp_path / "mine.safetensors")  # same bytes, a user's file
    assert not NetworkFlow(str(mine), "cpu", 12).shipped


def test_a_stack_of_one_window_says_its_speed_std_is_empty_and_how_to_get_two(tmp_path):
    """5 frames, pairs at stride 3: windows start every 3 frames, one fits (frames 0, 3); two need
    1 + 2 x 3 = 7 frames, or stride (5 - 1) // 2 = 2. The speed_std band is then nodata."""
    from riverflow.engine.progress import Progress

    write_stack(tmp_path / "s.tif", moving_frames((64, 96), 5, 1.0, 0.0))
    infos = []
    res = estimate_velocity(str(tmp_path / "s.tif"), "farneback", str(tmp_path / "v.tif"), frame_stride=3,
                            background="none", progress=Progress(info=infos.append))
    assert res.windows == 1
    (line,) = [m for m in infos if "one time window only" in m]
    assert "at least 7 frames" in line and "FRAME_STRIDE 2 or less" in line, line
    assert np.isnan(read_velocity_raster(str(tmp_path / "v.tif")).bands["speed_std"]).all()
    # with two windows there is no such line
    infos.clear()
    estimate_velocity(str(tmp_path / "s.tif"), "farneback", str(tmp_path / "v2.tif"), frame_stride=2,
                      background="none", progress=Progress(info=infos.append))
    assert not [m for m in infos if "one time window only" in m]


def test_vector_points_sit_on_the_spacing_grid_with_block_means():
    from riverflow.engine.geotiff import Grid

    grid = Grid(0.0, 10.0, 0.1, 20, 10)
    u = np.full((10, 20), 0.3)
    v = np.full((10, 20), -0.4)
    u[:, 10:] = np.nan
    pts = vector_points(grid, u, v, spacing=0.5)
    assert len(pts["x"]) == 2 * 2  # 5x5-cell blocks over the valid left half
    assert np.allclose(pts["speed"], 0.5) and np.allclose(pts["direction"], 180 - np.degrees(np.arctan(0.75)))
    assert sorted(set(np.round(pts["x"], 6))) == [0.25, 0.75]


def test_cancel_stops_between_windows_and_leaves_no_file(tmp_path):
    from riverflow.engine.errors import Cancelled
    from riverflow.engine.progress import Progress

    write_stack(tmp_path / "s.tif", moving_frames((128, 128), 21, 1.0, 0.0))
    seen = []
    progress = Progress(lambda pct, msg: seen.append(pct), lambda: len(seen) >= 3)
    with pytest.raises(Cancelled):
        estimate_velocity(str(tmp_path / "s.tif"), "dis", str(tmp_path / "v.tif"), frame_stride=1,
                          tile_size=64, tile_overlap=8, progress=progress)
    # 9 tiles x (background + 20 windows) = 189 steps: cancelled at step 3 of them
    assert len(seen) == 3 and max(seen) < 2.0
    assert os.listdir(tmp_path) == ["s.tif"]


# ---------------------------------------------------------------- bad input

def test_stack_without_fps_asks_for_fps(tmp_path):
    write_stack(tmp_path / "s.tif", moving_frames((64, 64), 3, 1.0, 0.0), with_fps=False)
    with pytest.raises(RiverFlowError, match="Give FPS"):
        estimate_velocity(str(tmp_path / "s.tif"), "dis", str(tmp_path / "v.tif"), frame_stride=1)
    res = estimate_velocity(str(tmp_path / "s.tif"), "dis", str(tmp_path / "v.tif"), frame_stride=1, fps=10.0,
                            background="none")
    assert res.dt == pytest.approx(0.1)


def test_too_few_frames_says_how_many_are_needed(tmp_path):
    write_stack(tmp_path / "s.tif", moving_frames((64, 64), 8, 1.0, 0.0))
    with pytest.raises(RiverFlowError, match=r"has 8 frames.*needs 11 frames"):
        estimate_velocity(str(tmp_path / "s.tif"), "farneback", str(tmp_path / "v.tif"), frame_stride=5,
                          sequence_length=3)
    assert not os.path.exists(tmp_path / "v.tif")


def test_mask_that_does_not_overlap_is_refused(tmp_path):
    write_stack(tmp_path / "s.tif", moving_frames((64, 64), 3, 1.0, 0.0))
    with pytest.raises(RiverFlowError, match="do not overlap"):
        estimate_velocity(str(tmp_path / "s.tif"), "dis", str(tmp_path / "v.tif"), frame_stride=1,
                          mask=np.zeros((64, 64), dtype=bool))


# ---------------------------------------------------------------- MF-RAFT driver (stub network)

@pytest.fixture
def stub_inference(monkeypatch):
    """A stand-in for models.inference with the agreed API; records what it is fed."""
    import torch

    calls = []
    mod = types.ModuleType("riverflow.models.inference")

    def load_model(path=None, device="cpu"):
        ckpt = torch.load(path, map_location="cpu")  # a foreign file fails here, as in the real loader
        if not isinstance(ckpt, dict) or "metadata" not in ckpt:
            raise KeyError("metadata")
        return "net", ckpt["metadata"]

    def predict_flow(model, frames, iterations=12, device="cpu"):
        frames = np.asarray(frames)
        calls.append((frames.shape, float(frames.min()), float(frames.max()), iterations))
        return np.stack([np.full(frames.shape[1:], 1.5), np.full(frames.shape[1:], -0.5)]).astype(np.float32)

    mod.load_model = load_model
    mod.predict_flow = predict_flow
    mod.predict_flows = lambda model, windows, iterations=12, device="cpu", cache=None: [
        predict_flow(model, frames, iterations, device) for frames in windows]
    mod.EncodingCache = lambda: None
    mod.batch_size = lambda height, width: 8
    mod.default_model_path = lambda: ""
    mod.select_device = lambda name="auto": "cpu"
    import riverflow.models as models_pkg

    monkeypatch.setitem(sys.modules, "riverflow.models.inference", mod)
    monkeypatch.setattr(models_pkg, "inference", mod, raising=False)
    return calls


def test_mfraft_feeds_model_length_windows_and_converts_by_eq10(tmp_path, stub_inference):
    import torch

    torch.save({"metadata": {"sequence_length": 4}, "state_dict": {}}, tmp_path / "m.pt")
    write_stack(tmp_path / "s.tif", moving_frames((96, 96), 25, 1.0, 0.0), res=0.02, fps=20.0)
    res = estimate_velocity(str(tmp_path / "s.tif"), "mf-raft", str(tmp_path / "v.tif"),
                            model_path=str(tmp_path / "m.pt"), frame_stride=4, iterations=7, symmetries=1)
    # 25 frames: the networks use every window, one stride apart: (0,4,8,12), (4,...,16), (8,...,20), (12,...,24)
    assert res.sequence_length == 4 and res.windows == 4
    assert [c[0] for c in stub_inference] == [(4, 96, 96)] * 4
    assert all(0 <= c[1] and c[2] <= 255 and c[3] == 7 for c in stub_inference)
    vel = read_velocity_raster(str(tmp_path / "v.tif"))
    assert np.allclose(vel.u, 1.5 * 0.02 / 0.2) and np.allclose(vel.v, 0.5 * 0.02 / 0.2)
    stub_inference.clear()
    estimate_velocity(str(tmp_path / "s.tif"), "RAFT (2 frames)", str(tmp_path / "r.tif"),
                      model_path=str(tmp_path / "m.pt"), frame_stride=4, symmetries=1)
    # pairs one stride apart: 6 windows of 2 frames, each one network call
    assert {c[0] for c in stub_inference} == {(2, 96, 96)} and len(stub_inference) == 6


def test_orientation_averaging_cancels_a_constant_network_bias(tmp_path, stub_inference):
    """The stub answers (1.5, -0.5) px whatever it sees, as a network with a fixed bias would:
    mapped back from the mirror images that is (+-1.5, -+0.5), and the 4- or 8-pass mean is 0."""
    import torch

    torch.save({"metadata": {"sequence_length": 4}, "state_dict": {}}, tmp_path / "m.pt")
    write_stack(tmp_path / "s.tif", moving_frames((64, 96), 13, 1.0, 0.0), res=0.02, fps=20.0)
    for passes, shapes in ((4, {(4, 64, 96)}), (8, {(4, 64, 96), (4, 96, 64)})):
        stub_inference.clear()
        res = estimate_velocity(str(tmp_path / "s.tif"), "mf-raft", str(tmp_path / f"v{passes}.tif"),
                                model_path=str(tmp_path / "m.pt"), frame_stride=4, symmetries=passes)
        assert len(stub_inference) == passes * res.windows and {c[0] for c in stub_inference} == shapes
        vel = read_velocity_raster(str(tmp_path / f"v{passes}.tif"))
        assert np.nanmax(np.abs(vel.u)) < 1e-6 and np.nanmax(np.abs(vel.v)) < 1e-6
        from osgeo import gdal

        assert gdal.Open(str(tmp_path / f"v{passes}.tif")).GetMetadata()["RIVERFLOW_SYMMETRY_PASSES"] == str(passes)


@pytest.mark.parametrize("passes", [1, 4, 8])
def test_orientation_averaging_keeps_the_answer_of_an_orientation_free_matcher(tmp_path, stub_inference,
                                                                            monkeypatch, passes):
    """An estimator that does not care about orientation (the whole-pixel shift that best matches
    frame 1 to frame 0) gives the true shift (2, -1) px per step in every pass, so every average
    gives it too: the mirrors and transposes are mapped back with the right signs and axes."""
    import torch

    from riverflow.models import inference

    # the interior only (8 px margin), where every shift in +-4 px stays inside the frame
    monkeypatch.setattr(inference, "predict_flows",
                        lambda model, windows, iterations=12, device="cpu", cache=None: [
                            best_whole_pixel_shift(frames, reach=4) for frames in windows])
    torch.save({"metadata": {"sequence_length": 3}, "state_dict": {}}, tmp_path / "m.pt")
    write_stack(tmp_path / "s.tif", moving_frames((64, 96), 7, 2.0, -1.0), res=0.02, fps=20.0)
    estimate_velocity(str(tmp_path / "s.tif"), "mf-raft", str(tmp_path / "v.tif"), model_path=str(tmp_path / "m.pt"),
                      frame_stride=1, background="none", contrast=False, symmetries=passes)
    vel = read_velocity_raster(str(tmp_path / "v.tif"))
    # Eq. 10: u = dx R / dT = 2 x 0.02 / 0.05 = 0.8 m/s; v = -dy R / dT = 0.4 m/s
    assert np.nanmedian(vel.u) == pytest.approx(0.8, abs=0.01)
    assert np.nanmedian(vel.v) == pytest.approx(0.4, abs=0.01)


def test_unknown_orientation_averaging_is_refused(tmp_path, stub_inference):
    import torch

    torch.save({"metadata": {"sequence_length": 3}, "state_dict": {}}, tmp_path / "m.pt")
    write_stack(tmp_path / "s.tif", moving_frames((64, 64), 7, 1.0, 0.0), res=0.02, fps=20.0)
    with pytest.raises(RiverFlowError, match="Orientation averaging with 3 passes is not offered; choose 1, 4 or 8"):
        estimate_velocity(str(tmp_path / "s.tif"), "mf-raft", str(tmp_path / "v.tif"),
                          model_path=str(tmp_path / "m.pt"), symmetries=3)
    assert not (tmp_path / "v.tif").exists()


def test_model_file_of_another_format_is_refused_with_the_fix(tmp_path):
    """Through the real loader (models.weights): a pickled torch file and an ONNX-like blob."""
    pytest.importorskip("torch")
    import torch

    torch.save({"state_dict": {}}, tmp_path / "foreign.pt")
    (tmp_path / "weights.onnx").write_bytes(b"\x08\x07\x12\x07pytorch-not-really")
    write_stack(tmp_path / "s.tif", moving_frames((64, 64), 11, 1.0, 0.0))
    for name in ("foreign.pt", "weights.onnx"):
        with pytest.raises(RiverFlowError, match=r"not .*safetensors"):
            estimate_velocity(str(tmp_path / "s.tif"), "mf-raft", str(tmp_path / "v.tif"),
                              model_path=str(tmp_path / name), device="cpu")
    with pytest.raises(RiverFlowError, match="MODEL file not found"):
        estimate_velocity(str(tmp_path / "s.tif"), "mf-raft", str(tmp_path / "v.tif"),
                          model_path=str(tmp_path / "absent.pt"), device="cpu")
    assert not os.path.exists(tmp_path / "v.tif")


def test_stub_loader_failure_of_any_kind_becomes_a_user_error(tmp_path, stub_inference):
    (tmp_path / "weights.onnx").write_bytes(b"\x08\x07\x12\x07pytorch-not-really")
    write_stack(tmp_path / "s.tif", moving_frames((64, 64), 11, 1.0, 0.0))
    with pytest.raises(RiverFlowError, match=r"not RiverFlow MF-RAFT weights \(Unpickling"):
        estimate_velocity(str(tmp_path / "s.tif"), "mf-raft", str(tmp_path / "v.tif"),
                          model_path=str(tmp_path / "weights.onnx"))


# ---------------------------------------------------------------- QGIS: toolbox, qgis_process, styles

def _mask_layer(path, polygon_wkt, epsg=32634):
    from osgeo import ogr, osr

    srs = osr.SpatialReference()
    srs.ImportFromEPSG(epsg)
    ds = ogr.GetDriverByName("GPKG").CreateDataSource(str(path))
    layer = ds.CreateLayer("water", srs, ogr.wkbPolygon)
    feat = ogr.Feature(layer.GetLayerDefn())
    feat.SetGeometry(ogr.CreateGeometryFromWkt(polygon_wkt))
    layer.CreateFeature(feat)
    ds = None
    return str(path)


def test_toolbox_run_writes_raster_and_arrows_inside_the_mask(tmp_path, run_alg):
    from qgis.core import QgsVectorLayer

    # flow towards north-east: dx = +1, dy = -1 px/frame -> azimuth 45 deg
    write_stack(tmp_path / "s.tif", moving_frames((100, 150), 9, 1.0, -1.0), res=0.01, fps=25.0)
    # the grid spans x 500000..500001.5, y 6099999..6100000; water in its west half
    mask = _mask_layer(tmp_path / "m.gpkg", "POLYGON((500000 6099999,500000.75 6099999,500000.75 6100000,"
                                            "500000 6100000,500000 6099999))")
    out = run_alg("riverflow:estimatevelocity", {
        "FRAMES": str(tmp_path / "s.tif"), "METHOD": 4, "FRAME_STRIDE": 2, "MASK": mask,
        "SUBTRACT_BACKGROUND": 0, "OUTPUT": str(tmp_path / "v.tif"),
        "OUTPUT_VECTORS": str(tmp_path / "arrows.gpkg"), "VECTOR_SPACING": 0.25})
    vel = read_velocity_raster(out["OUTPUT"])
    assert not np.isfinite(vel.u[:, 76:]).any() and np.isfinite(vel.u[5:-5, 5:70]).all()
    expected = 1.0 * 2 * 0.01 / (2 / 25.0)
    assert np.nanmedian(vel.u) == pytest.approx(expected, rel=0.02)
    assert np.nanmedian(vel.v) == pytest.approx(expected, rel=0.02)
    layer = QgsVectorLayer(out["OUTPUT_VECTORS"], "arrows", "ogr")
    feats = list(layer.getFeatures())
    assert len(feats) == 12  # 0.25 m grid over 0.75 m x 1 m of water
    assert [f.name() for f in layer.fields()][-6:] == ["u", "v", "speed", "direction", "speed_std",
                                                       "valid_fraction"]
    assert all(abs(f["direction"] - 45.0) < 2.0 for f in feats)
    assert all(f.geometry().asPoint().x() < 500000.75 for f in feats)


def test_toolbox_orientation_averaging_choices_reach_the_network(tmp_path, run_alg, stub_inference):
    """With the constant-answer stub: ORIENTATION_AVERAGING 0 keeps its 1.5 px (one call per window),
    the default (1, mirror images) averages it away with 4 calls per window."""
    import torch

    torch.save({"metadata": {"sequence_length": 4}, "state_dict": {}}, tmp_path / "m.pt")
    write_stack(tmp_path / "s.tif", moving_frames((64, 64), 13, 1.0, 0.0), res=0.02, fps=20.0)
    got = {}
    for choice in (0, None):
        stub_inference.clear()
        params = {"FRAMES": str(tmp_path / "s.tif"), "METHOD": 0, "MODEL": str(tmp_path / "m.pt"),
                  "FRAME_STRIDE": 4, "DEVICE": 1, "OUTPUT": str(tmp_path / f"v{choice}.tif"),
                  # the consensus check's known-answer translation calls the network once more
                  "CONSENSUS_CHECK": False}
        if choice is not None:
            params["ORIENTATION_AVERAGING"] = choice
        out = run_alg("riverflow:estimatevelocity", params)
        got[choice] = (len(stub_inference) / out["WINDOWS"],
                       float(np.nanmedian(read_velocity_raster(out["OUTPUT"]).u)))
    assert got[0] == (1, pytest.approx(1.5 * 0.02 / 0.2))
    assert got[None][0] == 4 and abs(got[None][1]) < 1e-6


def test_toolbox_window_step_sets_where_windows_start(tmp_path, run_alg):
    """21 frames, pairs at stride 2: auto (0) starts a pair every 2 frames (0, 2, .., 18: 10 windows);
    WINDOW_STEP 5 starts them at 0, 5, 10, 15 (4); both read the same uniform 1 px/frame."""
    write_stack(tmp_path / "s.tif", moving_frames((64, 96), 21, 1.0, 0.0), res=0.01, fps=25.0)
    got = {}
    for step in (0, 5):
        out = run_alg("riverflow:estimatevelocity", {
            "FRAMES": str(tmp_path / "s.tif"), "METHOD": 4, "FRAME_STRIDE": 2, "SUBTRACT_BACKGROUND": 0,
            "WINDOW_STEP": step, "OUTPUT": str(tmp_path / f"v{step}.tif")})
        got[step] = (out["WINDOWS"], float(np.nanmedian(read_velocity_raster(out["OUTPUT"]).u)))
    assert got[0][0] == 10 and got[5][0] == 4
    assert got[0][1] == pytest.approx(0.25, rel=0.02) and got[5][1] == pytest.approx(0.25, rel=0.02)


def test_outputs_loaded_on_completion_get_the_shipped_styles(tmp_path, riverflow_provider):
    import processing
    from qgis.core import QgsProcessingContext, QgsProcessingFeedback, QgsProject

    write_stack(tmp_path / "s.tif", moving_frames((64, 64), 3, 1.0, 0.0))
    out, arrows = str(tmp_path / "v.tif"), str(tmp_path / "a.gpkg")
    context = QgsProcessingContext()
    context.setProject(QgsProject.instance())
    for path in (out, arrows):  # what the dialog does for outputs with "open output file" ticked
        context.addLayerToLoadOnCompletion(path, QgsProcessingContext.LayerDetails("x", QgsProject.instance(), ""))
    processing.run("riverflow:estimatevelocity", {"FRAMES": str(tmp_path / "s.tif"), "METHOD": 4,
                                                  "FRAME_STRIDE": 1, "OUTPUT": out, "OUTPUT_VECTORS": arrows},
                   context=context, feedback=QgsProcessingFeedback())
    details = context.layersToLoadOnCompletion()
    assert details[out].name == "Surface speed" and details[out].postProcessor() is not None
    assert details[arrows].name == "Velocity vectors" and details[arrows].postProcessor() is not None


@pytest.mark.qgis_process
def test_qgis_process_runs_lspiv_and_refuses_a_stack_without_fps(tmp_path, qgis_process):
    write_stack(tmp_path / "s.tif", moving_frames((128, 128), 7, 2.0, 0.0), res=0.02, fps=10.0)
    out = qgis_process("riverflow:estimatevelocity", {
        "FRAMES": tmp_path / "s.tif", "METHOD": 2, "FRAME_STRIDE": 3, "SUBTRACT_BACKGROUND": 0,
        "OUTPUT": tmp_path / "v.tif", "OUTPUT_VECTORS": tmp_path / "a.gpkg"})
    vel = read_velocity_raster(out["results"]["OUTPUT"])
    # 2 px/frame x 3 frames x 0.02 m/px / 0.3 s = 0.4 m/s east
    assert np.nanmedian(vel.u) == pytest.approx(0.4, abs=0.004)
    assert abs(np.nanmedian(vel.v)) < 0.004
    write_stack(tmp_path / "n.tif", moving_frames((64, 64), 7, 2.0, 0.0), with_fps=False)
    with pytest.raises(AssertionError, match="Give FPS"):
        qgis_process("riverflow:estimatevelocity", {"FRAMES": tmp_path / "n.tif", "METHOD": 3,
                                                    "OUTPUT": tmp_path / "n_v.tif"})
    assert not os.path.exists(tmp_path / "n_v.tif")


def test_styles_load_in_qgis_speed_ramp_on_band_3_and_arrows_rotated_by_direction(tmp_path, qgis_iface):
    from qgis.core import QgsRasterLayer, QgsVectorLayer

    styles = os.path.join(REPO, "resources", "styles")
    write_stack(tmp_path / "s.tif", moving_frames((64, 64), 3, 1.0, 0.0))
    estimate_velocity(str(tmp_path / "s.tif"), "dis", str(tmp_path / "v.tif"), frame_stride=1, background="none")
    raster = QgsRasterLayer(str(tmp_path / "v.tif"), "v")
    msg, ok = raster.loadNamedStyle(os.path.join(styles, "velocity_speed.qml"))
    assert ok, msg
    assert raster.renderer().type() == "singlebandpseudocolor" and raster.renderer().band() == 3
    points = QgsVectorLayer("Point?crs=EPSG:32634&field=speed:double&field=direction:double", "p", "memory")
    msg, ok = points.loadNamedStyle(os.path.join(styles, "velocity_arrows.qml"))
    assert ok, msg
    from qgis.core import QgsRasterMinMaxOrigin, QgsSimpleMarkerSymbolLayerBase

    # colour range follows the speeds on screen (2-98 % cut), so slow and fast rivers both show contrast
    origin = raster.renderer().minMaxOrigin()
    assert origin.extent() == QgsRasterMinMaxOrigin.UpdatedCanvas
    assert origin.limits() == QgsRasterMinMaxOrigin.CumulativeCut
    layer = points.renderer().symbol().symbolLayer(0)
    assert layer.shape() == QgsSimpleMarkerSymbolLayerBase.Arrow
    props = layer.dataDefinedProperties()
    assert '"direction"' in props.property(layer.PropertyAngle).expressionString()
    assert '"speed"' in props.property(layer.PropertySize).expressionString()


# ---------------------------------------------------------------- end to end on a synthetic survey

# On the 'small' synthetic survey (0.05 m/px, 10 fps, 12 frames, 0.41 m/s mean, up to 2 px/frame, bed
# visible through the water) the median end-point error over the water measured 0.068 (Farneback),
# 0.063 (DIS) and 0.115 m/s (LSPIV, 16 px windows) with the temporal-median background removed; the
# median speed ratio to the truth 0.86, 0.91, 0.84 (12 frames are few for the median background).
# Without the removal the static bed pulls it to 0.64, 0.64, 0.70.
#: (median EPE_phys bound m/s, lowest median speed ratio); measured 0.052 / 0.046 / 0.107 m/s
SURVEY_BOUNDS = {"farneback": (0.07, 0.85), "dis": (0.07, 0.85), "lspiv": (0.13, 0.82)}


@pytest.fixture(scope="module")
def survey_stack(tmp_path_factory):
    return synthetic_survey_stack(tmp_path_factory.mktemp("survey"), seed=0)


@pytest.mark.parametrize("method", sorted(SURVEY_BOUNDS))
def test_synthetic_survey_each_method_recovers_the_true_field(tmp_path, survey_stack, method):
    stack, water, truth = survey_stack
    kw = dict(piv_window=16, piv_search=8) if method == "lspiv" else {}
    ratios = {}
    for background in ("none", "median"):
        estimate_velocity(stack, method, str(tmp_path / f"{background}.tif"), frame_stride=1, mask=water,
                          background=background, **kw)
        vel = read_velocity_raster(str(tmp_path / f"{background}.tif"))
        h = min(vel.grid.height, truth.grid.height)  # the two grids share their origin
        assert abs(vel.grid.x0 - truth.grid.x0) < 1e-6 and abs(vel.grid.y0 - truth.grid.y0) < 1e-6
        ok = np.isfinite(vel.u[:h]) & np.isfinite(truth.u[:h])
        epe = np.hypot(vel.u[:h] - truth.u[:h], vel.v[:h] - truth.v[:h])[ok]
        ratios[background] = np.median(vel.speed[:h][ok]) / np.median(truth.speed[:h][ok])
        if background == "median":
            bound, min_ratio = SURVEY_BOUNDS[method]
            assert ok.sum() > 0.85 * (water[:h] & np.isfinite(truth.u[:h])).sum()
            assert np.median(epe) < bound
            assert min_ratio < ratios["median"] < 1.1
    # measured (small preset, seed 0): without subtraction the static bed holds speeds at 0.77-0.84
    # of the truth; the temporal median brings them to 0.92-0.96
    assert ratios["none"] < 0.88 and ratios["median"] > ratios["none"] + 0.1


def test_synthetic_survey_mfraft_beats_lspiv_and_the_two_frame_baseline_of_the_same_recipe(tmp_path, survey_stack):
    """The paper's claim on our data: multi-frame fusion beats two-frame RAFT trained with the
    same recipe and budget (the stage-c2 weights, C2_WEIGHTS, beside models/raft2_baseline). Measured
    on this survey (median EPE_phys, m/s) with the default 4-pass orientation averaging: MF-RAFT 0.060
    (one pass: 0.066), RAFT (2 frames) 0.116, LSPIV 0.107; Farneback (0.052) and DIS (0.046) are still
    better on this tiny 256x160 px clip at stride 1 (0.8 px per stride); at stride 2 see the next
    test (models/README.md, benchmarks/results/heldout.md, test_survey_seeds.md). The bundled weights,
    fine-tuned beyond that recipe at the tile size, read this clip at 0.8 px per stride worse:
    0.108 m/s, no better than LSPIV (model card: below about 1 px per stride they read low)."""
    pytest.importorskip("torch")
    from riverflow.models.inference import default_model_path, default_two_frame_model_path

    if not os.path.isfile(default_model_path() or ""):
        pytest.skip(f"bundled MF-RAFT weights not in this checkout ({default_model_path()})")
    if default_two_frame_model_path() == default_model_path():
        pytest.skip("the two-frame baseline weights (models/raft2_baseline.safetensors) are not in this checkout")
    stack, water, truth = survey_stack
    errors = {}
    for method in ("mf-raft", "raft", "lspiv"):
        kw = dict(piv_window=16, piv_search=8) if method == "lspiv" else {}
        if method == "mf-raft":
            kw = dict(model_path=C2_WEIGHTS)
        estimate_velocity(stack, method, str(tmp_path / f"{method}.tif"), frame_stride=1, mask=water,
                          device="cpu", **kw)
        errors[method] = median_epe_against_truth(str(tmp_path / f"{method}.tif"), truth)
    assert errors["mf-raft"] < 0.075, errors  # 1 px here is 0.5 m/s: 0.075 m/s is 0.15 px
    assert errors["mf-raft"] < errors["lspiv"] and errors["mf-raft"] < 0.75 * errors["raft"], errors


#: seeds of the 'small' survey for the comparison at the networks' stride (benchmarks/bench_test_survey.py)
SURVEY_SEEDS = (0, 1, 2, 3, 4, 5)


def test_synthetic_surveys_bundled_mfraft_beats_the_classical_methods_at_the_networks_stride(tmp_path):
    """MF-RAFT against the classical methods on six 'small' surveys (seeds 0-5) at FRAME_STRIDE 2:
    1.6 px per stride, near the median of the networks' training targets (1.4 px). Measured (mean over
    the seeds of each survey's median EPE_phys, m/s) at the bundled weights' NETWORK_SCALE 1.5: MF-RAFT
    0.047, DIS 0.067, Farneback 0.070, LSPIV 0.095, MF-RAFT below each in 6 of 6 seeds; along-flow
    0.94-1.02 of the truth. On the stack's own pixels (NETWORK_SCALE 1, the default before 2026-12-22)
    MF-RAFT read 0.062, below DIS in 4 seeds, 0.91-0.98 of the truth. At stride 1 (0.8 px per stride)
    0.051 against DIS 0.053 and Farneback 0.060 (scale 1: 0.082) (benchmarks/results/test_survey_seeds.md)."""
    pytest.importorskip("torch")
    from riverflow.models.inference import default_model_path

    if not os.path.isfile(default_model_path() or ""):
        pytest.skip(f"bundled MF-RAFT weights not in this checkout ({default_model_path()})")
    errors = {"mf-raft": [], "dis": [], "farneback": [], "lspiv": []}
    for seed in SURVEY_SEEDS:
        folder = tmp_path / f"seed{seed}"
        folder.mkdir()
        stack, water, truth = synthetic_survey_stack(folder, seed)
        for method in errors:
            kw = dict(piv_window=16, piv_search=8) if method == "lspiv" else {}
            out = str(folder / f"{method}.tif")
            estimate_velocity(stack, method, out, frame_stride=2, mask=water, device="cpu", **kw)
            errors[method].append(median_epe_against_truth(out, truth))
    mean = {m: float(np.mean(e)) for m, e in errors.items()}
    assert mean["mf-raft"] < 0.075, errors  # 1 px per stride here is 0.25 m/s: 0.075 m/s is 0.3 px
    assert mean["mf-raft"] < min(mean["dis"], mean["farneback"], mean["lspiv"]), mean
