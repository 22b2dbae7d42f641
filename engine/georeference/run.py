"""The georeferencing step end to end: video + GCPs (+ camera) -> orthorectified frame stack."""

import dataclasses
import os
import queue
import threading

import numpy as np

from ..errors import RiverFlowError
from ..geotiff import FrameStackWriter, Grid
from ..polygon_mask import PolygonMask
from ..progress import NO_PROGRESS
from ..video import open_video, to_gray
from .camera import Camera
from .crs import crs_to_wkt, local_engineering_wkt
from .gcps import GcpSet, check_inside_image, check_metric_crs, read_gcps
from .homography import fit_homography, homography_from_matrix, image_footprint, read_homography
from .options import GeoreferenceOptions
from .orthorectify import build_ortho_map
from .pose import fit_pose
from .projection import rmse
from .pyorc_config import crs_text as pyorc_crs_text
from .pyorc_config import is_pyorc_config, read_pyorc_config
from .quality import check_gcp_fit, check_grid_size, check_image_share
from .stabilize import FrameRegistration, stable_mask_from_polygons

#: above this share of unregistered frames the stack is refused
MAX_UNREGISTERED_FRACTION = 0.2
#: largest ortho grid (cells)
MAX_ORTHO_CELLS = 100_000_000
#: memory of the ortho step per grid cell, as measured (issue 18): the float32 remap coordinates (8 bytes),
#: OpenCV's fixed-point copy of them (6), the validity and AOI masks, and a frame in and out per channel
ORTHO_BYTES_PER_CELL = 31
#: ground resolution (m/px) when neither the caller nor a pyorc configuration gives one
DEFAULT_RESOLUTION = 0.01


@dataclasses.dataclass
class GeoreferenceResult:
    output_path: str
    method: str
    grid: Grid
    rmse_px: float
    rmse_m: float
    frames: int
    #: effective frame rate of the stack (FPS / numbering step / FRAME_STEP)
    fps: float
    gcps: object
    residual_px: np.ndarray
    residual_m: np.ndarray
    #: (n, 2) map coordinates of the valid ortho area
    footprint: np.ndarray
    valid_fraction: float
    #: stack indices of frames that could not be registered (kept with the last good registration)
    unregistered: list
    source_frames: list
    geometry: object = None


