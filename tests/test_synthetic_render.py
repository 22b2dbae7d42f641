"""The rendered video obeys the true camera and the true flow."""

import numpy as np

from riverflow.engine.synthetic import build_world

#: only tracers on a flat background: no ripples, bed, light changes, noise or shake
CLEAN = dict(ripple_contrast=0.0, bed_visibility=0.0, noise_sigma=0.0, jitter=0.0, glint_rate=0.0,
             illumination_change=0.0, cloud_shadow=0.0, vignetting=0.0, texture_style="blobs",
             tracer_density=0.6, tracer_contrast=(0.35, 0.45), bright_tracer_fraction=1.0,
             tracer_lifetime=1e4, tracer_size=(0.08, 0.1), duration=0.6)


def _blobs(frame, background, water):
    """Intensity-weighted centroids (col, row) of isolated bright blobs inside the water."""
    import cv2

    grey = frame.astype(np.float64).mean(axis=2) - background
    grey[~water] = 0
    n, labels, stats, _ = cv2.connectedComponentsWithStats((grey > 12).astype(np.uint8), connectivity=8)
    out = []
    for k in range(1, n):
        x, y, w, h, area = stats[k]
        if not 10 <= area <= 150 or w > 14 or h > 14:
            continue   # merged pairs and specks
        r0, r1, c0, c1 = max(0, y - 2), y + h + 2, max(0, x - 2), x + w + 2
        win = grey[r0:r1, c0:c1].clip(0, None)
        if not water[r0:r1, c0:c1].all():
            continue
        rr, cc = np.mgrid[r0:r1, c0:c1]
        out.append((float((win * cc).sum() / win.sum()), float((win * rr).sum() / win.sum())))
    return np.array(out).reshape(-1, 2)


def test_tracers_move_with_the_true_field_between_consecutive_frames():
    world = build_world("small", seed=4, image_width=384, image_height=240, gsd=0.035, **CLEAN)
    cam, flow, p = world.camera, world.flow, world.params
    frames = [f for _, _, f, _ in world.renderer.frames()]
    cols, rows = np.meshgrid(np.arange(cam.width), np.arange(cam.height))
    X, Y = cam.rays_to_plane(cam.normalised_rays(cols.ravel(), rows.ravel()), p.water_level)
    # away from the banks and the rock, where the flat background is clean
    eta, _ = world.reach.eta(X, Y)
    water = ((np.abs(eta) < 0.85) & ~world.reach.in_emergent_boulder(X, Y, margin=0.3)).reshape(cam.height, cam.width)
    background = np.median(frames[0].astype(np.float64).mean(axis=2)[water])
    errors, moves = [], []
    for k in range(len(frames) - 1):
        a = _blobs(frames[k], background, water)
        b = _blobs(frames[k + 1], background, water)
        if not len(a) or not len(b):
            continue
        # detected centre -> world (true camera) -> RK4 through the true field -> next frame
        Xa, Ya = cam.rays_to_plane(cam.normalised_rays(a[:, 0], a[:, 1]), p.water_level)
        Xb, Yb = flow.advect(Xa, Ya, 1.0 / p.fps, substeps=4)
        pred = cam.project(np.column_stack([Xb, Yb, np.full(len(Xb), p.water_level)]))
        d = np.hypot(pred[:, None, 0] - b[None, :, 0], pred[:, None, 1] - b[None, :, 1])
        nearest = d.argmin(axis=1)
        ok = d[np.arange(len(a)), nearest] < 1.5
        errors.extend(d[np.arange(len(a)), nearest][ok])
        moves.extend(np.hypot(*(b[nearest[ok]] - a[ok]).T))
    errors, moves = np.array(errors), np.array(moves)
    assert len(errors) >= 40
    # the tracers really move (about 1 px per frame here), and exactly as the field says
    assert np.mean(moves) > 0.5
    assert np.mean(errors) < 0.1
    assert np.mean(errors) < 0.2 * np.mean(moves)


def test_gcp_markers_are_where_the_gcp_file_says():
    import cv2

    world = build_world("small", seed=2, gcp_size=0.6, noise_sigma=0.5, jitter=0.3)
    _, _, frame, cam = next(world.renderer.frames())
    grey = cv2.cvtColor(frame, cv2.COLOR_RGB2GRAY).astype(np.float32)
    listed = world.gcps.pixels
    # start the corner search 1 px off, let OpenCV find the chequer centre
    start = (listed + np.array([0.8, -0.7])).astype(np.float32).reshape(-1, 1, 2)
    crit = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 100, 1e-4)
    found = cv2.cornerSubPix(grey, start, (3, 3), (-1, -1), crit).reshape(-1, 2)
    err = np.hypot(*(found - listed).T)
    assert len(listed) >= 4
    assert np.max(err) < 0.5
    # frame 0 has no jitter: the rendered camera is the listed camera
    np.testing.assert_allclose(cam.R, world.camera.R, atol=1e-12)


def test_pixel_rays_invert_the_opencv_projection_of_the_distorted_lens():
    world = build_world("fast", seed=1, with_renderer=False, image_width=480, image_height=270, gsd=0.07)
    cam = world.camera
    cols, rows = np.meshgrid(np.linspace(0, cam.width - 1, 25), np.linspace(0, cam.height - 1, 15))
    X, Y = cam.rays_to_plane(cam.normalised_rays(cols.ravel(), rows.ravel()), world.params.water_level)
    back = cam.project(np.column_stack([X, Y, np.full(len(X), world.params.water_level)]))
    assert np.max(np.hypot(back[:, 0] - cols.ravel(), back[:, 1] - rows.ravel())) < 1e-4
    # the lens is really distorted: ignoring it would move the corners by pixels
    assert abs(cam.dist[0]) > 0.05


def test_video_frames_are_deterministic_for_a_seed():
    a = build_world("small", seed=5, duration=0.3)
    b = build_world("small", seed=5, duration=0.3)
    fa = [f for _, _, f, _ in a.renderer.frames()]
    fb = [f for _, _, f, _ in b.renderer.frames()]
    assert all(np.array_equal(x, y) for x, y in zip(fa, fb))
    c = build_world("small", seed=6, duration=0.3)
    fc = next(c.renderer.frames())[2]
    assert np.mean(np.abs(fc.astype(int) - fa[0].astype(int))) > 2
