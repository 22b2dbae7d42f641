"""Training instances straight from the synthetic engine, in memory: no GDAL, no files (issue 21).

The bundled weights were trained on the file chain of
``scripts/train_bundled_weights.py``: a survey video rendered to mp4,
georeferenced into a GeoTIFF frame stack, the FEM mesh rasterised on the stack
grid, patches cut by :func:`.extract.extract_patches`. :func:`world_instances`
takes the same steps for one synthetic world without writing anything, so a
training run can draw new surveys for ever (``models/stream.py``) on a machine
that has numpy, SciPy, OpenCV and torch but no GDAL:

1. **world**: a preset of ``TRAINING_PRESETS`` drawn per world, its look
   randomised by ``presets.training_randomisation`` (texture style, tracer
   density / contrast / size, flow direction, lighting, glints, vignetting,
   bed visibility, water colour, noise, blur, JPEG, clip size, GSD); the reach,
   the stream-function flow with its boulders, the GCP markers on the banks
   and the camera (``survey.build_world`` without its renderer);
2. **FEM supervision**: ``fem_model.build_fem_mesh`` (the true field plus the
   smooth model error of a calibrated hydraulic model), interpolated linearly
   on the stack-grid window (``reference_flow.rasterize.interpolate_on_grid``,
   the code behind riverflow:meshtoraster) and masked to the water, as the
   file chain's FEM raster; the exact truth is never the target;
3. **target points** uniform over the water minus the boulders of the
   survey's recommended grid (the stack grid of the file chain; ``sampling``)
   that the camera sees (the file chain also draws targets in the corners of
   the grid outside the view, whose instances have no valid pixel);
4. per target point: the window of the stack grid that the rotated patches
   read; the camera cut down to the image pixels that see that window (the
   principal point shifted, the lens model unchanged, vignetting of the whole
   picture), so only those pixels are rendered, and only the frames the strides
   need (the particles still move through every frame); a JPEG round trip as
   the stand-in for the mp4 codec (the file chain's video), gray as the stack
   (ITU-R 601); **orthorectification** of each frame onto the window: every
   cell centre on the water plane projected through that frame's camera (a
   perfectly stabilised stack; the file chain registers the frames to frame 0)
   and one bilinear remap; cells outside the picture are nodata 0;
5. **patches**: :func:`.extract.cut_instance`, the file chain's own code:
   each (point, stride) one seeded start frame, each resolution a rotation
   theta drawn as in section 2.5, the vectors rotated with the imagery (Eq. 5)
   and turned into px per stride (Eq. 3, 7): Eq. 8 gives
   points x resolutions x strides instances per world.

Every draw comes from the world's seed, so ``world_instances(seed)`` returns
the same arrays on every machine with the same numpy / OpenCV builds.
"""

import dataclasses
import math

import numpy as np

from ..errors import RiverFlowError
from .extract import GridSampler, ReferenceSampler, StackWindow, cut_instance, draw_rotation, zone_sampler
from .sampling import sample_target_points

#: patch ground resolutions as factors of the stack resolution, and strides (frames) at 30 fps / at the
#: ``small`` preset's 10 fps: the bundled weights' sampling (models/README.md, "Patches")
RESOLUTION_FACTORS = (0.85, 1.0, 1.2)
STRIDES = (3, 5)
SMALL_STRIDES = (1, 3)
#: JPEG quality range of the stand-in for the mp4v codec of the file chain's video
CODEC_QUALITY = (70, 95)
#: extra pixels round the window's image footprint (camera jitter, bilinear support)
CROP_MARGIN = 6


