"""The networks run several windows in one forward pass (issue 22): the same flows as one at a time.

Known answers: a window's flow does not depend on the other windows of its batch (instance norm is
per window, nothing else mixes the batch at inference), so batched and one-by-one flows agree to
float32 rounding; a whole velocity run gives the same raster with batches of 8 and of 1.
"""

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from riverflow.models import flow_methods, inference  # noqa: E402
from riverflow.models.mfraft import build_mfraft  # noqa: E402

from velocity_fixtures import write_stack  # noqa: E402


@pytest.fixture(scope="module")
def small():
    torch.manual_seed(0)
    return build_mfraft("small").eval()


def textured(shape, shift, frames, seed=0):
    """``frames`` frames of a smooth random texture moving ``shift`` (dx, dy) px per frame (whole px)."""
    import cv2

    rng = np.random.default_rng(seed)
    h, w = shape
    base = cv2.GaussianBlur(rng.uniform(0, 255, (h + 64, w + 64)).astype(np.float32), (0, 0), 1.5)
    base = np.clip(128 + 4 * (base - base.mean()), 0, 255)
    return np.stack([np.roll(base, (k * shift[1], k * shift[0]), axis=(0, 1))[32:32 + h, 32:32 + w]
                     for k in range(frames)]).astype(np.float32)


def test_batched_windows_give_each_window_its_own_flow_in_order(small):
    # three shapes mixed, more windows of one shape than a batch holds (batches of 8 and 3)
    windows = [textured((64, 64), (1, 0), 3, seed=s) for s in range(11)]
    windows += [textured((48, 80), (0, 2), 3, seed=20), textured((64, 64), (2, 1), 3, seed=21),
                textured((72, 40), (1, 1), 4, seed=22)]
    alone = [inference.predict_flow(small, w, iterations=3) for w in windows]
    together = inference.predict_flows(small, windows, iterations=3)
    assert len(together) == len(windows)
    for a, b in zip(alone, together):
        assert a.shape == b.shape and b.dtype == np.float32
        assert np.abs(a - b).max() < 1e-4


def test_batch_size_is_bounded_by_the_correlation_memory():
    assert inference.batch_size(128, 128) == inference.MAX_BATCH
    assert inference.batch_size(512, 512) == 6  # 85 MiB of correlation per window, 512 MiB a batch
    assert inference.batch_size(768, 768) == 1


@pytest.mark.parametrize("passes,scale", [(1, 1.0), (4, 1.0), (4, 1.5)])
def test_a_network_s_batched_windows_equal_each_window_run_in_its_orientation(passes, scale):
    """NetworkFlow.flows on 6 windows: window k in orientation k mod passes, mapped back, exactly what
    predict_flow gives on that window's mirrored frames, mapped back by hand (at NETWORK_SCALE 1.5: on
    the frames resampled to 96 px, the flow brought back to the 64 px tile)."""
    net = flow_methods.NetworkFlow(symmetries=passes, iterations=4, scale=scale)
    frames = textured((64, 64), (2, 1), 5 + 6)
    windows = [frames[s:s + 6] for s in range(6)]
    batched = net.flows(windows, 0, len(windows))
    size = int(round(64 * scale))
    for k, window in enumerate(windows):
        fx, fy, tr = flow_methods.SYMMETRY_PASSES[passes][k % passes]
        resampled = flow_methods.resample_frames(window, size, size) if scale != 1.0 else window
        seen = flow_methods.transform_frames(resampled, fx, fy, tr)
        by_hand = flow_methods.flow_back(inference.predict_flow(net.model, seen, 4), fx, fy, tr)
        by_hand = flow_methods.flow_to_tile(by_hand.astype(np.float32), 64, 64)
        assert batched[k].shape == (2, 64, 64)
        assert np.abs(batched[k] - by_hand).max() < 1e-4


def test_fewer_windows_than_orientations_average_every_orientation_of_each_window():
    net = flow_methods.NetworkFlow(symmetries=4, iterations=4, scale=1.0)
    window = textured((64, 64), (1, 2), 6)
    by_hand = np.mean([flow_methods.flow_back(inference.predict_flow(
        net.model, flow_methods.transform_frames(window, *o), 4), *o) for o in flow_methods.SYMMETRY_PASSES[4]],
        axis=0)
    (batched,) = net.flows([window], 0, 1)
    assert np.abs(batched - by_hand).max() < 1e-4


def test_a_velocity_run_gives_the_same_raster_with_batches_of_eight_and_of_one(tmp_path, monkeypatch):
    from riverflow.engine.geotiff import read_velocity_raster
    from riverflow.engine.velocity.run import estimate_velocity

    write_stack(tmp_path / "s.tif", textured((96, 160), (2, 0), 24).astype(np.uint8), res=0.05, fps=10.0)
    common = dict(frame_stride=1, iterations=4, tile_size=64, consensus_check=False, adaptation_steps=0)
    estimate_velocity(str(tmp_path / "s.tif"), "mf-raft", str(tmp_path / "batched.tif"), **common)
    monkeypatch.setattr(inference, "MAX_BATCH", 1)
    estimate_velocity(str(tmp_path / "s.tif"), "mf-raft", str(tmp_path / "single.tif"), **common)
    a, b = read_velocity_raster(str(tmp_path / "batched.tif")), read_velocity_raster(str(tmp_path / "single.tif"))
    assert np.isfinite(a.u).mean() > 0.9
    # 0.05 m/px, dT 0.1 s: 1e-3 px per stride is 5e-4 m/s
    assert np.nanmax(np.abs(a.u - b.u)) < 5e-4 and np.nanmax(np.abs(a.v - b.v)) < 5e-4


def test_cached_frame_encodings_give_the_flows_computed_afresh(small):
    """Windows one frame apart share all but one frame: with the encoding cache each frame is encoded
    once (5 windows of 4 frames in two batches: 8 frames, not 20; within a batch a shared frame is
    encoded once anyway), and the flows are those computed without it."""
    frames = textured((64, 64), (1, 1), 8)
    windows = [frames[s:s + 4] for s in range(5)]
    cache = inference.EncodingCache()
    cached = inference.predict_flows(small, windows[:3], iterations=3, cache=cache)
    cached += inference.predict_flows(small, windows[3:], iterations=3, cache=cache)  # a second batch reuses
    fresh = inference.predict_flows(small, windows, iterations=3)
    for a, b in zip(cached, fresh):
        assert np.abs(a - b).max() < 1e-4
    feature_misses = 8  # every frame once
    context_misses = 5  # every window's first frame once
    assert cache.misses == feature_misses + context_misses
    assert cache.hits == 3  # frames 3, 4, 5 of the second batch were encoded in the first


def test_the_encoding_cache_keeps_to_its_memory_bound():
    cache = inference.EncodingCache(max_bytes=10 * 4 * 100)
    for k in range(25):
        cache.put(("features", str(k)), torch.zeros(100))
    assert cache.get(("features", "24")) is not None and cache.get(("features", "0")) is None
    assert sum(v.numel() * 4 for v in cache._items.values()) <= 10 * 4 * 100
