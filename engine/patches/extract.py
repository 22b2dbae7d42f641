"""Rotated, multi-resolution, multi-stride training patches (paper sec. 2.5).

For each target point p_k, each ground resolution R in S and each stride in D
(Eq. 8: K * |S| * |D| instances) a square patch of P x P pixels centred on
p_k is cut, its content rotated counter-clockwise by theta. The frame stack is
sampled directly from the rotated patch grid with ONE cv2.remap per frame
(never resampled twice), and the velocity raster is sampled on the very same
map points, its vectors rotated by the same theta (Eq. 5) and turned into
pixel displacement per stride (Eq. 3, 7).

Geometry. Patch pixel (i, j) (col right, row down) has its centre at patch
offsets a = i + 0.5 - P/2, b = j + 0.5 - P/2 pixels. A content rotation by
theta counter-clockwise maps a map vector w to R(theta) w in the patch frame
(Eq. 5), so the map point under patch offset (a, b) is

    X = xc + R * (a cos t - b sin t),   Y = yc - R * (a sin t + b cos t).

A surface velocity (u, v) (east, north) becomes (u', v') = R(t) (u, v) in the
patch frame and the target displacement is dx = u' dt / R, dy = -v' dt / R
(image rows grow downwards), dt = stride / fps.

Start frames: each (point, stride) gets one seeded random start frame in
0 .. F - 1 - (N - 1) * stride, shared by that point's resolutions so the stack
windows are read once; rotations are drawn per instance. All draws come from
``numpy.random.default_rng([seed, k])`` for point k, so a seed reproduces the
dataset exactly.
"""

import dataclasses
import math
import os

import numpy as np

from .. import units
from ..atomic import atomic_directory
from ..errors import RiverFlowError
from ..geotiff import FrameStack, read_velocity_raster
from ..progress import NO_PROGRESS
from . import dataset_format
from .sampling import sample_target_points, target_mask

PAPER_RESOLUTIONS = (0.010, 0.012, 0.014, 0.016, 0.018, 0.020)
PAPER_STRIDES = (4, 5, 6)
MIN_PATCH_SIZE = 32


def rotate_vectors(u, v, theta_deg):
    """Eq. 5: (u', v') = [[cos, -sin], [sin, cos]] (u, v), counter-clockwise by theta."""
    t = math.radians(theta_deg)
    c, s = math.cos(t), math.sin(t)
    return u * c - v * s, u * s + v * c


def velocity_to_pixel_flow(u_rot, v_rot, dt, resolution):
    """Eq. 3, 7: patch-frame velocity (m/s) -> (dx right, dy down) px per stride."""
    return units.velocity_to_pixels(u_rot, v_rot, resolution, dt)


def patch_map_coordinates(xc, yc, resolution, size, theta_deg):
    """Map coordinates (X, Y), each (size, size), of the centres of a rotated patch's pixels."""
    t = math.radians(theta_deg)
    c, s = math.cos(t), math.sin(t)
    offs = np.arange(size, dtype=np.float64) + 0.5 - size / 2.0
    a, b = np.meshgrid(offs, offs)
    x = xc + resolution * (a * c - b * s)
    y = yc - resolution * (a * s + b * c)
    return x, y


def draw_rotation(rng, rotate=True):
    """theta uniform in [0, 90] deg plus k*90, k in {1, 2, 3} (sec. 2.5); 0 without ROTATE."""
    if not rotate:
        return 0.0
    return float((rng.uniform(0.0, 90.0) + 90.0 * rng.integers(1, 4)) % 360.0)


@dataclasses.dataclass
class StackWindow:
    """Pixels of one frame read from a stack window; ``col0, row0`` its offset in the stack."""

    pixels: np.ndarray
    footprint: np.ndarray  # float32, 1 where the frame has data
    col0: int
    row0: int