@dataclasses.dataclass(frozen=True)
class InstanceSampling:
    """How instances are cut from a world (every field has the bundled weights' value by default)."""

    sequence_length: int = 6
    patch_size: int = 96
    points: int = 2
    resolution_factors: tuple = RESOLUTION_FACTORS
    strides: tuple = STRIDES
    small_strides: tuple = SMALL_STRIDES
    presets: tuple = ("calm", "moderate", "fast", "low_texture", "small")
    rotate: bool = True
    codec_quality: tuple = CODEC_QUALITY

    def strides_for(self, preset):
        return tuple(self.small_strides if preset == "small" else self.strides)

    def instances_per_world(self):
        return self.points * len(self.resolution_factors) * len(self.strides)

    def check(self):
        if self.sequence_length < 2:
            raise RiverFlowError(f"SEQUENCE_LENGTH must be at least 2 frames, got {self.sequence_length}.")
        if self.patch_size < 32:
            raise RiverFlowError(f"The stream's patch size must be at least 32 px, got {self.patch_size}.")
        if self.points < 1:
            raise RiverFlowError(f"The stream needs at least 1 target point per world, got {self.points}.")
        if len(self.strides) != len(self.small_strides):
            raise RiverFlowError("The stream's strides and small-preset strides must be as many (a world's "
                                 "instance count must not depend on its preset).")
        from ..synthetic.presets import TRAINING_PRESETS

        unknown = [p for p in self.presets if p not in TRAINING_PRESETS]
        if unknown or not self.presets:
            raise RiverFlowError(f"Unknown stream presets {unknown}; choose among {', '.join(TRAINING_PRESETS)}.")
        return self


def _world(preset, seed, frames_needed=0):
    """``build_world`` with the training randomisation; a view with too few bank GCPs is widened (x1.12).

    The clip is lengthened where it holds fewer than ``frames_needed`` frames (long sequences or strides).
    """
    from ..synthetic.presets import PRESETS, training_randomisation
    from ..synthetic.survey import build_world

    overrides = training_randomisation(preset, seed)
    fps = overrides.get("fps", PRESETS[preset].fps)
    if overrides["duration"] * fps < frames_needed:
        overrides["duration"] = math.ceil(frames_needed) / fps
    for _ in range(4):
        try:
            return build_world(preset, seed, with_renderer=False, **overrides), overrides
        except RiverFlowError as err:
            if "GCP markers" not in str(err):
                raise
            overrides = dict(overrides, gsd=round(overrides["gsd"] * 1.12, 4))
    raise RiverFlowError(f"No GSD gave enough GCP markers in view for stream world {seed} ({preset}).")


def world_preset(seed, sampling):
    rng = np.random.default_rng([int(seed), 0x57E4])
    return sampling.presets[int(rng.integers(0, len(sampling.presets)))]


