"""Frame stacks with exact motion for the velocity tests and benchmark.

A random texture (Gaussian-blurred noise, grain ~3 px, like foam and ripples
on an orthophoto) is moved by a known displacement per stack frame:

* ``uniform``: the same sub-pixel shift everywhere (cubic warp);
* ``shear``: a smooth non-uniform field, a parabolic channel profile
  across an oblique channel, made by backward advection: frame k samples the
  texture at ``x - k*d(x)`` (each frame is one remap of the original texture,
  no accumulated resampling), exact because the speed is constant along
  each streamline.

And the end-to-end case: a ``small`` synthetic survey georeferenced as a user
would, with its exact truth (:func:`synthetic_survey_stack`), and the metric
the tests judge methods by (:func:`median_epe_against_truth`).
"""

import json
import os

import numpy as np

from riverflow.engine.geotiff import FrameStack, FrameStackWriter, Grid, read_grid, read_velocity_raster

#: MF-RAFT weights of stage c2, bundled until 2026-12-17 and kept for two known answers: the same recipe
#: and budget as the two-frame baseline models/raft2_baseline.safetensors (the paper's ablation), and a
#: network that reads fast (trained on 64 px crops, run on 128 px tiles: 1.09-1.13 of an exact
#: translation there, benchmarks/results/exact_motion.md)
C2_WEIGHTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "data", "mfraft_c2.safetensors")


def texture(shape, seed=0, grain=1.5):
    import cv2

    rng = np.random.default_rng(seed)
    t = cv2.GaussianBlur(rng.random(shape).astype(np.float32), (0, 0), grain)
    t = (t - t.min()) / (t.max() - t.min())
    return (t * 235 + 10).astype(np.float32)


def shear_field(shape, peak=1.2, base=0.3, angle_deg=20.0):
    """(dx, dy) px per stack frame on ``shape``: a channel profile along ``angle_deg``.

    The speed depends only on the distance across the flow direction (parabolic,
    ``peak`` mid-channel, ``base`` at the edges), so ``d . grad(speed) = 0`` and
    backward advection reproduces the field exactly at every frame.
    """
    h, w = shape
    a = np.radians(angle_deg)
    rows, cols = np.mgrid[0:h, 0:w].astype(np.float64)
    across = -(cols - (w - 1) / 2) * np.sin(a) + (rows - (h - 1) / 2) * np.cos(a)
    half = 0.5 * min(h, w)
    speed = base + (peak - base) * np.clip(1.0 - (across / half) ** 2, 0.0, 1.0)
    return speed * np.cos(a), speed * np.sin(a)


def moving_frames(shape, frames, dx, dy, seed=0, margin=80, static=None, static_weight=0.0, grain=1.5):
    """Frames (frames, h, w) of a texture (blur ``grain`` px) moved by (dx, dy) px per frame (scalars or arrays)."""
    import cv2

    h, w = shape
    big = texture((h + 2 * margin, w + 2 * margin), seed, grain)
    dx = np.broadcast_to(np.asarray(dx, dtype=np.float64), shape)
    dy = np.broadcast_to(np.asarray(dy, dtype=np.float64), shape)
    cols, rows = np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64))
    out = np.empty((frames, h, w), dtype=np.float32)
    for k in range(frames):
        mx = (cols + margin - k * dx).astype(np.float32)
        my = (rows + margin - k * dy).astype(np.float32)
        f = cv2.remap(big, mx, my, cv2.INTER_CUBIC, borderMode=cv2.BORDER_REFLECT)
        if static is not None:
            f = (1 - static_weight) * f + static_weight * static
        out[k] = f
    return out


def best_whole_pixel_shift(frames, reach=4, margin=8):
    """A stand-in for a network that cares neither about orientation nor scale: the whole-pixel shift
    (dx, dy) within +-``reach`` px that best matches frame 1 to frame 0 (mean absolute difference over the
    interior ``margin`` px in from the edges), returned as a uniform flow (2, h, w)."""
    a, b = np.asarray(frames[0], dtype=np.float64), np.asarray(frames[1], dtype=np.float64)
    m = margin
    cost = {(dx, dy): np.mean(np.abs(b[m + dy:b.shape[0] - m + dy, m + dx:b.shape[1] - m + dx]
                                     - a[m:a.shape[0] - m, m:a.shape[1] - m]))
            for dx in range(-reach, reach + 1) for dy in range(-reach, reach + 1)}
    dx, dy = min(cost, key=cost.get)
    return np.stack([np.full(a.shape, dx), np.full(a.shape, dy)]).astype(np.float32)


