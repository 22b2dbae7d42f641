"""Georeferencing inputs of issue 17 and the quality gate of issue 18, against synthetic views with exact truth.

Frame rate (FPS = the rate of the original recording, never assumed), image
sequences (folder, first file, list; numbering steps and gaps), HOMOGRAPHY
and pyorc camera configurations as alternatives to GCPS, AOI, and the GCP /
grid quality gate. Scenes: tests/georeference_scenes.py.
"""

import json
import os

import numpy as np
import pytest

from georeference_scenes import epsg_wkt, nadir_scene, oblique_scene, ortho_grid, phase_shift
from riverflow.engine.errors import RiverFlowError
from riverflow.engine.georeference import georeference_video
from riverflow.engine.georeference.gcps import GcpSet, write_gcps_csv
from riverflow.engine.georeference.homography import homography_from_matrix
from riverflow.engine.geotiff import FrameStack
from riverflow.engine.progress import Progress
from riverflow.engine.video import open_video, write_video


def logged():
    messages = []
    return messages, Progress(info=messages.append)


def true_pixel_to_map(scene):
    """The exact homography of ``scene``: undistorted pixel (col, row, 1) -> map (x, y, 1) on its plane."""
    K, R, t = scene.camera.matrix, scene.R, scene.t
    world_to_pixel = K @ np.column_stack([R[:, 0], R[:, 1], R[:, 2] * scene.plane_z + t])
    return np.linalg.inv(world_to_pixel)


def write_images(folder, names, size=(64, 48)):
    import cv2

    os.makedirs(folder, exist_ok=True)
    paths = []
    for k, name in enumerate(names):
        img = np.full((size[1], size[0], 3), 10 + 20 * (k % 10), np.uint8)
        cv2.imwrite(os.path.join(folder, name), img)
        paths.append(os.path.join(folder, name))
    return paths


@pytest.fixture(scope="module")
def nadir():
    return nadir_scene(noise_px=0.0)


@pytest.fixture(scope="module")
def nadir_files(nadir, tmp_path_factory):
    d = tmp_path_factory.mktemp("inputs")
    return {"first": nadir.write_frames(str(d / "seq"), 3), "csv": nadir.write_gcps(str(d), "csv"),
            "camera": nadir.camera.to_json(str(d / "camera.json")), "dir": d}


# ----------------------------------------------------------------------
# Frame rate: FPS is the rate of the original recording, never assumed
# ----------------------------------------------------------------------

def test_fps_overrides_the_rate_the_container_states(nadir, nadir_files, tmp_path):
    video = write_video(str(tmp_path / "clip.avi"), (nadir.render(k / 25) for k in range(3)), 25)
    messages, progress = logged()
    out = str(tmp_path / "stack.tif")
    r = georeference_video(video, nadir_files["csv"], out, camera_path=nadir_files["camera"], fps=10.0,
                           extent=ortho_grid(nadir).extent, stabilize=False, progress=progress)
    s = FrameStack(out)
    assert (r.fps, s.fps, s.metadata["RIVERFLOW_SOURCE_FPS"]) == (10.0, 10.0, "10.0")
    assert s.frame_time(2) == pytest.approx(0.2)  # frame 2 at 10 frames/s, not 2/25 = 0.08 s
    assert any("FPS 10 overrides the frame rate 25" in m for m in messages)


def test_clip_without_a_usable_rate_is_refused_unless_fps_is_given(nadir, tmp_path, monkeypatch):
    import cv2

    video = write_video(str(tmp_path / "clip.avi"), (nadir.render(0) for _ in range(2)), 25)

    real = cv2.VideoCapture

    class RatelessCapture:  # a container that states 0 frames/s (OpenCV's answer for some mkv / raw streams)
        def __init__(self, *args):
            self._cap = real(*args)

        def get(self, prop):
            return 0.0 if prop == cv2.CAP_PROP_FPS else self._cap.get(prop)

        def __getattr__(self, name):
            return getattr(self._cap, name)

    monkeypatch.setattr(cv2, "VideoCapture", RatelessCapture)
    with pytest.raises(RiverFlowError, match=r"clip\.avi does not state a usable frame rate \(OpenCV reads 0 "
                                             r"frames/s\), and no FPS was given.*ffprobe.*camera's video settings"):
        open_video(video)
    with open_video(video, fps=29.97) as v:
        assert v.info.fps == 29.97 and "no usable frame rate" in v.info.notes[0]


