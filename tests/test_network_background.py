"""SUBTRACT_BACKGROUND auto for the networks: the temporal median is removed where it can be estimated.

A static bed seen through the water matches itself at zero motion and pulls a network's reading down;
the temporal median of a stack over which the surface pattern travels far is that static layer alone.
Known answers: a texture moving 1.5 px per frame (3 px per stride 2) seen through a 40 % static bed.
"""

import math
import os
import re
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from riverflow.engine.geotiff import read_velocity_raster  # noqa: E402
from riverflow.engine.progress import Progress  # noqa: E402
from riverflow.engine.velocity.preprocess import NETWORK_BACKGROUND_MIN_TRAVEL_PX  # noqa: E402
from riverflow.engine.velocity.run import estimate_velocity  # noqa: E402
import riverflow.models.flow_methods  # noqa: E402,F401 (registers MF-RAFT and RAFT with the engine)

from velocity_fixtures import moving_frames, texture, write_stack  # noqa: E402

RES, FPS, STEP = 0.01, 25.0, 1.5  # m/px, frames/s, px per stack frame


def _reading(tmp_path, frames, background, name):
    lines = []
    out = str(tmp_path / f"{name}.tif")
    estimate_velocity(str(tmp_path / "s.tif"), "mf-raft", out, frame_stride=2, background=background,
                      adaptation_steps=0, consensus_check=False, progress=Progress(None, None, lines.append))
    vel = read_velocity_raster(out)
    per_stride = np.nanmedian(np.hypot(vel.u, vel.v)[16:-16, 16:-16]) * (2 / FPS) / RES
    return per_stride, vel.metadata.get("RIVERFLOW_BACKGROUND"), lines


def test_auto_removes_the_static_bed_for_a_network_when_the_pattern_travels_far(tmp_path):
    frames = 41  # the pattern travels 60 px over the stack
    assert STEP * (frames - 1) >= NETWORK_BACKGROUND_MIN_TRAVEL_PX
    bed = texture((128, 128), seed=5, grain=2.0)
    write_stack(tmp_path / "s.tif", moving_frames((128, 128), frames, STEP, 0.0, static=bed, static_weight=0.4),
                res=RES, fps=FPS)
    auto, used, lines = _reading(tmp_path, frames, "auto", "auto")
    raw, raw_used, _ = _reading(tmp_path, frames, "none", "none")
    assert used == "median" and raw_used == "none"
    assert any("temporal median is removed before the network" in line for line in lines)
    # the truth is 3 px per stride: the bed pulls the raw reading down, the median removes it
    assert auto == pytest.approx(3.0, rel=0.05)
    assert abs(auto - 3.0) < abs(raw - 3.0)


def test_auto_keeps_raw_frames_for_a_network_on_a_short_clip(tmp_path):
    frames = 17  # 24 px of travel: the median would still hold the moving pattern
    assert STEP * (frames - 1) < NETWORK_BACKGROUND_MIN_TRAVEL_PX
    write_stack(tmp_path / "s.tif", moving_frames((128, 128), frames, STEP, 0.0), res=RES, fps=FPS)
    _, used, lines = _reading(tmp_path, frames, "auto", "auto")
    assert used == "none"
    line = next(line for line in lines if "the network sees the frames as they are" in line)
    # the advice: how long a clip lets the median hold the bed alone. The pattern moves 1.5 px a frame,
    # so 48 px of travel take 32 frame steps: 33 frames, 1.3 s at 25 fps (the probe measures the speed,
    # hence a frame or two either way)
    needed = math.ceil(NETWORK_BACKGROUND_MIN_TRAVEL_PX / STEP) + 1
    found = re.search(r"a clip of at least ([0-9.]+) s at this speed \((\d+) frames at 25 fps; this stack has 17\)",
                      line)
    assert found, line
    assert abs(int(found.group(2)) - needed) <= 2
    assert float(found.group(1)) == pytest.approx(int(found.group(2)) / FPS, abs=0.06)


def test_auto_keeps_raw_frames_where_nothing_moves_beside_fast_water(tmp_path):
    """Left: the moving texture over the bed; right: the static bed alone with sensor noise. The whole
    stack's pattern travels far, but where nothing moves the median is everything, and frames minus it
    are noise the network reads as motion: auto weighs the median by the local motion (DIS on the first
    window). Measured: moving half 3.01 px per stride (truth 3), still half 1.16 (median everywhere:
    1.53; raw frames 0.33: the weight only partly sees through DIS's reading of the noise)."""
    frames = 41
    bed = texture((128, 192), seed=5, grain=2.0)
    stack = moving_frames((128, 192), frames, STEP, 0.0, static=bed, static_weight=0.4)
    stack[:, :, 112:] = bed[None, :, 112:] + np.random.default_rng(0).normal(0.0, 3.0, (frames, 128, 80))
    write_stack(tmp_path / "s.tif", stack, res=RES, fps=FPS)
    moving, still = {}, {}
    for background in ("auto", "median"):
        out = str(tmp_path / f"{background}.tif")
        estimate_velocity(str(tmp_path / "s.tif"), "mf-raft", out, frame_stride=2, background=background,
                          adaptation_steps=0, consensus_check=False)
        vel = read_velocity_raster(out)
        per_stride = np.hypot(vel.u, vel.v) * (2 / FPS) / RES
        moving[background] = np.nanmedian(per_stride[16:-16, 16:80])
        still[background] = np.nanmedian(per_stride[16:-16, 136:-16])
    assert moving["auto"] == pytest.approx(3.0, rel=0.05)
    assert still["auto"] < 0.9 * still["median"]


def _median_removed_weights(tmp_path):
    """The tests' c2 network re-saved with the metadata of weights trained on median-removed frames
    (``input``: ``weights.INPUT_MEDIAN_REMOVED``): what the engine does with such weights, not how well
    c2 reads them."""
    from riverflow.models.weights import INPUT_MEDIAN_REMOVED, load_model, save_model

    model, metadata = load_model(os.path.join(os.path.dirname(__file__), "data", "mfraft_c2.safetensors"))
    path = str(tmp_path / "median_removed.safetensors")
    save_model(path, model, int(metadata["sequence_length"]), extra={"input": INPUT_MEDIAN_REMOVED})
    return path


def test_weights_trained_on_median_removed_frames_get_it_removed_on_any_clip(tmp_path):
    frames = 17  # 24 px of travel: weights trained on raw frames would see them raw (test above)
    write_stack(tmp_path / "s.tif", moving_frames((128, 128), frames, STEP, 0.0), res=RES, fps=FPS)
    weights = _median_removed_weights(tmp_path)
    for background, used in (("auto", "median"), ("none", "none")):
        lines = []
        out = str(tmp_path / f"{background}.tif")
        estimate_velocity(str(tmp_path / "s.tif"), "mf-raft", out, model_path=weights, frame_stride=2,
                          background=background, adaptation_steps=0, consensus_check=False,
                          progress=Progress(None, None, lines.append))
        assert read_velocity_raster(out).metadata.get("RIVERFLOW_BACKGROUND") == used
        said = [line for line in lines if "these weights learnt from frames prepared so" in line]
        assert said, lines
        if background == "none":  # the user's choice is kept, with a warning naming the fix
            assert said[0].startswith("Warning: SUBTRACT_BACKGROUND=none") and "leave SUBTRACT_BACKGROUND auto" in said[0]
