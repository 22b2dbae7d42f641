"""Tile seams: windows dealt in turn to two tile grids half a step apart, the maps averaged.

A network reads a little differently near its tile's edge than in its middle; with one grid of
tiles that becomes a pattern along the grid (seams). Known answer: a method whose reading is exact
in a tile's middle and 10 % low at its edge, on a uniform flow.
"""

import numpy as np
import pytest

from riverflow.engine.velocity import methods
from riverflow.engine.velocity.run import estimate_velocity
from riverflow.engine.velocity.tiling import plan_tiles, tile_plans
from velocity_fixtures import moving_frames, write_stack

TILE, OVERLAP = 64, 16
TRUE_DX = 2.0


def _covered(shape, tiles):
    cover = np.zeros(shape, dtype=int)
    for t in tiles:
        cover[t.slices] += 1
    return cover


def test_a_moved_grid_covers_the_raster_with_full_size_tiles_and_offset_zero_is_the_plain_grid():
    shape = (100, 300)
    plain = plan_tiles(shape, TILE, OVERLAP)
    assert plan_tiles(shape, TILE, OVERLAP, offset=0) == plain
    moved = plan_tiles(shape, TILE, OVERLAP, offset=24)
    assert (_covered(shape, moved) >= 1).all()
    assert all((t.rows, t.cols) == (TILE, TILE) for t in moved)
    # the inner tiles start half a step (24 px) later; a tile stays at each edge
    assert sorted({t.col0 for t in moved}) == [0, 24, 72, 120, 168, 216, 236]
    assert sorted({t.col0 for t in plain}) == [0, 48, 96, 144, 192, 236]


def test_windows_go_to_the_grids_in_consecutive_runs_of_whole_cycles():
    plans = tile_plans((100, 300), TILE, OVERLAP, None, windows=19, grids=2, cycle=4)
    # 4 whole cycles, 2 per grid; the unfinished cycle (16-18) with the last grid
    assert [numbers for _, numbers in plans] == [list(range(8)), list(range(8, 19))]
    # every window once; every orientation of the cycle in each grid
    assert sorted(plans[0][1] + plans[1][1]) == list(range(19))
    assert [numbers for _, numbers in tile_plans((100, 300), TILE, OVERLAP, None, windows=9, grids=2,
                                                 cycle=4)] == [[0, 1, 2, 3], [4, 5, 6, 7, 8]]
    assert [numbers for _, numbers in tile_plans((100, 300), TILE, OVERLAP, None, windows=3, grids=2,
                                                 cycle=1)] == [[0], [1, 2]]
    assert all({k % 4 for k in numbers} == {0, 1, 2, 3} for _, numbers in plans)
    # too few windows for two whole cycles, one grid asked for, or a raster that fits one tile: one grid
    for args in (dict(windows=7, grids=2, cycle=4), dict(windows=19, grids=1, cycle=4)):
        (single,) = tile_plans((100, 300), TILE, OVERLAP, None, **args)
        assert single[1] == list(range(args["windows"]))
    assert len(tile_plans((60, 64), TILE, OVERLAP, None, windows=19, grids=2, cycle=4)) == 1


class _EdgeShyFlow(methods.WindowFlow):
    """Reads TRUE_DX exactly from 16 px inside its tile, falling linearly to 0.9 x at the tile's edge."""

    background = "none"
    tile_size = TILE

    def __init__(self, grids, calls):
        super().__init__(None)
        self.tile_grids = grids
        self.calls = calls

    def tile_overlap_for(self, tile_size):
        return OVERLAP

    def __call__(self, frames, window=0, windows=1):
        self.calls.append(window)
        h, w = frames.shape[1:]
        rows, cols = np.mgrid[:h, :w]
        edge = np.minimum(np.minimum(rows, h - 1 - rows), np.minimum(cols, w - 1 - cols))
        gain = 0.9 + 0.1 * np.minimum(1.0, edge / 16.0)
        return np.stack([TRUE_DX * gain, np.zeros_like(gain)]).astype(np.float32)


def _run(tmp_path, monkeypatch, grids):
    calls = []

    class Method(methods.FlowMethod):
        name = "raft"

        def open(self, options, progress):
            return _EdgeShyFlow(grids, calls)

    monkeypatch.setitem(methods._REGISTRY, "raft", Method())
    stack = tmp_path / "s.tif"
    if not stack.exists():
        write_stack(stack, moving_frames((112, 400), 13, TRUE_DX, 0.0), res=0.02, fps=20.0)
    out = tmp_path / f"v{grids}.tif"
    res = estimate_velocity(str(stack), "raft", str(out), frame_stride=1, sequence_length=2)
    from riverflow.engine.geotiff import read_velocity_raster

    return read_velocity_raster(str(out)), calls, res


def test_two_grids_halve_the_seams_of_a_method_that_reads_low_at_its_tile_edge(tmp_path, monkeypatch):
    """Along the middle rows (cols 64-336, away from the raster edges, where a tile's edge is on the
    border and keeps full weight): measured, one grid spreads the reading over 0.947-0.997 of the truth,
    two grids over 0.972-0.998 (the fundamental of the pattern cancels, its sharper harmonics not), the
    mean 0.988 both. Every window runs once in both cases."""
    one, calls_one, res_one = _run(tmp_path, monkeypatch, 1)
    two, calls_two, res_two = _run(tmp_path, monkeypatch, 2)
    middle = (slice(40, 72), slice(64, 336))
    profile_one = np.median(one.u[middle] / (TRUE_DX * 0.02 * 20.0), axis=0)
    profile_two = np.median(two.u[middle] / (TRUE_DX * 0.02 * 20.0), axis=0)
    spread_one = profile_one.max() - profile_one.min()
    spread_two = profile_two.max() - profile_two.min()
    assert spread_one == pytest.approx(0.050, abs=0.003)
    assert spread_two <= 0.55 * spread_one
    assert profile_two.mean() == pytest.approx(profile_one.mean(), abs=0.005)
    # 12 windows: each runs on the tiles of one grid only (8 tiles a grid here, 9 for the moved one)
    assert sorted(set(calls_one)) == sorted(set(calls_two)) == list(range(12))
    tiles_one = len(plan_tiles((112, 400), TILE, OVERLAP))
    tiles_moved = len(plan_tiles((112, 400), TILE, OVERLAP, offset=(TILE - OVERLAP) // 2))
    assert len(calls_one) == 12 * tiles_one
    assert len(calls_two) == 6 * tiles_one + 6 * tiles_moved
    from osgeo import gdal

    assert gdal.Open(str(tmp_path / "v2.tif")).GetMetadataItem("RIVERFLOW_TILE_GRIDS") == "2"
    assert gdal.Open(str(tmp_path / "v1.tif")).GetMetadataItem("RIVERFLOW_TILE_GRIDS") == "1"
