"""``estimate_velocity``: frame stack in, velocity raster (m/s) out.

Work is organised tile by tile (memory bounded by the tile size), and inside
a tile window by window; progress moves per window and cancel stops within a
tile. Per tile the windows are combined by their median (``windows``), the
tiles are blended (``tiling``), and pixels become m/s by Eq. 10.
"""

import contextlib
import dataclasses
import math

import numpy as np

from ..errors import RiverFlowError
from ..geotiff import FrameStack, write_velocity_raster
from ..progress import NO_PROGRESS
from . import preprocess
from .methods import flow_method
from .options import DEFAULT_TILE_OVERLAP, VelocityOptions
from .tiling import TileBlender, tile_plans
from .vectors import vector_points
from .water_mask import check_overlap
from ..units import pixels_to_ms, pixels_to_velocity
from .windows import WindowAccumulator, frames_needed, time_step, time_windows


@dataclasses.dataclass
class VelocityResult:
    output_path: str
    method: str
    windows: int
    sequence_length: int
    frame_stride: int
    fps: float
    dt: float
    resolution: float
    tiles: int
    valid_pixels: int
    median_speed: float
    vectors: dict
    crs_wkt: str
    #: networks: what the self-supervised adaptation did (``models.adaptation.AdaptationReport``), or None
    adaptation: object = None
    #: networks with CONSENSUS_CHECK: median along-flow speed of the method / DIS's over the water
    consensus_ratio: float = math.nan
    #: the motion check: the method's median displacement / the probe's, over the probe's tile (NaN: none)
    motion_ratio: float = math.nan
    #: why this FRAME_STRIDE ("given", or what the automatic choice aimed at)
    stride_reason: str = ""
    #: every warning of the run, in the words of the log
    warnings: tuple = ()


#: share of the cells, 0 in the first and the last frame of a stack that declares no nodata, above which
#: the velocity step warns of an undeclared fill (georeferencing tools write 0 outside the camera view)
UNDECLARED_FILL_WARN = 0.01


def undeclared_fill_fraction(stack):
    """Share of cells that are 0 (every channel) in both the first and the last frame.

    Called for stacks that declare no nodata: such cells are almost always the fill
    outside the camera view written by a tool that did not declare it. They are
    texture-less black to the matchers; a network reports arbitrary velocities there.
    """
    first, last = stack.read_frame(0), stack.read_frame(stack.frame_count - 1)
    zero = (first == 0) & (last == 0)
    if zero.ndim == 3:
        zero = zero.all(axis=-1)
    return float(zero.mean())


#: LSPIV: a 95th-percentile displacement (largest component) above this share of PIV_SEARCH means peaks
#: near the edge of the search area, beyond which the peaks of faster tracers fall outside it
LSPIV_SEARCH_MARGIN = 0.75


def displacement_advice(dx, dy, stride, trained=None, piv_search=None, where="the water", scale=1.0):
    """Messages on the displacement per stride found over ``where`` (dx, dy px; NaN = none).

    The first message always reports the median and 95th percentile; warnings follow when the
    displacements lie where the method is known to fail, each naming the fix:

    * ``trained`` = ``(low, high, target)`` px per stride that a network's weights were trained on
      (``WindowFlow.trained_displacement``; None for weights whose range is unknown): below ``low``
      the sub-pixel steps it reads worst, above ``high`` beyond anything it learnt;
    * ``piv_search`` (LSPIV): displacements near the edge of the search area;
    * ``scale``: the NETWORK_SCALE the network saw the stack at: the trained range is in its pixels, so
      ``high`` px of it is ``high / scale`` px of the stack.

    A suggested FRAME_STRIDE is never the stride in use: at stride 1 the fix for too large a
    displacement is a coarser stack.
    """
    d = np.hypot(dx, dy)
    d = d[np.isfinite(d)]
    if d.size == 0:
        return []
    median, p95 = float(np.median(d)), float(np.percentile(d, 95))
    out = [f"Displacement per stride over {where}: median {median:.2f} px, 95th percentile {p95:.2f} px."]
    if trained is not None:
        low, high, target = trained
        if median < low:
            better = max(stride + 1, int(round(stride * target / max(median, 1e-6))))
            out.append(f"Warning: a median displacement of {median:.2f} px per stride is below the {low:g} px "
                       "the bundled weights were trained down to; such sub-pixel steps are read least "
                       f"accurately. Raise FRAME_STRIDE (about {better} would give {target:g} "
                       "px per stride).")
        elif p95 > high / scale:
            limit = high / scale
            fix = (f"Lower FRAME_STRIDE (about {max(1, int(stride * limit / p95))}) or use a coarser frame stack"
                   if stride > 1 else
                   "FRAME_STRIDE is already 1: use a coarser frame stack (a larger RESOLUTION when "
                   f"georeferencing, about {p95 / limit:.1f} times the present one)")
            seen = "" if scale == 1.0 else (f" ({limit:.1f} px of this stack at NETWORK_SCALE {scale:g}, where they "
                                             "read fast beyond it)")
            out.append(f"Warning: 5 % of the cells move more than {p95:.1f} px per stride, beyond the {high:g} "
                       f"px the bundled weights were trained on{seen}. {fix}.")
    elif piv_search:
        # the search area bounds each component, not the magnitude
        component = np.maximum(np.abs(dx), np.abs(dy))
        q95 = float(np.percentile(component[np.isfinite(component)], 95))
        if q95 > LSPIV_SEARCH_MARGIN * float(piv_search):
            out.append(f"Warning: 5 % of the cells move more than {q95:.1f} px per stride along x or y, near the "
                       f"PIV_SEARCH limit of {piv_search} px: faster tracers leave the search area, and their "
                       "vectors are rejected or wrong. Raise PIV_SEARCH or lower FRAME_STRIDE.")
    return out