class GridSampler:
    """Samples frame windows of a north-up ``grid`` on rotated patch grids (no file, no GDAL).

    The on-the-fly training stream (``engine.patches.synthetic``) cuts its
    instances with this, from frames orthorectified in memory onto a window
    of the grid, exactly as :class:`FrameStackSampler` does from a stack.
    """

    def __init__(self, grid):
        self.grid = grid

    def window_for(self, xc, yc, radius):
        """(col0, row0, width, height) of the stack window covering a disc, clipped to the stack."""
        g = self.grid
        c0 = int(math.floor((xc - radius - g.x0) / g.res)) - 2
        c1 = int(math.ceil((xc + radius - g.x0) / g.res)) + 2
        r0 = int(math.floor((g.y0 - yc - radius) / g.res)) - 2
        r1 = int(math.ceil((g.y0 - yc + radius) / g.res)) + 2
        c0, r0 = max(c0, 0), max(r0, 0)
        c1, r1 = min(c1, g.width), min(r1, g.height)
        if c1 <= c0 or r1 <= r0:
            return None
        return c0, r0, c1 - c0, r1 - r0

    def patch_maps(self, win, x, y, blur_sigma=0.0):
        """cv2.remap maps from map points into a window (the same for every frame window of one read).

        Returns ``(mapx, mapy, crop)``; ``crop`` (r0, r1, c0, c1) is the part of
        the window the patch reads, which alone is filtered when ``blur_sigma`` > 0.
        """
        g = self.grid
        # remap indexes pixel centres at integers; Grid puts them at .5
        mapx = (x - g.x0) / g.res - 0.5 - win.col0
        mapy = (g.y0 - y) / g.res - 0.5 - win.row0
        h, w = win.footprint.shape
        margin = int(math.ceil(4 * blur_sigma)) + 2
        c0 = min(max(int(math.floor(mapx.min())) - margin, 0), w - 1)
        r0 = min(max(int(math.floor(mapy.min())) - margin, 0), h - 1)
        c1 = max(min(int(math.ceil(mapx.max())) + margin + 1, w), c0 + 1)
        r1 = max(min(int(math.ceil(mapy.max())) + margin + 1, h), r0 + 1)
        return (mapx - c0).astype(np.float32), (mapy - r0).astype(np.float32), (r0, r1, c0, c1)

    def sample(self, win, maps, blur_sigma=0.0):
        """One cv2.remap of the frame (bilinear) on the patch grid, and whether its samples are all data.

        ``blur_sigma`` (stack px): Gaussian anti-aliasing applied to the stack
        pixels before the remap when the patch is coarser than the stack, so a
        0.020 m/px patch looks like a camera at 0.020 m/px rather than an
        aliased subsample. It is a low-pass filter, not a second resampling.
        """
        import cv2

        mapx, mapy, (r0, r1, c0, c1) = maps
        pixels, footprint = win.pixels[r0:r1, c0:c1], win.footprint[r0:r1, c0:c1]
        if blur_sigma > 0.05:
            pixels = cv2.GaussianBlur(pixels, (0, 0), blur_sigma, borderType=cv2.BORDER_REPLICATE)
            if footprint.min() < 1.0:   # all data: blurring changes nothing
                footprint = cv2.GaussianBlur(footprint, (0, 0), blur_sigma, borderType=cv2.BORDER_REPLICATE)
        out = cv2.remap(pixels, mapx, mapy, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=0)
        # a sample is clean only where every stack pixel it weighs (blur included) is data
        foot = cv2.remap(footprint, mapx, mapy, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT,
                         borderValue=0) > 0.9999
        return out, foot


class FrameStackSampler(GridSampler):
    """Reads frame windows from a stack and samples them on rotated patch grids."""

    def __init__(self, stack):
        from osgeo import gdal

        super().__init__(stack.grid)
        self.stack = stack
        ds = gdal.Open(stack.path)
        band = ds.GetRasterBand(1)
        self.nodata = band.GetNoDataValue()
        dtype = band.DataType
        ds = None
        if dtype != gdal.GDT_Byte:
            raise RiverFlowError(f"{stack.path} holds {gdal.GetDataTypeName(dtype)} frames; training patches are "
                                 "8-bit. Write the frame stack as Byte (riverflow:georeferencevideo does).")

    def read(self, k, window):
        pixels = self.stack.read_frame(k, window)
        data = pixels if pixels.ndim == 2 else pixels.max(axis=2)
        footprint = data != 0
        if self.nodata is not None:
            footprint &= (pixels if pixels.ndim == 2 else pixels[..., 0]) != self.nodata
        return StackWindow(np.ascontiguousarray(pixels), footprint.astype(np.float32), window[0], window[1])


