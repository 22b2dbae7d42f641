"""Georeferencing of UAV video against synthetic views with exact truth.

Scenes (tests/georeference_scenes.py): a 640x480 pinhole camera with lens
distortion (k1 = -0.12) over a textured plane in EPSG:3346 coordinates,
~0.01 m/px, a river band whose texture drifts east at 0.5 m/s.
"""

import glob
import os

import numpy as np
import pytest

from georeference_scenes import nadir_scene, oblique_scene, ortho_grid, phase_shift
from riverflow.engine.errors import Cancelled, RiverFlowError
from riverflow.engine.georeference import georeference_video as _georeference_video
from riverflow.engine.georeference.camera import Camera
from riverflow.engine.georeference.gcps import GcpSet, read_gcps, write_gcps_csv
from riverflow.engine.geotiff import FrameStack
from riverflow.engine.progress import Progress
from riverflow.engine.video import open_video, write_video


def georeference_video(*args, **kwargs):
    """The engine step with FPS 25: the scenes' image sequences are rendered at Scene.fps = 25 frames/s,
    and an image sequence carries no rate of its own (issue 17: FPS is never assumed)."""
    kwargs.setdefault("fps", 25.0)
    return _georeference_video(*args, **kwargs)


@pytest.fixture(scope="module")
def nadir():
    return nadir_scene()


@pytest.fixture(scope="module")
def oblique():
    return oblique_scene()


@pytest.fixture(scope="module")
def nadir_files(nadir, tmp_path_factory):
    d = tmp_path_factory.mktemp("nadir")
    first = nadir.write_frames(str(d / "seq"), 3)
    return {"first": first, "csv": nadir.write_gcps(str(d), "csv"), "points": nadir.write_gcps(str(d), "points"),
            "camera": nadir.camera.to_json(str(d / "camera.json")), "dir": d}


def ortho_error(scene, stack_path, k=0):
    """(shift px, normalised correlation) of stack frame ``k`` (red band) against the true ortho."""
    stack = FrameStack(stack_path)
    img = stack.read_frame(k)
    img = (img[..., 0] if img.ndim == 3 else img).astype(np.float64)
    t = stack.frame_time(k)
    true = scene.true_ortho(stack.grid, t)
    dx, dy, ncc = phase_shift(true, img, img > 0)
    return float(np.hypot(dx, dy)), ncc


def no_partial_files(folder):
    return not glob.glob(os.path.join(str(folder), ".*partial*"))


# ----------------------------------------------------------------------
# GCP files, camera model
# ----------------------------------------------------------------------

def test_points_file_reads_qgis_georeferencer_convention(tmp_path):
    """sourceY is minus the row and QGIS pixel coordinates are corner-based: (10.5, -20.5) is pixel (10, 20)."""
    p = tmp_path / "g.points"
    p.write_text("#CRS: EPSG:3346\nmapX,mapY,sourceX,sourceY,enable,dX,dY,residual\n"
                 "583000.5,6100001.25,10.5,-20.5,1,0,0,0\n583003,6100001,600.5,-30.5,0,0,0,0\n"
                 "583003,6100004,600.5,-400.5,1,0,0,0\n")
    g = read_gcps(str(p))
    assert len(g) == 2 and g.ids == ["1", "3"]  # the disabled row is skipped, as in the Georeferencer
    np.testing.assert_allclose(g.pixels, [[10.0, 20.0], [600.0, 400.0]])
    np.testing.assert_allclose(g.world[0, :2], [583000.5, 6100001.25])
    assert g.crs_wkt == "EPSG:3346" and not g.has_z


def test_csv_and_points_round_trip_to_1e_9_px(nadir, tmp_path):
    a = read_gcps(write_gcps_csv(str(tmp_path / "g.csv"), nadir.gcps))
    b = read_gcps(nadir.write_gcps(str(tmp_path), "points"))
    np.testing.assert_allclose(a.pixels, nadir.gcps.pixels, atol=1e-9)
    np.testing.assert_allclose(b.pixels, nadir.gcps.pixels, atol=1e-9)
    np.testing.assert_allclose(a.world, nadir.gcps.world, atol=1e-9)
    assert a.ids == nadir.gcps.ids and a.has_z


