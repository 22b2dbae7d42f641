"""NETWORK_SCALE: the networks see each tile resampled, and their flow comes back in the stack's pixels.

Known answers: a matcher that finds the whole-pixel shift between two frames, fed a texture moving
(2, -2) px per frame; resampled by 1.5 it sees (3, -3) px, and the engine must report (2, -2) px on the
stack's cells. The area average of a uniform flow on a resampled tile is that flow times the size ratio.
"""

import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from riverflow.engine.errors import RiverFlowError  # noqa: E402
from riverflow.engine.geotiff import read_velocity_raster  # noqa: E402
from riverflow.engine.velocity.run import estimate_velocity  # noqa: E402
import riverflow.models.flow_methods as flow_methods  # noqa: E402 (registers MF-RAFT and RAFT with the engine)

from velocity_fixtures import moving_frames, write_stack  # noqa: E402


def test_a_uniform_flow_comes_back_scaled_by_the_size_ratio_and_unchanged_at_scale_one():
    flow = np.stack([np.full((96, 144), 3.0), np.full((96, 144), -1.5)]).astype(np.float32)
    back = flow_methods.flow_to_tile(flow, 64, 96)
    assert back.shape == (2, 64, 96)
    np.testing.assert_allclose(back[0], 2.0, rtol=1e-6)
    np.testing.assert_allclose(back[1], -1.0, rtol=1e-6)
    assert flow_methods.flow_to_tile(flow, 96, 144) is flow


def _run(tmp_path, name, **kw):
    from osgeo import gdal

    out = str(tmp_path / f"{name}.tif")
    estimate_velocity(str(tmp_path / "s.tif"), "mf-raft", out, frame_stride=1, background="none", contrast=False,
                      symmetries=1, adaptation_steps=0, consensus_check=False, device="cpu", **kw)
    return read_velocity_raster(out), gdal.Open(out).GetMetadataItem("RIVERFLOW_NETWORK_SCALE")


def test_the_network_sees_the_tile_resampled_and_the_velocity_is_in_the_stacks_pixels(tmp_path, shift_matcher):
    from riverflow.models.inference import default_model_path

    write_stack(tmp_path / "s.tif", moving_frames((64, 64), 8, 2.0, -2.0, seed=4), res=0.02, fps=20.0)
    # the shipped weights' tiles (85 px, seen by the network as 128 px) hold this 64 x 64 px stack at once
    vel, scale = _run(tmp_path, "auto", model_path=default_model_path())
    assert scale == "1.5"
    assert set(shift_matcher) == {(6, 96, 96)}  # 6-frame windows, resampled by 1.5
    # Eq. 10 on the stack's pixels: u = dx R / dT = 2 x 0.02 / 0.05 = 0.8 m/s, v = -dy R / dT = 0.8 m/s
    assert np.nanmedian(vel.u) == pytest.approx(0.8, abs=1e-6)
    assert np.nanmedian(vel.v) == pytest.approx(0.8, abs=1e-6)
    shift_matcher.clear()
    vel, scale = _run(tmp_path, "one", model_path=default_model_path(), network_scale=1.0)
    assert scale == "1" and set(shift_matcher) == {(6, 64, 64)}
    assert np.nanmedian(vel.u) == pytest.approx(0.8, abs=1e-6)


def test_weights_from_elsewhere_run_at_their_own_scale_unless_told(tmp_path, shift_matcher):
    """Weights from riverflow:trainmodel were trained on the stack's own pixels: auto leaves them at 1;
    adapted copies record the scale they were adapted at, and auto reuses it."""
    from riverflow.models.inference import default_model_path
    from riverflow.models.weights import read_safetensors, write_safetensors

    write_stack(tmp_path / "s.tif", moving_frames((64, 64), 8, 2.0, -2.0, seed=4), res=0.02, fps=20.0)
    tensors, metadata = read_safetensors(default_model_path())
    write_safetensors(str(tmp_path / "mine.safetensors"), tensors, metadata)
    _, scale = _run(tmp_path, "mine", model_path=str(tmp_path / "mine.safetensors"))
    assert scale == "1" and set(shift_matcher) == {(6, 64, 64)}
    write_safetensors(str(tmp_path / "adapted.safetensors"), tensors, dict(metadata, network_scale="2"))
    shift_matcher.clear()
    vel, scale = _run(tmp_path, "adapted", model_path=str(tmp_path / "adapted.safetensors"))
    assert scale == "2" and set(shift_matcher) == {(6, 128, 128)}
    assert np.nanmedian(vel.u) == pytest.approx(0.8, abs=1e-6)


@pytest.mark.parametrize("scale", [0.25, 5.0, -1.0])
def test_a_network_scale_out_of_range_is_refused_before_any_work(tmp_path, scale):
    pytest.importorskip("torch")
    write_stack(tmp_path / "s.tif", moving_frames((64, 64), 8, 1.0, 0.0), res=0.02, fps=20.0)
    with pytest.raises(RiverFlowError, match=r"NETWORK_SCALE is .*; give 0 \(auto\) or a factor between 0.5 and 3"):
        estimate_velocity(str(tmp_path / "s.tif"), "mf-raft", str(tmp_path / "v.tif"), network_scale=scale)
    assert not (tmp_path / "v.tif").exists()