def anti_alias_sigma(patch_resolution, stack_resolution):
    """Gaussian sigma (stack px) for sampling at ``patch_resolution``: 0.5 * sqrt(s^2 - 1), s = ratio."""
    s = patch_resolution / stack_resolution
    return 0.5 * math.sqrt(s * s - 1.0) if s > 1.0 else 0.0


class ReferenceSampler:
    """The velocity raster, sampled bilinearly at map points (nodata-aware)."""

    def __init__(self, path, stack_grid):
        self.path = path
        ref = read_velocity_raster(path)
        _check_same_crs(stack_grid, ref.grid, path)
        _check_overlap(stack_grid, ref.grid, path)
        if not ref.valid.any():
            raise RiverFlowError(f"The reference velocity raster {path} holds only nodata. Rasterise the FEM "
                                 "result again (riverflow:meshtoraster) over the water.")
        self._set(ref.grid, ref.u, ref.v, ref.valid)

    @classmethod
    def from_arrays(cls, grid, u, v):
        """The reference from in-memory (u, v) on ``grid`` (NaN = no data), as the stream builds it."""
        self = cls.__new__(cls)
        self.path = "<memory>"
        self._set(grid, u, v, np.isfinite(u) & np.isfinite(v))
        return self

    def _set(self, grid, u, v, valid):
        self.grid = grid
        self.valid = valid.astype(np.float32)
        self.u = np.where(valid, u, 0.0).astype(np.float32)
        self.v = np.where(valid, v, 0.0).astype(np.float32)

    def valid_on(self, grid, rows_per_block=512):
        """Boolean mask of ``grid`` cells whose centre has reference data (bilinear-valid)."""
        out = np.zeros(grid.shape, dtype=bool)
        xs = grid.x0 + (np.arange(grid.width) + 0.5) * grid.res
        for r0 in range(0, grid.height, rows_per_block):
            r1 = min(r0 + rows_per_block, grid.height)
            ys = grid.y0 - (np.arange(r0, r1) + 0.5) * grid.res
            x, y = np.meshgrid(xs, ys)
            out[r0:r1] = self.sample(x, y)[2]
        return out

    def sample(self, x, y):
        import cv2

        g = self.grid
        mapx = ((x - g.x0) / g.res - 0.5).astype(np.float32)
        mapy = ((g.y0 - y) / g.res - 0.5).astype(np.float32)
        kw = dict(interpolation=cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=0)
        u = cv2.remap(self.u, mapx, mapy, **kw)
        v = cv2.remap(self.v, mapx, mapy, **kw)
        # a sample is valid only where every bilinear neighbour is valid
        ok = cv2.remap(self.valid, mapx, mapy, **kw) > 0.9999
        return u, v, ok


def _check_same_crs(stack_grid, ref_grid, path):
    if not (stack_grid.crs_wkt and ref_grid.crs_wkt):
        return
    from osgeo import osr

    a, b = osr.SpatialReference(), osr.SpatialReference()
    a.ImportFromWkt(stack_grid.crs_wkt)
    b.ImportFromWkt(ref_grid.crs_wkt)
    if not a.IsSame(b):
        raise RiverFlowError(
            f"The reference velocity raster {path} is in CRS '{b.GetName()}' but the frame stack is in "
            f"'{a.GetName()}'. Velocity components are tied to the CRS axes, so rasterise the reference on the "
            "frame-stack grid: riverflow:meshtoraster or riverflow:pointstoraster with REFERENCE = the frame stack.")


def _check_overlap(stack_grid, ref_grid, path):
    sx0, sy0, sx1, sy1 = stack_grid.extent
    rx0, ry0, rx1, ry1 = ref_grid.extent
    if rx0 >= sx1 or rx1 <= sx0 or ry0 >= sy1 or ry1 <= sy0:
        raise RiverFlowError(
            f"The reference velocity raster {path} (x {rx0:.2f}..{rx1:.2f}, y {ry0:.2f}..{ry1:.2f}) does not "
            f"overlap the frame stack (x {sx0:.2f}..{sx1:.2f}, y {sy0:.2f}..{sy1:.2f}). Give the velocity "
            "raster of the same river reach, rasterised on the frame-stack grid.")