def georeference_video(input_path, gcps_path, output_path, options=None, progress=NO_PROGRESS, **keywords):
    """Orthorectify ``input_path`` onto a north-up grid of ``options.resolution`` m/px, write the frame stack.

    Settings come as a :class:`~.options.GeoreferenceOptions` (``options``) or as its field names
    (``resolution=0.02, stabilize=False, ...``), not both.
    The view comes from ``gcps_path`` (GCP file), from ``homography_path``
    (a pixel -> map matrix, instead of GCPs) or from a pyorc camera
    configuration as ``camera_path`` (its GCPs, CRS, water level z_0, bbox
    and resolution, each unless given here).
    ``extent``: (xmin, ymin, xmax, ymax) in the output CRS, default the AOI's bounding box, else the
    GCPs' (the image's footprint for a homography).
    ``aoi_polygons``: WKT polygons; the stack covers their bounding box and cells outside are nodata.
    ``water_polygons``: rings (n, 2) of map coordinates excluded from stabilisation features.
    ``fps``: frame rate of the original recording (overrides the container's; required for image
    sequences). ``max_rmse_px``: refuse a GCP RMSE above it (None: no limit). ``threads``: GDAL's
    compression threads (default: the cores beyond two, see ``geotiff.FrameStackWriter``); decoding,
    rectification and writing overlap in three threads of their own.
    Nothing is written at ``output_path`` unless every frame was processed.
    """
    if options is None:
        options = GeoreferenceOptions(**keywords)
    elif keywords:
        raise TypeError("give the settings either as options= or as keywords, not both")
    o = options
    progress.update(0.0, "reading inputs")
    with open_video(input_path, fps=o.fps) as video:
        info = video.info
        for note in info.notes:
            progress.info(note)
        inputs = _view_inputs(gcps_path, o.camera_path, o.homography_path, o.crs_wkt, o.water_level, progress)
        gcps, camera, crs = inputs.gcps, inputs.camera, inputs.crs_wkt
        resolution = o.resolution if o.resolution is not None else (inputs.resolution or DEFAULT_RESOLUTION)
        aoi_polygons, extent = o.aoi_polygons, o.extent
        if aoi_polygons is None and extent is None and inputs.bbox_wkt:
            aoi_polygons = [inputs.bbox_wkt]
            progress.info("Area of interest: the bbox of the pyorc camera configuration.")
        if camera is not None:
            camera.check_image_size(info.width, info.height, info.name)

        geometry = _view_geometry(gcps, camera, info, inputs.water_level, o.homography_path, progress)
        if len(gcps):
            res_px, res_m = geometry.gcp_residuals(gcps)
            progress.info(f"{geometry.method}: GCP RMSE {rmse(res_px):.3f} px, {rmse(res_m):.4f} m over "
                          f"{len(gcps)} GCPs")
        else:
            res_px, res_m = np.zeros(0), np.zeros(0)
        check_gcp_fit(gcps, res_px, res_m, geometry.method, o.max_rmse_px, progress)

        grid = Grid.from_extent(*_stack_extent(extent, aoi_polygons, gcps, geometry), resolution, crs)
        check_grid_size(grid, gcps, _crs_name(crs))
        indices = video.frame_indices(o.start_frame, o.end_frame, o.frame_step)
        stack_fps = info.fps / o.frame_step
        if info.is_sequence or o.frame_step > 1:
            progress.info(f"Stack frame rate {stack_fps:g} frames/s = FPS {info.recording_fps:g} of the recording"
                          + (f" / numbering step {info.numbering_step}" if info.numbering_step > 1 else "")
                          + f" / FRAME_STEP {o.frame_step}.")
        writer = FrameStackWriter(
            output_path, grid, len(indices), stack_fps, channels=1 if o.grayscale else 3, source=info.name,
            size_limit=o.size_limit, nodata=0,
            extra_metadata=_stack_metadata(grid, geometry, res_px, res_m, indices, o.frame_step, info,
                                           inputs.water_level),
            threads=o.threads, compress=o.compress)
        _check_ortho_cells(grid)
        aoi_mask = PolygonMask(grid, aoi_polygons, what="AOI").block(0, grid.height) if aoi_polygons else None
        ortho = build_ortho_map(geometry, grid, progress.sub(0.0, 0.05), keep=aoi_mask)
        share = check_image_share(ortho, info.width, info.height)
        progress.info(f"ortho grid {grid.width} x {grid.height} cells at {grid.res} m/px, "
                      f"{100 * ortho.valid_fraction:.1f}% seen by the camera"
                      + (" inside the AOI" if aoi_mask is not None else "")
                      + f" ({100 * share:.0f}% of the image); {len(indices)} frames")

        loop = progress.sub(0.05, 1.0)
        unregistered = []
        with writer:
            writes = _BackgroundWrites(writer)
            try:
                written_sources = _rectify_frames(video, indices, info, ortho, geometry, writes, o.stabilize,
                                                  o.grayscale, o.water_polygons, unregistered, loop, progress)
                writes.finish()
            finally:
                writes.stop()
            if len(written_sources) < len(indices):
                progress.info(f"{info.name} ended after {len(written_sources)} of the {len(indices)} frames its "
                              "container announced; the stack holds those.")
            if len(unregistered) > MAX_UNREGISTERED_FRACTION * max(1, len(written_sources)):
                raise _too_many_unregistered(unregistered, len(written_sources))
            if unregistered:
                writer.extra_metadata["RIVERFLOW_UNREGISTERED_FRAMES"] = ",".join(map(str, unregistered))
    return GeoreferenceResult(
        output_path=output_path, method=geometry.method, grid=grid, rmse_px=rmse(res_px), rmse_m=rmse(res_m),
        frames=len(written_sources), fps=stack_fps, gcps=gcps, residual_px=res_px, residual_m=res_m,
        footprint=ortho.footprint(), valid_fraction=ortho.valid_fraction, unregistered=unregistered,
        source_frames=written_sources, geometry=geometry)