def test_csv_row_that_does_not_parse_is_named_by_line(tmp_path):
    p = tmp_path / "g.csv"
    p.write_text("id;x;y;z;col;row\nA;583000;6100000;100;10;20\nB;583001;6100000;100;20;20\n"
                 "C;583001;61OOOOO;100;30;40\n")
    with pytest.raises(RiverFlowError, match=r"line 4: '61OOOOO' in column y is not a number"):
        read_gcps(str(p))
    p.write_text("x,y,col\n1,2,3\n")
    with pytest.raises(RiverFlowError, match="lacks row"):
        read_gcps(str(p))


def test_camera_json_round_trip_and_distortion_inverse_within_1e_6_px(nadir, tmp_path):
    cam = Camera.from_json(nadir.camera.to_json(str(tmp_path / "c.json")))
    np.testing.assert_allclose(cam.matrix, nadir.camera.matrix)
    np.testing.assert_allclose(cam.dist[:5], [-0.12, 0.035, 0.0008, -0.0006, -0.004])
    grid = np.array([[c, r] for c in np.linspace(0, 639, 9) for r in np.linspace(0, 479, 7)])
    back = cam.distort_pixels(cam.undistort_pixels(grid))
    assert np.abs(back - grid).max() < 1e-6
    # the corners move by several pixels: the model is really exercised
    assert np.abs(cam.undistort_pixels(grid) - grid).max() > 5
    (tmp_path / "bad.json").write_text('{"camera_matrix": [[1, 0], [0, 1]]}')
    with pytest.raises(RiverFlowError, match="must be 3x3"):
        Camera.from_json(str(tmp_path / "bad.json"))


# ----------------------------------------------------------------------
# Geometry against the true ortho
# ----------------------------------------------------------------------

def test_nadir_homography_ortho_matches_true_ortho_within_0_5_px(nadir, nadir_files, tmp_path):
    grid = ortho_grid(nadir)
    out = str(tmp_path / "stack.tif")
    r = georeference_video(nadir_files["first"], nadir_files["points"], out, camera_path=nadir_files["camera"],
                           extent=grid.extent, resolution=0.01, stabilize=False)
    assert r.method == "homography"
    # 0.15 px of noise on the GCP pixels: RMSE well under 1 px, ground residual ~1 mm
    assert r.rmse_px < 0.3 and r.rmse_m < 0.005
    assert r.residual_px.shape == (len(nadir.gcps),)
    shift, ncc = ortho_error(nadir, out)
    assert shift < 0.5 and ncc > 0.95, (shift, ncc)
    assert r.valid_fraction == 1.0


def test_ignoring_the_lens_distortion_is_detected_by_the_truth(nadir, nadir_files, tmp_path):
    """Without the camera file the same scene does not reach 0.5 px: the test is sensitive to the lens model."""
    grid = ortho_grid(nadir, shrink=0.05)
    out = str(tmp_path / "stack.tif")
    r = georeference_video(nadir_files["first"], nadir_files["csv"], out, extent=grid.extent, stabilize=False,
                           end_frame=0)
    assert r.rmse_px > 1.0
    with_camera = georeference_video(nadir_files["first"], nadir_files["csv"], str(tmp_path / "s2.tif"),
                                     camera_path=nadir_files["camera"], extent=grid.extent, stabilize=False,
                                     end_frame=0)
    assert with_camera.rmse_px < 0.3


def test_oblique_30_deg_pnp_on_water_level_matches_true_ortho(oblique, tmp_path):
    first = oblique.write_frames(str(tmp_path / "seq"), 2)
    gcps = oblique.write_gcps(str(tmp_path), "csv")
    cam = oblique.camera.to_json(str(tmp_path / "camera.json"))
    grid = ortho_grid(oblique)
    out = str(tmp_path / "stack.tif")
    r = georeference_video(first, gcps, out, camera_path=cam, water_level=oblique.plane_z, extent=grid.extent,
                           stabilize=False)
    assert r.method == "pose"
    assert r.rmse_px < 0.3 and r.rmse_m < 0.01
    shift, ncc = ortho_error(oblique, out)
    assert shift < 0.5 and ncc > 0.95, (shift, ncc)
    # The homography of the same GCPs (bank elevations 0.3-1.5 m above the water) is visibly wrong.
    # (measured with the quality gate off: at the default MAX_RMSE_PX 10 it is refused, see test_quality_gate_*)
    r_h = georeference_video(first, gcps, str(tmp_path / "h.tif"), camera_path=cam, extent=grid.extent,
                             stabilize=False, max_rmse_px=None)
    assert r_h.method == "homography" and r_h.rmse_px > 3


