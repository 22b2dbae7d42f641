"""Training patches (paper sec. 2.5): Eq. 5 on data, Eq. 8, Eq. 3/7 targets, masks, errors."""

import os

import numpy as np
import pytest

from riverflow.engine.errors import Cancelled, RiverFlowError
from riverflow.engine.geotiff import FrameStack, Grid
from riverflow.engine.patches import dataset_format
from riverflow.engine.patches import extract as ex
from riverflow.engine.progress import Progress

from patches_fixtures import (FPS, RES, SPEED, X0, Y0, crs_wkt, grid_box_wkt, stack_grid, write_rotating_stack,
                              write_translating_stack, write_uniform_velocity)


@pytest.fixture(scope="module")
def survey(tmp_path_factory):
    d = tmp_path_factory.mktemp("patch_survey")
    stack = write_translating_stack(str(d / "stack.tif"), frames=16)
    ref = write_uniform_velocity(str(d / "ref.tif"))
    return stack, ref


def _extract(survey, out, **kw):
    stack, ref = survey
    args = dict(zone=grid_box_wkt(60, 60, 340, 240), points=4, resolutions="0.01,0.014", strides="4,5",
                sequence_length=3, patch_size=48, rotate=True, seed=7, survey_id="S1", output_dir=str(out))
    args.update(kw)
    zone = args.pop("zone")
    return ex.extract_patches(stack, ref, zone, **args)


def test_eq5_rotation_signs_by_hand():
    # 1 m/s east rotated 90 deg counter-clockwise is 1 m/s north, 1 m/s west after 180
    assert np.allclose(ex.rotate_vectors(1.0, 0.0, 90.0), (0.0, 1.0), atol=1e-12)
    assert np.allclose(ex.rotate_vectors(1.0, 0.0, 180.0), (-1.0, 0.0), atol=1e-12)
    assert np.allclose(ex.rotate_vectors(0.0, 1.0, 30.0), (-0.5, np.sqrt(3) / 2), atol=1e-12)
    # north (v > 0) is up on the image: dy negative
    assert ex.velocity_to_pixel_flow(0.0, 0.5, 0.2, 0.01) == (0.0, -10.0)


@pytest.mark.parametrize("theta", [0.0, 30.0, 90.0 + 20.0, 180.0 + 45.0, 270.0 + 70.0])
def test_eq5_texture_in_rotated_patch_moves_like_its_target(survey, theta):
    """Farneback on the rotated patch measures the stored target within 0.05 px."""
    import cv2

    stack = FrameStack(survey[0])
    sampler = ex.FrameStackSampler(stack)
    reference = ex.ReferenceSampler(survey[1], stack.grid)
    zone_at = ex.zone_sampler(np.ones(stack.grid.shape, bool), stack.grid)
    xc, yc = stack.grid.pixel_to_map(200.3, 150.7)
    window = sampler.window_for(xc, yc, 1.0)
    windows = [sampler.read(k, window) for k in (0, 2)]   # stride 2: 4 stack px east
    res, size, dt = 0.012, 96, 2 / FPS
    frames, flow, valid = ex.cut_instance(sampler, windows, reference, zone_at, xc, yc, res, size, theta, dt)
    assert valid.all()
    measured = cv2.calcOpticalFlowFarneback(frames[0], frames[1], None, 0.5, 3, 15, 3, 5, 1.2, 0)
    inner = (slice(20, 76), slice(20, 76))
    mdx, mdy = measured[inner + (0,)].mean(), measured[inner + (1,)].mean()
    # Eq. 5 then Eq. 3: 0.5 m/s east, 0.08 s, 0.012 m/px -> 3.333 px along the rotated east axis
    t = np.radians(theta)
    expect = (SPEED * dt / res * np.cos(t), -SPEED * dt / res * np.sin(t))
    assert np.allclose(flow[0], expect[0], atol=1e-4) and np.allclose(flow[1], expect[1], atol=1e-4)
    assert abs(mdx - flow[0].mean()) < 0.05 and abs(mdy - flow[1].mean()) < 0.05
    if theta:
        # rotating the pixels but not the vectors (the naive crop the paper warns of) is off by > 1 px
        assert np.hypot(mdx - SPEED * dt / res, mdy) > 1.0