def world_instances(seed, sampling=InstanceSampling()):
    """Every instance of stream world ``seed``: a list of dicts ``frames`` uint8 (N, P, P), ``flow``
    float32 (2, P, P) px per stride, ``valid`` uint8 (P, P), and ``meta`` (preset, resolution, stride,
    rotation_deg, fps, dt, valid_fraction, ...), ``sampling.instances_per_world()`` of them (Eq. 8)."""
    from ..geotiff import Grid
    from ..reference_flow.rasterize import interpolate_on_grid
    from ..synthetic.fem_model import build_fem_mesh
    from ..synthetic.survey import _rngs, recommended_grid

    seed = int(seed)
    preset = world_preset(seed, sampling)
    strides = sampling.strides_for(preset)
    n, size = sampling.sequence_length, sampling.patch_size
    # room for the random start frames: the training clips' 36 frames leave 10 at N = 6, stride 5
    world, overrides = _world(preset, seed, (n - 1) * max(strides) + 1 + 10)
    p = world.params
    stack_grid, _ = recommended_grid(world)
    res = stack_grid.res
    resolutions = tuple(round(res * f, 5) for f in sampling.resolution_factors)
    frames_total = p.frame_count
    if (n - 1) * max(strides) + 1 > frames_total:
        raise RiverFlowError(f"Stream world {seed} ({preset}) has {frames_total} frames; STRIDES up to "
                             f"{max(strides)} with SEQUENCE_LENGTH {n} need {(n - 1) * max(strides) + 1}.")
    mesh = build_fem_mesh(world.reach, world.flow, p, _rngs(seed)[4])
    fem_uv = np.column_stack([mesh.u, mesh.v])
    X, Y = stack_grid.cell_centres()
    zone_full = _zone(world, X, Y)
    # the file chain also draws targets in the corners of the stack grid that the camera does not see
    # (instances without a valid pixel); here targets fall only where frame 0 sees the water
    rows, cols = np.nonzero(zone_full)
    pix = world.camera.project(np.column_stack([X[rows, cols], Y[rows, cols], np.full(rows.size, p.water_level)]))
    inside = (pix[:, 0] >= 0) & (pix[:, 0] <= world.camera.width - 1) & (pix[:, 1] >= 0) & \
        (pix[:, 1] <= world.camera.height - 1)
    zone_full[rows[~inside], cols[~inside]] = False
    master = np.random.default_rng([seed, 0xA11])
    targets = sample_target_points(zone_full, stack_grid, sampling.points, master)
    sampler_full = GridSampler(stack_grid)
    radius = max(resolutions) * size * math.sqrt(0.5) + res
    out = []
    for k, (xc, yc) in enumerate(targets):
        rng = np.random.default_rng([seed, k])
        c0, r0, w, h = sampler_full.window_for(xc, yc, radius)
        grid = Grid(stack_grid.x0 + c0 * res, stack_grid.y0 - r0 * res, res, w, h)
        X, Y = grid.cell_centres()
        water = world.reach.in_water(X, Y)
        uv = interpolate_on_grid(grid, mesh.nodes, mesh.triangles, fem_uv)
        uv[:, ~water] = np.nan
        reference = ReferenceSampler.from_arrays(grid, uv[0], uv[1])
        zone_at = zone_sampler(_zone(world, X, Y), grid)
        starts = []
        for stride in strides:
            last_start = frames_total - 1 - (n - 1) * stride
            starts.append(int(rng.integers(0, last_start + 1)))
        # the clip is rendered from the earliest start frame: its particles are in steady state from
        # the first frame on, so frame ``s`` of the survey and frame ``s - first`` look alike
        first = min(starts)
        needed = sorted({s - first + i * st for s, st in zip(starts, strides) for i in range(n)})
        quality = int(rng.integers(sampling.codec_quality[0], sampling.codec_quality[1] + 1))
        windows = _orthorectified_frames(world, grid, X, Y, needed, quality, np.random.default_rng([seed, k, 5]))
        windows = {f + first: win for f, win in windows.items()}
        sampler = GridSampler(grid)
        for stride, start in zip(strides, starts):
            stack_windows = [windows[start + i * stride] for i in range(n)]
            dt = stride / p.fps
            for r in resolutions:
                theta = draw_rotation(rng, sampling.rotate)
                frames, flow, valid = cut_instance(sampler, stack_windows, reference, zone_at, xc, yc, r, size,
                                                   theta, dt)
                out.append({"frames": frames, "flow": flow, "valid": valid,
                            "meta": {"world_seed": seed, "preset": preset, "point": k, "x": float(xc),
                                     "y": float(yc), "resolution": float(r), "stack_resolution": float(res),
                                     "stride": int(stride), "start_frame": int(start),
                                     "rotation_deg": round(theta, 6), "fps": float(p.fps), "dt": float(dt),
                                     "valid_fraction": float(valid.mean()), "codec_quality": quality,
                                     "texture_style": overrides["texture_style"], "gsd": float(p.gsd)}})
    return out


def _zone(world, X, Y):
    """Where targets and valid pixels may fall: the water minus every boulder (areas.gpkg's layers)."""
    zone = world.reach.in_water(X, Y)
    for b in world.reach.boulders:
        zone &= (X - b.x) ** 2 + (Y - b.y) ** 2 >= b.radius ** 2
    return zone