def single_window_warning(frame_count, sequence_length, stride, window_step=0):
    """The log line for a stack that holds one time window only: what is lost, and how to get two."""
    n, stride = int(sequence_length), int(stride)
    step = int(window_step) if window_step and window_step > 0 else (n - 1) * stride
    two = frames_needed(n, stride) + step  # the second window starts ``step`` frames after the first
    # the largest stride for two windows at the default step: 1 + 2 (n-1) stride <= frame_count
    stride_for_two = (int(frame_count) - 1) // (2 * (n - 1))
    fixes = [f"a stack of at least {two} frames (END_FRAME, FRAME_STEP=1 when georeferencing)"]
    spare = int(frame_count) - frames_needed(n, stride)  # frames the first window leaves over
    if window_step and window_step > 0:
        if spare >= 1:
            fixes.append(f"WINDOW_STEP {spare} or less")
    elif stride_for_two >= 1:
        fixes.append(f"FRAME_STRIDE {stride_for_two} or less")
    return ("Warning: the stack holds one time window only, so the output is that window's field, not a "
            "time average, and its speed_std band (the spread across windows) is nodata: a discharge from it "
            "carries no velocity uncertainty. Two windows need " + " or ".join(fixes) + ".")


def _read_frames(stack, frames, tile, nodata):
    """Gray frames (N, h, w) of ``tile`` and the pixels that are nodata in any of them."""
    out, nodata_each = _read_gray_frames(stack, frames, tile, nodata)
    invalid = nodata_each.any(axis=0) if nodata_each is not None else np.zeros((tile.rows, tile.cols), dtype=bool)
    return out, invalid


def _read_gray_frames(stack, frames, tile, nodata):
    """Gray frames (N, h, w) of ``tile`` and, per frame, its nodata pixels (None without ``nodata``)."""
    out = np.empty((len(frames), tile.rows, tile.cols), dtype=np.float32)
    nodata_each = np.zeros(out.shape, dtype=bool) if nodata is not None else None
    for i, k in enumerate(frames):
        raw = stack.read_frame(int(k), tile.window)
        if nodata is not None:
            nodata_each[i] = np.all(raw == nodata, axis=-1) if raw.ndim == 3 else (raw == nodata)
        if raw.ndim == 3:
            raw = 0.299 * raw[..., 0] + 0.587 * raw[..., 1] + 0.114 * raw[..., 2]
        out[i] = raw
    return out, nodata_each


class _BatchFrames:
    """The stack frames of a batch of consecutive windows of one tile, each read once (windows one
    stride apart share most of their frames), and the windows' frames prepared for a method.

    Preparing is per frame (background, contrast), so where no frame of the batch has nodata a shared
    frame is prepared once for all of its windows; otherwise window by window, as nodata anywhere in
    a window greys those pixels in all of its frames (``preprocess.prepare_window``)."""

    def __init__(self, stack, tile, nodata, windows):
        frames = sorted({int(k) for window in windows for k in window})
        self.gray, self.nodata_each = _read_gray_frames(stack, frames, tile, nodata)
        self.rows = [[frames.index(int(k)) for k in window] for window in windows]
        self.clean = self.nodata_each is None or not self.nodata_each.any()
        self.invalid = [np.zeros((tile.rows, tile.cols), dtype=bool) if self.clean
                        else self.nodata_each[rows].any(axis=0) for rows in self.rows]

    def prepared(self, background, contrast):
        """Every window's frames (N, h, w) ready for a method, in the batch's order."""
        if self.clean:
            ready = preprocess.prepare_window(self.gray, background, contrast, None)
            return [ready[rows] for rows in self.rows]
        return [preprocess.prepare_window(self.gray[rows], background, contrast, invalid if invalid.any() else None)
                for rows, invalid in zip(self.rows, self.invalid)]


def estimate_velocity(frame_stack_path, method="mf-raft", output_path=None, progress=NO_PROGRESS, mask=None,
                      options=None, **keywords):
    """Estimate the time-averaged surface velocity of a frame stack.

    Settings come as a :class:`~.options.VelocityOptions` (``options``) or as its field names
    (``frame_stride=3, symmetries=1, ...``), not both. ``mask``: boolean array on the stack
    grid (True = water) or None. Writes ``output_path`` (bands u, v, speed, speed_std,
    valid_fraction) and returns a :class:`VelocityResult` whose ``vectors`` hold the arrow points.
    The method must be registered (``methods.flow_method``): the networks by ``models.flow_methods``.
    """
    if options is None:
        options = VelocityOptions.from_keywords(method, **keywords)
    elif keywords:
        raise TypeError("give the settings either as options= or as keywords, not both")
    options = options.normalised()
    if not output_path:
        raise RiverFlowError("No OUTPUT raster given.")
    stack = FrameStack(frame_stack_path)
    try:
        return _estimate(stack, output_path, options, mask, progress)
    finally:
        stack.close()


@contextlib.contextmanager
def _opencv_single_threaded(active):
    """OpenCV on one thread while a network runs: between the network's forward passes the engine
    blurs and resamples with OpenCV, whose thread pool then competes with PyTorch's for the same cores
    (Navizence crop, 2 cores: 92 ms per network window with both pools, 83 with OpenCV on one thread).
    The pre-processing it slows is small next to the network; the setting is restored afterwards."""
    if not active:
        yield
        return
    import cv2

    before = cv2.getNumThreads()
    cv2.setNumThreads(1)
    try:
        yield
    finally:
        cv2.setNumThreads(before)


def _frame_rate(stack, fps, progress):
    if fps is not None:
        if stack.fps and abs(stack.fps - fps) > 1e-6 * fps:
            progress.info(f"FPS {fps:g} given; it overrides the stack's RIVERFLOW_FPS {stack.fps:g}.")
        return fps
    if stack.fps:
        return stack.fps
    raise RiverFlowError(
        f"The frame stack {stack.path} does not record its frame rate (no RIVERFLOW_FPS metadata), so pixel "
        "displacements cannot be turned into m/s. Give FPS: the frames per second of the stack (the video's "
        "frame rate divided by the FRAME_STEP used when georeferencing).")


def _warn_about_fill(stack, progress):
    """A stack that declares no nodata but is black over a large area: say what it means."""
    fill = undeclared_fill_fraction(stack)
    if fill > UNDECLARED_FILL_WARN:
        progress.info(
            f"Warning: the frame stack declares no nodata value, yet {100 * fill:.1f} % of its cells are 0 in "
            "its first and last frames: most likely the area outside the camera view. Those cells count as "
            "image data, so the velocities there mean nothing (a network can report metres per second over "
            "black). Declare the fill as nodata (gdal_edit.py -a_nodata 0 on the stack; "
            "riverflow:georeferencevideo declares it) or limit the work with MASK.")