def write_stack(path, frames, res=0.01, fps=25.0, x0=500000.0, y0=6100000.0, crs_epsg=32634, nodata=None,
                with_fps=True):
    """Write frames as a frame stack GeoTIFF; ``with_fps=False`` strips RIVERFLOW_FPS."""
    from osgeo import gdal, osr

    n, h, w = frames.shape
    srs = osr.SpatialReference()
    srs.ImportFromEPSG(crs_epsg)
    grid = Grid(x0, y0, res, w, h, srs.ExportToWkt())
    with FrameStackWriter(str(path), grid, n, fps, source="synthetic") as writer:
        for f in frames:
            writer.write(np.clip(np.round(f), 0, 255).astype(np.uint8))
    if nodata is not None or not with_fps:
        ds = gdal.Open(str(path), gdal.GA_Update)
        if nodata is not None:
            for b in range(1, ds.RasterCount + 1):
                ds.GetRasterBand(b).SetNoDataValue(nodata)
        if not with_fps:
            md = ds.GetMetadata()
            md.pop("RIVERFLOW_FPS", None)
            ds.SetMetadata(md)
        ds = None
    return grid


def synthetic_survey_stack(folder, seed=0, preset="small"):
    """A synthetic survey georeferenced as a user would: ``(stack path, water the camera sees, truth)``.

    Written under ``folder`` (``survey/``, ``stack.tif``); what is already there is reused, so the
    benchmark can cache it.
    """
    from osgeo import ogr

    from riverflow.engine.georeference.run import georeference_video
    from riverflow.engine.synthetic import create_survey
    from riverflow.engine.synthetic.survey import SurveyFiles
    from riverflow.engine.velocity.water_mask import rasterize_polygons

    files = SurveyFiles.in_folder(os.path.join(str(folder), "survey"))
    if not os.path.exists(files.survey_json):
        files = create_survey(files.folder, preset=preset, seed=seed)
    info = json.load(open(files.survey_json))
    stack = os.path.join(str(folder), "stack.tif")
    if not os.path.exists(stack):
        # GCPs with z + the water level: the camera pose, so the water plane itself is rectified
        georeference_video(files.video, files.gcps_csv, stack, camera_path=files.camera, crs_wkt=info["crs_wkt"],
                           water_level=info["water_level"], resolution=info["recommended_resolution"],
                           extent=tuple(info["recommended_extent"]))
    ds = ogr.Open(files.areas)
    water = [f.GetGeometryRef().ExportToWkt() for f in ds.GetLayerByName("water")]
    # water the camera sees: the stack's nodata (0) marks cells outside the view
    seen = FrameStack(stack).read_frame(0) > 0
    if seen.ndim == 3:
        seen = seen.any(axis=-1)
    return stack, rasterize_polygons(read_grid(stack), water) & seen, read_velocity_raster(files.true_velocity)


def errors_against_truth(path, truth):
    """Per-cell EPE_phys (m/s) and along-flow speed / true speed, over the cells valid in both rasters
    (a velocity raster on the survey's stack grid shares its origin with the truth)."""
    vel = read_velocity_raster(str(path))
    h = min(vel.grid.height, truth.grid.height)
    ok = np.isfinite(vel.u[:h]) & np.isfinite(truth.u[:h])
    u, v, tu, tv = vel.u[:h][ok], vel.v[:h][ok], truth.u[:h][ok], truth.v[:h][ok]
    ts = np.hypot(tu, tv)
    moving = ts > 1e-3
    return np.hypot(u - tu, v - tv), (u * tu + v * tv)[moving] / ts[moving] ** 2


def median_epe_against_truth(path, truth):
    """The tests' metric: the median EPE_phys (m/s) over the cells valid in both rasters."""
    return float(np.median(errors_against_truth(path, truth)[0]))
