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
