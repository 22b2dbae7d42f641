"""The surface texture's grain, and the network scale the bundled weights run at because of it.

Known answers: white noise blurred by a Gaussian of standard deviation s has the autocorrelation
exp(-r^2 / 4 s^2), which falls to half at r = 2 s sqrt(ln 2) = 1.665 s, whatever its contrast, with
sensor noise on top or a static pattern behind it (which the temporal median removes).
"""

import math
import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from riverflow.engine.velocity.texture import texture_grain  # noqa: E402

from velocity_fixtures import moving_frames, texture, write_stack  # noqa: E402

HALF_WIDTH_PER_SIGMA = 2.0 * math.sqrt(math.log(2.0))


@pytest.mark.parametrize("sigma", [1.5, 3.0, 4.5])
def test_the_grain_of_blurred_noise_is_its_autocorrelation_half_width(sigma):
    frames = np.stack([texture((192, 256), seed=k, grain=sigma) for k in range(3)])
    grain = texture_grain(frames, np.zeros(frames.shape[1:]))
    assert grain == pytest.approx(HALF_WIDTH_PER_SIGMA * sigma, rel=0.08)


def test_sensor_noise_and_a_static_bed_do_not_change_the_grain():
    rng = np.random.default_rng(3)
    moving = moving_frames((160, 224), 24, 3.0, 1.0, seed=5, grain=2.0)
    clean = texture_grain(moving, None)
    bed = texture((160, 224), seed=9, grain=8.0)
    noisy = 0.5 * moving + 0.5 * bed[None] + rng.normal(0.0, 0.5 * moving.std(), moving.shape)
    measured = texture_grain(noisy, None)
    # the median of 24 frames travelling 76 px holds the bed, not the moving pattern
    assert clean == pytest.approx(HALF_WIDTH_PER_SIGMA * 2.0, rel=0.1)
    assert measured == pytest.approx(clean, rel=0.1)
    # without the median the coarse bed would dominate
    assert texture_grain(noisy, np.zeros(noisy.shape[1:])) > 1.3 * clean


def test_too_little_water_gives_no_grain():
    frames = np.stack([texture((64, 64), seed=k) for k in range(3)])
    water = np.zeros((64, 64), dtype=bool)
    water[:10, :10] = True
    assert math.isnan(texture_grain(frames, None, water))


def test_the_bundled_weights_scale_comes_down_only_on_a_coarse_texture():
    from riverflow.models.flow_methods import SHIPPED_MAX_NETWORK_GRAIN_PX, texture_scale

    assert texture_scale(2.0) == 1.5
    assert texture_scale(SHIPPED_MAX_NETWORK_GRAIN_PX / 1.5) == 1.5
    # 6.3 / 5 = 1.26: the network sees about the largest grain it was shown to read right
    assert texture_scale(5.0) == 1.25
    assert texture_scale(8.0) == 1.0  # never below the stack's own pixels
    assert texture_scale(40.0) == 1.0


def test_auto_runs_the_bundled_weights_at_scale_one_on_a_coarse_texture_and_says_why(tmp_path, shift_matcher):
    from osgeo import gdal

    from riverflow.engine.geotiff import read_velocity_raster
    from riverflow.engine.progress import Progress
    from riverflow.engine.velocity.run import estimate_velocity
    import riverflow.models.flow_methods  # noqa: F401 (registers MF-RAFT)

    # grain 1.665 x 5 = 8.3 px: at 1.5 the network would see 12.5 px, far coarser than the 6.3 px it was shown
    # to read right
    write_stack(tmp_path / "s.tif", moving_frames((64, 64), 12, 2.0, -2.0, seed=4, grain=5.0), res=0.02, fps=20.0)
    lines = []
    out = str(tmp_path / "v.tif")
    estimate_velocity(str(tmp_path / "s.tif"), "mf-raft", out, frame_stride=1, background="none", contrast=False,
                      symmetries=1, adaptation_steps=-1, consensus_check=False, device="cpu",
                      progress=Progress(info=lines.append))
    assert gdal.Open(out).GetMetadataItem("RIVERFLOW_NETWORK_SCALE") == "1"
    assert set(shift_matcher) == {(6, 64, 64)}  # the stack's own pixels
    assert any("Network scale 1 (NETWORK_SCALE auto): the surface texture is coarse" in line for line in lines)
    assert any("Self-supervised adaptation not run" in line for line in lines)
    vel = read_velocity_raster(out)
    assert np.nanmedian(vel.u) == pytest.approx(0.8, abs=1e-6)  # 2 px x 0.02 m / 0.05 s
    # a scale given is kept, coarse or not
    shift_matcher.clear()
    estimate_velocity(str(tmp_path / "s.tif"), "mf-raft", str(tmp_path / "w.tif"), frame_stride=1, background="none",
                      contrast=False, symmetries=1, adaptation_steps=0, consensus_check=False, device="cpu",
                      network_scale=1.5)
    assert gdal.Open(str(tmp_path / "w.tif")).GetMetadataItem("RIVERFLOW_NETWORK_SCALE") == "1.5"
    assert set(shift_matcher) == {(6, 96, 96)}