def test_image_sequence_without_fps_is_refused(nadir_files):
    with pytest.raises(RiverFlowError, match=r"image sequence \(3 images\), which carries no frame rate: give FPS"):
        open_video(os.path.dirname(nadir_files["first"]))


# ----------------------------------------------------------------------
# Image sequences: folder, first file, list; numbering steps and gaps
# ----------------------------------------------------------------------

def test_sequence_numbered_in_steps_of_two_is_every_second_frame(nadir, nadir_files, tmp_path):
    """0000000000.jpg, 0000000002.jpg, ... at FPS 25: 6 stack frames 0.08 s apart (12.5 frames/s).

    Before issue 17 the first file alone gave a one-frame stack (the sequence stopped at the missing 0000000001).
    """
    import cv2

    seq = tmp_path / "seq"
    seq.mkdir()
    for k in range(6):
        cv2.imwrite(str(seq / f"{2 * k:010d}.jpg"), nadir.render(2 * k / 25), [cv2.IMWRITE_JPEG_QUALITY, 95])
    messages, progress = logged()
    out = str(tmp_path / "stack.tif")
    r = georeference_video(str(seq / "0000000000.jpg"), nadir_files["csv"], out, camera_path=nadir_files["camera"],
                           fps=25.0, extent=ortho_grid(nadir).extent, stabilize=False, progress=progress)
    s = FrameStack(out)
    assert (r.frames, r.fps, s.fps) == (6, 12.5, 12.5)
    assert (s.metadata["RIVERFLOW_FPS"], s.metadata["RIVERFLOW_SOURCE_FPS"], s.metadata["RIVERFLOW_NUMBERING_STEP"]) \
        == ("12.5", "25.0", "2")
    assert s.frame_time(3) == pytest.approx(0.24)
    assert any("numbered in steps of 2" in m and "12.5 frames/s" in m for m in messages)
    # FRAME_STEP 2 on top: every fourth recorded frame
    r2 = georeference_video(str(seq / "0000000000.jpg"), nadir_files["csv"], str(tmp_path / "s2.tif"),
                            camera_path=nadir_files["camera"], fps=25.0, extent=ortho_grid(nadir).extent,
                            stabilize=False, frame_step=2)
    assert (r2.frames, r2.fps) == (3, 6.25)
    # the water drifts 0.5 m/s * 0.08 s = 4 cm between stack frames 0 and 1: the ortho shows it
    drift = phase_shift(s.read_frame(0)[..., 0], s.read_frame(1)[..., 0], s.read_frame(0)[..., 0] > 0)
    assert drift[2] > 0.5


def test_sequence_gaps_are_reported_and_times_follow_the_numbering(tmp_path):
    files = write_images(str(tmp_path / "seq"), [f"img{n:03d}.png" for n in (0, 2, 4, 8, 10)])
    with open_video(files[0], fps=25) as v:
        info = v.info
    assert (info.frame_count, info.numbering_step, info.missing_numbers, info.fps) == (5, 2, [6], 12.5)
    assert info.frame_time(3) == pytest.approx(8 / 25)
    assert any("Gap(s) in the numbering" in n and "(6)" in n for n in info.notes)


def test_sequence_from_a_folder_a_first_file_or_a_list_sorts_numerically(tmp_path):
    names = [f"f_{n}.png" for n in (1, 2, 3, 10, 11, 12)]  # no zero padding: a text sort would put 10 before 2
    files = write_images(str(tmp_path / "seq"), names)
    with open_video(str(tmp_path / "seq"), fps=30) as v:
        assert [os.path.basename(f) for f in v._files] == names
        assert v.info.missing_numbers == [4, 5, 6, 7, 8, 9] and v.info.numbering_step == 1
    with open_video(files[3], fps=30) as v:  # from f_10.png on
        assert [os.path.basename(f) for f in v._files] == names[3:]
    listed = ";".join(files[i] for i in (4, 0, 3))
    with open_video(listed, fps=30) as v:
        assert [os.path.basename(f) for f in v._files] == ["f_1.png", "f_10.png", "f_11.png"]
    with open_video(",".join(files[:2]), fps=30) as v:
        assert v.info.frame_count == 2 and v.info.is_sequence


