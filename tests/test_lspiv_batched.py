"""LSPIV's batched correlation against a straightforward one, window by window.

The engine correlates shared blocks of the interrogation windows in batched
single-precision FFTs (``lspiv.ensemble_correlation``). The reference here is
the textbook form (as RiverFlow computed it before issue 22): per frame pair
and per window, the mean-free template zero-padded into its mean-free search
area, correlated by a double-precision FFT, the planes summed over the pairs.
Both feed the same peak search, so any difference is the correlation's.
"""

import numpy as np
import pytest

from riverflow.engine.velocity import lspiv

from velocity_fixtures import moving_frames, shear_field


def reference_correlation(frames, rows, cols, window, search, threads=None):
    """Planes and energies of :func:`lspiv.ensemble_correlation`, one window and one pair at a time."""
    frames = np.asarray(frames, dtype=np.float64)
    size, lags = window + 2 * search, 2 * search + 1
    plane = np.zeros((rows.size, cols.size, lags, lags))
    energy_a = np.zeros((rows.size, cols.size))
    energy_b = np.zeros((rows.size, cols.size))
    for k in range(len(frames) - 1):
        for i, r in enumerate(rows):
            for j, c in enumerate(cols):
                a = frames[k, r:r + window, c:c + window]
                b = frames[k + 1, r - search:r + window + search, c - search:c + window + search]
                a, b = a - a.mean(), b - b.mean()
                spectrum = np.conj(np.fft.rfft2(a, s=(size, size))) * np.fft.rfft2(b)
                plane[i, j] += np.fft.irfft2(spectrum, s=(size, size))[:lags, :lags]
                energy_a[i, j] += (a * a).sum()
                energy_b[i, j] += (b * b).sum() * window * window / float(size * size)
    return plane, energy_a, energy_b


def _stacks():
    dx, dy = shear_field((160, 192), 2.0, 0.3, 20.0)
    return {"uniform 2.3, -1.7 px": moving_frames((160, 160), 2, 2.3, -1.7),
            "channel profile, 3 frames": moving_frames((160, 192), 3, dx, dy)}


@pytest.mark.parametrize("settings", [dict(), dict(window=16, search=8), dict(window=24, overlap=25, search=5),
                                      dict(window=32, overlap=75, search=8)])
@pytest.mark.parametrize("stack", sorted(_stacks()))
def test_batched_correlation_gives_the_window_by_window_field_within_0_001_px(monkeypatch, stack, settings):
    frames = _stacks()[stack]
    fast = lspiv.correlate_window(frames, threads=2, **settings)
    monkeypatch.setattr(lspiv, "ensemble_correlation", reference_correlation)
    slow = lspiv.correlate_window(frames, **settings)
    # the same vectors survive the filters, and they agree far inside 0.01 px
    assert np.array_equal(np.isnan(fast), np.isnan(slow))
    assert np.isfinite(slow).mean() > 0.5
    assert np.nanmax(np.abs(fast - slow)) < 0.001


def test_batched_planes_match_the_window_by_window_planes_to_float32_precision():
    frames = _stacks()["channel profile, 3 frames"]
    rows = lspiv._window_starts(frames.shape[1], 32, 16, 16)
    cols = lspiv._window_starts(frames.shape[2], 32, 16, 16)
    got = lspiv.ensemble_correlation(frames, rows, cols, 32, 16, threads=1)
    want = reference_correlation(frames, rows, cols, 32, 16)
    for g, w in zip(got, want):
        assert np.abs(g - w).max() <= 1e-5 * np.abs(w).max()


def test_one_thread_or_two_give_the_same_field():
    frames = _stacks()["channel profile, 3 frames"]
    one = lspiv.correlate_window(frames, threads=1)
    two = lspiv.correlate_window(frames, threads=2)
    assert np.allclose(one, two, atol=1e-5, equal_nan=True)


def test_grid_interpolation_is_scipys_bilinear_bit_for_bit():
    from scipy import ndimage

    rng = np.random.default_rng(3)
    grid = rng.normal(size=(9, 13))
    grid[rng.random(grid.shape) < 0.3] = -0.0
    gi = np.clip((np.arange(150) - 15.5) / 16.0, 0, 8)
    gj = np.clip((np.arange(220) - 15.5) / 16.0, 0, 12)
    want = ndimage.map_coordinates(grid, np.meshgrid(gi, gj, indexing="ij"), order=1, mode="nearest")
    assert lspiv._TensorBilinear(gi, gj, grid.shape)(grid).tobytes() == want.tobytes()


def test_local_maxima_of_the_planes_are_scipys_with_ties_and_edges():
    """The second-peak search's "at least as high as its 8 neighbours" by shifted maxima equals scipy's
    maximum filter over the 8 neighbours (lags beyond the plane's edge do not count), ties included."""
    from scipy import ndimage

    rng = np.random.default_rng(5)
    neighbours = np.ones((1, 1, 3, 3), dtype=bool)
    neighbours[..., 1, 1] = False
    for shape in ((4, 6, 33, 33), (2, 3, 3, 3), (1, 1, 5, 5)):
        plane = np.round(rng.normal(size=shape), 1)  # rounded: many equal neighbours
        want = plane >= ndimage.maximum_filter(plane, footprint=neighbours, mode="constant", cval=-np.inf)
        assert np.array_equal(plane >= lspiv._max_3x3(plane), want)


@pytest.mark.parametrize("chunk", [1, 7, 64])
def test_transforms_in_bands_of_block_rows_give_the_same_bytes(monkeypatch, chunk):
    """The transform calls cover bands of block rows (``CHUNK_BLOCKS`` blocks at most, to keep their
    buffers small); every block is transformed on its own and the pairs summed in the same groups,
    so any banding gives the planes, energies and field of one call over all blocks, bit for bit."""
    frames = _stacks()["channel profile, 3 frames"]
    rows = lspiv._window_starts(frames.shape[1], 32, 16, 16)
    cols = lspiv._window_starts(frames.shape[2], 32, 16, 16)
    monkeypatch.setattr(lspiv, "CHUNK_BLOCKS", 10 ** 9)
    whole = lspiv.ensemble_correlation(frames, rows, cols, 32, 16, threads=1)
    field = lspiv.correlate_window(frames, threads=1)
    monkeypatch.setattr(lspiv, "CHUNK_BLOCKS", chunk)
    banded = lspiv.ensemble_correlation(frames, rows, cols, 32, 16, threads=1)
    assert all(np.array_equal(a, b) for a, b in zip(whole, banded))
    assert lspiv.correlate_window(frames, threads=1).tobytes() == field.tobytes()
