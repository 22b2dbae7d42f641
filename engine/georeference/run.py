"""The georeferencing step end to end: video + GCPs (+ camera) -> orthorectified frame stack."""

import dataclasses
import queue
import threading

import numpy as np

from ..errors import RiverFlowError
from ..geotiff import DEFAULT_SIZE_LIMIT, FrameStackWriter, Grid
from ..progress import NO_PROGRESS
from ..video import open_video, to_gray
from .camera import Camera
from .gcps import check_inside_image, check_metric_crs, read_gcps
from .homography import fit_homography
from .orthorectify import build_ortho_map
from .pose import fit_pose
from .projection import rmse
from .stabilize import FrameRegistration, stable_mask_from_polygons

#: above this share of unregistered frames the stack is refused
MAX_UNREGISTERED_FRACTION = 0.2
#: largest ortho grid (cells): the remap maps take ~15 bytes a cell
MAX_ORTHO_CELLS = 100_000_000


@dataclasses.dataclass
class GeoreferenceResult:
    output_path: str
    method: str
    grid: Grid
    rmse_px: float
    rmse_m: float
    frames: int
    #: effective frame rate of the stack (source fps / FRAME_STEP)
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


def georeference_video(input_path, gcps_path, output_path, camera_path=None, water_level=None, crs_wkt=None,
                       resolution=0.01, extent=None, start_frame=0, end_frame=-1, frame_step=1, stabilize=True,
                       grayscale=False, fps=None, water_polygons=None, size_limit=DEFAULT_SIZE_LIMIT,
                       progress=NO_PROGRESS):
    """Orthorectify ``input_path`` onto a north-up grid of ``resolution`` m/px, write the frame stack.

    ``extent``: (xmin, ymin, xmax, ymax) in the GCP CRS, default the GCPs' bounding box.
    ``water_polygons``: rings (n, 2) of map coordinates excluded from stabilisation features.
    ``fps``: frame rate of an image sequence, or of a video whose container states none.
    Nothing is written at ``output_path`` unless every frame was processed.
    """
    progress.update(0.0, "reading inputs")
    with open_video(input_path, fps=fps) as video:
        info = video.info
        gcps = read_gcps(gcps_path)
        crs = check_metric_crs(crs_wkt or gcps.crs_wkt)
        camera = Camera.from_json(camera_path) if camera_path else None
        if camera is not None:
            camera.check_image_size(info.width, info.height, info.name)
        check_inside_image(gcps, info.width, info.height)

        if water_level is not None and gcps.has_z:
            geometry = fit_pose(gcps, camera, info.width, info.height, float(water_level))
        else:
            if water_level is not None:
                progress.info("GCPs carry no elevation z: a plane homography is used and the GCPs are taken "
                              "to lie on the water surface.")
            geometry = fit_homography(gcps, camera, info.width, info.height, water_level)
        res_px, res_m = geometry.gcp_residuals(gcps)
        progress.info(f"{geometry.method}: GCP RMSE {rmse(res_px):.3f} px, {rmse(res_m):.4f} m over {len(gcps)} GCPs")
        if len(gcps) == (4 if geometry.method == "homography" else 6):
            progress.info("With the minimum number of GCPs the residuals are zero by construction and say "
                          "nothing about accuracy; add GCPs to check the georeferencing.")

        if extent is None:
            xmin, ymin = gcps.world[:, :2].min(axis=0)
            xmax, ymax = gcps.world[:, :2].max(axis=0)
            extent = (xmin, ymin, xmax, ymax)
        grid = Grid.from_extent(*extent, resolution, crs)
        indices = video.frame_indices(start_frame, end_frame, frame_step)
        channels = 1 if grayscale else 3
        stack_fps = info.fps / frame_step
        writer = FrameStackWriter(
            output_path, grid, len(indices), stack_fps, channels=channels, source=info.name,
            size_limit=size_limit, nodata=0,
            extra_metadata={"RIVERFLOW_RESOLUTION": repr(grid.res), "RIVERFLOW_GEOREFERENCE": geometry.method,
                            "RIVERFLOW_RMSE_PX": f"{rmse(res_px):.4f}", "RIVERFLOW_RMSE_M": f"{rmse(res_m):.5f}",
                            "RIVERFLOW_START_FRAME": str(indices[0]), "RIVERFLOW_FRAME_STEP": str(frame_step),
                            "RIVERFLOW_SOURCE_FPS": repr(info.fps),
                            "RIVERFLOW_WATER_LEVEL": "" if water_level is None else repr(float(water_level))})
        if grid.width * grid.height > MAX_ORTHO_CELLS:
            raise RiverFlowError(
                f"The ortho grid would be {grid.width} x {grid.height} cells ({grid.width * grid.height / 1e6:.0f} "
                f"million; its remap alone needs ~{grid.width * grid.height * 15 / 1024**3:.1f} GiB of memory), over "
                f"the limit of {MAX_ORTHO_CELLS / 1e6:.0f} million. Use a coarser RESOLUTION or a smaller EXTENT "
                "(the river reach you measure).")
        ortho = build_ortho_map(geometry, grid, progress.sub(0.0, 0.05))
        progress.info(f"ortho grid {grid.width} x {grid.height} cells at {grid.res} m/px, "
                      f"{100 * ortho.valid_fraction:.1f}% seen by the camera; {len(indices)} frames")

        loop = progress.sub(0.05, 1.0)
        unregistered = []
        with writer:
            writes = _BackgroundWrites(writer)
            try:
                written_sources = _rectify_frames(video, indices, info, ortho, geometry, writes, stabilize,
                                                  grayscale, water_polygons, unregistered, loop, progress)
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
            writes.put(ortho.rectify(gray, registration), index / info.fps)
        else:  # rectify in OpenCV's BGR order; the stack holds RGB
            writes.put(ortho.rectify(frame, registration)[..., ::-1], index / info.fps)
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