def test_single_image_and_mixed_sizes_are_refused(tmp_path):
    one = write_images(str(tmp_path / "one"), ["frame_0000.png"])
    with pytest.raises(RiverFlowError, match="single image.*one frame gives no velocity"):
        open_video(one[0], fps=25)
    with pytest.raises(RiverFlowError, match="single image"):
        open_video(str(tmp_path / "one"), fps=25)
    lone = write_images(str(tmp_path / "lone"), ["photo.png"])
    with pytest.raises(RiverFlowError, match="single image"):
        open_video(lone[0], fps=25)
    write_images(str(tmp_path / "mixed"), ["frame_0000.png", "frame_0001.png"])
    write_images(str(tmp_path / "mixed"), ["frame_0002.png"], size=(32, 24))
    with pytest.raises(RiverFlowError, match=r"frame_0002\.png is 32x24 px but frame_0000\.png is 64x48 px"):
        open_video(str(tmp_path / "mixed"), fps=25)


# ----------------------------------------------------------------------
# HOMOGRAPHY instead of GCPS
# ----------------------------------------------------------------------

def write_homography(path, G):
    with open(path, "w") as f:
        json.dump(np.asarray(G).tolist(), f)
    return path


def test_homography_file_gives_the_stack_of_the_equivalent_gcps_within_0_1_px(nadir, nadir_files, tmp_path):
    """Noise-free GCPs on the plane and the scene's exact pixel -> map matrix: one view, two inputs."""
    grid = ortho_grid(nadir)
    common = dict(camera_path=nadir_files["camera"], extent=grid.extent, stabilize=False, fps=25.0, end_frame=1)
    a = georeference_video(nadir_files["first"], nadir_files["csv"], str(tmp_path / "gcps.tif"), **common)
    h = write_homography(str(tmp_path / "transformation.json"), true_pixel_to_map(nadir))
    messages, progress = logged()
    b = georeference_video(nadir_files["first"], None, str(tmp_path / "h.tif"), homography_path=h,
                           crs_wkt=epsg_wkt(3346), progress=progress, **common)
    assert b.method == "homography" and np.isnan(b.rmse_px) and len(b.gcps) == 0
    assert (a.grid.width, a.grid.height, a.grid.x0, a.grid.y0) == (b.grid.width, b.grid.height, b.grid.x0, b.grid.y0)
    X, Y = a.grid.cell_centres()
    ca, ra, _ = a.geometry.world_to_pixel(X, Y)
    cb, rb, _ = b.geometry.world_to_pixel(X, Y)
    gap = np.hypot(ca - cb, ra - rb).max()
    assert gap < 0.1, gap
    fa, fb = FrameStack(a.output_path).read_frame(1)[..., 0], FrameStack(b.output_path).read_frame(1)[..., 0]
    dx, dy, ncc = phase_shift(fa.astype(float), fb.astype(float), fa > 0)
    assert np.hypot(dx, dy) < 0.1 and ncc > 0.99
    assert any("No GCPs: the georeference cannot be checked" in m for m in messages)


def test_homography_without_crs_is_in_a_local_engineering_crs_over_the_image_footprint(nadir, nadir_files, tmp_path):
    G = true_pixel_to_map(nadir)
    shift = np.array([[1, 0, -583000.0], [0, 1, -6100000.0], [0, 0, 1]])  # local metres: a site origin
    h = write_homography(str(tmp_path / "h.json"), shift @ G)
    messages, progress = logged()
    r = georeference_video(nadir_files["first"], None, str(tmp_path / "s.tif"), camera_path=nadir_files["camera"],
                           homography_path=h, resolution=0.02, stabilize=False, fps=25.0, end_frame=1,
                           progress=progress)
    assert "LOCAL_CS" in r.grid.crs_wkt and any("local engineering CRS" in m for m in messages)
    # default extent: the image's footprint, about 6.4 m x 4.8 m at 6 m altitude and f = 600 px (yawed 20 deg)
    x0, y0, x1, y1 = r.grid.extent
    assert -2 < x0 < 3 < x1 < 8 and -2 < y0 < 2 < y1 < 6
    assert 0.5 < r.valid_fraction < 0.8  # a yawed image footprint inside its bounding box


