"""What makes a network's velocity trustworthy on a river it never saw (issue 16), with known answers:
streaming aggregation over every window, the consensus check against DIS, self-supervised
adaptation to the stack, seamless tiles, and the CSV / NetCDF exports."""

import os

import types

import numpy as np
import pytest

from riverflow.engine.errors import RiverFlowError
from riverflow.engine.geotiff import read_velocity_raster
from riverflow.engine.progress import Progress
from riverflow.engine.velocity import methods
from riverflow.engine.velocity.run import consensus_messages, consensus_ratio, estimate_velocity
from riverflow.engine.velocity.windows import EXACT_MEDIAN_WINDOWS, WindowAccumulator, combine_windows
import riverflow.models.flow_methods  # noqa: F401 (registers MF-RAFT and RAFT with the engine)

from velocity_fixtures import C2_WEIGHTS, moving_frames, write_stack


# ---------------------------------------------------------------- every window, in bounded memory

def test_up_to_24_windows_the_accumulator_is_the_exact_median():
    rng = np.random.default_rng(0)
    flows = rng.normal(size=(EXACT_MEDIAN_WINDOWS, 2, 5, 6)).astype(np.float32)
    flows[3, :, 1, 1] = np.nan
    acc = WindowAccumulator(len(flows), (5, 6))
    for f in flows:
        acc.add(f)
    for got, want in zip(acc.result(), combine_windows(flows)):
        np.testing.assert_array_equal(got, want)


def test_a_long_clip_is_pooled_in_24_groups_robust_to_a_spoilt_stretch_with_the_exact_spread():
    """400 windows of 1.0 px east, the 30 windows 100-129 spoilt by glare (50 px): the median over the
    24 group means ignores the two groups those windows fill and half-spoil; the speed spread and the
    valid share are exact over all 400 windows."""
    w = 400
    flows = np.zeros((w, 2, 4, 4), dtype=np.float32)
    flows[:, 0] = 1.0
    flows[100:130] = 50.0
    flows[7, :, 0, 0] = np.nan
    acc = WindowAccumulator(w, (4, 4))
    assert not acc.exact and acc.groups == EXACT_MEDIAN_WINDOWS
    for f in flows:
        acc.add(f)
    dx, dy, std, valid = acc.result()
    assert np.allclose(dx, 1.0) and np.allclose(dy, 0.0)
    speed = np.hypot(flows[:, 0], flows[:, 1])
    np.testing.assert_allclose(std, np.nanstd(speed, axis=0), rtol=1e-5)
    assert valid[0, 0] == pytest.approx(399 / 400) and valid[1, 1] == 1.0
    # memory: 24 groups whatever the clip's length
    assert acc._sum.shape[0] == 24


def test_orientation_cycles_average_out_where_a_plain_median_would_vote_for_one_orientation():
    """Five windows run in orientations 0, 1, 2, 3, 0 whose bias is +0.3, -0.1, +0.1, -0.3 px: the plain
    median keeps a biased value; the mean of the per-orientation medians is the truth (1.0 px)."""
    bias = [0.3, -0.1, 0.1, -0.3, 0.3]
    flows = np.zeros((5, 2, 3, 3), dtype=np.float32)
    flows[:, 0] = (1.0 + np.array(bias, dtype=np.float32))[:, None, None]
    acc = WindowAccumulator(5, (3, 3), cycle=4)
    for f in flows:
        acc.add(f)
    assert np.allclose(acc.result()[0], 1.0)
    assert np.allclose(combine_windows(flows)[0], 1.1)
    # a long clip: whole cycles stay in one of the 24 groups, each group mean is unbiased
    flows = np.zeros((400, 2, 2, 2), dtype=np.float32)
    flows[:, 0] = (1.0 + np.array([0.3, -0.1, 0.1, -0.3] * 100, dtype=np.float32))[:, None, None]
    acc = WindowAccumulator(400, (2, 2), cycle=4)
    for f in flows:
        acc.add(f)
    assert np.allclose(acc.result()[0], 1.0, atol=1e-6)


