"""Exact-motion training instances (models/exact_motion.py): the imagery moves as the target says."""

import math

import numpy as np
import pytest

from riverflow.models import exact_motion


def test_uniform_flow_trajectories_are_exact():
    flow = np.stack([np.full((40, 50), 2.0, np.float32), np.full((40, 50), -1.0, np.float32)])
    origins = exact_motion.trajectory_origins(flow, 5)
    gx, gy = np.meshgrid(np.arange(50, dtype=np.float32), np.arange(40, dtype=np.float32))
    for k, (x, y) in enumerate(origins):
        np.testing.assert_allclose(x, gx - 2.0 * k, atol=1e-4)
        np.testing.assert_allclose(y, gy + 1.0 * k, atol=1e-4)


def test_rotating_flow_trajectories_stay_on_their_circle():
    # solid-body rotation about the centre, omega rad per stride: a point reaching x after k strides
    # started k omega earlier on the same circle (a non-uniform steady flow with a closed-form answer)
    size, omega = 81, 0.02
    yy, xx = np.mgrid[:size, :size].astype(np.float32) - 40.0
    flow = np.stack([-omega * yy, omega * xx]).astype(np.float32)
    origins = exact_motion.trajectory_origins(flow, 4)
    radius, angle = np.hypot(xx, yy), np.arctan2(yy, xx)
    inner = radius < 30
    for k, (x, y) in enumerate(origins):
        ox, oy = x - 40.0, y - 40.0
        assert np.abs(np.hypot(ox, oy) - radius)[inner].max() < 0.02
        turn = (np.arctan2(oy, ox) - angle + math.pi) % (2 * math.pi) - math.pi
        assert np.abs(turn + k * omega)[inner & (radius > 5)].max() < 1e-3


def test_frames_follow_the_target_displacement(monkeypatch):
    # brightness constancy with the stated flow: frame k+1 sampled back along the target flow is frame k
    # (the surface alone: a static bed, a bank or a renewing pattern are not carried by the flow)
    import cv2

    for name in ("BED_PROBABILITY", "BANK_PROBABILITY", "RENEWAL_PROBABILITY"):
        monkeypatch.setattr(exact_motion, name, 0.0)
    rng = np.random.default_rng([3, 0, 0])
    frames, flow, valid = exact_motion.make_instance(rng, 64, 6)
    assert frames.shape == (6, 64, 64) and flow.shape == (2, 64, 64) and valid.shape == (64, 64)
    assert np.isfinite(frames).all() and 0 <= frames.min() and frames.max() <= 255
    gx, gy = np.meshgrid(np.arange(64, dtype=np.float32), np.arange(64, dtype=np.float32))
    warped = cv2.remap(frames[1], gx + flow[0], gy + flow[1], cv2.INTER_CUBIC)
    keep = valid > 0
    keep[:12], keep[-12:], keep[:, :12], keep[:, -12:] = False, False, False, False
    moved = np.abs(warped - frames[0])[keep].mean()
    still = np.abs(frames[1] - frames[0])[keep].mean()
    assert moved < 0.1 * still, (moved, still)


def test_instances_are_reproducible_and_banks_are_invalid():
    a = exact_motion.make_instance(np.random.default_rng([0, 0, 7]), 48, 4)
    b = exact_motion.make_instance(np.random.default_rng([0, 0, 7]), 48, 4)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)
    banks = 0
    for i in range(40):
        frames, flow, valid = exact_motion.make_instance(np.random.default_rng([1, 0, i]), 48, 4)
        if (valid == 0).any():
            banks += 1
            assert np.all(flow[:, valid == 0] == 0)
            # the bank does not move
            assert np.abs(frames[1] - frames[0])[valid == 0].max() < 1e-3
        speed = np.hypot(flow[0], flow[1])[valid > 0]
        assert speed.size == 0 or speed.max() < exact_motion.DISPLACEMENT_RANGE[1] * 2.0
    assert 2 <= banks <= 20  # BANK_PROBABILITY 0.2 of 40


def test_dataset_items_match_the_patch_dataset_layout():
    pytest.importorskip("torch")
    data = exact_motion.ExactMotionDataset(3, size=32, sequence_length=5, channels=3, seed=2)
    item = data[1]
    assert tuple(item["frames"].shape) == (5, 3, 32, 32)
    assert tuple(item["flow"].shape) == (2, 32, 32) and tuple(item["valid"].shape) == (32, 32)
    again = exact_motion.ExactMotionDataset(3, size=32, sequence_length=5, channels=3, seed=2)[1]
    assert bool((item["frames"] == again["frames"]).all())


