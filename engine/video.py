"""Reading UAV footage: video files (OpenCV / FFmpeg) and numbered image sequences.

One interface for both, :func:`open_video`, which yields frames as BGR
``uint8`` arrays (OpenCV order) together with their index in the source.
The frame rate comes from the container for videos; image sequences carry
none, so the caller states it (``FPS`` parameter, default 25).
"""

import dataclasses
import os
import re

import numpy as np

from .errors import RiverFlowError

VIDEO_EXTENSIONS = (".mp4", ".mov", ".avi", ".mkv", ".m4v", ".mts", ".mpg", ".mpeg", ".wmv", ".webm")
IMAGE_EXTENSIONS = (".png", ".jpg", ".jpeg", ".tif", ".tiff", ".bmp")
DEFAULT_SEQUENCE_FPS = 25.0


def _natural_key(name):
    return [int(t) if t.isdigit() else t.lower() for t in re.split(r"(\d+)", name)]


@dataclasses.dataclass
class VideoInfo:
    path: str
    name: str
    width: int
    height: int
    fps: float
    #: frames the source announces (a container's count can be off by a few)
    frame_count: int
    is_sequence: bool


class VideoSource:
    """Frames of a video file or an image sequence, read in order.

    Use :func:`open_video`; iterate with :meth:`frames`. Close with
    :meth:`close` (or use as a context manager).
    """

    def __init__(self, info, capture=None, files=None):
        self.info = info
        self._capture = capture
        self._files = files

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self):
        if self._capture is not None:
            self._capture.release()
            self._capture = None

    def frame_indices(self, start=0, end=-1, step=1):
        """Source indices that ``start..end`` (inclusive, -1 = last) with ``step`` selects."""
        n = self.info.frame_count
        if step < 1:
            raise RiverFlowError(f"FRAME_STEP must be 1 or more, got {step}.")
        if start < 0:
            raise RiverFlowError(f"START_FRAME must be 0 or more, got {start}.")
        last = n - 1 if end is None or end < 0 else min(int(end), n - 1)
        if start > last:
            raise RiverFlowError(
                f"START_FRAME {start} is after the last frame ({last}) of {self.info.name}, which has "
                f"{n} frames. Choose START_FRAME below {n} and END_FRAME -1 or above START_FRAME.")
        return list(range(int(start), last + 1, int(step)))

    def frames(self, indices):
        """Yield ``(index, bgr_frame)`` for the sorted source ``indices``.

        Videos are decoded sequentially (seeking is unreliable with many
        codecs); frames between the wanted ones are grabbed, not decoded
        to RGB. Reading stops quietly at the true end of a video whose
        container over-announced its length; the caller sees fewer frames.
        """
        if self._files is not None:
            for i in indices:
                import cv2

                img = cv2.imread(self._files[i], cv2.IMREAD_COLOR)
                if img is None:
                    raise RiverFlowError(f"Cannot read image {self._files[i]} of the sequence. "
                                         "Check that the file is a complete PNG/JPEG/TIFF image.")
                if img.shape[:2] != (self.info.height, self.info.width):
                    raise RiverFlowError(
                        f"Image {self._files[i]} is {img.shape[1]}x{img.shape[0]} px but the sequence "
                        f"started at {self.info.width}x{self.info.height}; all frames need one size.")
                yield i, img
            return
        cap = self._capture
        position = 0
        wanted = iter(indices)
        target = next(wanted, None)
        while target is not None:
            while position < target:
                if not cap.grab():
                    return
                position += 1
            ok, img = cap.read()
            if not ok or img is None:
                return
            position += 1
            yield target, img
            target = next(wanted, None)