def test_networks_use_every_window_and_rotate_their_orientation_passes(tmp_path, stub_network):
    """25 frames, N = 4 at stride 2: windows start every stride (0, 2, ..., 18: 10 windows), where the
    classical default (windows that share only their end frame) gave 4; with 4 orientation passes
    each window is run in one orientation, in turn, so the time is that of 2.5 windows x 4 passes.
    The stub 'network' is DIS (orientation-equivariant): 1 px per frame = 2 px per stride east."""
    write_stack(tmp_path / "s.tif", moving_frames((64, 64), 25, 1.0, 0.0), res=0.02, fps=20.0)
    res = estimate_velocity(str(tmp_path / "s.tif"), "mf-raft", str(tmp_path / "v.tif"), frame_stride=2,
                            symmetries=4, consensus_check=False)
    assert res.windows == 10
    assert len(stub_network) == 10  # one pass per window
    vel = read_velocity_raster(str(tmp_path / "v.tif"))
    assert np.nanmedian(vel.u) == pytest.approx(2.0 * 0.02 / 0.1, rel=0.02)
    assert np.isfinite(vel.bands["speed_std"]).any()  # a spread across windows exists


# ---------------------------------------------------------------- consensus check

def test_consensus_ratio_of_a_field_against_itself_is_one_and_scales_with_the_speed():
    rng = np.random.default_rng(1)
    dx, dy = rng.normal(1.0, 0.3, (30, 30)), rng.normal(-0.5, 0.3, (30, 30))
    assert consensus_ratio(dx, dy, dx, dy) == pytest.approx(1.0)
    assert consensus_ratio(1.27 * dx, 1.27 * dy, dx, dy) == pytest.approx(1.27)
    # symmetric: the reference against the method is the inverse
    assert consensus_ratio(dx, dy, 1.27 * dx, 1.27 * dy) == pytest.approx(1 / 1.27)
    # the same speed 10 degrees apart in direction is the same along-flow speed; nothing moving: no ratio
    a, b = np.radians(5.0), np.radians(-5.0)
    ones = np.ones((8, 8))
    assert consensus_ratio(np.cos(a) * ones, np.sin(a) * ones, np.cos(b) * ones, np.sin(b) * ones) == pytest.approx(1.0)
    assert np.isnan(consensus_ratio(np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3)))


def test_a_reference_noisy_cell_by_cell_does_not_bias_the_consensus_ratio():
    """A river 1 px per stride at the centre line, 0 at the banks; the method reads 0.9 of it exactly, the
    reference the truth plus noise of 0.4 px per component in every cell (DIS on slow, weakly textured
    water). The ratio of medians on the smoothed common direction reads 0.9; the median of the
    cell-by-cell ratios on the reference's own direction, the rule until 2026-12-24, read low."""
    rng = np.random.default_rng(3)
    rows, cols = 120, 160
    across = np.abs(np.linspace(-1.0, 1.0, rows))[:, None] * np.ones((1, cols))
    truth = np.sqrt(np.clip(1.0 - across ** 4, 0.0, None))
    ref_dx, ref_dy = truth + rng.normal(0, 0.4, truth.shape), rng.normal(0, 0.4, truth.shape)
    assert consensus_ratio(0.9 * truth, 0.0 * truth, ref_dx, ref_dy) == pytest.approx(0.9, abs=0.02)
    ref = np.hypot(ref_dx, ref_dy)
    old_rule = np.median((0.9 * truth * ref_dx / ref / ref)[ref > 0.1])
    assert old_rule < 0.8


def test_consensus_warning_speaks_of_speeds_and_what_to_do():
    assert len(consensus_messages(1.05, "MF-RAFT")) == 1
    (line, warning) = consensus_messages(1.27, "MF-RAFT")
    assert "1.27 times" in line
    assert "27 % faster than DIS" in warning and "0.9-1.1" in warning and "discharge" in warning