def _estimate(stack, output_path, options, mask, progress):
    warnings = []
    progress = progress.tapped(lambda line: warnings.append(line) if line.startswith("Warning:") else None)
    grid = stack.grid
    fps = _frame_rate(stack, options.fps, progress)
    if mask is not None:
        mask = np.asarray(mask, dtype=bool)
        check_overlap(mask, grid)

    method = flow_method(options.method)
    estimator = method.open(options, progress)
    n = options.sequence_length or estimator.sequence_length
    stride = options.frame_stride
    probe = _probe(stack, mask, progress)
    # NETWORK_SCALE auto of the bundled weights follows the texture's grain (models/flow_methods.py); before
    # the stride, whose limit is the network's trained range as it sees the stack (_largest_displacement)
    line = estimator.fit_to_texture(probe.grain if probe is not None else math.nan)
    if line:
        progress.info(line)
    if stride == 0:
        stride, stride_reason = _auto_stride(stack, estimator, method.label, n, probe, progress)
        options = dataclasses.replace(options, frame_stride=stride)
    else:
        stride_reason = "given"
        if probe is not None:
            progress.info(f"Motion check: a quick DIS probe read {probe.describe()} over the water.")
            for message in pull_messages(probe, stride, _largest_displacement(estimator)):
                progress.info(message)
    dt = time_step(stride, fps)
    background = _background(options, estimator, stack, probe, progress, fps)
    window_step = options.window_step or (estimator.window_step_strides or 0) * stride
    windows = time_windows(stack.frame_count, n, stride, window_step)
    progress.info(f"{len(windows)} window(s) of {n} frames, stride {stride} ({frames_needed(n, stride)} stack "
                  f"frames each), dT = {dt:.4f} s, R = {grid.res:g} m/px.")
    if len(windows) == 1:
        progress.info(single_window_warning(stack.frame_count, n, stride, window_step))
    tile_size = options.tile_size or estimator.tile_size
    tile_overlap = options.tile_overlap if options.tile_overlap is not None else estimator.tile_overlap_for(tile_size)
    grids = options.tile_grids or estimator.tile_grids
    plans = tile_plans(grid.shape, tile_size, tile_overlap, mask, len(windows), grids,
                       estimator.window_cycle(len(windows)))
    tiles = plans[0][0]
    if len(plans) > 1:
        progress.info(f"Tiles: {tile_size} px, overlap {tile_overlap} px, {len(plans)} grids "
                      f"{(tile_size - tile_overlap) // len(plans)} px apart with the windows in turn "
                      f"({', '.join(str(len(p[0])) for p in plans)} tiles): the maps are averaged, so that "
                      "where a cell lies in its tile does not show as seams.")
    scale = float(getattr(estimator, "scale", 1.0))
    if scale != 1.0:
        progress.info(f"Network scale {scale:g}: the network sees each {tile_size} px tile resampled to "
                      f"{int(round(tile_size * scale))} px, and its flow is averaged back onto the stack's cells "
                      "(NETWORK_SCALE).")
    estimator.check_tile(tiles[0], grid)
    nodata = stack.nodata
    if nodata is None:
        _warn_about_fill(stack, progress)
    bg_frames = preprocess.background_frames(stack.frame_count) if background != "none" else None
    if bg_frames is not None and stack.frame_count < preprocess.BACKGROUND_MIN_FRAMES:
        progress.info(f"Warning: SUBTRACT_BACKGROUND={background} on only {stack.frame_count} frames. The temporal "
                      f"{background} of so short a stack still holds the moving surface pattern and biases the "
                      "speeds; use a longer stack, or SUBTRACT_BACKGROUND=none.")

    adaptation = None
    if estimator.is_network and options.adaptation_steps != 0:
        with _opencv_single_threaded(estimator.is_network):
            # the inference to come, in tile-windows per window (every window runs on one grid)
            tile_count = round(sum(len(t) * len(w) for t, w in plans) / max(1, len(windows)))
            adaptation = _adapt(stack, estimator, options, n, mask, nodata, tile_count, len(windows),
                                progress.sub(0.0, ADAPTATION_SHARE), probe, background)
        progress = progress.sub(ADAPTATION_SHARE, 1.0)
    referee = None
    if estimator.is_network and options.consensus_check:
        # the consensus check: DIS over the same stack at the same stride, as the toolbox runs DIS
        # (``_referee_flow``)
        referee = flow_method("dis").open(options, progress)

    # SUBTRACT_BACKGROUND auto for a network: the median is removed only where the pattern travels far
    # enough, cell by cell (slow water and the banks keep their raw frames)
    local_travel = (estimator.background_min_travel_px
                    if options.background == "auto" and background != "none" and options.contrast else None)
    with _opencv_single_threaded(estimator.is_network):
        fields = _flow_over_tiles(stack, estimator, plans, windows, tile_overlap, mask, nodata, background, bg_frames,
                                  options.contrast, method.label,
                                  progress.sub(0.0, REFEREE_SHARE) if referee is not None else progress,
                                  local_travel, stride)
    referee_fields = None
    if referee is not None:
        referee_fields = _referee_flow(stack, referee, mask, nodata, stride, options.contrast,
                                       progress.sub(REFEREE_SHARE, 1.0))
    dx, dy = fields["dx"], fields["dy"]
    inside = np.ones(grid.shape, dtype=bool) if mask is None else mask
    where = "the water" if mask is not None else "the whole stack (no MASK)"
    piv_search = options.piv_search if method.name == "lspiv" else None
    for message in displacement_advice(dx[inside], dy[inside], stride, estimator.trained_displacement, piv_search,
                                       where, float(getattr(estimator, "scale", 1.0) or 1.0)):
        progress.info(message)
    motion = math.nan
    if probe is not None:
        motion = motion_ratio(dx[probe.slices], dy[probe.slices], probe, stride)
        for message in motion_messages(motion, probe, stride, method.label):
            progress.info(message)
    consensus = translation = math.nan
    if referee is not None:
        outside = ~inside
        consensus = consensus_ratio(*(np.where(outside, np.nan, f[k]) for f in (fields, referee_fields)
                                      for k in ("dx", "dy")))
        for message in consensus_messages(consensus, method.label):
            progress.info(message)
        translation = _translation_check(stack, estimator, referee, mask, nodata, tile_size, n, options, dx, dy,
                                         inside, method.label, progress)
    u, v = pixels_to_velocity(dx, dy, grid.res, dt)
    speed_std = pixels_to_ms(fields["std"], grid.res, dt).astype(np.float32)
    valid_fraction = fields["valid"]
    water = np.isfinite(u) & np.isfinite(v)
    if mask is not None:
        water &= mask
    u[~water] = np.nan
    v[~water] = np.nan
    speed_std[~water] = np.nan
    valid_fraction = np.where(water, valid_fraction, np.nan)
    metadata = _velocity_metadata(method.label, stride, stride_reason, n, windows, fps, dt, grid, background, options,
                                  stack.path, estimator.metadata, referee is not None, consensus, translation,
                                  probe, motion, warnings)
    metadata["RIVERFLOW_TILE_GRIDS"] = len(plans)
    progress.update(1.0, "writing")
    write_velocity_raster(output_path, grid, u, v,
                          extra_bands={"speed_std": speed_std, "valid_fraction": valid_fraction},
                          metadata=metadata)
    vectors = vector_points(grid, u, v, speed_std, valid_fraction, options.vector_spacing)
    speed = np.hypot(u, v)
    return VelocityResult(output_path, method.name, len(windows), n, stride, float(fps), dt, grid.res, len(tiles),
                          int(water.sum()), float(np.nanmedian(speed)) if water.any() else math.nan, vectors,
                          grid.crs_wkt, adaptation, consensus, motion, stride_reason, tuple(warnings))