def test_oblique_without_camera_file_uses_dlt_with_ideal_lens(tmp_path):
    scene = oblique_scene(distortion=False, seed=4)
    first = scene.write_frames(str(tmp_path / "seq"), 2)  # one image alone is refused (no velocity)
    gcps = scene.write_gcps(str(tmp_path), "csv")
    grid = ortho_grid(scene)
    out = str(tmp_path / "stack.tif")
    r = georeference_video(first, gcps, out, water_level=scene.plane_z, extent=grid.extent, stabilize=False)
    assert r.method == "dlt" and r.rmse_px < 0.3
    shift, ncc = ortho_error(scene, out)
    assert shift < 0.5 and ncc > 0.95, (shift, ncc)


# ----------------------------------------------------------------------
# Stabilisation
# ----------------------------------------------------------------------

@pytest.fixture(scope="module")
def jittered(nadir, tmp_path_factory):
    n = 6
    rng = np.random.default_rng(7)
    ang = rng.uniform(0, 2 * np.pi, n)
    jitter = 3.0 * np.column_stack([np.cos(ang), np.sin(ang)])
    jitter[0] = 0
    d = tmp_path_factory.mktemp("jitter")
    first = nadir.write_frames(str(d / "seq"), n, jitter)
    return first, n, d


def test_injected_3_px_jitter_is_removed_to_under_0_3_px(nadir, nadir_files, jittered, tmp_path):
    first, n, _ = jittered
    grid = ortho_grid(nadir)
    common = dict(camera_path=nadir_files["camera"], extent=grid.extent, grayscale=True)
    raw = str(tmp_path / "raw.tif")
    georeference_video(first, nadir_files["csv"], raw, stabilize=False, **common)
    stab = str(tmp_path / "stab.tif")
    r = georeference_video(first, nadir_files["csv"], stab, stabilize=True,
                           water_polygons=[nadir.water_polygon(0.1)], **common)
    assert r.unregistered == []
    before = [ortho_error(nadir, raw, k)[0] for k in range(n)]
    after = [ortho_error(nadir, stab, k)[0] for k in range(n)]
    # the true ortho of frame k includes the water drift of k/25 s, so only the jitter is measured
    assert min(before[1:]) > 2.5, before
    assert max(after) < 0.3, after


def test_frame_that_cannot_be_registered_is_reported_not_silently_warped(nadir, nadir_files, jittered, tmp_path):
    first, n, d = jittered
    import shutil

    import cv2

    seq = tmp_path / "seq"
    shutil.copytree(os.path.dirname(first), seq)
    noise = np.random.default_rng(0).integers(0, 255, (nadir.height, nadir.width, 3), dtype=np.uint8)
    cv2.imwrite(str(seq / "frame_0003.png"), noise)  # e.g. a frame lost to glare or a decoder glitch
    out = str(tmp_path / "stack.tif")
    messages = []
    r = georeference_video(str(seq / "frame_0000.png"), nadir_files["csv"], out, camera_path=nadir_files["camera"],
                           extent=ortho_grid(nadir).extent, grayscale=True,
                           water_polygons=[nadir.water_polygon(0.1)], progress=Progress(info=messages.append))
    assert r.unregistered == [3]
    assert any("frame 3: not registered" in m for m in messages)
    assert FrameStack(out).metadata["RIVERFLOW_UNREGISTERED_FRAMES"] == "3"
    # two of six frames (33%) unusable: refused, nothing written
    cv2.imwrite(str(seq / "frame_0004.png"), noise[::-1])
    out2 = tmp_path / "refused.tif"
    with pytest.raises(RiverFlowError, match=r"2 of 6 frames could not be registered .*stack frames 3, 4"):
        georeference_video(str(seq / "frame_0000.png"), nadir_files["csv"], str(out2),
                           camera_path=nadir_files["camera"], extent=ortho_grid(nadir).extent, grayscale=True,
                           water_polygons=[nadir.water_polygon(0.1)])
    assert not out2.exists() and no_partial_files(tmp_path)


# ----------------------------------------------------------------------
# Frame stack format, video reading
# ----------------------------------------------------------------------