def test_the_consensus_ratio_of_dis_run_as_a_network_against_dis_is_one(tmp_path, monkeypatch):
    """A 'network' that is DIS itself, on the same pre-processing: the check must read exactly 1."""
    from riverflow.engine.velocity import classical

    class DisAsNetwork(methods.WindowFlow):
        is_network = True
        background = "median"

    class Method(methods.FlowMethod):
        name = "raft"
        is_network = True

        def open(self, options, progress):
            return DisAsNetwork(classical.dis_window)

    monkeypatch.setitem(methods._REGISTRY, "raft", Method())
    write_stack(tmp_path / "s.tif", moving_frames((96, 96), 9, 1.2, 0.4), res=0.02, fps=20.0)
    logs = []
    res = estimate_velocity(str(tmp_path / "s.tif"), "raft", str(tmp_path / "v.tif"), frame_stride=2,
                            consensus_check=True, progress=Progress(info=logs.append))
    assert res.consensus_ratio == pytest.approx(1.0, abs=1e-6)
    assert any("1.00 times the along-flow speed of DIS" in m for m in logs)
    from osgeo import gdal

    assert gdal.Open(str(tmp_path / "v.tif")).GetMetadataItem("RIVERFLOW_CONSENSUS_RATIO") == "1.0000"
    # the known-answer check ran on the stack's own texture at the run's displacement (DIS reads it right)
    check = [m for m in logs if m.startswith("Known-answer check")]
    assert len(check) == 1 and "(DIS: " in check[0]
    ratio = float(gdal.Open(str(tmp_path / "v.tif")).GetMetadataItem("RIVERFLOW_TRANSLATION_CHECK"))
    assert ratio == pytest.approx(1.0, abs=0.05)


def test_the_known_answer_check_reads_the_scale_error_of_a_mis_scaled_method(tmp_path):
    """DIS, and DIS scaled by 1.2 (a method that reads 20 % fast), on an exact translation of a stack's
    own texture by 1.5 px per stride: ratios 1.0 and 1.2 (measured 0.994, 1.193), and the warning says how
    far off the method reads."""
    from riverflow.engine.geotiff import FrameStack
    from riverflow.engine.velocity import classical, translation_check
    from riverflow.engine.velocity.run import _read_frames

    write_stack(tmp_path / "s.tif", moving_frames((128, 128), 3, 0.0, 0.0, seed=4), res=0.02, fps=20.0)
    stack = FrameStack(str(tmp_path / "s.tif"))
    try:
        def dis(frames, window=0, windows=1):
            return classical.dis_window(frames)

        def fast(frames, window=0, windows=1):
            return 1.2 * classical.dis_window(frames)

        ratio, reference = translation_check.check(fast, dis, stack, None, None, _read_frames, 128, 6, True,
                                                   1.2, -0.9)
    finally:
        stack.close()
    assert reference == pytest.approx(1.0, abs=0.03)
    assert ratio == pytest.approx(1.2, abs=0.04)
    line, warning = translation_check.messages(ratio, reference, "MF-RAFT", 1.5)
    assert "1.50 px per stride" in line and f"{abs(ratio - 1) * 100:.0f} % too fast" in warning
    assert "discharge" in warning and "(DIS: 0.99" in line
    assert translation_check.messages(float("nan"), None, "MF-RAFT", 0.1) == []


# ---------------------------------------------------------------- stub network

@pytest.fixture
def stub_network(monkeypatch):
    """MF-RAFT replaced by DIS on the network's input (orientation-equivariant, no torch); records calls."""
    from riverflow.engine.velocity import classical
    from riverflow.models import flow_methods

    calls = []

    class Stub(flow_methods.NetworkFlow):
        def __init__(self, *args, symmetries=1, **kwargs):
            methods.WindowFlow.__init__(self, None)
            self.passes = flow_methods.SYMMETRY_PASSES[int(symmetries)]
            self.sequence_length = self.model_sequence_length = 4
            self.tile_size, self.pairwise, self.path = 128, False, "stub"
            self.trained_displacement = None
            self.metadata = {"RIVERFLOW_SYMMETRY_PASSES": len(self.passes)}
            self.inference = types.SimpleNamespace(batch_size=lambda height, width: 8)

        def _network_flows(self, inputs):
            calls.extend(frames.shape for frames in inputs)
            return [classical.dis_window(frames) for frames in inputs]

    monkeypatch.setattr(flow_methods, "NetworkFlow", Stub)
    return calls