def _view_geometry(gcps, camera, info, water_level, homography_path, progress):
    """The camera's view of the water surface: from the homography file, a full pose (GCPs with z and a
    water level), or a plane homography fitted to the GCPs."""
    if homography_path:
        geometry = homography_from_matrix(read_homography(homography_path), camera, info.width, info.height,
                                          water_level, source=f"HOMOGRAPHY ({os.path.basename(homography_path)})")
        progress.info(f"View from the homography in {os.path.basename(homography_path)}"
                      + (" (it maps undistorted pixels: CAMERA's lens model is applied)"
                         if camera is not None and camera.has_distortion else "") + ".")
        return geometry
    check_inside_image(gcps, info.width, info.height)
    if water_level is not None and gcps.has_z:
        return fit_pose(gcps, camera, info.width, info.height, float(water_level))
    if water_level is not None:
        progress.info("GCPs carry no elevation z: a plane homography is used and the GCPs are taken "
                      "to lie on the water surface.")
    return fit_homography(gcps, camera, info.width, info.height, water_level)


def _stack_extent(extent, aoi_polygons, gcps, geometry):
    """(xmin, ymin, xmax, ymax): EXTENT, else the AOI's bounding box, else the GCPs', else the image's
    footprint on the water surface (a homography without GCPs)."""
    if extent is None and aoi_polygons:
        extent = _polygons_bounds(aoi_polygons)
    if extent is not None:
        return extent
    if len(gcps):
        xmin, ymin = gcps.world[:, :2].min(axis=0)
        xmax, ymax = gcps.world[:, :2].max(axis=0)
    else:
        xy, whole = image_footprint(geometry)
        if not whole:
            raise RiverFlowError(
                "Part of the image lies beyond the horizon of the HOMOGRAPHY, so the image has no finite "
                "footprint to take as the extent. Give EXTENT or AOI (the river reach you measure).")
        xmin, ymin = xy.min(axis=0)
        xmax, ymax = xy.max(axis=0)
    return (xmin, ymin, xmax, ymax)


def _stack_metadata(grid, geometry, res_px, res_m, indices, frame_step, info, water_level):
    """The stack's RIVERFLOW_* metadata: what later steps (velocity, validation) read back."""
    metadata = {"RIVERFLOW_RESOLUTION": repr(float(grid.res)), "RIVERFLOW_GEOREFERENCE": geometry.method,
                "RIVERFLOW_RMSE_PX": f"{rmse(res_px):.4f}", "RIVERFLOW_RMSE_M": f"{rmse(res_m):.5f}",
                "RIVERFLOW_START_FRAME": str(indices[0]), "RIVERFLOW_FRAME_STEP": str(frame_step),
                "RIVERFLOW_SOURCE_FPS": repr(float(info.recording_fps)),
                "RIVERFLOW_WATER_LEVEL": "" if water_level is None else repr(float(water_level))}
    if info.is_sequence:
        metadata["RIVERFLOW_NUMBERING_STEP"] = str(info.numbering_step)
        if info.missing_numbers:
            metadata["RIVERFLOW_MISSING_NUMBERS"] = ",".join(map(str, info.missing_numbers[:1000]))
    return metadata


def _check_ortho_cells(grid):
    if grid.width * grid.height > MAX_ORTHO_CELLS:
        raise RiverFlowError(
            f"The ortho grid would be {grid.width} x {grid.height} cells ({grid.width * grid.height / 1e6:.0f} "
            f"million; the ortho step alone needs ~{grid.width * grid.height * ORTHO_BYTES_PER_CELL / 1024**3:.1f} "
            f"GiB of memory), over the limit of {MAX_ORTHO_CELLS / 1e6:.0f} million. Use a coarser RESOLUTION or a "
            "smaller EXTENT (the river reach you measure).")


@dataclasses.dataclass
class _ViewInputs:
    gcps: object
    camera: object
    crs_wkt: str
    water_level: float
    resolution: float = None
    bbox_wkt: str = ""