def test_target_px_per_stride_and_frames_are_stride_apart(survey, tmp_path):
    """0.5 m/s, stride 5 at 25 fps, 0.01 m/px -> 10 px per stride (Eq. 3, 7)."""
    result = _extract(survey, tmp_path / "ds", resolutions="0.01", strides="5", rotate=False, points=3)
    rows = dataset_format.read_index(result.dataset_dir)
    assert [r["dt"] for r in rows] == [0.2] * 3 and all(r["rotation_deg"] == 0.0 for r in rows)
    for row in rows:
        inst = dataset_format.load_instance(result.dataset_dir, row)
        v = inst["valid"].astype(bool)
        assert v.sum() > 500
        assert np.allclose(inst["flow"][0][v], 10.0, atol=1e-4)
        assert np.allclose(inst["flow"][1][v], 0.0, atol=1e-4)
        # consecutive entries are one stride apart: the content moved 10 px right
        f = inst["frames"].astype(np.float64)
        diff = np.abs(f[1][:, 10:] - f[0][:, :-10])[v[:, 10:] & v[:, :-10]]
        assert diff.mean() < 1.0


def test_eq8_instance_count_and_dataset_files(survey, tmp_path):
    result = _extract(survey, tmp_path / "ds", points=5, resolutions="0.010,0.012,0.016", strides="4,6")
    rows = dataset_format.read_index(result.dataset_dir)
    assert len(rows) == 5 * 3 * 2 == 30
    doc = dataset_format.read_dataset_json(result.dataset_dir)
    assert doc["count"] == 30 and doc["sequence_length"] == 3 and doc["patch_size"] == 48
    assert doc["channels"] == 1 and doc["surveys"] == ["S1"] and doc["flow_units"] == "px per stride"
    combos = {(round(r["x"], 6), round(r["y"], 6), r["resolution"], r["stride"]) for r in rows}
    assert len(combos) == 30
    assert all(r["survey_id"] == "S1" for r in rows)
    files = sorted(os.listdir(os.path.join(result.dataset_dir, "instances")))
    assert files == [f"{i:06d}.npz" for i in range(30)]
    inst = dataset_format.load_instance(result.dataset_dir, 29)
    assert inst["frames"].shape == (3, 48, 48) and inst["frames"].dtype == np.uint8
    assert inst["flow"].shape == (2, 48, 48) and inst["flow"].dtype == np.float32
    assert inst["valid"].dtype == np.uint8
    # rotations: [0, 90] plus 1..3 x 90 -> always in [90, 360)
    assert all(90.0 <= r["rotation_deg"] < 360.0 for r in rows)


def test_valid_mask_respects_zone_exclude_reference_and_footprint(tmp_path):
    grid = stack_grid()
    stack = write_translating_stack(str(tmp_path / "stack.tif"), frames=12, blank_west_px=80)
    ref_mask = np.ones(grid.shape, bool)
    ref_mask[250:, :] = False                      # no reference in the southern 50 rows
    ref = write_uniform_velocity(str(tmp_path / "ref.tif"), mask=ref_mask)
    zone_box = (40, 40, 360, 290)                  # col0, row0, col1, row1
    excl_box = (180, 120, 240, 180)
    result = ex.extract_patches(stack, ref, grid_box_wkt(*zone_box), grid_box_wkt(*excl_box), points=12,
                                resolutions="0.01,0.02", strides="3", sequence_length=3, patch_size=64,
                                seed=2, output_dir=str(tmp_path / "ds"))
    g = Grid(X0, Y0, RES, 400, 300)
    for row in result.rows:
        col_t, row_t = g.map_to_pixel(row["x"], row["y"])
        assert zone_box[0] <= col_t <= zone_box[2] and zone_box[1] <= row_t <= zone_box[3]
        assert not (excl_box[0] <= col_t <= excl_box[2] and excl_box[1] <= row_t <= excl_box[3])
        inst = dataset_format.load_instance(result.dataset_dir, row)
        valid = inst["valid"].astype(bool)
        x, y = ex.patch_map_coordinates(row["x"], row["y"], row["resolution"], 64, row["rotation_deg"])
        c, r = g.map_to_pixel(x, y)
        in_zone = (c >= zone_box[0]) & (c <= zone_box[2]) & (r >= zone_box[1]) & (r <= zone_box[3])
        in_excl = (c > excl_box[0]) & (c < excl_box[2]) & (r > excl_box[1]) & (r < excl_box[3])
        # every valid target is water (zone minus exclude), has a reference and frame data
        assert not (valid & ~in_zone).any()
        assert not (valid & in_excl).any()
        assert not (valid & (r > 250)).any() and not (valid & (c < 80)).any()
        # and clearly-inside pixels are valid: a 2-cell margin for bilinear sampling, 5 cells from the
        # frame footprint, which the anti-aliasing blur at 0.02 m/px (sigma 0.87 px) erodes by ~3.2 cells
        inside = ((c > zone_box[0] + 2) & (c > 80 + 5) & (c < zone_box[2] - 2) & (r > zone_box[1] + 2)
                  & (r < min(zone_box[3], 250) - 2)
                  & ~((c > excl_box[0] - 2) & (c < excl_box[2] + 2) & (r > excl_box[1] - 2) & (r < excl_box[3] + 2)))
        assert valid[inside].mean() == 1.0
        assert abs(row["valid_fraction"] - valid.mean()) < 1e-9
        assert np.all(inst["flow"][:, ~valid] == 0.0)