# ---------------------------------------------------------------- adaptation: bad input

@pytest.fixture
def textured_stack(tmp_path):
    path = tmp_path / "s.tif"
    write_stack(path, moving_frames((128, 128), 12, 1.0, 0.5, seed=3), res=0.02, fps=20.0)
    return str(path)


def test_too_little_water_to_learn_from_is_said_and_the_unadapted_weights_are_used(tmp_path, textured_stack):
    pytest.importorskip("torch")
    from osgeo import gdal

    mask = np.zeros((128, 128), dtype=bool)
    mask[40:80, 40:80] = True  # 40 x 40 px of water: no 96 px crop is half water
    logs = []
    res = estimate_velocity(textured_stack, "mf-raft", str(tmp_path / "v.tif"), frame_stride=1, mask=mask,
                            symmetries=1, adaptation_steps=5, progress=Progress(info=logs.append))
    assert res.adaptation is not None and not res.adaptation.adapted
    (warning,) = [m for m in logs if "no self-supervised adaptation" in m]
    assert "too few water areas" in warning and "unadapted weights are used" in warning
    assert gdal.Open(str(tmp_path / "v.tif")).GetMetadataItem("RIVERFLOW_ADAPTATION_STEPS") == "0"


def test_auto_adaptation_is_not_run_where_the_loss_would_still_see_the_static_layer(tmp_path):
    """12 frames moving 0.6 px per frame travel about 7 px over the stack: too little for a clean temporal
    background, so a photometric loss would compare frames that still hold whatever does not move, and
    such a loss is smallest at zero motion (held-out calm surveys: adapted 0.78 / 0.83 of the true speed,
    unadapted 0.93 / 1.03). ADAPTATION_STEPS -1 (auto) says so and uses the weights as they are; a
    positive step count still adapts. (At NETWORK_SCALE 1: at the bundled weights' own 1.5 auto does not
    adapt at all, the next test.)"""
    pytest.importorskip("torch")
    from osgeo import gdal

    path = str(tmp_path / "slow.tif")
    write_stack(path, moving_frames((128, 128), 12, 0.5, 0.33, seed=3), res=0.02, fps=20.0)
    logs = []
    res = estimate_velocity(path, "mf-raft", str(tmp_path / "v.tif"), frame_stride=1, symmetries=1,
                            adaptation_steps=-1, network_scale=1.0, progress=Progress(info=logs.append))
    assert res.adaptation is None
    (line,) = [m for m in logs if m.startswith("Self-supervised adaptation not run")]
    assert "travels about 7 px" in line and "ADAPTATION_STEPS > 0" in line
    assert gdal.Open(str(tmp_path / "v.tif")).GetMetadataItem("RIVERFLOW_ADAPTATION_STEPS") == "0"
    forced = estimate_velocity(path, "mf-raft", str(tmp_path / "w.tif"), frame_stride=1, symmetries=1,
                               adaptation_steps=2, network_scale=1.0, progress=Progress(info=logs.append))
    assert forced.adaptation.adapted and forced.adaptation.steps == 2


