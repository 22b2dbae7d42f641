"""riverflow:extractframe: the frame written is the frame the georeferencing reads, undistorted with its lens model."""

import json

import numpy as np
import pytest

from riverflow.engine.errors import RiverFlowError
from riverflow.engine.georeference.camera import Camera
from riverflow.engine.georeference.frame import extract_frame, raw_gcp_pixels, undistortion_maps
from riverflow.engine.georeference.gcps import read_gcps
from riverflow.engine.video import write_video

W, H = 640, 480
#: the georeference tests' lens: barrel distortion moving the corners by ~10 px
K = [[600.0, 0.0, 321.5], [0.0, 600.0, 238.0], [0.0, 0.0, 1.0]]
DIST = [-0.12, 0.035, 0.0008, -0.0006, -0.004]


def moving_square_frames(n):
    """Smooth background plus a bright 40 px square 8 px further right in each frame (BGR uint8)."""
    cols, rows = np.meshgrid(np.arange(W), np.arange(H))
    base = 60 + 40 * np.sin(cols / 37.0) * np.cos(rows / 23.0)
    frames = []
    for k in range(n):
        img = np.repeat(base[..., None], 3, axis=2)
        img[200:240, 100 + 8 * k:140 + 8 * k] = (230, 200, 170)
        frames.append(np.clip(img, 0, 255).astype(np.uint8))
    return frames


def write_sequence(folder, frames):
    import cv2

    folder.mkdir()
    for k, f in enumerate(frames):
        cv2.imwrite(str(folder / f"frame_{k:03d}.png"), f)
    return folder


def camera_json(path, **extra):
    path.write_text(json.dumps({"camera_matrix": K, "dist_coeffs": DIST, **extra}))
    return str(path)


def distort_by_formula(q):
    """OpenCV's lens model written out: ideal pixel q -> raw pixel (k1, k2, p1, p2, k3)."""
    k1, k2, p1, p2, k3 = DIST
    x = (q[:, 0] - K[0][2]) / K[0][0]
    y = (q[:, 1] - K[1][2]) / K[1][1]
    r2 = x * x + y * y
    radial = 1 + k1 * r2 + k2 * r2 ** 2 + k3 * r2 ** 3
    xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x)
    yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y
    return np.stack([K[0][0] * xd + K[0][2], K[1][1] * yd + K[1][2]], axis=1)


def centroid(img, near, half=9):
    c, r = int(round(near[0])), int(round(near[1]))
    win = img[r - half:r + half + 1, c - half:c + half + 1].astype(np.float64)
    win = np.where(win > 8, win, 0.0)
    rr, cc = np.mgrid[r - half:r + half + 1, c - half:c + half + 1]
    return np.array([(win * cc).sum() / win.sum(), (win * rr).sum() / win.sum()])


# ---------------------------------------------------------------------------------------------- engine


def test_frame_of_a_lossless_sequence_is_copied_exactly(tmp_path):
    import cv2

    rng = np.random.default_rng(3)
    frames = [rng.integers(0, 256, (H, W, 3), dtype=np.uint8) for _ in range(6)]
    folder = write_sequence(tmp_path / "seq", frames)
    for source in (folder, folder / "frame_000.png"):
        out = extract_frame(str(source), 4, str(tmp_path / "f4.tif"))
        assert (out.width, out.height, out.frame_count, out.undistorted) == (W, H, 6, False)
        assert np.array_equal(cv2.imread(str(tmp_path / "f4.tif"), cv2.IMREAD_COLOR), frames[4])
    with pytest.raises(RiverFlowError, match=r"FRAME 6 is beyond the last frame of seq, which has 6 frames \(0 to 5\)"):
        extract_frame(str(folder), 6, str(tmp_path / "f6.png"))
    assert not (tmp_path / "f6.png").exists()


def test_undistorted_frame_shows_each_raw_point_where_the_lens_formula_puts_it(tmp_path):
    import cv2

    raw_points = np.array([[60.0, 50.0], [590.3, 70.6], [95.5, 420.2], [575.0, 430.0], [330.2, 245.7]])
    rows, cols = np.mgrid[0:H, 0:W]
    img = np.zeros((H, W), dtype=np.float64)
    for c, r in raw_points:
        img += 250.0 * np.exp(-((cols - c) ** 2 + (rows - r) ** 2) / (2 * 1.5 ** 2))
    frame = np.repeat(np.clip(np.round(img), 0, 255).astype(np.uint8)[..., None], 3, axis=2)
    folder = write_sequence(tmp_path / "seq", [frame])
    out = extract_frame(str(folder), 0, str(tmp_path / "u.png"), camera_path=camera_json(tmp_path / "cam.json"))
    assert out.undistorted and out.valid_fraction == 1.0  # barrel distortion: the ideal image is all seen
    und = cv2.imread(str(tmp_path / "u.png"), cv2.IMREAD_GRAYSCALE)
    expected = Camera(K, DIST).undistort_pixels(raw_points)
    found = np.array([centroid(und, e) for e in expected])
    assert np.abs(found - expected).max() < 0.05
    # independent of the engine's code: the written-out formula takes the found spots back to the raw ones
    assert np.abs(distort_by_formula(found) - raw_points).max() < 0.05
    # and the lens really moved the corner spots (by ~9 px), the centre one hardly
    moved = np.hypot(*(found - raw_points).T)
    assert moved[:4].min() > 5 and moved[4] < 0.2
    # picked there in the Georeferencer (corner-based, sourceY = minus the row) and taken back to raw pixels
    points = tmp_path / "u.png.points"
    points.write_text("mapX,mapY,sourceX,sourceY,enable,dX,dY,residual\n" + "".join(
        f"{500000 + i},{6100000 + i},{c + 0.5},{-(r + 0.5)},1,0,0,0\n" for i, (c, r) in enumerate(found)))
    raw = raw_gcp_pixels(read_gcps(str(points)), Camera.from_json(str(tmp_path / "cam.json")))
    assert np.abs(raw.pixels - raw_points).max() < 0.05