def zone_sampler(mask, grid):
    """Nearest-cell lookup of a boolean mask on ``grid`` at map points."""
    import cv2

    mask_u8 = mask.astype(np.uint8)

    def sample(x, y):
        mapx = ((x - grid.x0) / grid.res - 0.5).astype(np.float32)
        mapy = ((grid.y0 - y) / grid.res - 0.5).astype(np.float32)
        return cv2.remap(mask_u8, mapx, mapy, cv2.INTER_NEAREST, borderMode=cv2.BORDER_CONSTANT,
                         borderValue=0) > 0

    return sample


def cut_instance(sampler, windows, reference, zone_at, xc, yc, resolution, size, theta_deg, dt):
    """One training instance from frame windows already read.

    Returns ``frames`` uint8 (N, P, P[, 3]), ``flow`` float32 (2, P, P) in px
    per stride (Eq. 3, 5, 7) and ``valid`` uint8 (P, P).
    """
    x, y = patch_map_coordinates(xc, yc, resolution, size, theta_deg)
    sigma = anti_alias_sigma(resolution, sampler.grid.res)
    frames = []
    valid = zone_at(x, y)
    maps = sampler.patch_maps(windows[0], x, y, sigma)   # all windows of one read share the offsets
    for win in windows:
        pixels, foot = sampler.sample(win, maps, sigma)
        frames.append(pixels)
        valid &= foot
    u, v, ref_ok = reference.sample(x, y)
    valid &= ref_ok
    u_rot, v_rot = rotate_vectors(u.astype(np.float64), v.astype(np.float64), theta_deg)
    dx, dy = velocity_to_pixel_flow(u_rot, v_rot, dt, resolution)
    flow = np.stack([np.where(valid, dx, 0.0), np.where(valid, dy, 0.0)]).astype(np.float32)
    return np.stack(frames).astype(np.uint8), flow, valid.astype(np.uint8)


def parse_number_list(text, kind, name):
    """'0.010, 0.012' -> (0.01, 0.012); ``kind`` int or float; clear error on junk."""
    if isinstance(text, (list, tuple)):
        items = list(text)
    else:
        items = [t for t in str(text).replace(";", ",").split(",") if t.strip()]
    try:
        values = [kind(float(t)) if kind is int else float(t) for t in items]
        if kind is int and any(float(t) != int(float(t)) for t in items):
            raise ValueError("not whole numbers")
    except ValueError as err:
        raise RiverFlowError(f"{name} must be a comma-separated list of numbers, got '{text}' ({err}).") from err
    if not values:
        raise RiverFlowError(f"{name} is empty; give at least one value, e.g. "
                             f"'{','.join(str(x) for x in (PAPER_STRIDES if kind is int else PAPER_RESOLUTIONS))}'.")
    if any(x <= 0 for x in values):
        raise RiverFlowError(f"{name} must be positive, got '{text}'.")
    if len(set(values)) != len(values):
        raise RiverFlowError(f"{name} lists a value twice ('{text}'); each value gives its own instances (Eq. 8).")
    return tuple(values)


@dataclasses.dataclass
class ExtractionResult:
    dataset_dir: str
    rows: list
    metadata: dict


@dataclasses.dataclass(frozen=True)
class PatchOptions:
    """The settings of one patch extraction (toolbox names in the comments; Eq. 8: POINTS x |RESOLUTIONS| x
    |STRIDES| instances). :meth:`normalised` parses the lists and checks every value."""

    #: POINTS: target points p_k drawn in the zone
    points: int = 180
    #: RESOLUTIONS: ground resolutions of the patches (m/px), a list or comma-separated text
    resolutions: object = PAPER_RESOLUTIONS
    #: STRIDES: frame strides (stack frames), a list or comma-separated text
    strides: object = PAPER_STRIDES
    #: SEQUENCE_LENGTH: frames per instance (2 = two-frame RAFT)
    sequence_length: int = 10
    #: PATCH_SIZE (px)
    patch_size: int = 512
    #: ROTATE: a random content rotation per instance, the vectors rotated with it (Eq. 5)
    rotate: bool = True
    seed: int = 0
    #: SURVEY_ID: recorded with every instance; empty: the stack's file name
    survey_id: str = ""
    #: FPS: overrides the stack's RIVERFLOW_FPS
    fps: object = None
    #: COMPRESS: numpy.savez_compressed instances (same loader)
    compress: bool = False

    def normalised(self):
        """The options with the lists parsed and the counts as integers; RiverFlowError on a bad value."""
        o = dataclasses.replace(self, resolutions=parse_number_list(self.resolutions, float, "RESOLUTIONS"),
                                strides=parse_number_list(self.strides, int, "STRIDES"), points=int(self.points),
                                sequence_length=int(self.sequence_length), patch_size=int(self.patch_size))
        if o.sequence_length < 2:
            raise RiverFlowError(f"SEQUENCE_LENGTH must be at least 2 frames (2 = two-frame RAFT), got "
                                 f"{o.sequence_length}.")
        if o.patch_size < MIN_PATCH_SIZE:
            raise RiverFlowError(f"PATCH_SIZE must be at least {MIN_PATCH_SIZE} px, got {o.patch_size}.")
        if o.points < 1:
            raise RiverFlowError(f"POINTS must be at least 1, got {o.points}.")
        return o