def test_auto_adaptation_leaves_the_bundled_weights_alone_at_their_network_scale(tmp_path):
    """At NETWORK_SCALE 1.5 (auto for the bundled weights) adapting read the speed low: held-out fast
    surveys 1.009 / 0.998 -> 0.961 / 0.956 of the truth, Navizence 0.970 -> 0.819 of the classical
    methods. A clip whose pattern travels far (30 px) is therefore not adapted by auto, and the log says
    why; a positive step count adapts, on crops resampled as the network sees them."""
    pytest.importorskip("torch")
    from osgeo import gdal

    path = str(tmp_path / "far.tif")
    write_stack(path, moving_frames((128, 128), 12, 2.4, 1.6, seed=3), res=0.02, fps=20.0)
    logs = []
    res = estimate_velocity(path, "mf-raft", str(tmp_path / "v.tif"), frame_stride=1, symmetries=1,
                            adaptation_steps=-1, progress=Progress(info=logs.append))
    assert res.adaptation is None
    (line,) = [m for m in logs if m.startswith("Self-supervised adaptation not run")]
    assert "NETWORK_SCALE 1.5" in line and "ADAPTATION_STEPS > 0" in line
    ds = gdal.Open(str(tmp_path / "v.tif"))
    assert ds.GetMetadataItem("RIVERFLOW_ADAPTATION_STEPS") == "0"
    assert ds.GetMetadataItem("RIVERFLOW_NETWORK_SCALE") == "1.5"
    forced = estimate_velocity(path, "mf-raft", str(tmp_path / "w.tif"), frame_stride=1, symmetries=1,
                               adaptation_steps=2, progress=Progress(info=logs.append))
    assert forced.adaptation.adapted and forced.adaptation.steps == 2


def test_adaptation_logs_the_loss_step_by_step_and_writes_reusable_weights(tmp_path, textured_stack):
    pytest.importorskip("torch")
    from riverflow.models.weights import load_model

    logs = []
    res = estimate_velocity(textured_stack, "mf-raft", str(tmp_path / "v.tif"), frame_stride=1, symmetries=1,
                            adaptation_steps=3, adapted_model_path=str(tmp_path / "site.safetensors"),
                            progress=Progress(info=logs.append))
    assert res.adaptation.adapted and res.adaptation.steps == 3 and len(res.adaptation.losses) == 3
    (line,) = [m for m in logs if m.startswith("Self-supervised adaptation")]
    assert "3 steps" in line and "1: " in line and "3: " in line
    model, metadata = load_model(str(tmp_path / "site.safetensors"))
    assert metadata["adaptation_steps"] == "3" and metadata["adaptation_stack"] == textured_stack
    assert metadata["sequence_length"] == 6
    # the same seed gives the same adaptation
    again = estimate_velocity(textured_stack, "mf-raft", str(tmp_path / "w.tif"), frame_stride=1, symmetries=1,
                              adaptation_steps=3)
    assert again.adaptation.losses == res.adaptation.losses


def test_cancel_during_adaptation_leaves_no_file(tmp_path, textured_stack):
    pytest.importorskip("torch")
    from riverflow.engine.errors import Cancelled

    updates = []

    def cancelled():
        updates.append(1)
        return len(updates) > 2  # a couple of progress updates, then the user presses Cancel

    with pytest.raises(Cancelled):
        estimate_velocity(textured_stack, "mf-raft", str(tmp_path / "v.tif"), frame_stride=1, symmetries=1,
                          adaptation_steps=20, adapted_model_path=str(tmp_path / "site.safetensors"),
                          progress=Progress(is_cancelled=cancelled))
    assert sorted(os.listdir(tmp_path)) == ["s.tif"]


def test_an_unwritable_output_model_folder_is_refused_before_any_work(tmp_path, textured_stack, run_alg):
    (tmp_path / "a_file").write_text("not a folder")
    with pytest.raises(Exception, match=r"Cannot write OUTPUT_MODEL .* is a file, not a folder"):
        run_alg("riverflow:estimatevelocity", {"FRAMES": textured_stack, "METHOD": 0, "FRAME_STRIDE": 1,
                                               "OUTPUT": str(tmp_path / "v.tif"),
                                               "OUTPUT_MODEL": str(tmp_path / "a_file" / "m.safetensors")})
    assert not os.path.exists(tmp_path / "v.tif")


# ---------------------------------------------------------------- FRAME_STRIDE 0 = auto