def test_stack_metadata_and_frame_times_follow_the_interface(nadir, nadir_files, tmp_path):
    video = write_video(str(tmp_path / "clip.avi"), (nadir.render(k / 25) for k in range(5)), 25)
    with open_video(video) as v:
        assert (v.info.width, v.info.height, v.info.fps, v.info.frame_count) == (640, 480, 25.0, 5)
    out = str(tmp_path / "stack.tif")
    r = georeference_video(video, nadir_files["csv"], out, camera_path=nadir_files["camera"],
                           extent=ortho_grid(nadir).extent, start_frame=1, frame_step=2, stabilize=False)
    s = FrameStack(out)
    assert (r.frames, r.fps, s.frame_count, s.channels, s.fps) == (2, 12.5, 2, 3, 12.5)
    assert s.metadata["RIVERFLOW_SOURCE"] == "clip.avi" and s.metadata["RIVERFLOW_FRAMES"] == "2"
    assert s._ds.GetRasterBand(4).GetDescription() == "frame 1 t=0.1200"  # source frame 3 at 25 fps
    assert s.grid.res == 0.01 and "3346" in s.grid.crs_wkt
    # MJPEG is lossy: the ortho still lines up with the truth
    shift, ncc = ortho_error(nadir, out, 1)
    assert shift < 0.5 and ncc > 0.9


# ----------------------------------------------------------------------
# Bad input: clear message, nothing left behind
# ----------------------------------------------------------------------

def _gcps_file(tmp_path, scene, idx=None, pixels=None, crs=None, name="g.csv"):
    g = scene.gcps
    sel = list(range(len(g))) if idx is None else list(idx)
    sub = GcpSet([g.ids[i] for i in sel], g.world[sel], g.pixels[sel] if pixels is None else pixels,
                 crs or g.crs_wkt)
    return write_gcps_csv(str(tmp_path / name), sub)


@pytest.mark.parametrize("case, match", [
    ("empty_video", "no decodable frame|cannot open"),
    ("three_gcps", "3 ground control point.* at least 4"),
    ("collinear", "lie on one line"),
    ("outside", r"G1 \(col -40\.0.*outside the 640x480"),
    ("geographic", "geographic.*metric projected CRS"),
    ("five_for_pnp", "5 ground control point.*at least 6"),
    ("size_limit", r"about 0\.\d GiB uncompressed, over the limit"),
])
def test_bad_input_is_refused_with_a_clear_message_and_no_output(case, match, nadir, nadir_files, oblique, tmp_path):
    video, gcps, kw = nadir_files["first"], nadir_files["csv"], {}
    if case == "empty_video":
        video = str(tmp_path / "empty.mp4")
        open(video, "wb").close()
    elif case == "three_gcps":
        gcps = _gcps_file(tmp_path, nadir, idx=[0, 1, 5])
    elif case == "collinear":
        # four GCPs along one line on the ground (and so in the image)
        g = nadir.gcps
        pts = np.array([[100 + 100 * i, 50 + 60 * i] for i in range(4)], float)
        world = nadir.back_project(pts, nadir.plane_z)
        gcps = write_gcps_csv(str(tmp_path / "g.csv"), GcpSet(g.ids[:4], world, pts, g.crs_wkt))
    elif case == "outside":
        pix = nadir.gcps.pixels.copy()
        pix[0] = (-40, 10)
        gcps = _gcps_file(tmp_path, nadir, pixels=pix)
    elif case == "geographic":
        gcps = _gcps_file(tmp_path, nadir, crs="EPSG:4326")
    elif case == "five_for_pnp":
        gcps = _gcps_file(tmp_path, oblique, idx=range(5))
        video = oblique.write_frames(str(tmp_path / "seq"), 2)
        kw = dict(water_level=oblique.plane_z)
    elif case == "size_limit":
        kw = dict(size_limit=1024**2, extent=ortho_grid(nadir).extent)
    out = tmp_path / "out" / "stack.tif"
    with pytest.raises(RiverFlowError, match=match):
        georeference_video(video, gcps, str(out), **kw)
    assert not out.exists() and no_partial_files(out.parent)


def test_stack_larger_than_free_disk_is_refused_with_its_size(nadir, nadir_files, tmp_path):
    """3 RGB frames of a 1 km x 1 km ortho at 1 mm (9e12 bytes) cannot fit on this disk."""
    extent = (583000.0, 6099000.0, 584000.0, 6100000.0)
    with pytest.raises(RiverFlowError, match=r"about 8381\.9 GiB uncompressed but only"):
        georeference_video(nadir_files["first"], nadir_files["csv"], str(tmp_path / "s.tif"), extent=extent,
                           resolution=0.001, size_limit=1e18)
    assert not os.path.exists(tmp_path / "s.tif")


