"""``estimate_velocity``: frame stack in, velocity raster (m/s) out.

Work is organised tile by tile (memory bounded by the tile size), and inside
a tile window by window; progress moves per window and cancel stops within a
tile. Per tile the windows are combined by their median (``windows``), the
tiles are blended (``tiling``), and pixels become m/s by Eq. 10.
"""

import dataclasses
import math

import numpy as np

from ..errors import RiverFlowError
from ..geotiff import FrameStack, write_velocity_raster
from ..progress import NO_PROGRESS
from . import classical, lspiv, preprocess
from .tiling import TileBlender, plan_tiles
from .vectors import vector_points
from .water_mask import check_overlap
from .windows import combine_windows, frames_needed, pixels_to_velocity, time_step, time_windows

#: METHOD enum of the toolbox, in INTERFACE order, and the engine names
METHOD_LABELS = ("MF-RAFT", "RAFT (2 frames)", "LSPIV", "Farneback", "DIS")
METHODS = ("mf-raft", "raft", "lspiv", "farneback", "dis")
DEVICES = ("auto", "cpu", "cuda")
NETWORK_METHODS = ("mf-raft", "raft")

#: the network's input size (paper sec. 3.1: 512 x 512 patches)
DEFAULT_TILE_SIZE = 512
DEFAULT_TILE_OVERLAP = 64
#: orientation averaging of the networks by default: the 4 mirror images of each window (4x the
#: time). The bundled weights' error depends on the footage's orientation (engine/velocity/mfraft.py);
#: a velocity map must not depend on which way the drone faced.
DEFAULT_NETWORK_SYMMETRIES = 4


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


def method_name(method):
    """Engine name of a METHOD given as enum index, label or name."""
    if isinstance(method, (int, np.integer)):
        if not 0 <= method < len(METHODS):
            raise RiverFlowError(f"METHOD {method} is not one of 0..{len(METHODS) - 1} ({', '.join(METHOD_LABELS)}).")
        return METHODS[method]
    key = str(method).strip().lower()
    for name, label in zip(METHODS, METHOD_LABELS):
        if key in (name, label.lower()):
            return name
    raise RiverFlowError(f"METHOD '{method}' is unknown; choose one of {', '.join(METHOD_LABELS)}.")


def _stack_nodata(path, bands):
    from osgeo import gdal

    gdal.UseExceptions()
    ds = gdal.Open(path)
    values = {ds.GetRasterBand(b).GetNoDataValue() for b in range(1, min(bands, ds.RasterCount) + 1)}
    values.discard(None)
    return values.pop() if len(values) == 1 else None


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


#: displacement per stride (px) the bundled weights were trained on: 5th and 99th percentiles of the
#: training targets over valid pixels (models/README.md: 0.3 / 1.37 median / 5.2 at 95 % / 8.0 px)
NETWORK_TRAINED_DISPLACEMENT = (0.3, 8.0)
#: the displacement per stride the networks read best: the median of their training targets (px)
NETWORK_TARGET_DISPLACEMENT = 1.4
#: LSPIV: a 95th-percentile displacement (largest component) above this share of PIV_SEARCH means peaks
#: near the edge of the search area, beyond which the peaks of faster tracers fall outside it
LSPIV_SEARCH_MARGIN = 0.75