@pytest.mark.parametrize("method,per_frame,target", [("dis", 0.7, 2.0), ("farneback", 0.25, 2.0), ("lspiv", 1.0, 4.0)])
def test_auto_stride_brings_the_displacement_near_what_the_method_reads_best(tmp_path, method, per_frame, target):
    """DIS and Farneback aim at 2 px per stride, LSPIV (PIV_SEARCH 16) at 4 px: the chosen whole stride puts
    the true displacement within 15 % of that (the probe's own sub-pixel error included), and the
    velocity is right in m/s."""
    write_stack(tmp_path / "s.tif", moving_frames((128, 128), 40, per_frame, 0.0, seed=5), res=0.01, fps=25.0)
    logs = []
    res = estimate_velocity(str(tmp_path / "s.tif"), method, str(tmp_path / "v.tif"), frame_stride=0,
                            background="none", progress=Progress(info=logs.append))
    assert abs(res.frame_stride * per_frame - target) <= 0.15 * target
    (line,) = [m for m in logs if m.startswith("FRAME_STRIDE 0 (auto)")]
    assert f"FRAME_STRIDE {res.frame_stride} gives" in line
    vel = read_velocity_raster(str(tmp_path / "v.tif"))
    assert np.nanmedian(vel.u) == pytest.approx(per_frame * 0.01 * 25.0, rel=0.03)


def test_auto_stride_aims_the_bundled_network_at_3_px(tmp_path):
    """MF-RAFT with the bundled weights: 1.0 px per frame asks for stride 3 (3 px; measured as what these
    weights read best, benchmarks/results/stride_target.md), not the 1 that the training targets' median
    (1.4 px) gave; the log says so."""
    pytest.importorskip("torch")
    write_stack(tmp_path / "s.tif", moving_frames((96, 96), 40, 1.0, 0.0, seed=5), res=0.01, fps=25.0)
    logs = []
    res = estimate_velocity(str(tmp_path / "s.tif"), "mf-raft", str(tmp_path / "v.tif"), frame_stride=0,
                            background="none", symmetries=1, window_step=12, consensus_check=False,
                            adaptation_steps=0, progress=Progress(info=logs.append))
    assert res.frame_stride == 3
    (line,) = [m for m in logs if m.startswith("FRAME_STRIDE 0 (auto)")]
    assert "FRAME_STRIDE 3 gives" in line and "about 3 px per stride, what the method reads best" in line


def test_auto_stride_keeps_two_windows_on_a_short_stack(tmp_path):
    """0.1 px per frame would want stride 20 for DIS, but 11 frames allow at most stride 5 for two pairs."""
    write_stack(tmp_path / "s.tif", moving_frames((96, 96), 11, 0.1, 0.0, seed=6), res=0.01, fps=25.0)
    res = estimate_velocity(str(tmp_path / "s.tif"), "dis", str(tmp_path / "v.tif"), frame_stride=0,
                            background="none")
    assert res.frame_stride == 5 and res.windows == 2
    with pytest.raises(RiverFlowError, match="FRAME_STRIDE is -1"):
        estimate_velocity(str(tmp_path / "s.tif"), "dis", str(tmp_path / "w.tif"), frame_stride=-1)


# ---------------------------------------------------------------- results out: CSV and NetCDF