def test_cancel_in_the_middle_leaves_no_file(nadir, nadir_files, jittered, tmp_path):
    first, n, _ = jittered
    calls = []

    def cancelled():
        calls.append(1)
        return len(calls) > 8  # after the ortho map, during the frames

    out = tmp_path / "stack.tif"
    with pytest.raises(Cancelled):
        georeference_video(first, nadir_files["csv"], str(out), camera_path=nadir_files["camera"],
                           extent=ortho_grid(nadir).extent, progress=Progress(lambda p, m: None, cancelled))
    assert not out.exists() and no_partial_files(tmp_path)


def test_registration_composed_on_nodes_matches_exact_composition_within_0_01_px(nadir):
    """The map of a jittered frame (node interpolation) against transforming every cell."""
    import cv2

    from riverflow.engine.georeference.homography import fit_homography
    from riverflow.engine.georeference.orthorectify import build_ortho_map

    geometry = fit_homography(nadir.gcps, nadir.camera, nadir.width, nadir.height)
    ortho = build_ortho_map(geometry, ortho_grid(nadir, shrink=0.0))
    H = np.array([[1.002, 0.004, 2.7], [-0.003, 0.998, -1.9], [2e-6, -1e-6, 1.0]])
    m1, m2 = ortho.registered_maps(H)
    approx = cv2.convertMaps(m1, m2, cv2.CV_32FC2)[0]
    exact = cv2.perspectiveTransform(ortho.xy.reshape(-1, 1, 2), H).reshape(ortho.xy.shape)
    v = ortho.valid
    assert 0.5 < v.mean() < 1.0  # part of the grid is outside the view: the mask is exercised
    assert np.abs(approx[v] - exact[v]).max() < 1.0 / 32 + 0.01
    assert np.all(approx[~v] < -1000)


def test_rgb_rectified_plane_by_plane_is_the_interleaved_remap_byte_for_byte(nadir):
    """Issue 22: the RGB path remaps the three planes of the source frame into the stack's band order; OpenCV's
    8-bit bilinear remap is integer arithmetic per channel, so the bands are those of the interleaved remap."""
    from riverflow.engine.georeference.homography import fit_homography
    from riverflow.engine.georeference.orthorectify import build_ortho_map

    geometry = fit_homography(nadir.gcps, nadir.camera, nadir.width, nadir.height)
    ortho = build_ortho_map(geometry, ortho_grid(nadir, shrink=0.0))
    frame = nadir.render(0.0)
    frame[:40, :60] = 0  # black picture pixels: lifted to 1 in both paths
    jitter = np.array([[1.002, 0.004, 2.7], [-0.003, 0.998, -1.9], [2e-6, -1e-6, 1.0]])
    for registration in (None, jitter):
        interleaved = ortho.rectify(frame, registration)[..., ::-1]
        planes = ortho.rectify_planes(frame, registration)
        assert [p.flags.c_contiguous for p in planes] == [True] * 3
        for band in range(3):
            assert planes[band].tobytes() == np.ascontiguousarray(interleaved[..., band]).tobytes()
        if registration is None:  # 0 only where the camera does not see
            assert np.array_equal(planes[0] == 0, ~ortho.valid)


def test_image_sequence_from_a_folder_or_from_a_middle_file(nadir_files):
    folder = os.path.dirname(nadir_files["first"])
    with open_video(folder, fps=12.5) as v:
        assert (v.info.frame_count, v.info.fps, v.info.is_sequence) == (3, 12.5, True)
        assert v.frame_indices(1, -1, 1) == [1, 2]
    with open_video(os.path.join(folder, "frame_0001.png"), fps=25) as v:
        assert (v.info.frame_count, v.info.fps) == (2, 25.0)  # from frame_0001 on, at the FPS given
        frames = list(v.frames([0, 1]))
        assert [i for i, _ in frames] == [0, 1] and frames[0][1].shape == (480, 640, 3)
    with pytest.raises(RiverFlowError, match="START_FRAME 5 is after the last frame"):
        open_video(folder, fps=25).frame_indices(5, -1, 1)