def _quiet_video(monkeypatch):
    """No sensor noise, flicker or blur in the clips' photometric randomisation (brightness constancy)."""
    from riverflow.models import dataset

    for key, value in (("noise_sigma", (0.0, 0.0)), ("flicker", 0.0), ("blur_probability", 0.0)):
        monkeypatch.setitem(dataset.AUGMENTATION, key, value)


def _constancy(frames, flow, valid, margin=16):
    """Mean |frame 1 sampled back along the flow - frame 0| against |frame 1 - frame 0| inside ``margin``."""
    import cv2

    size = frames.shape[-1]
    gx, gy = np.meshgrid(np.arange(size, dtype=np.float32), np.arange(size, dtype=np.float32))
    warped = cv2.remap(frames[1], gx + flow[0], gy + flow[1], cv2.INTER_CUBIC)
    keep = valid > 0
    keep[:margin], keep[-margin:], keep[:, :margin], keep[:, -margin:] = False, False, False, False
    return np.abs(warped - frames[0])[keep].mean(), np.abs(frames[1] - frames[0])[keep].mean()


def _clip(seed, size=96, travel_at_least=0.0, **info_wanted):
    """The first clip instance from seeds (seed, 0, i) whose draw travels at least ``travel_at_least`` px."""
    for i in range(200):
        info = {}
        out = exact_motion.make_clip_instance(np.random.default_rng([seed, 0, i]), size, 6, info)
        if info["travel"] >= travel_at_least and all(info[k] == v for k, v in info_wanted.items()):
            return out, info
    raise AssertionError("no such draw in 200 seeds")


def test_clip_windows_follow_the_target_displacement_with_the_bed_removed(monkeypatch):
    # a whole stack over a static bed at visibility 0.6, the pattern travelling 80 px or more: its temporal
    # median is the bed alone, so the prepared window (median removed, contrast normalised, as the engine
    # hands it to a network) moves as the target says, bed or not
    _quiet_video(monkeypatch)
    monkeypatch.setattr(exact_motion, "BED_PROBABILITY", 1.0)
    monkeypatch.setattr(exact_motion, "BED_VISIBILITY", (0.6, 0.6))
    for name in ("BANK_PROBABILITY", "RENEWAL_PROBABILITY"):
        monkeypatch.setattr(exact_motion, name, 0.0)
    # (the residual is not zero: a median over a few dozen frames still holds a trace of the pattern's
    # coarsest scales; a target of one stack frame's motion at stride 3 leaves 0.85 x the frame difference)
    (frames, flow, valid), info = _clip(4, travel_at_least=80.0)
    assert frames.shape == (6, 96, 96) and flow.shape == (2, 96, 96)
    assert 0 <= frames.min() and frames.max() <= 255
    assert info["frames"] >= 5 * info["stride"] + 1
    moved, still = _constancy(frames, flow, valid)
    assert moved < 0.3 * still, (moved, still, info)
    # the per-stride target is the stride's worth of per-frame motion: 1 to 4 frames of it
    assert exact_motion.DISPLACEMENT_RANGE[0] * 0.3 < np.median(np.hypot(*flow)) < exact_motion.DISPLACEMENT_RANGE[1] * 2


def test_clip_target_is_per_network_stride_not_per_stack_frame(monkeypatch):
    # the same brightness constancy holds for a stride of 3 stack frames: the target spans all three
    _quiet_video(monkeypatch)
    for name in ("BED_PROBABILITY", "BANK_PROBABILITY", "RENEWAL_PROBABILITY"):
        monkeypatch.setattr(exact_motion, name, 0.0)
    (frames, flow, valid), info = _clip(5, travel_at_least=60.0, stride=3)
    moved, still = _constancy(frames, flow, valid)
    assert moved < 0.3 * still, (moved, still, info)


def test_clip_instances_are_reproducible_and_dataset_items_keep_the_layout():
    pytest.importorskip("torch")
    a = exact_motion.make_clip_instance(np.random.default_rng([2, 0, 3]), 48, 6)
    b = exact_motion.make_clip_instance(np.random.default_rng([2, 0, 3]), 48, 6)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)
    item = exact_motion.ExactMotionDataset(2, size=48, sequence_length=6, channels=3, seed=2, clips=True)[1]
    assert tuple(item["frames"].shape) == (6, 3, 48, 48) and tuple(item["flow"].shape) == (2, 48, 48)