def test_csv_and_netcdf_outputs_hold_the_same_velocities_as_the_raster(tmp_path, run_alg):
    """1 px per frame east at stride 2, 0.02 m/px, 20 fps: u = 0.4 m/s everywhere; the CSV rows are
    the arrow points (CRS in the first line), the NetCDF variables the raster's bands with units."""
    import csv

    write_stack(tmp_path / "s.tif", moving_frames((96, 96), 9, 1.0, 0.0), res=0.02, fps=20.0)
    out = run_alg("riverflow:estimatevelocity", {
        "FRAMES": str(tmp_path / "s.tif"), "METHOD": 4, "FRAME_STRIDE": 2, "SUBTRACT_BACKGROUND": 0,
        "VECTOR_SPACING": 0.2, "OUTPUT": str(tmp_path / "v.tif"), "OUTPUT_CSV": str(tmp_path / "v.csv"),
        "OUTPUT_NETCDF": str(tmp_path / "v.nc")})
    assert out["OUTPUT_CSV"] == str(tmp_path / "v.csv") and out["OUTPUT_NETCDF"] == str(tmp_path / "v.nc")
    lines = open(tmp_path / "v.csv", encoding="utf-8").read().splitlines()
    assert lines[0].startswith("# CRS: ") and "32634" in lines[0]
    rows = list(csv.DictReader(lines[1:]))
    assert list(rows[0]) == ["x", "y", "u", "v", "speed", "direction", "speed_std", "valid_fraction"]
    u = np.array([float(r["u"]) for r in rows if r["u"]])
    assert len(u) > 50 and np.median(u) == pytest.approx(0.4, rel=0.02)
    assert np.median([float(r["direction"]) for r in rows if r["direction"]]) == pytest.approx(90.0, abs=1.0)

    from osgeo import gdal

    vel = read_velocity_raster(str(tmp_path / "v.tif"))
    nc = gdal.OpenEx(str(tmp_path / "v.nc"), gdal.OF_MULTIDIM_RASTER)
    root = nc.GetRootGroup()
    assert root.GetAttribute("Conventions").Read() == "CF-1.8"
    for name in ("u", "v", "speed", "speed_std", "valid_fraction"):
        assert name in root.GetMDArrayNames()
    uvar = root.OpenMDArray("u")
    assert uvar.GetAttribute("units").Read() == "m s-1"
    assert uvar.GetSpatialRef() is not None and "32634" in uvar.GetSpatialRef().ExportToWkt()
    data = uvar.ReadAsArray()
    np.testing.assert_allclose(np.where(data == -9999, np.nan, data), vel.u, equal_nan=True)
    x = root.OpenMDArray("x").ReadAsArray()
    assert x[0] == pytest.approx(vel.grid.x0 + 0.5 * vel.grid.res)


# ---------------------------------------------------------------- adaptation: the known answer

def test_adaptation_corrects_a_networks_over_read_of_an_unseen_texture(tmp_path):
    """A fine-grained texture (a kind the training renders never made) moving a uniform 3 px per frame
    (2.4 right, 1.8 down; 1.2 m/s at 0.02 m/px and 20 fps), read by a network known to read fast (the
    weights bundled before, C2_WEIGHTS): 1.130 of the speed, median EPE 0.164 m/s. 60 steps of
    self-supervised adaptation on the stack itself brought it to 1.040 and 0.080 m/s: less than half
    the speed bias and half the error, with no reference at all."""
    pytest.importorskip("torch")
    write_stack(tmp_path / "s.tif", moving_frames((160, 160), 8, 2.4, 1.8, seed=2), res=0.02, fps=20.0)
    true_u, true_v = 2.4 * 0.02 * 20, -1.8 * 0.02 * 20
    results = {}
    for steps in (0, 60):
        out = str(tmp_path / f"v{steps}.tif")
        estimate_velocity(str(tmp_path / "s.tif"), "mf-raft", out, frame_stride=1, background="none",
                          device="cpu", adaptation_steps=steps, model_path=C2_WEIGHTS)
        vel = read_velocity_raster(out)
        ratio = float(np.nanmedian(np.hypot(vel.u, vel.v)) / np.hypot(true_u, true_v))
        epe = float(np.nanmedian(np.hypot(vel.u - true_u, vel.v - true_v)))
        results[steps] = (ratio, epe)
    (ratio0, epe0), (ratio1, epe1) = results[0], results[60]
    assert ratio0 > 1.08, results  # the mis-read this test is about
    assert abs(ratio1 - 1.0) < 0.5 * abs(ratio0 - 1.0), results
    assert epe1 < 0.7 * epe0, results