def displacement_advice(method, dx, dy, stride, piv_search=None, where="the water", bundled_weights=True):
    """Messages on the displacement per stride found over ``where`` (dx, dy px; NaN = none).

    The first message always reports the median and 95th percentile; warnings follow when the
    displacements lie where the method is known to fail: the networks outside the range of
    their training targets (too small: the sub-pixel steps they read worst; too large: beyond
    anything they learnt), LSPIV near the edge of its search area. Each warning names the fix.
    The training range is that of the shipped weights: with other weights (``bundled_weights``
    False) the networks get the report only, their own range being unknown here.
    """
    d = np.hypot(dx, dy)
    d = d[np.isfinite(d)]
    if d.size == 0:
        return []
    median, p95 = float(np.median(d)), float(np.percentile(d, 95))
    out = [f"Displacement per stride over {where}: median {median:.2f} px, 95th percentile {p95:.2f} px."]
    if method in NETWORK_METHODS and bundled_weights:
        low, high = NETWORK_TRAINED_DISPLACEMENT
        better = max(1, int(round(stride * NETWORK_TARGET_DISPLACEMENT / max(median, 1e-6))))
        if median < low:
            out.append(f"Warning: a median displacement of {median:.2f} px per stride is below the {low:g} px "
                       "the bundled weights were trained down to; such sub-pixel steps are read least "
                       f"accurately. Raise FRAME_STRIDE (about {better} would give {NETWORK_TARGET_DISPLACEMENT:g} "
                       "px per stride).")
        elif p95 > high:
            out.append(f"Warning: 5 % of the cells move more than {p95:.1f} px per stride, beyond the {high:g} "
                       "px the bundled weights were trained on. Lower FRAME_STRIDE (about "
                       f"{max(1, int(stride * high / p95))}) or use a coarser frame stack.")
    elif method == "lspiv" and piv_search:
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
    out = np.empty((len(frames), tile.rows, tile.cols), dtype=np.float32)
    invalid = np.zeros((tile.rows, tile.cols), dtype=bool)
    for i, k in enumerate(frames):
        raw = stack.read_frame(int(k), tile.window)
        if nodata is not None:
            invalid |= np.all(raw == nodata, axis=-1) if raw.ndim == 3 else (raw == nodata)
        if raw.ndim == 3:
            raw = 0.299 * raw[..., 0] + 0.587 * raw[..., 1] + 0.114 * raw[..., 2]
        out[i] = raw
    return out, invalid


def estimate_velocity(frame_stack_path, method="mf-raft", output_path=None, model_path=None, frame_stride=5,
                      sequence_length=None, iterations=12, mask=None, device="auto", fps=None,
                      background="auto", contrast=True, piv_window=32, piv_overlap=50, piv_search=16,
                      tile_size=None, tile_overlap=None, window_step=0, vector_spacing=0.5,
                      symmetries=None, progress=NO_PROGRESS):
    """Estimate the time-averaged surface velocity of a frame stack.

    ``mask``: boolean array on the stack grid (True = water) or None.
    ``fps``: overrides the stack's ``RIVERFLOW_FPS`` (required when it lacks one).
    ``sequence_length``: None/0 = the model's (MF-RAFT) or 2 (other methods).
    ``symmetries``: networks only, 1, 4 or 8 passes of orientation averaging
    (``mfraft.SYMMETRY_PASSES``); None = DEFAULT_NETWORK_SYMMETRIES.
    Writes ``output_path`` (bands u, v, speed, speed_std, valid_fraction) and
    returns a :class:`VelocityResult` whose ``vectors`` hold the arrow points.
    """
    method = method_name(method)
    if background == "auto":
        # The networks learnt from raw frames, static bed and glare included (models/README.md);
        # the classical matchers need them removed or they pull velocities towards zero.
        background = "none" if method in NETWORK_METHODS else "median"
    if background not in preprocess.BACKGROUNDS:
        raise RiverFlowError(f"SUBTRACT_BACKGROUND '{background}' is unknown; choose auto, none, mean or median.")
    if device not in DEVICES:
        raise RiverFlowError(f"DEVICE '{device}' is unknown; choose auto, cpu or cuda.")
    if not output_path:
        raise RiverFlowError("No OUTPUT raster given.")
    stack = FrameStack(frame_stack_path)
    try:
        return _estimate(stack, method, output_path, model_path, int(frame_stride), sequence_length,
                         int(iterations), mask, device, fps, background, contrast, piv_window, piv_overlap,
                         piv_search, tile_size, tile_overlap, window_step, vector_spacing, symmetries,
                         progress)
    finally:
        stack.close()