def extract_patches(frame_stack_path, reference_path, zone, exclude=None, options=None, output_dir=None,
                    progress=None, **keywords):
    """Write a patch dataset (dataset_format) to ``output_dir``; returns :class:`ExtractionResult`.

    Settings come as a :class:`PatchOptions` (``options``) or as its field names (``points=12,
    resolutions="0.01,0.02", ...``), not both. ``zone`` / ``exclude``: polygon WKT (string or list,
    in the frame stack's CRS) or boolean masks on the stack grid. The folder appears only when every
    instance is written.
    """
    progress = progress or NO_PROGRESS
    if options is None:
        options = PatchOptions(**keywords)
    elif keywords:
        raise TypeError("give the settings either as options= or as keywords, not both")
    if output_dir is None:
        raise RiverFlowError("No OUTPUT_DIR given for the patch dataset.")
    options = options.normalised()
    _check_destination(output_dir)

    stack = FrameStack(frame_stack_path)
    try:
        return _extract(stack, reference_path, zone, exclude, options, output_dir, progress)
    finally:
        stack.close()


def _extract(stack, reference_path, zone, exclude, options, output_dir, progress):
    points, resolutions, strides = options.points, options.resolutions, options.strides
    sequence_length, patch_size, rotate, seed = (options.sequence_length, options.patch_size, options.rotate,
                                                 options.seed)
    compress = options.compress
    frame_stack_path = stack.path
    grid = stack.grid
    survey_id = str(options.survey_id or "").strip() or os.path.splitext(os.path.basename(frame_stack_path))[0]
    fps = float(options.fps) if options.fps else stack.fps
    if not fps or fps <= 0:
        raise RiverFlowError(f"{frame_stack_path} has no RIVERFLOW_FPS metadata; give the frame rate (FPS) "
                             "of the stack so that dt = stride / fps (Eq. 7) is known.")
    needed = (sequence_length - 1) * max(strides) + 1
    if needed > stack.frame_count:
        raise RiverFlowError(
            f"STRIDES up to {max(strides)} with SEQUENCE_LENGTH {sequence_length} need "
            f"(N - 1) * stride + 1 = {needed} frames, but the frame stack has {stack.frame_count}. Use smaller "
            "STRIDES or SEQUENCE_LENGTH, or georeference more frames.")
    sampler = FrameStackSampler(stack)
    reference = ReferenceSampler(reference_path, grid)
    mask = target_mask(zone, exclude, grid)
    zone_at = zone_sampler(mask, grid)
    # A target without reference flow under it teaches nothing: targets fall where the
    # zone AND the reference have data; the valid mask is still decided pixel by pixel.
    with_reference = mask & reference.valid_on(grid)
    if mask.any() and not with_reference.any():
        raise RiverFlowError(
            f"The reference velocity raster {reference_path} has no data inside the ZONE (minus EXCLUDE). "
            "Rasterise the FEM result over the water zone (riverflow:meshtoraster with REFERENCE = the frame "
            "stack) or draw the zone where the reference has velocities.")

    master = np.random.default_rng(int(seed))
    targets = sample_target_points(with_reference if mask.any() else mask, grid, points, master)
    for res in resolutions:
        if res < grid.res * 0.999:
            progress.info(f"RESOLUTIONS {res} m/px is finer than the frame stack ({grid.res} m/px): "
                          "those patches are upsampled and carry no extra detail.")
    radius = max(resolutions) * patch_size * math.sqrt(0.5) + grid.res
    total = points * len(resolutions) * len(strides)  # Eq. 8
    # numpy.savez stores arrays uncompressed: frames + float32 flow + valid per instance
    per_instance = patch_size * patch_size * (sequence_length * stack.channels + 8 + 1) + 1024
    if not compress:
        _check_disk_space(output_dir, total, per_instance)
    progress.info(f"Eq. 8: {points} points x {len(resolutions)} resolutions x {len(strides)} strides = {total} "
                  f"instances of {sequence_length} x {patch_size} x {patch_size} px, survey '{survey_id}'")
    rows = []
    surveys = [str(survey_id)]
    with atomic_directory(output_dir) as tmp:
        for k, (xc, yc) in enumerate(targets):
            rng = np.random.default_rng([int(seed), k])
            window = sampler.window_for(xc, yc, radius)
            for stride in strides:
                last_start = stack.frame_count - 1 - (sequence_length - 1) * stride
                start = int(rng.integers(0, last_start + 1))
                frame_ids = [start + n * stride for n in range(sequence_length)]
                windows = [sampler.read(f, window) for f in frame_ids]
                dt = stride / fps
                for res in resolutions:
                    theta = draw_rotation(rng, rotate)
                    frames, flow, valid = cut_instance(sampler, windows, reference, zone_at, xc, yc, res,
                                                       patch_size, theta, dt)
                    iid = len(rows)
                    rel = dataset_format.write_instance(tmp, iid, frames, flow, valid, compress)
                    rows.append({"id": iid, "file": rel, "survey_id": str(survey_id), "resolution": float(res),
                                 "stride": int(stride), "rotation_deg": round(theta, 6), "x": float(xc),
                                 "y": float(yc), "valid_fraction": float(valid.mean()), "fps": float(fps),
                                 "dt": float(dt), "start_frame": start})
                    progress.update(len(rows) / total, f"instance {len(rows)}/{total}")
        dataset_format.write_index(tmp, rows)
        sparse = sum(r["valid_fraction"] < 0.05 for r in rows)
        if sparse:
            progress.info(f"{sparse} of {len(rows)} instances have under 5 % valid target pixels (targets near "
                          "the zone or reference edge); the training loss ignores invalid pixels.")
        parameters = {"frame_stack": os.path.abspath(frame_stack_path),
                      "reference_flow": os.path.abspath(reference_path), "points": points,
                      "resolutions": list(resolutions), "strides": list(strides),
                      "sequence_length": sequence_length, "patch_size": patch_size, "rotate": bool(rotate),
                      "seed": int(seed), "fps": fps, "compressed": bool(compress),
                      "stack_resolution": grid.res,
                      "crs_wkt": grid.crs_wkt}
        meta = dict(sequence_length=sequence_length, patch_size=patch_size, channels=stack.channels,
                    count=len(rows), surveys=surveys, parameters=parameters)
        dataset_format.write_dataset_json(tmp, **meta)
    return ExtractionResult(os.path.abspath(output_dir), rows, meta)