def test_singular_or_mirrored_homography_is_refused(nadir, nadir_files, tmp_path):
    G = true_pixel_to_map(nadir)
    mirror = np.diag([-1.0, 1.0, 1.0]) @ G  # x -> -x: east and west swapped
    with pytest.raises(RiverFlowError, match="mirrors the image"):
        homography_from_matrix(mirror, None, 640, 480)
    singular = G.copy()
    singular[1] = 2 * singular[0]
    with pytest.raises(RiverFlowError, match="singular"):
        homography_from_matrix(singular, None, 640, 480)
    (tmp_path / "bad.json").write_text("[[1, 0], [0, 1]]")
    with pytest.raises(RiverFlowError, match=r"bad\.json holds a matrix of shape \(2, 2\), not 3x3"):
        georeference_video(nadir_files["first"], None, str(tmp_path / "s.tif"),
                           homography_path=str(tmp_path / "bad.json"), crs_wkt=epsg_wkt(3346), fps=25.0)
    with pytest.raises(RiverFlowError, match="Both GCPS and HOMOGRAPHY"):
        georeference_video(nadir_files["first"], nadir_files["csv"], str(tmp_path / "s.tif"),
                           homography_path=write_homography(str(tmp_path / "h.json"), G), fps=25.0)
    assert not os.path.exists(tmp_path / "s.tif")


# ----------------------------------------------------------------------
# pyorc camera configuration as CAMERA
# ----------------------------------------------------------------------

def pyorc_config(scene, path, gcps=None, bbox=None, resolution=0.01, **overrides):
    g = gcps or scene.gcps
    cam = scene.camera
    data = {"height": scene.height, "width": scene.width, "crs": 3346, "resolution": resolution,
            "camera_matrix": cam.matrix.tolist(), "dist_coeffs": [[d] for d in cam.opencv_dist],
            "gcps": {"src": g.pixels.tolist(), "dst": g.world.tolist() if g.has_z else g.world[:, :2].tolist(),
                     "z_0": scene.plane_z, "h_ref": 0.0}}
    if bbox is not None:
        data["bbox"] = bbox
    data.update(overrides)
    with open(path, "w") as f:
        json.dump(data, f)
    return path


def rotated_box_wkt(grid, inset=0.15, angle_deg=12.0):
    x0, y0, x1, y1 = grid.extent
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    hw, hh = (1 - 2 * inset) * (x1 - x0) / 2, (1 - 2 * inset) * (y1 - y0) / 2
    a = np.radians(angle_deg)
    pts = [(cx + u * np.cos(a) - v * np.sin(a), cy + u * np.sin(a) + v * np.cos(a))
           for u, v in ((-hw, -hh), (hw, -hh), (hw, hh), (-hw, hh), (-hw, -hh))]
    return "POLYGON ((" + ", ".join(f"{float(x)!r} {float(y)!r}" for x, y in pts) + "))"


def test_pyorc_configuration_gives_the_stack_of_the_equivalent_riverflow_inputs(tmp_path):
    """Oblique view, 8 x,y,z GCPs, z_0 = the water plane, a rotated bbox: same grid, maps within 0.1 px, mask."""
    scene = oblique_scene()
    first = scene.write_frames(str(tmp_path / "seq"), 2)
    bbox = rotated_box_wkt(ortho_grid(scene))
    config = pyorc_config(scene, str(tmp_path / "pyorc.json"), bbox=bbox, resolution=0.02)
    messages, progress = logged()
    a = georeference_video(first, None, str(tmp_path / "pyorc.tif"), camera_path=config, stabilize=False, fps=25.0,
                           progress=progress)
    b = georeference_video(first, scene.write_gcps(str(tmp_path), "csv"), str(tmp_path / "rf.tif"),
                           camera_path=scene.camera.to_json(str(tmp_path / "camera.json")), water_level=scene.plane_z,
                           aoi_polygons=[bbox], resolution=0.02, stabilize=False, fps=25.0)
    assert a.method == b.method == "pose" and len(a.gcps) == 8
    assert any("Water level z_0 = 100" in m for m in messages)
    assert (a.grid.width, a.grid.height, a.grid.x0, a.grid.y0, a.grid.res) == \
        (b.grid.width, b.grid.height, b.grid.x0, b.grid.y0, b.grid.res)
    X, Y = a.grid.cell_centres()
    ca, ra, _ = a.geometry.world_to_pixel(X, Y)
    cb, rb, _ = b.geometry.world_to_pixel(X, Y)
    assert np.hypot(ca - cb, ra - rb).max() < 0.1
    fa, fb = FrameStack(a.output_path).read_frame(0), FrameStack(b.output_path).read_frame(0)
    assert np.array_equal(fa == 0, fb == 0) and np.abs(fa.astype(int) - fb.astype(int)).max() <= 1
    # the bbox, a rectangle rotated 12 deg, fills area(rectangle) / area(its bounding box) of the grid,
    # the rest is nodata 0 (it lies inside the camera's view)
    from osgeo import ogr

    poly = ogr.CreateGeometryFromWkt(bbox)
    x0, x1, y0, y1 = poly.GetEnvelope()
    assert a.valid_fraction == pytest.approx(poly.GetArea() / ((x1 - x0) * (y1 - y0)), abs=0.02)
    assert "3346" in a.grid.crs_wkt