def open_video(path, fps=None):
    """Open a video file, an image folder or the first file of a numbered sequence.

    ``fps``: frames per second of an image sequence (default 25); for a
    video, a positive ``fps`` overrides a container that reports none.
    """
    import cv2

    if not path:
        raise RiverFlowError("No input video given. Choose a video file (mp4/mov/avi/mkv) or an image sequence.")
    if not os.path.exists(path):
        raise RiverFlowError(f"Input video not found: {path}. Check the path.")
    if os.path.isdir(path) or os.path.splitext(path)[1].lower() in IMAGE_EXTENSIONS:
        return _open_sequence(path, fps)
    cap = cv2.VideoCapture(path)
    if not cap.isOpened():
        raise RiverFlowError(
            f"OpenCV cannot open {path} as a video. Check that the file is complete and its codec is "
            "supported (H.264/H.265 in mp4/mov/mkv work with OpenCV's FFmpeg back end), or convert it "
            "with: ffmpeg -i input -c:v libx264 output.mp4")
    ok, first = cap.read()
    if not ok or first is None:
        cap.release()
        raise RiverFlowError(f"{path} holds no decodable frame (empty or damaged video). "
                             "Check the file, or re-encode it with ffmpeg.")
    # Reopening is the reliable way back to frame 0 for every back end.
    cap.release()
    cap = cv2.VideoCapture(path)
    container_fps = cap.get(cv2.CAP_PROP_FPS) or 0.0
    if not container_fps > 0 or container_fps > 1000:
        if fps and fps > 0:
            container_fps = float(fps)
        else:
            cap.release()
            raise RiverFlowError(
                f"{path} does not state its frame rate (OpenCV reads {container_fps}). Give the "
                "frame rate of the recording in the FPS parameter.")
    count = int(round(cap.get(cv2.CAP_PROP_FRAME_COUNT) or 0))
    if count <= 0:
        count = _count_frames(path)
    info = VideoInfo(path=path, name=os.path.basename(path), width=first.shape[1], height=first.shape[0],
                     fps=float(container_fps), frame_count=count, is_sequence=False)
    return VideoSource(info, capture=cap)


def _count_frames(path):
    import cv2

    cap = cv2.VideoCapture(path)
    n = 0
    while cap.grab():
        n += 1
    cap.release()
    return n


def _open_sequence(path, fps):
    import cv2

    if os.path.isdir(path):
        names = sorted((f for f in os.listdir(path) if os.path.splitext(f)[1].lower() in IMAGE_EXTENSIONS),
                       key=_natural_key)
        files = [os.path.join(path, f) for f in names]
        if not files:
            raise RiverFlowError(f"Folder {path} holds no images ({', '.join(IMAGE_EXTENSIONS)}). "
                                 "Point INPUT at a video file or at a folder of numbered frames.")
        name = os.path.basename(os.path.normpath(path))
    else:
        folder, base = os.path.split(os.path.abspath(path))
        m = re.match(r"^(.*?)(\d+)(\.[^.]+)$", base)
        if not m:
            files = [os.path.abspath(path)]
        else:
            prefix, digits, ext = m.groups()
            pattern = re.compile(r"^" + re.escape(prefix) + r"(\d+)" + re.escape(ext) + r"$")
            numbered = {}
            for f in os.listdir(folder):
                mm = pattern.match(f)
                if mm:
                    numbered[int(mm.group(1))] = os.path.join(folder, f)
            # The sequence runs from the chosen file while the numbers are consecutive.
            files = []
            k = int(digits)
            while k in numbered:
                files.append(numbered[k])
                k += 1
        name = os.path.basename(files[0])
    first = cv2.imread(files[0], cv2.IMREAD_COLOR)
    if first is None:
        raise RiverFlowError(f"Cannot read image {files[0]}. Check that it is a complete PNG/JPEG/TIFF image.")
    rate = float(fps) if fps and fps > 0 else DEFAULT_SEQUENCE_FPS
    info = VideoInfo(path=path, name=name, width=first.shape[1], height=first.shape[0], fps=rate,
                     frame_count=len(files), is_sequence=True)
    return VideoSource(info, files=files)


def to_gray(frame):
    """BGR uint8 -> gray uint8 (ITU-R 601 weights, as OpenCV)."""
    import cv2

    return frame if frame.ndim == 2 else cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY)


def write_video(path, frames, fps):
    """Write BGR frames to a lossless-enough video (tests, demos): MJPG in .avi, mp4v in .mp4."""
    import cv2

    out = None
    for f in frames:
        if out is None:
            h, w = f.shape[:2]
            fourcc = cv2.VideoWriter_fourcc(*("mp4v" if path.lower().endswith(".mp4") else "MJPG"))
            out = cv2.VideoWriter(path, fourcc, float(fps), (w, h))
            if not out.isOpened():
                raise RiverFlowError(f"OpenCV cannot write the video {path}.")
        out.write(np.ascontiguousarray(f if f.ndim == 3 else np.repeat(f[..., None], 3, axis=2)))
    if out is None:
        raise RiverFlowError("No frames to write.")
    out.release()
    return path