def _estimate(stack, method, output_path, model_path, stride, sequence_length, iterations, mask, device, fps,
              background, contrast, piv_window, piv_overlap, piv_search, tile_size, tile_overlap, window_step,
              vector_spacing, symmetries, progress):
    grid = stack.grid
    if fps is not None and fps > 0:
        if stack.fps and abs(stack.fps - fps) > 1e-6 * fps:
            progress.info(f"FPS {fps:g} given; it overrides the stack's RIVERFLOW_FPS {stack.fps:g}.")
    elif stack.fps:
        fps = stack.fps
    else:
        raise RiverFlowError(
            f"The frame stack {stack.path} does not record its frame rate (no RIVERFLOW_FPS metadata), so pixel "
            "displacements cannot be turned into m/s. Give FPS: the frames per second of the stack (the video's "
            "frame rate divided by the FRAME_STEP used when georeferencing).")
    dt = time_step(stride, fps)
    if mask is not None:
        mask = np.asarray(mask, dtype=bool)
        check_overlap(mask, grid)

    network = None
    if method in NETWORK_METHODS:
        from .mfraft import NetworkFlow

        symmetries = DEFAULT_NETWORK_SYMMETRIES if symmetries is None else int(symmetries)
        network = NetworkFlow(model_path, device, iterations, pairwise=(method == "raft"), symmetries=symmetries)
        model_n = network.sequence_length
        if method == "raft":
            n = int(sequence_length) if sequence_length else 2
        else:
            n = int(sequence_length) if sequence_length else model_n
            if n != model_n:
                progress.info(f"SEQUENCE_LENGTH {n} differs from the {model_n} frames the model was trained on; "
                              "accuracy may suffer.")
        flow_of = network
    else:
        n = int(sequence_length) if sequence_length else 2
        if method == "lspiv":
            def flow_of(frames):
                return lspiv.correlate_window(frames, piv_window, piv_overlap, piv_search)
        elif method == "farneback":
            flow_of = classical.farneback_window
        else:
            flow_of = classical.dis_window

    windows = time_windows(stack.frame_count, n, stride, window_step)
    progress.info(f"{len(windows)} window(s) of {n} frames, stride {stride} ({frames_needed(n, stride)} stack "
                  f"frames each), dT = {dt:.4f} s, R = {grid.res:g} m/px.")
    if len(windows) == 1:
        progress.info(single_window_warning(stack.frame_count, n, stride, window_step))
    if not tile_size:
        # A network is run on tiles of about the size it was trained on: far larger inputs
        # gave outliers of tens of m/s with the bundled weights (trained on 64-96 px patches).
        tile_size = network.preferred_tile_size if network is not None else DEFAULT_TILE_SIZE
    tile_size = int(tile_size)
    if tile_overlap is None or tile_overlap < 0:
        tile_overlap = DEFAULT_TILE_OVERLAP if network is None else max(16, tile_size // 4)
    tile_overlap = int(tile_overlap)
    tiles = plan_tiles(grid.shape, tile_size, tile_overlap, mask)
    if method == "lspiv":
        need = int(piv_window) + 2 * int(piv_search)
        if min(tiles[0].rows, tiles[0].cols) < need:
            raise RiverFlowError(
                f"The frame stack ({grid.width} x {grid.height} px) or TILE_SIZE is smaller than one LSPIV "
                f"interrogation area ({need} px = PIV_WINDOW + 2 x PIV_SEARCH). Use a smaller PIV_WINDOW / PIV_SEARCH.")
    nodata = _stack_nodata(stack.path, stack.channels)
    if nodata is None:
        fill = undeclared_fill_fraction(stack)
        if fill > UNDECLARED_FILL_WARN:
            progress.info(
                f"Warning: the frame stack declares no nodata value, yet {100 * fill:.1f} % of its cells are 0 in "
                "its first and last frames: most likely the area outside the camera view. Those cells count as "
                "image data, so the velocities there mean nothing (a network can report metres per second over "
                "black). Declare the fill as nodata (gdal_edit.py -a_nodata 0 on the stack; "
                "riverflow:georeferencevideo declares it) or limit the work with MASK.")
    bg_frames = preprocess.background_frames(stack.frame_count) if background != "none" else None
    if bg_frames is not None and stack.frame_count < preprocess.BACKGROUND_MIN_FRAMES:
        progress.info(f"Warning: SUBTRACT_BACKGROUND={background} on only {stack.frame_count} frames. The temporal "
                      f"{background} of so short a stack still holds the moving surface pattern and biases the "
                      "speeds; use a longer stack, or SUBTRACT_BACKGROUND=none.")

    blender = TileBlender(grid.shape, ("dx", "dy", "std", "valid"), tile_overlap)
    total = max(1, len(tiles) * (len(windows) + (1 if bg_frames is not None else 0)))
    done = 0
    for t, tile in enumerate(tiles):
        tile_mask = mask[tile.slices] if mask is not None else None
        bg = None
        if bg_frames is not None:
            frames, _ = _read_frames(stack, bg_frames, tile, None)
            bg = preprocess.temporal_background(frames, background)
            del frames
            done += 1
            progress.update(done / total, "temporal background")
        flows = np.full((len(windows), 2, tile.rows, tile.cols), np.nan, dtype=np.float32)
        for i, frames_idx in enumerate(windows):
            frames, invalid = _read_frames(stack, frames_idx, tile, nodata)
            prepared = preprocess.prepare_window(frames, bg, contrast, invalid if invalid.any() else None)
            flow = np.asarray(flow_of(prepared), dtype=np.float32)
            if flow.shape != (2, tile.rows, tile.cols):
                raise RiverFlowError(f"The {method} flow has shape {flow.shape}, expected (2, {tile.rows}, "
                                     f"{tile.cols}); the model does not fit this RiverFlow version.")
            flow[:, invalid] = np.nan
            if tile_mask is not None:
                flow[:, ~tile_mask] = np.nan
            flows[i] = flow
            done += 1
            progress.update(done / total, f"tile {t + 1}/{len(tiles)}, window {i + 1}/{len(windows)}")
        dx, dy, std, valid = combine_windows(flows)
        del flows
        blender.add(tile, {"dx": dx, "dy": dy, "std": std, "valid": valid})

    dx, dy = blender.result("dx"), blender.result("dy")
    inside = np.ones(grid.shape, dtype=bool) if mask is None else mask
    where = "the water" if mask is not None else "the whole stack (no MASK)"
    for message in displacement_advice(method, dx[inside], dy[inside], stride, piv_search, where,
                                       network is not None and network.shipped):
        progress.info(message)
    u, v = pixels_to_velocity(dx, dy, grid.res, dt)
    speed_std = blender.result("std") * grid.res / dt
    valid_fraction = blender.result("valid")
    water = np.isfinite(u) & np.isfinite(v)
    if mask is not None:
        water &= mask
    u[~water] = np.nan
    v[~water] = np.nan
    speed_std[~water] = np.nan
    valid_fraction = np.where(water, valid_fraction, np.nan)
    metadata = {"RIVERFLOW_METHOD": METHOD_LABELS[METHODS.index(method)], "RIVERFLOW_FRAME_STRIDE": stride,
                "RIVERFLOW_SEQUENCE_LENGTH": n, "RIVERFLOW_WINDOWS": len(windows), "RIVERFLOW_FPS": repr(float(fps)),
                "RIVERFLOW_DT": repr(dt), "RIVERFLOW_RESOLUTION": repr(grid.res),
                "RIVERFLOW_BACKGROUND": background, "RIVERFLOW_CONTRAST": str(bool(contrast)),
                "RIVERFLOW_FRAMES_SOURCE": stack.path}
    if network is not None:
        metadata.update({"RIVERFLOW_MODEL": network.path, "RIVERFLOW_ITERATIONS": iterations,
                         "RIVERFLOW_SYMMETRY_PASSES": len(network.passes)})
    if method == "lspiv":
        metadata.update({"RIVERFLOW_PIV_WINDOW": piv_window, "RIVERFLOW_PIV_OVERLAP": piv_overlap,
                         "RIVERFLOW_PIV_SEARCH": piv_search})
    progress.update(1.0, "writing")
    write_velocity_raster(output_path, grid, u, v,
                          extra_bands={"speed_std": speed_std, "valid_fraction": valid_fraction},
                          metadata=metadata)
    vectors = vector_points(grid, u, v, speed_std, valid_fraction, vector_spacing)
    speed = np.hypot(u, v)
    return VelocityResult(output_path, method, len(windows), n, stride, float(fps), dt, grid.res, len(tiles),
                          int(water.sum()), float(np.nanmedian(speed)) if water.any() else math.nan, vectors,
                          grid.crs_wkt)