def test_ortho_grid_too_large_for_memory_is_refused(nadir_files, tmp_path):
    """200 x 100 m at 0.01 m/px: one gray frame is only 200 MB, but its remap would need ~3 GiB."""
    with pytest.raises(RiverFlowError, match=r"ortho grid would be 20000 x 10000 cells \(200 million"):
        georeference_video(nadir_files["first"], nadir_files["csv"], str(tmp_path / "s.tif"),
                           extent=(583000.0, 6099900.0, 583200.0, 6100000.0), resolution=0.01, end_frame=0,
                           grayscale=True)
    assert not os.listdir(tmp_path)


def test_cells_outside_the_view_are_the_stacks_nodata_0_and_only_they(oblique, tmp_path):
    from osgeo import gdal

    first = oblique.write_frames(str(tmp_path / "seq"), 2)
    gcps = oblique.write_gcps(str(tmp_path), "csv")
    cam = oblique.camera.to_json(str(tmp_path / "camera.json"))
    xmin, ymin, xmax, ymax = ortho_grid(oblique).extent
    pad = 0.5 * (xmax - xmin)  # half of this wider grid lies outside the camera's view
    out = str(tmp_path / "stack.tif")
    r = georeference_video(first, gcps, out, camera_path=cam, water_level=oblique.plane_z,
                           extent=(xmin - pad, ymin - pad, xmax + pad, ymax + pad), stabilize=False)
    ds = gdal.Open(out)
    assert all(ds.GetRasterBand(b).GetNoDataValue() == 0 for b in range(1, ds.RasterCount + 1))
    frame = ds.GetRasterBand(1).ReadAsArray()
    zero_share = float((frame == 0).mean())
    assert 0.3 < zero_share < 0.95
    # exactly the cells the camera does not see (up to the interpolation rim at the view's edge)
    assert zero_share == pytest.approx(1.0 - r.valid_fraction, abs=0.01)


def test_uncompressed_stack_holds_the_same_pixels_and_leaves_unseen_tiles_out(oblique, tmp_path):
    """COMPRESS_STACK off: the tiles are stored raw, those the camera never sees not at all (they read
    back as the nodata 0), and every pixel, band name and metadata item is the compressed stack's."""
    from osgeo import gdal

    first = oblique.write_frames(str(tmp_path / "seq"), 2)
    gcps = oblique.write_gcps(str(tmp_path), "csv")
    cam = oblique.camera.to_json(str(tmp_path / "camera.json"))
    xmin, ymin, xmax, ymax = ortho_grid(oblique).extent
    pad = 0.5 * (xmax - xmin)  # a wide margin the camera does not see: whole tiles of nodata
    kw = dict(camera_path=cam, water_level=oblique.plane_z, extent=(xmin - pad, ymin - pad, xmax + pad, ymax + pad),
              stabilize=False)
    packed, raw = str(tmp_path / "zstd.tif"), str(tmp_path / "raw.tif")
    georeference_video(first, gcps, packed, **kw)
    georeference_video(first, gcps, raw, compress=False, **kw)
    a, b = gdal.Open(packed), gdal.Open(raw)
    assert a.GetMetadata("IMAGE_STRUCTURE").get("COMPRESSION") == "ZSTD"
    assert "COMPRESSION" not in b.GetMetadata("IMAGE_STRUCTURE")
    assert a.RasterCount == b.RasterCount == 6 and a.GetMetadata() == b.GetMetadata()
    for k in range(1, a.RasterCount + 1):
        assert a.GetRasterBand(k).GetDescription() == b.GetRasterBand(k).GetDescription()
        assert np.array_equal(a.GetRasterBand(k).ReadAsArray(), b.GetRasterBand(k).ReadAsArray())
    # exactly the tiles that are all nodata are not in the raw file (GDAL gives no offset for them)
    band, pixels = b.GetRasterBand(1), b.GetRasterBand(1).ReadAsArray()
    stored, empty = [], []
    for j in range(-(-band.YSize // 128)):
        for i in range(-(-band.XSize // 128)):
            stored.append(band.GetMetadataItem(f"BLOCK_OFFSET_{i}_{j}", "TIFF") not in (None, "", "0"))
            empty.append(not pixels[128 * j:128 * (j + 1), 128 * i:128 * (i + 1)].any())
    assert any(empty) and not all(empty)
    assert stored == [not e for e in empty]
