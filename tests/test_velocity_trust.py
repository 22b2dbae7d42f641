"""What makes a network's velocity trustworthy on a river it never saw (issue 16), with known answers:
streaming aggregation over every window, the consensus check against DIS, self-supervised
adaptation to the stack, seamless tiles, and the CSV / NetCDF exports."""

import os

import numpy as np
import pytest

from riverflow.engine.errors import RiverFlowError
from riverflow.engine.geotiff import read_velocity_raster
from riverflow.engine.progress import Progress
from riverflow.engine.velocity import methods
from riverflow.engine.velocity.run import consensus_messages, consensus_ratio, estimate_velocity
from riverflow.engine.velocity.windows import EXACT_MEDIAN_WINDOWS, WindowAccumulator, combine_windows
import riverflow.models.flow_methods  # noqa: F401 (registers MF-RAFT and RAFT with the engine)

from velocity_fixtures import moving_frames, write_stack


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
    # a cross-flow component does not count; motionless reference cells are left out
    assert consensus_ratio(np.full(4, 1.0), np.full(4, 3.0), np.full(4, 1.0), np.zeros(4)) == pytest.approx(1.0)
    assert np.isnan(consensus_ratio(np.ones(3), np.ones(3), np.zeros(3), np.zeros(3)))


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

        def _flow(self, frames):
            calls.append(frames.shape)
            return classical.dis_window(frames)

    monkeypatch.setattr(flow_methods, "NetworkFlow", Stub)
    return calls