def test_undistortion_map_samples_the_raw_pixel_of_each_ideal_pixel():
    map_x, map_y, ok = undistortion_maps(Camera(K, DIST), W, H)
    q = np.array([[0.0, 0.0], [639.0, 479.0], [100.0, 380.0]])
    got = np.stack([map_x[q[:, 1].astype(int), q[:, 0].astype(int)],
                    map_y[q[:, 1].astype(int), q[:, 0].astype(int)]], axis=1)
    assert np.abs(got - distort_by_formula(q)).max() < 1e-3  # float32 maps
    assert ok.all()


# ------------------------------------------------------------------------------------------ algorithm


def test_video_frame_is_the_frame_opencv_decodes(run_alg, tmp_path):
    import cv2

    frames = moving_square_frames(12)
    video = write_video(str(tmp_path / "clip.avi"), frames, 25.0)
    res = run_alg("riverflow:extractframe", {"INPUT": video, "FRAME": 7, "OUTPUT": str(tmp_path / "f7.png")})
    assert (res["WIDTH"], res["HEIGHT"], res["FRAMES"]) == (W, H, 12)
    got = cv2.imread(res["OUTPUT"], cv2.IMREAD_COLOR)
    cap = cv2.VideoCapture(video)
    for _ in range(8):
        ok, direct = cap.read()
    cap.release()
    assert ok and np.array_equal(got, direct)
    # within MJPG's error of the frame that was encoded, and far from its neighbours (square 8 px away)
    box = (slice(190, 250), slice(90, 260))
    err = [np.abs(got[box].astype(int) - f[box].astype(int)).mean() for f in frames[6:9]]
    assert err[1] < 2.0 and min(err[0], err[2]) > 5 * err[1]


def test_camera_undistorts_and_bad_inputs_are_refused_without_output(run_alg, tmp_path):
    import cv2
    from qgis.core import QgsProcessingException

    frames = moving_square_frames(3)
    folder = write_sequence(tmp_path / "seq", frames)
    cam = camera_json(tmp_path / "cam.json", image_width=W, image_height=H)
    res = run_alg("riverflow:extractframe", {"INPUT": str(folder), "FRAME": 2, "CAMERA": cam,
                                             "OUTPUT": str(tmp_path / "u.tif")})
    map_x, map_y, _ = undistortion_maps(Camera(K, DIST), W, H)
    expected = cv2.remap(frames[2], map_x, map_y, cv2.INTER_LINEAR)
    assert np.abs(cv2.imread(res["OUTPUT"]).astype(int) - expected.astype(int)).max() <= 1

    bad = tmp_path / "broken.mp4"
    bad.write_bytes(b"not a video at all" * 100)
    out = tmp_path / "x.png"
    cases = [({"INPUT": str(bad)}, "cannot open|no decodable frame"),
             ({"INPUT": str(folder), "FRAME": 3}, "FRAME 3 is beyond the last frame.*has 3 frames"),
             ({"INPUT": str(folder), "CAMERA": camera_json(tmp_path / "c4k.json", image_width=3840,
                                                           image_height=2160)}, "calibrated for 3840x2160"),
             ({"INPUT": str(folder), "OUTPUT": str(tmp_path / "x.jpg")}, "PNG or TIFF")]
    for params, why in cases:
        with pytest.raises(QgsProcessingException, match=why):
            run_alg("riverflow:extractframe", {"FRAME": 0, "OUTPUT": str(out), **params})
    assert not out.exists() and not (tmp_path / "x.jpg").exists()
    assert not [p for p in tmp_path.iterdir() if ".partial-" in p.name]


def test_cancel_while_decoding_writes_nothing(run_alg, tmp_path):
    from qgis.core import QgsProcessingException, QgsProcessingFeedback

    video = write_video(str(tmp_path / "clip.avi"), moving_square_frames(30), 25.0)
    feedback = QgsProcessingFeedback()
    feedback.progressChanged.connect(lambda pct: feedback.cancel() if pct > 10 else None)
    with pytest.raises(QgsProcessingException, match="Cancelled by the user; no output was written"):
        run_alg("riverflow:extractframe", {"INPUT": video, "FRAME": 29, "OUTPUT": str(tmp_path / "f.png")},
                feedback=feedback)
    assert not (tmp_path / "f.png").exists()


def test_temporary_output_is_a_png(run_alg, tmp_path):
    import cv2

    frames = moving_square_frames(2)
    folder = write_sequence(tmp_path / "seq", frames)
    res = run_alg("riverflow:extractframe", {"INPUT": str(folder / "frame_001.png"), "OUTPUT": "TEMPORARY_OUTPUT"})
    assert res["OUTPUT"].endswith(".png") and res["FRAMES"] == 1
    assert np.array_equal(cv2.imread(res["OUTPUT"]), frames[1])