def _check_destination(output_dir):
    """Refuse to replace a non-empty folder that is not a patch dataset (the user's other data)."""
    output_dir = os.path.abspath(output_dir)
    if os.path.isfile(output_dir):
        raise RiverFlowError(f"OUTPUT_DIR {output_dir} is a file; give a folder for the patch dataset.")
    if os.path.isdir(output_dir) and os.listdir(output_dir) and \
            not os.path.exists(os.path.join(output_dir, dataset_format.DATASET_JSON)):
        raise RiverFlowError(f"OUTPUT_DIR {output_dir} already holds other files; it would be replaced. Give an "
                             "empty or new folder (an earlier patch dataset there is replaced).")


def _check_disk_space(output_dir, count, per_instance):
    import shutil

    parent = os.path.dirname(os.path.abspath(output_dir))
    os.makedirs(parent, exist_ok=True)
    need = count * per_instance
    free = shutil.disk_usage(parent).free
    if need > free:
        raise RiverFlowError(
            f"The patch dataset would take about {need / 1024**3:.1f} GiB ({count} instances of "
            f"{per_instance / 1024**2:.1f} MiB) but only {free / 1024**3:.1f} GiB are free in {parent}. Free disk "
            "space, write elsewhere, or use fewer POINTS / RESOLUTIONS / STRIDES, a smaller PATCH_SIZE or "
            "SEQUENCE_LENGTH.")