def _flow_over_tiles(stack, estimator, plans, windows, tile_overlap, mask, nodata, background, bg_frames,
                     contrast, label, progress, local_travel=None, stride=1):
    """Every window through the method on the tiles of its grid (``plans``: ``[(tiles, window numbers)]``,
    ``tiling.tile_plans``), the windows aggregated per tile (median and spread), each grid's tiles blended,
    the grids averaged. Returns the ``{"dx", "dy", "std", "valid"}`` full-raster arrays."""
    grid = stack.grid
    # each grid's maps, kept as plain arrays once its tiles are blended: one grid's blender at a time
    maps = []
    cycle = estimator.window_cycle(len(windows))
    total = max(1, sum(len(tiles) * (len(numbers) + (1 if bg_frames is not None else 0)) for tiles, numbers in plans))
    done = 0
    for p, (tiles, numbers) in enumerate(plans):
        where = f"grid {p + 1}/{len(plans)}, " if len(plans) > 1 else ""
        blender = TileBlender(grid.shape, ("dx", "dy", "std", "valid"), tile_overlap)
        for t, tile in enumerate(tiles):
            tile_mask = mask[tile.slices] if mask is not None else None
            bg = None
            if bg_frames is not None:
                frames, _ = _read_frames(stack, bg_frames, tile, None)
                bg = preprocess.temporal_background(frames, background)
                del frames
                if bg is not None and local_travel is not None:
                    bg = bg * _background_weight(stack, windows[0], tile, nodata, bg, stride, local_travel)
                done += 1
                progress.update(done / total, "temporal background")
            estimator.start_tile()
            fields = WindowAccumulator(len(numbers), (tile.rows, tile.cols), cycle=cycle)
            batch = max(1, int(estimator.window_batch(tile.rows, tile.cols)))
            batch = -(-len(numbers) // -(-len(numbers) // batch))  # even batches: 9 windows as 5 + 4, not 8 + 1
            for first in range(0, len(numbers), batch):
                # a batch of windows: a network runs them in one forward pass; they share most of their
                # frames (windows start one stride apart), each frame is read once
                chunk = numbers[first:first + batch]
                frames = _BatchFrames(stack, tile, nodata, [windows[i] for i in chunk])
                flows = estimator.flows(frames.prepared(bg, contrast), chunk, len(windows))
                for j, (flow, invalid) in enumerate(zip(flows, frames.invalid)):
                    fields.add(_window_field(flow, label, tile, invalid, tile_mask))
                    done += 1
                    progress.update(done / total, f"{where}tile {t + 1}/{len(tiles)}, window {chunk[j] + 1}/"
                                                  f"{len(windows)}")
            dx, dy, std, valid = fields.result()
            del fields
            blender.add(tile, {"dx": dx, "dy": dy, "std": std, "valid": valid})
        maps.append({name: blender.result(name) for name in ("dx", "dy", "std", "valid")})
        del blender
    return _average_grids(maps)


def _referee_flow(stack, referee, mask, nodata, stride, contrast, progress):
    """The consensus check's reference: DIS over the whole stack at the network's stride, run as the
    toolbox runs DIS (every frame pair one stride apart, median over the pairs, its own tiles, the
    temporal median removed). Not on the network's windows: a DIS window of N frames is the mean of
    its N-1 pairs, and on slow, weakly textured water one failed pair in the mean spoils the window;
    on the held-out calm survey DIS on MF-RAFT's 6-frame windows read 1.66 x the truth and the check
    reported MF-RAFT at 0.48 x DIS, where MF-RAFT read 0.94 x the truth and DIS on pairs 0.99 x.
    Returns ``{"dx", "dy", "std", "valid"}``."""
    pairs = time_windows(stack.frame_count, 2, stride, stride)
    plans = tile_plans(stack.grid.shape, referee.tile_size, DEFAULT_TILE_OVERLAP, mask, len(pairs))
    return _flow_over_tiles(stack, referee, plans, pairs, DEFAULT_TILE_OVERLAP, mask, nodata, "median",
                            preprocess.background_frames(stack.frame_count), contrast, "DIS",
                            progress, None, stride)


def _average_grids(maps):
    """Per band, the mean of the grids' maps (``[{band: array}]``) where they have a value (one grid: its
    maps as they are)."""
    if len(maps) == 1:
        return maps[0]
    out = {}
    for name in maps[0]:
        total = np.zeros(maps[0][name].shape, dtype=np.float64)
        count = np.zeros(maps[0][name].shape, dtype=np.int32)
        for grid_maps in maps:
            ok = np.isfinite(grid_maps[name])
            total += np.where(ok, grid_maps[name], 0.0)
            count += ok
        with np.errstate(invalid="ignore", divide="ignore"):
            out[name] = np.where(count > 0, total / np.maximum(count, 1), np.nan).astype(maps[0][name].dtype)
    return out


def _background_weight(stack, frames_idx, tile, nodata, bg, stride, least):
    """Per cell, 0..1: the share of the temporal background removed from a network's input.

    The median is the static layer only where the surface pattern travels far over the stack: 1 where it
    travels ``least`` px or more, 0 below half of that (slow water, eddies, the banks: there the median
    still holds the pattern, and frames minus it read as spurious motion: on Navizence 0.67 m/s where
    the classical methods read 0.22), a linear ramp between. The travel is DIS's mean over the
    consecutive frames of the run's first window (``stride`` apart), smoothed over about 4 cells."""
    import cv2

    from .classical import dis_window

    frames, invalid = _read_frames(stack, frames_idx, tile, nodata)
    flow = dis_window(preprocess.prepare_window(frames, bg, True, invalid if invalid.any() else None))
    travel = np.hypot(flow[0], flow[1]) / max(int(stride), 1) * (stack.frame_count - 1)
    travel = cv2.GaussianBlur(np.nan_to_num(travel).astype(np.float32), (0, 0), 4.0)
    return np.clip(2.0 * travel / float(least) - 1.0, 0.0, 1.0).astype(np.float32)


def _velocity_metadata(label, stride, stride_reason, n, windows, fps, dt, grid, background, options, source,
                       estimator_metadata, has_referee, consensus, translation, probe, motion, warnings):
    """The RIVERFLOW_* metadata of the velocity raster: how it was made, and every warning of the run."""
    metadata = {"RIVERFLOW_METHOD": label, "RIVERFLOW_FRAME_STRIDE": stride,
                "RIVERFLOW_SEQUENCE_LENGTH": n, "RIVERFLOW_WINDOWS": len(windows), "RIVERFLOW_FPS": repr(float(fps)),
                "RIVERFLOW_DT": repr(float(dt)), "RIVERFLOW_RESOLUTION": repr(float(grid.res)),
                "RIVERFLOW_BACKGROUND": background, "RIVERFLOW_CONTRAST": str(bool(options.contrast)),
                "RIVERFLOW_FRAMES_SOURCE": source}
    metadata.update(estimator_metadata)
    if has_referee:
        metadata["RIVERFLOW_CONSENSUS_RATIO"] = f"{consensus:.4f}"
        if np.isfinite(translation):
            metadata["RIVERFLOW_TRANSLATION_CHECK"] = f"{translation:.4f}"
    metadata["RIVERFLOW_FRAME_STRIDE_REASON"] = stride_reason
    if probe is not None:
        metadata["RIVERFLOW_MOTION_PROBE"] = probe.describe()
        metadata["RIVERFLOW_MOTION_RATIO"] = f"{motion:.4f}"
    # the batch summary's quality flags: every warning of the run, one per line
    metadata["RIVERFLOW_WARNINGS"] = "\n".join(warnings)
    return metadata


def _translation_check(stack, estimator, referee, mask, nodata, tile_size, n, options, dx, dy, inside, label,
                       progress):
    """The known-answer check (``translation_check``) at the run's median displacement; its ratio."""
    from . import translation_check

    with np.errstate(all="ignore"):
        mdx, mdy = float(np.nanmedian(dx[inside])), float(np.nanmedian(dy[inside]))
    ratio, reference = translation_check.check(estimator, referee, stack, mask, nodata, _read_frames, tile_size, n,
                                               options.contrast, mdx, mdy)
    for message in translation_check.messages(ratio, reference, label, math.hypot(mdx, mdy)):
        progress.info(message)
    return ratio


def _window_field(flow, label, tile, invalid, tile_mask):
    """A window's flow as the engine keeps it: checked, NaN where the data or the water end."""
    flow = np.array(flow, dtype=np.float32)
    if flow.shape != (2, tile.rows, tile.cols):
        raise RiverFlowError(f"The {label} flow has shape {flow.shape}, expected (2, {tile.rows}, "
                             f"{tile.cols}); the model does not fit this RiverFlow version.")
    flow[:, invalid] = np.nan
    if tile_mask is not None:
        flow[:, ~tile_mask] = np.nan
    return flow


def _background(options, estimator, stack, probe, progress, fps=None):
    """SUBTRACT_BACKGROUND as run: the user's choice, else the method's own (the networks': by how far the
    surface pattern travels over the stack, ``WindowFlow.background_min_travel_px``). ``fps``: the stack's
    frame rate, to say how long a clip would let the background be removed."""
    note = estimator.background_note
    if options.background != "auto":
        if note and options.background != estimator.background:
            progress.info(f"Warning: SUBTRACT_BACKGROUND={options.background}, but by default {note} The network "
                          "now sees frames unlike those it learnt from; leave SUBTRACT_BACKGROUND auto for these "
                          "weights.")
        return options.background
    least = estimator.background_min_travel_px
    if least is None or estimator.background == "none":
        if note:
            progress.info(f"Background (SUBTRACT_BACKGROUND auto): {note}")
        return estimator.background
    travel = probe.per_frame * (stack.frame_count - 1) if probe is not None else math.nan
    if np.isfinite(travel) and travel >= least:
        progress.info(f"Background (SUBTRACT_BACKGROUND auto): the temporal {estimator.background} is removed before "
                      f"the network. The surface pattern travels about {travel:.0f} px over the stack, so it holds "
                      "only what does not move (bed, fixed glare, standing waves), which would pull the reading down.")
        return estimator.background
    what = f"only about {travel:.0f} px" if np.isfinite(travel) else "an unknown distance (no motion check)"
    progress.info(f"Background (SUBTRACT_BACKGROUND auto): the network sees the frames as they are. The surface "
                  f"pattern travels {what} over the stack (under {least:.0f} px), so its temporal "
                  f"{estimator.background} would still hold the moving pattern. A static bed seen through the "
                  "water then pulls the reading down (on test surveys with exact truth, a bed at visibility "
                  f"0.3-0.6 read 2-11 % low); {_clip_length_advice(stack, probe, least, fps)}")
    return "none"


def _clip_length_advice(stack, probe, least, fps):
    """How long a clip lets SUBTRACT_BACKGROUND auto remove the bed before the network, in seconds at
    this stack's frame rate where the motion check measured the pattern's speed."""
    per_frame = probe.per_frame if probe is not None else math.nan
    if not (fps and np.isfinite(per_frame) and per_frame > 0):
        return "a longer clip lets the plugin remove it."
    frames = math.ceil(least / per_frame) + 1
    if frames > 30 * 60 * fps:  # the pattern would need more than half an hour: no clip will do
        return "the pattern moves too slowly for a temporal background to hold the bed alone."
    seconds = frames / fps
    length = f"{seconds:.1f} s" if seconds < 10 else f"{seconds:.0f} s"
    return (f"a clip of at least {length} at this speed ({frames} frames at {fps:g} fps; this stack has "
            f"{stack.frame_count}) lets the plugin remove it.")


def _probe(stack, mask, progress):
    """The motion check's probe (``stride.probe_motion``), or None on a stack too short for it."""
    from .stride import probe_motion

    probe = probe_motion(stack, mask, stack.nodata, _read_frames)
    if probe is None:
        progress.info(f"Motion check skipped: the stack has {stack.frame_count} frames, too few to compare two "
                      "strides.")
    elif probe.frozen:
        progress.info(frozen_message(probe))
    return probe


def _largest_displacement(estimator):
    """The longest displacement per stride (stack px) that the method reads well.

    A network's trained range is in the pixels it sees, NETWORK_SCALE times the stack's: at the bundled
    weights' 1.5, 8 px of training range is 5.3 stack px, and beyond it they read fast (unseen scenes,
    5.8 stack px per stride: 1.05-1.06 of the truth, EPE 1.5-2.0 x that at 2.9 px;
    benchmarks/results/stride_target.md)."""
    trained = estimator.trained_displacement
    if not trained:
        return float(estimator.largest_displacement)
    return float(trained[1]) / float(getattr(estimator, "scale", 1.0) or 1.0)


def _auto_stride(stack, estimator, label, n, probe, progress):
    """FRAME_STRIDE 0: the stride that brings the probed motion nearest the method's target.

    Returns (stride, the reason in words)."""
    from .stride import choose_stride, largest_stride

    target = estimator.target_displacement
    if probe is None or not probe.found_motion or probe.frozen:
        stride = largest_stride(stack.frame_count, n)
        progress.info(f"FRAME_STRIDE 0 (auto): the probe found no motion that grows with the stride; FRAME_STRIDE "
                      f"{stride}, the longest the stack allows, is used. Check that the stack shows moving water.")
        return stride, "auto: no motion found that grows with the stride; the longest stride the stack allows"
    per_frame = probe.per_frame
    stride, why = choose_stride(probe, target, stack.frame_count, n, _largest_displacement(estimator))
    progress.info(f"FRAME_STRIDE 0 (auto): a DIS probe read {probe.describe()} over the water, so the surface moves "
                  f"about {per_frame:.2f} px per stack frame; FRAME_STRIDE {stride} gives about "
                  f"{per_frame * stride:.2f} px per stride ({label}: {why}).")
    for message in pull_messages(probe, stride, _largest_displacement(estimator), auto=True):
        progress.info(message)
    return stride, f"auto: {per_frame * stride:.2f} px per stride, {why}"


#: the motion check: a method whose median displacement is outside this share of the probe's is warned about
MOTION_RANGE = (0.9, 1.15)


def motion_ratio(dx, dy, probe, stride):
    """The method's median displacement over the probe's water / the displacement the probe expects."""
    d = np.hypot(np.asarray(dx, dtype=np.float64), np.asarray(dy, dtype=np.float64))
    keep = np.isfinite(d) if probe.water is None else (np.isfinite(d) & probe.water)
    expected = probe.expected(stride)
    if not keep.any() or not probe.found_motion or probe.frozen or not expected > 0:
        return math.nan
    return float(np.median(d[keep]) / expected)


def frozen_message(probe):
    (s1, s2), (d1, d2) = probe.strides, probe.displacements
    return (f"Warning: the texture in view moves hardly further at FRAME_STRIDE {s2} ({d2:.2f} px) than at {s1} "
            f"({d1:.2f} px), where moving water would move twice as far. Most of what the camera sees does not move "
            "with the water (the bed through clear water, fixed glare, residual camera motion), or the surface "
            "changes faster than a stride. Speeds from this stack are doubtful with every method: check that the "
            "surface pattern moves in the stack, give a MASK over the moving water only, and measure a float.")


def pull_messages(probe, stride, largest_displacement, auto=False):
    """Warn when, at ``stride``, the probe reads well below the surface's motion (a static pull)."""
    from .stride import PULL_LIMIT

    if not probe.found_motion or probe.frozen:
        return []
    share = probe.pull_share(stride)
    if not share > PULL_LIMIT:
        return []
    better = next((k for k in range(stride + 1, int(largest_displacement / probe.per_frame) + 1)
                   if probe.pull_share(k) <= PULL_LIMIT), None) if not auto else None
    fix = (f"FRAME_STRIDE {better} (or 0, auto) brings it under {100 * PULL_LIMIT:.0f} %" if better else
           "a longer stride would take the displacement beyond what the method reads well or the stack allows; "
           "use a longer clip, SUBTRACT_BACKGROUND=mean, and compare methods")
    return [f"Warning: at FRAME_STRIDE {stride} the quick DIS probe reads {probe.reading(stride):.2f} px per stride "
            f"where the surface moves about {probe.expected(stride):.2f} px ({100 * share:.0f} % less): something "
            "that does not move with the water (most likely the bed seen through calm clear water, or fixed "
            f"glare) pulls the readings towards zero, and speeds may read that much low; {fix}."]


def motion_messages(ratio, probe, stride, label):
    """The motion check after the run: the method's displacement against the probe's, in words."""
    if not np.isfinite(ratio):
        if probe.found_motion and probe.frozen:
            return ["Motion check: no comparison, the probe found no motion that grows with the stride."]
        if probe.water is None:
            return ["Motion check: the probe found almost no motion over the stack; without a MASK the banks "
                    "count as much as the water. Give a MASK over the water for the motion check."]
        return [f"Motion check: no cell of {label}'s field (or no motion of the probe's) to compare."]
    expected = probe.expected(stride)
    found = ratio * expected
    line = (f"Motion check: {label} moves {found:.2f} px per stride over the probe's water, the quick DIS probe "
            f"about {expected:.2f} px ({ratio:.2f} times).")
    low, high = MOTION_RANGE
    if low <= ratio <= high:
        return [line]
    if ratio < low:
        what = ("followed something that does not move with the water (the bed seen through calm clear water, "
                "fixed glare, what the background subtraction left, or camera motion the stabilisation missed)")
        # a probe pulled low itself makes the deficit a lower bound
        effect = f"its speeds read {'at least' if probe.pulled else 'about'} {100 * (1 - ratio):.0f} % low"
    elif probe.pulled:
        # The probe is pulled low itself (raw frames, a reading that grows faster than the stride): the
        # excess is then an upper bound. On the held-out calm surveys DIS read the truth (0.998-1.051) where
        # this check found 1.30-1.37; on a short clip over a static bed it read 1.26 where the check found
        # 1.36 (tests/test_motion_check.py): which of the two a result is, the probe cannot tell.
        return [line, f"Warning: the result moves {found:.2f} px per stride where the quick DIS probe found about "
                      f"{expected:.2f} px: {label} may have followed something that moves faster than the water's "
                      f"surface pattern (waves, glints, camera motion), and read up to {100 * (ratio - 1):.0f} % "
                      "high. The probe itself reads low on these frames (its reading grew "
                      f"{100 * (probe.scaling - 1):.0f} % faster than the stride: something static pulls it towards "
                      "zero, and the clip is too short for a temporal background), so part or all of the difference "
                      "may be the probe's. Check the result against a float or a gauging before using it for a "
                      "discharge; FRAME_STRIDE 0 (auto), a longer clip or another METHOD may agree better."]
    else:
        what = "followed something that moves faster than the water's surface pattern (waves, glints, camera motion)"
        effect = f"its speeds read about {100 * (ratio - 1):.0f} % high"
    return [line, f"Warning: the result moves {found:.2f} px per stride where the surface moves about {expected:.2f} "
                  f"px: {label} {what}, and {effect}. Do not use it for a discharge as it is. Try FRAME_STRIDE 0 "
                  "(auto) or a longer stride, another METHOD (DIS, LSPIV), SUBTRACT_BACKGROUND=mean, and check "
                  "against a float or a gauging."]


#: the adaptation's loss subtracts the temporal background only when the pattern travels this far (px)
#: over the stack: about three times the size of foam patches and ripples on the orthophotos
ADAPTATION_MIN_TRAVEL_PX = 16.0
#: share of the progress bar the adaptation takes when it runs
ADAPTATION_SHARE = 0.5
#: share of the velocity step's progress bar the network's pass takes when the consensus check runs
#: (the rest: the DIS reference; on the Navizence stack at stride 2 DIS takes 19 s, MF-RAFT over every
#: window about 330 s)
REFEREE_SHARE = 0.95


def _adapt(stack, estimator, options, n, mask, nodata, tiles, windows, progress, probe=None, background="none"):
    """Adapt the network to this stack before inference; log the loss; save OUTPUT_MODEL if asked."""
    from .adaptation_sampler import StackCropSampler

    from .stride import probe_displacement

    crop = min(96, stack.grid.width, stack.grid.height)
    # The loss compares frames after removing the temporal median (the static bed and fixed glare match
    # themselves at zero motion), but only where the surface pattern travels well beyond its own size
    # over the stack: otherwise the median still holds the pattern, subtracting it leaves mostly noise,
    # and the loss learns nothing (a 1 s clip of calm water moves ~6 px).
    scale = float(getattr(estimator, "scale", 1.0))
    auto_scale = bool(getattr(estimator, "scale_follows_texture", False))  # classical methods have neither
    if options.adaptation_steps < 0 and (scale != 1.0 or auto_scale):
        # Measured with the bundled weights at their NETWORK_SCALE 1.5: adapting pulled the speed low, on
        # the held-out fast surveys from 1.009 / 0.998 to 0.961 / 0.956 of the truth and on the Navizence
        # clip from 0.970 to 0.819 of the classical methods (benchmarks/results/heldout.md,
        # real_footage.md). Auto therefore leaves such weights as they are, also where the auto scale
        # came down to 1 on a coarse texture (the same weights, the same auto).
        progress.info(f"Self-supervised adaptation not run (ADAPTATION_STEPS -1, auto): the network sees the "
                      f"stack at NETWORK_SCALE {scale:g}{' (auto)' if auto_scale else ''}, "
                      "where adapting the bundled weights read the speed 4-15 % low on test surveys and real footage. "
                      "The weights are used as they are; give ADAPTATION_STEPS > 0 to adapt anyway, or NETWORK_SCALE 1.")
        estimator.metadata["RIVERFLOW_ADAPTATION_STEPS"] = 0
        return None
    per_frame = probe.per_frame if probe is not None else probe_displacement(stack, mask, nodata, _read_frames)
    travel = per_frame * (stack.frame_count - 1)
    loss_background = "median" if np.isfinite(travel) and travel >= ADAPTATION_MIN_TRAVEL_PX else "none"
    if loss_background == "none" and options.adaptation_steps < 0:
        # A photometric loss on frames that still hold the static bed is smallest at zero motion: on the
        # held-out calm surveys it pulled the bundled weights from 0.93 / 1.03 to 0.78 / 0.83 of the true
        # speed (benchmarks/results/heldout.md). Auto therefore adapts only where the bed can be removed.
        progress.info(f"Self-supervised adaptation not run (ADAPTATION_STEPS -1, auto): the surface pattern "
                      f"travels about {travel:.0f} px over the whole stack, too little for a clean temporal "
                      "background, and a loss that still sees the static bed reads the motion low. The weights are "
                      "used as they are; a longer clip adapts, or give ADAPTATION_STEPS > 0 to adapt anyway.")
        estimator.metadata["RIVERFLOW_ADAPTATION_STEPS"] = 0
        return None
    if loss_background == "none":
        progress.info(f"Adaptation: the surface pattern travels about {travel:.0f} px over the whole stack, too "
                      "little for a clean temporal background; the loss compares the frames as they are, where a "
                      "visible static bed pulls it towards zero motion.")
    # at least 4 frames a window for the loss: pairs 1-3 strides apart constrain the scale of the flow
    # (a two-frame network is fed the first two)
    sampler = StackCropSampler(stack, max(n, 4), options.frame_stride, mask, nodata, options.contrast,
                               loss_background,
                               _read_frames, crop, seed=options.seed,
                               input_background=background != "none", input_frames=n)
    report = estimator.adapt(sampler, options, tiles, windows, progress)
    if not report.adapted:
        progress.info(f"Warning: no self-supervised adaptation: {report.skipped_reason}. The unadapted weights are "
                      "used; check the result against DIS (CONSENSUS_CHECK) or a classical method.")
        return report
    first, last = report.loss_change()
    stride = max(1, report.steps // 10)
    trace = ", ".join(f"{k + 1}: {report.losses[k]:.4f}" for k in range(0, report.steps, stride))
    progress.info(f"Self-supervised adaptation to this stack: {report.steps} steps, photometric loss "
                  f"{first:.4f} -> {last:.4f} (step: loss {trace}).")
    if options.adapted_model_path:
        estimator.save_adapted(options.adapted_model_path, report, stack.path)
        progress.info(f"Adapted weights written to {options.adapted_model_path} (reusable as MODEL for later "
                      "flights over the same site).")
    return report


#: CONSENSUS_CHECK: a network's along-flow speed within this ratio of DIS's is in consensus
CONSENSUS_RANGE = (0.9, 1.1)


#: the common flow direction of the consensus check is averaged over about this many cells (Gaussian sigma)
CONSENSUS_DIRECTION_SIGMA = 4.0
#: the consensus check compares the faster water: the slowest 30 % of the compared cells are left out
CONSENSUS_SLOW_SHARE = 0.3
#: ... and cells whose mean along-flow displacement is below this (px per stride), whose direction is noise
CONSENSUS_MIN_DISPLACEMENT_PX = 0.1


def consensus_ratio(dx, dy, ref_dx, ref_dy, sigma=CONSENSUS_DIRECTION_SIGMA):
    """How many times the reference's along-flow speed the method reads (NaN when no cell qualifies).

    Both fields are projected on their common direction, the mean of the two vectors averaged over
    about ``sigma`` cells (2-D fields; NaN cells do not count); over the cells where that averaged mean
    is at least 0.1 px per stride, the faster 70 % of them, the ratio is the median of the method's
    projection over the median of the reference's.

    Why not the median of the cell-by-cell ratios (the rule until 2026-12-24): a reference that is
    noisy cell by cell (DIS on slow or weakly textured water) sits in the denominator, and that median
    reads low: on the held-out calm survey it gave 0.84 / 0.84 (strides 3 / 5) where the two fields'
    along-flow speeds against the truth stood at 0.95 / 0.98 of each other; on 11 cases its mean
    error was 4.2 %, at most 14.6 %. This rule: 0.7 %, at most 5.4 %, on 22 surveys and scenes with
    exact truth (``benchmarks/results/trust_checks.md``).
    Symmetric: swapping the fields inverts the ratio, and a difference in direction alone does not
    read as one in speed.
    """
    dx, dy, ref_dx, ref_dy = (np.asarray(a, dtype=np.float64) for a in (dx, dy, ref_dx, ref_dy))
    ok = np.isfinite(dx) & np.isfinite(dy) & np.isfinite(ref_dx) & np.isfinite(ref_dy)
    ex, ey = np.where(ok, dx + ref_dx, 0.0), np.where(ok, dy + ref_dy, 0.0)
    if ex.ndim == 2 and sigma:
        import cv2

        ex = cv2.GaussianBlur(ex, (0, 0), float(sigma))
        ey = cv2.GaussianBlur(ey, (0, 0), float(sigma))
    norm = np.hypot(ex, ey)
    ok &= norm > 0
    if not ok.any():
        return math.nan
    ex, ey = ex[ok] / norm[ok], ey[ok] / norm[ok]
    along = dx[ok] * ex + dy[ok] * ey
    ref_along = ref_dx[ok] * ex + ref_dy[ok] * ey
    # the cells are chosen by the smoothed mean of the two fields, not cell by cell: chosen by a noisy
    # field's own values, the cells where its noise adds to the speed would be chosen, and its median rise
    mean = 0.5 * norm[ok]
    keep = mean >= CONSENSUS_MIN_DISPLACEMENT_PX
    if not keep.any():
        return math.nan
    keep &= mean >= np.quantile(mean[keep], CONSENSUS_SLOW_SHARE)
    reference = float(np.median(ref_along[keep]))
    return float(np.median(along[keep])) / reference if reference > 0 else math.nan


def consensus_messages(ratio, label):
    """The log lines of the consensus check, in a hydrologist's words."""
    if not np.isfinite(ratio):
        return [f"Consensus check: DIS found too little motion over the water to compare {label} with."]
    low, high = CONSENSUS_RANGE
    line = (f"Consensus check: {label} reads {ratio:.2f} times the along-flow speed of DIS (a classical optical "
            "flow run on the same frames at the same stride, frame pair by frame pair), median over the water.")
    if low <= ratio <= high:
        return [line]
    side = "faster" if ratio > high else "slower"
    return [line, f"Warning: {label} reads the water {abs(ratio - 1) * 100:.0f} % {side} than DIS, outside the "
                  f"{low:g}-{high:g} band in which independent methods agree on a well-textured surface. Do not "
                  "trust either speed, nor a discharge from it, until one is checked: compare with LSPIV, with a "
                  "float or a gauging, and look at the speed map for patches where the methods differ."]