def test_pyorc_configuration_with_too_few_gcps_or_no_camera_matrix_is_refused(tmp_path):
    scene = oblique_scene()
    first = scene.write_frames(str(tmp_path / "seq"), 2)
    g = scene.gcps
    five = GcpSet(g.ids[:5], g.world[:5], g.pixels[:5], g.crs_wkt)
    config = pyorc_config(scene, str(tmp_path / "five.json"), gcps=five)
    with pytest.raises(RiverFlowError, match=r"five\.json has 5 GCP\(s\); x, y, z GCPs need at least 6"):
        georeference_video(first, None, str(tmp_path / "s.tif"), camera_path=config, fps=25.0)
    config = pyorc_config(scene, str(tmp_path / "nocam.json"), camera_matrix=None)
    with pytest.raises(RiverFlowError, match=r"nocam\.json has no camera_matrix"):
        georeference_video(first, None, str(tmp_path / "s.tif"), camera_path=config, fps=25.0)
    assert not os.path.exists(tmp_path / "s.tif")


# ----------------------------------------------------------------------
# AOI
# ----------------------------------------------------------------------

def test_aoi_crops_to_its_bounding_box_and_masks_outside(nadir, nadir_files, tmp_path):
    x0, y0, x1, y1 = ortho_grid(nadir).extent
    x0, y0, x1, y1 = (float(c) for c in (x0, y0, x1, y1))  # a NumPy 2 scalar's repr is np.float64(...)
    tri = f"POLYGON (({x0!r} {y0!r}, {x1!r} {y0!r}, {x0!r} {y1!r}, {x0!r} {y0!r}))"
    out = str(tmp_path / "s.tif")
    r = georeference_video(nadir_files["first"], nadir_files["csv"], out, camera_path=nadir_files["camera"],
                           aoi_polygons=[tri], resolution=0.02, stabilize=False, fps=25.0, end_frame=1)
    gx0, gy0, gx1, gy1 = r.grid.extent
    assert abs(gx0 - x0) < 0.02 and abs(gy1 - y1) < 0.02 and abs(gx1 - x1) < 0.02
    frame = FrameStack(out).read_frame(0)[..., 0]
    assert frame[-2, 1] > 0 and frame[1, -2] == 0  # inside the triangle (bottom-left) / outside (top-right)
    assert r.valid_fraction == pytest.approx(0.5, abs=0.02)
    dx, dy, ncc = phase_shift(nadir.true_ortho(r.grid), frame.astype(float), frame > 0)
    assert np.hypot(dx, dy) < 0.5


# ----------------------------------------------------------------------
# Quality gate (issue 18)
# ----------------------------------------------------------------------

def test_rmse_above_max_rmse_px_is_refused_naming_the_worst_gcps(tmp_path):
    """The oblique scene's bank GCPs (0.3-1.5 m above the water) fitted by a plane homography: RMSE ~15 px."""
    scene = oblique_scene()
    first = scene.write_frames(str(tmp_path / "seq"), 2)
    gcps = scene.write_gcps(str(tmp_path), "csv")
    cam = scene.camera.to_json(str(tmp_path / "camera.json"))
    kw = dict(camera_path=cam, extent=ortho_grid(scene).extent, stabilize=False, fps=25.0)
    with pytest.raises(RiverFlowError, match=r"GCP RMSE is 1\d\.\d\d px .*above MAX_RMSE_PX 10 px.*Largest "
                                             r"residuals in gcps\.csv: GCP G7 \(2\d\.\d\d px"):
        georeference_video(first, gcps, str(tmp_path / "s.tif"), **kw)
    assert not os.path.exists(tmp_path / "s.tif")
    messages, progress = logged()
    r = georeference_video(first, gcps, str(tmp_path / "s.tif"), max_rmse_px=20, progress=progress, **kw)
    assert 10 < r.rmse_px < 20
    assert any(m.startswith("Warning: the GCP RMSE") and "G7" in m for m in messages)
    assert any(m.startswith("GCP residuals: G1 ") for m in messages)


