"""One frame of a video as an image for QGIS's Georeferencer (riverflow:extractframe).

The frame is read with the georeferencing's own reader (:func:`..video.open_video`:
videos, image folders, numbered sequences), so frame ``k`` here is frame ``k``
of riverflow:georeferencevideo's ``START_FRAME`` / ``END_FRAME``.

Without a camera the image is the raw frame, pixel for pixel: GCP pixels
picked on it in the Georeferencer are the raw-video pixels that
georeferencevideo reads from a ``.points`` file (``sourceX, -sourceY``,
corner-based, see :mod:`.gcps`).

With a camera the image is the frame undistorted with the georeferencing's
lens model (:class:`.camera.Camera`, OpenCV's k1, k2, p1, p2, k3[, k4-k6]):
the ideal pinhole image with the *same* camera matrix and size, i.e. the
image whose pixel ``q`` shows the raw pixel ``camera.distort_pixels(q)``, and
a raw pixel ``p`` appears at ``camera.undistort_pixels(p)`` (the pixels the
georeferencing's homography and pose work in). Output pixels outside the
trusted zone of the distortion polynomial or outside the raw frame are
black, with the same rules as the ortho maps (:mod:`.orthorectify`).

georeferencevideo reads GCP pixels as raw-frame pixels (:class:`.gcps.GcpSet`)
and undistorts them itself; GCPs picked on an undistorted frame are taken back
to raw pixels with :func:`raw_gcp_pixels` (the lens model forwards), which is
what a georeferencing that accepts such points has to apply first.
"""

import dataclasses
import os

import numpy as np

from ..atomic import atomic_path
from ..errors import RiverFlowError
from ..progress import NO_PROGRESS
from ..video import open_video
from .camera import Camera

#: one frame needs no time base; image sequences and clips without a rate must still be given one to open
FRAME_RATE_UNUSED = 1.0

IMAGE_FORMATS = (".png", ".tif", ".tiff")
#: the frames up to the wanted one are decoded in this many stretches (progress, cancel)
_READ_STEPS = 20


@dataclasses.dataclass
class ExtractedFrame:
    path: str
    index: int
    width: int
    height: int
    source: str
    frame_count: int
    undistorted: bool
    #: share of the output pixels that show the frame (1 without a camera)
    valid_fraction: float = 1.0


def undistortion_maps(camera, width, height):
    """``cv2.remap`` maps (float32, h x w) from the undistorted image's pixels to raw-frame pixels.

    Also the boolean mask of output pixels the raw frame covers: inside the
    polynomial's trusted zone and with both bilinear neighbours in the frame.
    """
    cols, rows = np.meshgrid(np.arange(width, dtype=np.float64), np.arange(height, dtype=np.float64))
    K = camera.matrix
    yn = (rows - K[1, 2]) / K[1, 1]
    xn = (cols - K[0, 2] - K[0, 1] * yn) / K[0, 0]
    c, r = camera.distort_normalized(xn, yn)
    ok = (xn * xn + yn * yn) <= camera.max_valid_radius2(width, height)
    ok &= (c >= 0) & (c <= width - 1) & (r >= 0) & (r <= height - 1)
    outside = -16000.0  # far outside the frame, as orthorectify.OUTSIDE
    return (np.where(ok, c, outside).astype(np.float32), np.where(ok, r, outside).astype(np.float32), ok)


def undistort_frame(frame, camera):
    """The frame (h, w[, 3]) as the ideal pinhole image of ``camera``; black where the frame has no pixel."""
    import cv2

    h, w = frame.shape[:2]
    map_x, map_y, ok = undistortion_maps(camera, w, h)
    image = cv2.remap(frame, map_x, map_y, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=0)
    return image, float(ok.mean())


def raw_gcp_pixels(gcps, camera):
    """``gcps`` (a :class:`.gcps.GcpSet`) picked on a frame undistorted with ``camera``, in raw-frame pixels."""
    return dataclasses.replace(gcps, pixels=camera.distort_pixels(gcps.pixels))


def read_frame(input_path, index, progress=NO_PROGRESS):
    """``(bgr_frame, VideoInfo)`` of source frame ``index`` (0-based)."""
    index = int(index)
    if index < 0:
        raise RiverFlowError(f"FRAME must be 0 or more (0 = the first frame), got {index}.")
    # The frame rate does not pick a frame: a video that states none still opens.
    with open_video(input_path, fps=FRAME_RATE_UNUSED, single_image=True) as video:
        info = video.info
        if index >= info.frame_count:
            raise RiverFlowError(
                f"FRAME {index} is beyond the last frame of {info.name}, which has {info.frame_count} frames "
                f"(0 to {info.frame_count - 1}). Choose FRAME between 0 and {info.frame_count - 1}.")
        # Videos decode sequentially: stop at a few frames on the way to report progress and honour cancel.
        stops = sorted({index * k // _READ_STEPS for k in range(1, _READ_STEPS)} | {index})
        if info.is_sequence:
            stops = [index]
        frame = None
        seen = 0
        for seen_index, img in video.frames(stops):
            seen = seen_index + 1
            progress.update(seen / (index + 1), f"frame {seen_index}")
            if seen_index == index:
                frame = img
        if frame is None:
            raise RiverFlowError(
                f"{info.name} ended after about {seen} frames although its container announces "
                f"{info.frame_count}; frame {index} cannot be decoded. Choose an earlier FRAME, or re-encode the "
                "video with ffmpeg (ffmpeg -i input -c:v libx264 output.mp4).")
    return frame, info


def check_image_destination(output_path):
    ext = os.path.splitext(output_path or "")[1].lower()
    if ext not in IMAGE_FORMATS:
        raise RiverFlowError(
            f"OUTPUT must be a PNG or TIFF image (.png, .tif, .tiff), got '{os.path.basename(output_path or '')}'. "
            "Give a file name ending in .png or .tif: QGIS's Georeferencer opens both.")
    return ext


def extract_frame(input_path, index, output_path, camera_path=None, progress=NO_PROGRESS):
    """Write source frame ``index`` of ``input_path`` to ``output_path`` (PNG / TIFF), undistorted with ``camera_path``.

    Nothing is written unless the frame was read (and undistorted).
    """
    import cv2

    check_image_destination(output_path)
    camera = Camera.from_json(camera_path) if camera_path else None
    frame, info = read_frame(input_path, index, progress.sub(0.0, 0.8))
    valid = 1.0
    if camera is not None:
        camera.check_image_size(info.width, info.height, info.name)
        frame, valid = undistort_frame(frame, camera)
    progress.update(0.9, "writing the image")
    with atomic_path(output_path) as tmp:
        if not cv2.imwrite(tmp, np.ascontiguousarray(frame)):
            raise RiverFlowError(f"OpenCV could not write {output_path}. Check that the folder is writable.")
    progress.update(1.0)
    return ExtractedFrame(path=output_path, index=int(index), width=info.width, height=info.height,
                          source=info.name,
                          frame_count=info.frame_count, undistorted=camera is not None, valid_fraction=valid)