def _view_inputs(gcps_path, camera_path, homography_path, crs_wkt, water_level, progress):
    """GCPs, lens, CRS and water level from GCPS / CAMERA (plain or pyorc) / HOMOGRAPHY."""
    config = read_pyorc_config(camera_path) if camera_path and is_pyorc_config(camera_path) else None
    camera = config.camera if config is not None else (Camera.from_json(camera_path) if camera_path else None)
    if camera is not None and not camera.dist_given:
        progress.info(f"The camera file {os.path.basename(camera_path)} gives no dist_coeffs: the lens is taken as "
                      "free of distortion. If the camera was calibrated, add its k1, k2, p1, p2[, k3].")
    if homography_path and gcps_path:
        raise RiverFlowError("Both GCPS and HOMOGRAPHY are given. Give one: GCPS to fit the view, or HOMOGRAPHY "
                             "for a view already solved (nadir or planar).")
    if gcps_path:
        gcps = read_gcps(gcps_path)
    elif homography_path:
        gcps = GcpSet([], np.zeros((0, 3)), np.zeros((0, 2)), "", "")
    elif config is not None:
        gcps = config.gcps
        progress.info(f"GCPs from the pyorc camera configuration {os.path.basename(camera_path)}: {len(gcps)} "
                      f"({'x, y, z' if gcps.has_z else 'x, y on the water surface'}).")
    else:
        raise RiverFlowError("No ground control points: give GCPS (a .points or CSV file), HOMOGRAPHY (a 3x3 pixel -> "
                             "map matrix), or a pyorc camera configuration (with gcps) as CAMERA.")
    crs_text = crs_wkt or gcps.crs_wkt or (config.crs_wkt if config is not None else "")
    if crs_text:
        crs = check_metric_crs(crs_to_wkt(crs_text))
    elif homography_path:
        crs = local_engineering_wkt()
        progress.info("No CRS given for the HOMOGRAPHY: the stack is in a local engineering CRS (metres, the "
                      "homography's map units). Set CRS if its x, y are coordinates of a real projection.")
    else:
        crs = check_metric_crs("")  # raises: no CRS
    resolution, bbox = None, ""
    if config is not None:
        if water_level is None and config.z_0 is not None:
            water_level = config.z_0
            progress.info(f"Water level z_0 = {config.z_0:g} from the pyorc configuration (the level at the GCP "
                          "survey" + (f", h_ref {config.h_ref:g} on the gauge" if config.h_ref is not None else "")
                          + "); for a video at gauge level h give WATER_LEVEL = z_0 + h - h_ref.")
        resolution, bbox = config.resolution, config.bbox_wkt
    return _ViewInputs(gcps, camera, crs, water_level, resolution, bbox)


def input_crs_text(gcps_path=None, camera_path=None):
    """The CRS the inputs carry (GCP file's #CRS line, else a pyorc configuration's crs), as written; '' if none."""
    text = read_gcps(gcps_path).crs_wkt if gcps_path else ""
    if not text and camera_path and is_pyorc_config(camera_path):
        text = pyorc_crs_text(camera_path)
    return text


def _polygons_bounds(polygons_wkt):
    from osgeo import ogr

    env = None
    for wkt in polygons_wkt:
        try:
            geom = ogr.CreateGeometryFromWkt(str(wkt)) if wkt else None
        except RuntimeError as err:  # ogr.UseExceptions() is on once the engine has opened a raster
            raise RiverFlowError(f"An AOI polygon is not valid WKT ({err}): {str(wkt)[:80]}...") from err
        if geom is None or geom.IsEmpty():
            continue
        e = geom.GetEnvelope()  # (minx, maxx, miny, maxy)
        env = e if env is None else (min(env[0], e[0]), max(env[1], e[1]), min(env[2], e[2]), max(env[3], e[3]))
    if env is None:
        raise RiverFlowError("The AOI holds no polygon. Give the polygons of the area to keep, or leave AOI empty.")
    return (env[0], env[2], env[1], env[3])


def _crs_name(wkt):
    from osgeo import osr

    srs = osr.SpatialReference()
    try:
        srs.ImportFromWkt(wkt)
    except RuntimeError:
        return ""
    code = srs.GetAuthorityCode(None)
    return f"{srs.GetName()}" + (f" (EPSG:{code})" if code else "")