def test_same_seed_same_dataset_other_seed_other_points(survey, tmp_path):
    a = _extract(survey, tmp_path / "a", seed=11)
    b = _extract(survey, tmp_path / "b", seed=11)
    c = _extract(survey, tmp_path / "c", seed=12)
    assert a.rows == b.rows
    for row in a.rows:
        ia = dataset_format.load_instance(a.dataset_dir, row)
        ib = dataset_format.load_instance(b.dataset_dir, row)
        assert all(np.array_equal(ia[k], ib[k]) for k in ia)
    assert [r["x"] for r in a.rows] != [r["x"] for r in c.rows]


def test_rgb_stack_gives_rgb_frames(tmp_path):
    stack = write_translating_stack(str(tmp_path / "rgb.tif"), frames=8, rgb=True)
    ref = write_uniform_velocity(str(tmp_path / "ref.tif"))
    result = ex.extract_patches(stack, ref, grid_box_wkt(100, 100, 300, 200), points=2, resolutions="0.01",
                                strides="2", sequence_length=4, patch_size=32, rotate=False,
                                output_dir=str(tmp_path / "ds"))
    inst = dataset_format.load_instance(result.dataset_dir, 0)
    assert inst["frames"].shape == (4, 32, 32, 3)
    assert dataset_format.read_dataset_json(result.dataset_dir)["channels"] == 3
    # channel 3 is 255 - channel 1 in the fixture: the colour planes were not mixed up
    f = inst["frames"].astype(int)
    assert np.abs(f[..., 2] - (255 - f[..., 0])).max() <= 1


def test_bad_inputs_name_the_problem(survey, tmp_path):
    stack, ref = survey
    out = tmp_path / "ds"
    with pytest.raises(RiverFlowError, match="does not overlap the frame stack"):
        _extract(survey, out, zone=grid_box_wkt(1000, 1000, 1200, 1200))
    with pytest.raises(RiverFlowError, match=r"need \(N - 1\) \* stride \+ 1 = 19 frames.*has 16"):
        _extract(survey, out, strides="4,6", sequence_length=4)
    with pytest.raises(RiverFlowError, match="at least 2"):
        _extract(survey, out, sequence_length=1)
    with pytest.raises(RiverFlowError, match="PATCH_SIZE must be at least 32"):
        _extract(survey, out, patch_size=16)
    with pytest.raises(RiverFlowError, match="STRIDES must be a comma-separated list"):
        _extract(survey, out, strides="4,five")
    far = Grid(X0 + 1000.0, Y0, RES, 100, 100, crs_wkt())
    far_ref = write_uniform_velocity(str(tmp_path / "far.tif"), grid=far)
    with pytest.raises(RiverFlowError, match="does not overlap the frame stack"):
        ex.extract_patches(stack, far_ref, grid_box_wkt(60, 60, 340, 240), output_dir=str(out), points=2,
                           resolutions="0.01", strides="2", sequence_length=2, patch_size=32)
    other = Grid(X0, Y0, RES, 400, 300, crs_wkt(32635))
    other_ref = write_uniform_velocity(str(tmp_path / "other_crs.tif"), grid=other)
    with pytest.raises(RiverFlowError, match="REFERENCE = the frame stack"):
        ex.extract_patches(stack, other_ref, grid_box_wkt(60, 60, 340, 240), output_dir=str(out), points=2,
                           resolutions="0.01", strides="2", sequence_length=2, patch_size=32)
    assert not out.exists()
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "thesis.docx").write_text("x")
    with pytest.raises(RiverFlowError, match="already holds other files"):
        _extract(survey, foreign)
    assert (foreign / "thesis.docx").exists()