@pytest.mark.parametrize("count, water_level, says_zero", [
    (4, False, True),   # homography: 8 equations for 8 unknowns
    (5, False, False),  # homography: 2 spare equations
    (8, False, False),
    (6, True, False),   # camera pose with the lens (PnP): 12 equations for 6 unknowns
])
def test_zero_residuals_by_construction_only_at_the_models_minimum(count, water_level, says_zero, tmp_path):
    scene = oblique_scene(noise_px=0.3) if water_level else nadir_scene(noise_px=0.3)
    first = scene.write_frames(str(tmp_path / "seq"), 2)
    g = scene.gcps
    idx = [0, 2, 3, 5, 1, 4, 6, 7][:count]
    gcps = write_gcps_csv(str(tmp_path / "g.csv"), GcpSet([g.ids[i] for i in idx], g.world[idx], g.pixels[idx],
                                                          g.crs_wkt))
    messages, progress = logged()
    r = georeference_video(first, gcps, str(tmp_path / "s.tif"), camera_path=scene.camera.to_json(
        str(tmp_path / "c.json")), water_level=scene.plane_z if water_level else None,
        extent=ortho_grid(scene).extent, stabilize=False, fps=25.0, end_frame=0, progress=progress)
    zero = any("residuals are zero by construction" in m for m in messages)
    assert zero == says_zero
    if count == 4:
        assert r.rmse_px < 1e-3  # and they are: exactly determined (up to the iterative undistortion)
    else:
        assert r.rmse_px > 0.05  # 0.3 px of pixel noise shows


def test_dlt_at_its_minimum_says_its_residuals_understate_the_error(tmp_path):
    scene = oblique_scene(distortion=False, seed=4)
    first = scene.write_frames(str(tmp_path / "seq"), 2)
    g = scene.gcps
    gcps = write_gcps_csv(str(tmp_path / "g.csv"), GcpSet(g.ids[:6], g.world[:6], g.pixels[:6], g.crs_wkt))
    messages, progress = logged()
    r = georeference_video(first, gcps, str(tmp_path / "s.tif"), water_level=scene.plane_z,
                           extent=ortho_grid(scene).extent, stabilize=False, fps=25.0, progress=progress)
    assert r.method == "dlt"
    assert any("6 GCPs give 12 equations for the 11 unknowns of the dlt: only 1 spare" in m for m in messages)
    assert not any("zero by construction" in m for m in messages)


def test_longitude_latitude_under_a_projected_crs_is_refused_not_a_1_px_grid(nadir, nadir_files, tmp_path):
    from osgeo import osr

    src, dst = osr.SpatialReference(), osr.SpatialReference()
    src.ImportFromEPSG(3346)
    dst.ImportFromEPSG(4326)
    for s in (src, dst):
        s.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
    ct = osr.CoordinateTransformation(src, dst)
    g = nadir.gcps
    lonlat = np.array([ct.TransformPoint(float(x), float(y))[:2] for x, y, _ in g.world])
    world = np.column_stack([lonlat, g.world[:, 2]])
    gcps = write_gcps_csv(str(tmp_path / "g.csv"), GcpSet(g.ids, world, g.pixels, epsg_wkt(3346)))
    with pytest.raises(RiverFlowError, match=r"ortho grid is only 0 x 0 cells|ortho grid is only \d x \d cells.*"
                                             r"look like longitude/latitude in degrees.*EPSG:3346"):
        georeference_video(nadir_files["first"], gcps, str(tmp_path / "s.tif"), camera_path=nadir_files["camera"],
                           fps=25.0)
    assert not os.path.exists(tmp_path / "s.tif")


def test_extent_covering_under_1_percent_of_the_image_is_refused(nadir, nadir_files, tmp_path):
    """0.4 m x 0.4 m at 5 mm: 80 x 80 cells, but only ~40 x 40 px of the 640 x 480 image (0.5 %)."""
    x0, y0, x1, y1 = ortho_grid(nadir).extent
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    with pytest.raises(RiverFlowError, match=r"covers only 0\.[3-7]\d% of the 640x480 px image"):
        georeference_video(nadir_files["first"], nadir_files["csv"], str(tmp_path / "s.tif"),
                           camera_path=nadir_files["camera"], extent=(cx - 0.2, cy - 0.2, cx + 0.2, cy + 0.2),
                           resolution=0.005, fps=25.0)
    assert not os.path.exists(tmp_path / "s.tif")