def _window_camera(camera, grid, z):
    """The camera cut down to the pixels that see ``grid`` on the plane ``z``; None if it does not."""
    w, h = grid.width, grid.height
    t = np.linspace(0.0, 1.0, 17)
    x0, y0, x1, y1 = grid.extent
    xs = np.concatenate([x0 + (x1 - x0) * t, np.full(17, x1), x1 - (x1 - x0) * t, np.full(17, x0)])
    ys = np.concatenate([np.full(17, y1), y1 - (y1 - y0) * t, np.full(17, y0), y0 + (y1 - y0) * t])
    pts = np.column_stack([xs, ys, np.full(len(xs), z)])
    if not np.all(camera.in_front(pts)) or not (w and h):
        return None, None
    pix = camera.project(pts)
    c0 = max(int(math.floor(pix[:, 0].min())) - CROP_MARGIN, 0)
    r0 = max(int(math.floor(pix[:, 1].min())) - CROP_MARGIN, 0)
    c1 = min(int(math.ceil(pix[:, 0].max())) + CROP_MARGIN + 1, camera.width)
    r1 = min(int(math.ceil(pix[:, 1].max())) + CROP_MARGIN + 1, camera.height)
    if c1 - c0 < 8 or r1 - r0 < 8:
        return None, None
    K = camera.K.copy()
    K[0, 2] -= c0
    K[1, 2] -= r0
    return dataclasses.replace(camera, K=K, width=c1 - c0, height=r1 - r0), (c0, r0, camera.width, camera.height)


def _orthorectified_frames(world, grid, X, Y, frame_ids, quality, rng):
    """{frame id: StackWindow} of the window ``grid``: rendered, codec round trip, gray, orthorectified."""
    import cv2

    from ..synthetic.render import SurveyRenderer

    p = world.params
    cam, full = _window_camera(world.camera, grid, p.water_level)
    empty = np.zeros(grid.shape, np.uint8)
    if cam is None:
        return {k: StackWindow(empty, np.zeros(grid.shape, np.float32), 0, 0) for k in frame_ids}
    # the boulders that act on this window and on the water that flows into it during the clip
    reach_up = 3.0 + p.mean_speed * (p.duration + 0.5 * p.tracer_lifetime)
    gx, gy = np.meshgrid(np.linspace(X.min() - reach_up, X.max() + reach_up, 24),
                         np.linspace(Y.min() - reach_up, Y.max() + reach_up, 24))
    flow = world.flow.local(gx, gy)
    renderer = SurveyRenderer(world.reach, flow, cam, p, rng, full_image=full)
    renderer.set_gcps(world.gcps.xyz[:, :2], world.gcps.marker_size)
    ground = np.column_stack([X.ravel(), Y.ravel(), np.full(X.size, p.water_level)])
    out = {}
    for k, _, rgb, frame_cam in renderer.frames(frame_ids=frame_ids):
        ok, buf = cv2.imencode(".jpg", cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, quality])
        gray = cv2.cvtColor(cv2.imdecode(buf, cv2.IMREAD_COLOR), cv2.COLOR_BGR2GRAY)
        pix = frame_cam.project(ground).reshape(grid.height, grid.width, 2).astype(np.float32)
        # cells seen by the whole picture; the window camera covers them all (CROP_MARGIN)
        cols, rows = pix[..., 0] + full[0], pix[..., 1] + full[1]
        seen = (cols >= 0) & (cols <= full[2] - 1) & (rows >= 0) & (rows <= full[3] - 1)
        # 0 is the stack's nodata: black pixels of the picture are lifted to 1, as OrthoMap.rectify does
        pixels = cv2.remap(np.maximum(gray, 1), pix[..., 0], pix[..., 1], cv2.INTER_LINEAR,
                           borderMode=cv2.BORDER_CONSTANT, borderValue=0)
        pixels[~seen] = 0
        out[k] = StackWindow(np.ascontiguousarray(pixels), (seen & (pixels > 0)).astype(np.float32), 0, 0)
    return out