def test_cancel_leaves_nothing(survey, tmp_path):
    calls = []

    def cancelled():
        calls.append(1)
        return len(calls) > 3

    with pytest.raises(Cancelled):
        _extract(survey, tmp_path / "ds", progress=Progress(None, cancelled))
    assert os.listdir(tmp_path) == []


def test_dataset_folder_validation(survey, tmp_path):
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(RiverFlowError, match="is empty: it is not a RiverFlow patch dataset"):
        dataset_format.list_datasets(str(empty))
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "dataset.json").write_text('{"format": "kitti-flow"}')
    with pytest.raises(RiverFlowError, match="'kitti-flow' dataset"):
        dataset_format.list_datasets(str(foreign))
    with pytest.raises(RiverFlowError, match="No patch dataset folder"):
        dataset_format.list_datasets(" , ")
    a = _extract(survey, tmp_path / "a", points=1)
    b = _extract(survey, tmp_path / "b", points=1, survey_id="S2")
    assert dataset_format.list_datasets(f"{a.dataset_dir}, {b.dataset_dir}") == [a.dataset_dir, b.dataset_dir]
    # an instance holding a pickled object is refused, never unpickled
    evil = os.path.join(a.dataset_dir, "instances", "000000.npz")
    np.savez(evil, frames=np.array([object()], dtype=object), flow=np.zeros(1), valid=np.zeros(1))
    with pytest.raises(RiverFlowError, match="without pickle"):
        dataset_format.load_instance(a.dataset_dir, 0)


def test_patch_grid_turns_content_counter_clockwise():
    """At theta = 90 deg, what lies 0.315 m east of the target shows in the top row of the patch."""
    xc, yc, res, size = 100.0, 200.0, 0.01, 64
    x, y = ex.patch_map_coordinates(xc, yc, res, size, 90.0)
    col, row = 32, 0   # pixel-centre offsets from the patch centre: a = +0.5 px right, b = -31.5 px (up)
    assert abs(x[row, col] - (xc + 0.315)) < 1e-9 and abs(y[row, col] - (yc - 0.005)) < 1e-9
    x0, y0 = ex.patch_map_coordinates(xc, yc, res, size, 0.0)
    assert abs(x0[0, 63] - (xc + 0.315)) < 1e-9 and abs(y0[0, 63] - (yc + 0.315)) < 1e-9


def test_mask_zone_and_compressed_instances_equal_polygon_zone(survey, tmp_path):
    """A rasterised zone gives the same dataset as its polygon; compressed files load to the same arrays."""
    grid = FrameStack(survey[0]).grid
    mask = np.zeros(grid.shape, bool)
    mask[60:240, 60:340] = True
    a = _extract(survey, tmp_path / "a")
    b = _extract(survey, tmp_path / "b", zone=mask, compress=True)
    assert [(r["x"], r["y"], r["rotation_deg"]) for r in a.rows] == [(r["x"], r["y"], r["rotation_deg"]) for r in b.rows]
    for row in a.rows:
        ia = dataset_format.load_instance(a.dataset_dir, row)
        ib = dataset_format.load_instance(b.dataset_dir, row)
        assert all(np.array_equal(ia[k], ib[k]) for k in ia)
    assert os.path.getsize(os.path.join(b.dataset_dir, b.rows[0]["file"])) < \
        os.path.getsize(os.path.join(a.dataset_dir, a.rows[0]["file"]))


def test_every_extracted_rotated_instance_moves_like_its_target(survey, tmp_path):
    """End to end (random rotations, Eq. 5 + Eq. 3): Farneback on each instance agrees within 0.06 px."""
    import cv2

    result = _extract(survey, tmp_path / "ds", zone=grid_box_wkt(150, 110, 250, 190), points=3,
                      resolutions="0.012", strides="2", sequence_length=2, patch_size=64)
    for row in result.rows:
        inst = dataset_format.load_instance(result.dataset_dir, row)
        f = inst["frames"]
        measured = cv2.calcOpticalFlowFarneback(f[0], f[1], None, 0.5, 3, 15, 3, 5, 1.2, 0)
        inner = (slice(16, 48), slice(16, 48))
        valid = inst["valid"].astype(bool)
        assert valid.mean() > 0.3
        t = np.radians(row["rotation_deg"])
        px = SPEED * row["dt"] / row["resolution"]   # 3.333 px per stride
        assert np.allclose(inst["flow"][0][valid], px * np.cos(t), atol=1e-4)
        assert np.allclose(inst["flow"][1][valid], -px * np.sin(t), atol=1e-4)
        assert abs(measured[inner + (0,)].mean() - px * np.cos(t)) < 0.06
        assert abs(measured[inner + (1,)].mean() + px * np.sin(t)) < 0.06