def test_a_weights_file_whose_configuration_asks_for_gigabytes_is_refused_before_allocation(tmp_path):
    """A bundled weights file whose config is edited to 12,000-channel features (tens of GB): refused,
    naming the size and the weights the file holds, and nothing is allocated."""
    pytest.importorskip("torch")
    import json

    from riverflow.models.inference import default_model_path
    from riverflow.models.weights import load_model, read_safetensors, write_safetensors

    tensors, metadata = read_safetensors(default_model_path())
    config = json.loads(metadata["config"])
    config["feature_dim"] = 12000
    metadata["config"] = json.dumps(config)
    write_safetensors(str(tmp_path / "huge.safetensors"), tensors, metadata)
    with pytest.raises(RiverFlowError, match=r"asks for .* but the file holds 1,286,064 weights"):
        load_model(str(tmp_path / "huge.safetensors"))


# ---------------------------------------------------------------- the bundled network on exact motion

def _translated(texture, d, n, tile, angle_deg=17.0):
    import cv2

    dx, dy = d * np.cos(np.radians(angle_deg)), d * np.sin(np.radians(angle_deg))
    c = (texture.shape[0] - tile) // 2
    frames = []
    for k in range(n):
        m = np.float32([[1, 0, k * dx], [0, 1, k * dy]])
        moved = cv2.warpAffine(texture, m, texture.shape[::-1], flags=cv2.INTER_CUBIC,
                               borderMode=cv2.BORDER_REFLECT101)
        frames.append(moved[c:c + tile, c:c + tile])
    return np.clip(128.0 + 30.0 * np.array(frames), 0, 255).astype(np.float32)


def test_the_bundled_network_reads_an_exact_translation_at_its_tile_size():
    """Gaussian-spectrum noise (correlation length 4 px) and sparse Gaussian spots, textures no training
    generator makes, moved by exactly 3 px per stride at 17 deg, read on one tile of the size the engine
    gives the network (85 stack px, seen by the network as 128 px at the bundled weights' NETWORK_SCALE
    1.5) with the plugin's preprocessing and 4 orientation passes: measured 1.023 (spots) and 1.038
    (noise) of the displacement, and 1.037 / 1.034 on a window 1.5 x larger (at NETWORK_SCALE 1 on 128 /
    192 px: 1.017 / 1.032 and 1.045 / 1.047). The weights bundled before (C2_WEIGHTS, trained on 64 px
    crops) read the noise 1.136 at 128 px and 1.166 at 192 px (benchmarks/results/exact_motion.md: the
    same over more textures)."""
    pytest.importorskip("torch")
    from riverflow.engine.velocity import preprocess
    from riverflow.models.flow_methods import NetworkFlow
    from riverflow.models.inference import default_model_path

    rng = np.random.default_rng(0)
    size = 256
    k = np.hypot(np.fft.fftfreq(size)[:, None], np.fft.fftfreq(size)[None])
    noise = rng.standard_normal((size, size)) + 1j * rng.standard_normal((size, size))
    spectral = np.fft.ifft2(noise * np.exp(-(k * 4.0) ** 2) * (k > 0)).real
    yy, xx = np.mgrid[:size, :size]
    spots = np.zeros((size, size))
    for cy, cx in rng.uniform(0, size, (540, 2)):
        spots += np.exp(-((xx - cx) ** 2 + (yy - cy) ** 2) / 8.0)
    net = NetworkFlow(default_model_path(), "cpu", 12, symmetries=4)
    assert net.preferred_tile_size == 128 and net.scale == 1.5 and net.tile_size == 85
    tile, larger = net.tile_size, int(round(1.5 * net.tile_size))
    for texture in (spots, spectral):
        texture = ((texture - texture.mean()) / texture.std()).astype(np.float32)
        readings = {}
        for size in (tile, larger):
            flow = net(preprocess.prepare_window(_translated(texture, 3.0, net.sequence_length, size), None, True))
            readings[size] = float(np.median(np.hypot(flow[0], flow[1]))) / 3.0
        assert readings[tile] == pytest.approx(1.0, abs=0.05), readings
        assert readings[larger] == pytest.approx(readings[tile], abs=0.04), readings