def _rectify_frames(video, indices, info, ortho, geometry, writes, stabilize, grayscale, water_polygons,
                    unregistered, loop, progress):
    """Register (optionally) and rectify each frame; returns the source indices written."""
    frames = _prefetch(video.frames(indices))
    try:
        return _rectify_loop(frames, indices, info, ortho, geometry, writes, stabilize, grayscale,
                                water_polygons, unregistered, loop, progress)
    finally:
        # stop the decoding thread now, before the caller closes the video it reads
        frames.close()


def _rectify_loop(frames, indices, info, ortho, geometry, writes, stabilize, grayscale, water_polygons,
                  unregistered, loop, progress):
    registrar = None
    written = []
    for k, (index, frame) in enumerate(frames):
        gray = to_gray(frame) if (stabilize or grayscale) else None
        if stabilize and registrar is None:
            mask = stable_mask_from_polygons(geometry, water_polygons) if water_polygons else None
            registrar = FrameRegistration(gray, mask)
        registration = None
        if stabilize and k > 0:
            reg = registrar.register(gray)
            if reg.matrix is None:
                unregistered.append(k)
                progress.info(f"frame {index}: not registered ({reg.reason}); the last good "
                              "registration is used")
                if len(unregistered) > MAX_UNREGISTERED_FRACTION * len(indices):
                    raise _too_many_unregistered(unregistered, len(indices))
                registration = registrar.last_matrix
            else:
                registration = reg.matrix
        if grayscale:
            writes.put(ortho.rectify(gray, registration), info.frame_time(index))
        else:  # OpenCV decodes BGR; the stack holds RGB, written plane by plane
            writes.put(ortho.rectify_planes(frame, registration), info.frame_time(index))
        written.append(index)
        loop.update((k + 1) / len(indices), f"frame {k + 1}/{len(indices)}")
    return written


def _too_many_unregistered(unregistered, frames):
    return RiverFlowError(
        f"{len(unregistered)} of {frames} frames could not be registered to the first one (stack frames "
        + ", ".join(map(str, unregistered[:20])) + (" ..." if len(unregistered) > 20 else "") + "), more than "
        f"{MAX_UNREGISTERED_FRACTION:.0%}. Give a WATER_MASK so that features come from the banks only, start "
        "at a sharper frame (START_FRAME), or set STABILIZE to false for a steady camera.")


class _BackgroundWrites:
    """Compress and write frames in a thread while the next one is rectified (GDAL releases the GIL).

    Bounded queue: memory stays flat. An error in the thread is raised in the caller.
    """

    def __init__(self, writer, depth=3):
        self._writer = writer
        self._queue = queue.Queue(maxsize=depth)
        self._error = None
        self._thread = threading.Thread(target=self._work, daemon=True)
        self._thread.start()

    def _work(self):
        while True:
            item = self._queue.get()
            if item is None:
                return
            if self._error is None:
                try:
                    self._writer.write(item[0], time_s=item[1])
                except BaseException as err:  # handed over to the caller
                    self._error = err

    def put(self, frame, time_s):
        if self._error is not None:
            raise self._error
        self._queue.put((frame, time_s))

    def finish(self):
        self.stop()
        if self._error is not None:
            raise self._error

    def stop(self):
        if self._thread.is_alive():
            self._queue.put(None)
            self._thread.join()


def _prefetch(frames, depth=4):
    """Decode the next frames in a thread while this one is rectified (FFmpeg and OpenCV release the GIL).

    The queue is bounded, so memory stays flat whatever the video length.
    """
    q = queue.Queue(maxsize=depth)
    stop = threading.Event()
    done = object()

    def produce():
        try:
            for item in frames:
                if stop.is_set():
                    return
                q.put(item)
            q.put(done)
        except BaseException as err:  # handed over to the consumer
            q.put(err)

    thread = threading.Thread(target=produce, daemon=True)
    thread.start()
    try:
        while True:
            item = q.get()
            if item is done:
                return
            if isinstance(item, BaseException):
                raise item
            yield item
    finally:
        stop.set()
        while thread.is_alive():
            try:
                q.get_nowait()
            except queue.Empty:
                thread.join(0.05)