@pytest.mark.parametrize("theta", [40.0, 90.0 + 40.0, 180.0 + 80.0, 270.0 + 63.0])
def test_eq5_holds_pixel_by_pixel_in_a_rotating_flow(tmp_path, theta):
    """Rigid-body rotation (speed 0.9..2.1 px per stride across the patch): the dense Farneback field of
    the rotated patch matches the stored target with an RMS error under 0.1 px; the naive target
    (pixels rotated, vectors not) is off by more than 0.5 px RMS."""
    import cv2

    xc, yc = write_rotating_stack(str(tmp_path / "rot.tif"), str(tmp_path / "rot_ref.tif"))
    stack = FrameStack(str(tmp_path / "rot.tif"))
    sampler = ex.FrameStackSampler(stack)
    reference = ex.ReferenceSampler(str(tmp_path / "rot_ref.tif"), stack.grid)
    zone_at = ex.zone_sampler(np.ones(stack.grid.shape, bool), stack.grid)
    px, py = xc + 0.6, yc - 0.4          # off the rotation centre: the flow varies across the patch
    windows = [sampler.read(k, sampler.window_for(px, py, 1.0)) for k in (0, 2)]
    res, size, dt = 0.01, 64, 2 / FPS
    frames, flow, valid = ex.cut_instance(sampler, windows, reference, zone_at, px, py, res, size, theta, dt)
    assert valid.all()
    measured = cv2.calcOpticalFlowFarneback(frames[0], frames[1], None, 0.5, 3, 11, 5, 5, 1.1, 0)
    inner = (slice(12, 52), slice(12, 52))
    speed = np.hypot(flow[0][inner], flow[1][inner])
    assert speed.min() < 1.2 and speed.max() > 1.9

    def rms(target):
        return np.sqrt(((measured[inner + (0,)] - target[0][inner]) ** 2
                        + (measured[inner + (1,)] - target[1][inner]) ** 2).mean())

    u, v, _ = reference.sample(*ex.patch_map_coordinates(px, py, res, size, theta))
    naive = np.stack(ex.velocity_to_pixel_flow(u, v, dt, res))
    assert rms(flow) < 0.1
    assert rms(naive) > 0.5


def test_targets_fall_where_zone_and_reference_have_data(tmp_path):
    grid = stack_grid()
    stack = write_translating_stack(str(tmp_path / "stack.tif"), frames=8)
    ref_mask = np.zeros(grid.shape, bool)
    ref_mask[:, 200:] = True                    # reference only on the eastern half
    ref = write_uniform_velocity(str(tmp_path / "ref.tif"), mask=ref_mask)
    result = ex.extract_patches(stack, ref, grid_box_wkt(50, 50, 350, 250), points=20, resolutions="0.01",
                                strides="2", sequence_length=2, patch_size=32, output_dir=str(tmp_path / "a"))
    cols = [Grid(X0, Y0, RES, 400, 300).map_to_pixel(r["x"], r["y"])[0] for r in result.rows]
    assert min(cols) >= 200.0 and max(cols) <= 350.0
    assert {r["survey_id"] for r in result.rows} == {"stack"}   # default: the stack's file name
    with pytest.raises(RiverFlowError, match="has no data inside the ZONE"):
        ex.extract_patches(stack, ref, grid_box_wkt(50, 50, 150, 250), points=2, resolutions="0.01",
                           strides="2", sequence_length=2, patch_size=32, output_dir=str(tmp_path / "b"))


def test_rerun_replaces_a_dataset_only_when_complete(survey, tmp_path):
    out = tmp_path / "ds"
    first = _extract(survey, out, points=2, seed=1)
    with pytest.raises(Cancelled):
        _extract(survey, out, points=3, seed=2, progress=Progress(None, lambda: True))
    assert dataset_format.read_index(str(out)) == dataset_format.read_index(first.dataset_dir)
    assert len(dataset_format.read_index(str(out))) == 2 * 2 * 2
    _extract(survey, out, points=3, seed=2)
    assert len(dataset_format.read_index(str(out))) == 3 * 2 * 2
    assert sorted(os.listdir(tmp_path)) == ["ds"]
