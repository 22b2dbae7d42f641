"""Reading UAV footage: video files (OpenCV / FFmpeg) and numbered image sequences.

One interface for both, :func:`open_video`, which yields frames as BGR
``uint8`` arrays (OpenCV order) together with their index in the source.

Frame rate: ``fps`` is always the rate of the *original* recording (the
video, or the camera that shot the image sequence). Given, it overrides a
video container's rate; a container without a usable rate needs it; image
sequences carry none, so they need it too. Nothing is assumed. An image
sequence whose numbering advances by ``n`` (every n-th frame extracted:
0, 2, 4, ...) holds frames ``n / fps`` seconds apart.
"""

import dataclasses
import os
import re

import numpy as np

from .errors import RiverFlowError

VIDEO_EXTENSIONS = (".mp4", ".mov", ".avi", ".mkv", ".m4v", ".mts", ".mpg", ".mpeg", ".wmv", ".webm")
IMAGE_EXTENSIONS = (".png", ".jpg", ".jpeg", ".tif", ".tiff", ".bmp")
#: container rates above this are taken as unusable (some muxers write 90000, the timebase)
MAX_PLAUSIBLE_FPS = 1000.0
#: how to find a clip's frame rate, for the messages
FPS_HINT = ("Find the recording's frame rate with: ffprobe -v error -select_streams v:0 -show_entries "
            "stream=r_frame_rate,avg_frame_rate <file> (or in the camera's video settings, e.g. 29.97, 30, "
            "50, 59.94) and give it as FPS.")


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
    #: rate of the original recording (container or FPS), frames/s
    recording_fps: float = 0.0
    #: an image sequence's numbering step (every n-th recorded frame); 1 for videos
    numbering_step: int = 1
    #: numbers of a sequence's files (None for videos)
    numbers: list = None
    #: numbers missing from a sequence's numbering (gaps)
    missing_numbers: list = dataclasses.field(default_factory=list)
    #: what the caller should log about the frame rate and the numbering
    notes: list = dataclasses.field(default_factory=list)

    def frame_time(self, index):
        """Seconds from the first frame of the source to frame ``index`` (sequences: by their numbering)."""
        if self.numbers is not None and self.recording_fps > 0:
            return (self.numbers[index] - self.numbers[0]) / self.recording_fps
        return index / self.fps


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


def open_video(path, fps=None, single_image=False):
    """Open a video file, an image folder, the first file of a numbered sequence, or a list of images.

    ``path``: a video; a folder of images; one image of a numbered sequence
    (the sequence runs from it, any zero padding, any step in the numbering);
    or several image files separated by ``;`` (or ``,``).
    ``fps``: frame rate of the original recording; overrides a video
    container's rate; required for image sequences and for clips whose
    container states no usable rate. ``single_image``: accept a sequence of one image (one frame
    to look at, riverflow:extractframe); velocities need two, so georeferencing refuses it.
    """
    import cv2

    if not path:
        raise RiverFlowError("No input video given. Choose a video file (mp4/mov/avi/mkv) or an image sequence.")
    files = _listed_files(path)
    if files is not None:
        return _open_sequence(path, fps, files=files, single_image=single_image)
    if not os.path.exists(path):
        raise RiverFlowError(f"Input video not found: {path}. Check the path.")
    if os.path.isdir(path) or os.path.splitext(path)[1].lower() in IMAGE_EXTENSIONS:
        return _open_sequence(path, fps, single_image=single_image)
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
    container_fps = float(cap.get(cv2.CAP_PROP_FPS) or 0.0)
    usable = container_fps > 0 and container_fps <= MAX_PLAUSIBLE_FPS  # NaN is not usable either
    notes = []
    if fps is not None and fps > 0:
        rate = float(fps)
        if not usable:
            notes.append(f"{os.path.basename(path)} states no usable frame rate (OpenCV reads "
                         f"{container_fps:g}); FPS {rate:g} is used.")
        elif abs(rate - container_fps) > 1e-6 * rate:
            notes.append(f"FPS {rate:g} overrides the frame rate {container_fps:g} that "
                         f"{os.path.basename(path)} states.")
    elif usable:
        rate = container_fps
    else:
        cap.release()
        raise RiverFlowError(
            f"{path} does not state a usable frame rate (OpenCV reads {container_fps:g} frames/s), and no FPS "
            f"was given; RiverFlow does not guess it, because every velocity scales with it. {FPS_HINT}")
    count = int(round(cap.get(cv2.CAP_PROP_FRAME_COUNT) or 0))
    if count <= 0:
        count = _count_frames(path)
    info = VideoInfo(path=path, name=os.path.basename(path), width=first.shape[1], height=first.shape[0],
                     fps=rate, frame_count=count, is_sequence=False, recording_fps=rate, notes=notes)
    return VideoSource(info, capture=cap)


def _count_frames(path):
    import cv2

    cap = cv2.VideoCapture(path)
    n = 0
    while cap.grab():
        n += 1
    cap.release()
    return n


_NUMBERED = re.compile(r"^(.*?)(\d+)(\.[^.]+)$")


def _listed_files(path):
    """The files of an INPUT that lists several images (``a.png;b.png`` or ``a.png,b.png``), else None."""
    text = str(path).strip()
    if os.path.exists(text):
        return None
    for sep in (";", ","):
        if sep in text:
            parts = [p.strip().strip('"') for p in text.split(sep) if p.strip()]
            if len(parts) > 1:
                missing = [p for p in parts if not os.path.isfile(p)]
                if len(missing) == len(parts):
                    return None  # one path that does not exist, not a list
                if missing:
                    raise RiverFlowError(
                        f"INPUT lists {len(parts)} files but {len(missing)} do not exist, e.g. {missing[0]}. "
                        "Check the paths (separate them with ';').")
                odd = [p for p in parts if os.path.splitext(p)[1].lower() not in IMAGE_EXTENSIONS]
                if odd:
                    raise RiverFlowError(
                        f"INPUT lists several files but {odd[0]} is not an image "
                        f"({', '.join(IMAGE_EXTENSIONS)}). A list must name the images of one sequence; "
                        "give a video on its own.")
                return parts
    return None


def _sequence_numbers(files):
    """Numbers of ``files`` (the last digit run of each name), or None where a name has none."""
    numbers = []
    for f in files:
        m = _NUMBERED.match(os.path.basename(f))
        if not m:
            return None
        numbers.append(int(m.group(2)))
    return numbers


def _open_sequence(path, fps, files=None, single_image=False):
    if files is not None:
        files = sorted((os.path.abspath(f) for f in files), key=lambda f: _natural_key(os.path.basename(f)))
        name = os.path.basename(files[0])
        what = "The listed images"
    elif os.path.isdir(path):
        names = sorted((f for f in os.listdir(path) if os.path.splitext(f)[1].lower() in IMAGE_EXTENSIONS),
                       key=_natural_key)
        files = [os.path.join(path, f) for f in names]
        if not files:
            raise RiverFlowError(f"Folder {path} holds no images ({', '.join(IMAGE_EXTENSIONS)}). "
                                 "Point INPUT at a video file or at a folder of numbered frames.")
        name = os.path.basename(os.path.normpath(path))
        what = f"Folder {path}"
    else:
        folder, base = os.path.split(os.path.abspath(path))
        m = _NUMBERED.match(base)
        if not m:
            files = [os.path.abspath(path)]
        else:
            prefix, digits, ext = m.groups()
            pattern = re.compile(r"^" + re.escape(prefix) + r"(\d+)" + re.escape(ext) + r"$")
            numbered = {}
            for f in os.listdir(folder):
                mm = pattern.match(f)
                if mm and int(mm.group(1)) >= int(digits):
                    # the sequence runs from the chosen file on, whatever the padding or the step
                    numbered.setdefault(int(mm.group(1)), os.path.join(folder, f))
            files = [numbered[k] for k in sorted(numbered)]
        name = os.path.basename(files[0])
        what = f"The sequence from {base}"
    if len(files) < 2 and not single_image:
        raise RiverFlowError(
            f"{what} holds a single image ({os.path.basename(files[0])}): one frame gives no velocity. "
            "Give the folder or the first file of the numbered frames, a list of images, or the video.")
    width, height = _check_one_size(files)
    numbers = _sequence_numbers(files)
    if numbers is not None and len(set(numbers)) < len(numbers):
        numbers = None  # e.g. a.png and b.png numbered alike in a mixed folder: order only
    step, missing, notes = 1, [], []
    if numbers is not None:
        diffs = np.diff(numbers)
        step = int(np.gcd.reduce(diffs)) if len(diffs) else 1
        expected = set(range(numbers[0], numbers[-1] + 1, step))
        missing = sorted(expected - set(numbers))
    if not (fps is not None and fps > 0):
        raise RiverFlowError(
            f"{what} is an image sequence ({len(files)} images), which carries no frame rate: give FPS, the "
            "frame rate of the original video or camera (the images' time step is FPS divided by the step "
            f"of their numbering). {FPS_HINT.replace('<file>', 'the original video')}")
    recording = float(fps)
    rate = recording / step
    if step > 1:
        notes.append(f"Image sequence numbered in steps of {step} ({', '.join(os.path.basename(f) for f in files[:3])}"
                     f", ...): every {step}th frame of the {recording:g} frames/s recording, so "
                     f"{rate:g} frames/s of sequence frames.")
    if missing:
        shown = ", ".join(map(str, missing[:10])) + (" ..." if len(missing) > 10 else "")
        notes.append(f"Gap(s) in the numbering of {name}: {len(missing)} frame number(s) missing ({shown}). "
                     "Frame times follow the numbering, but a velocity window across a gap spans a longer "
                     "time: choose START_FRAME / END_FRAME inside one run of frames, or re-extract the "
                     "missing ones.")
    info = VideoInfo(path=path, name=name, width=width, height=height, fps=rate, frame_count=len(files),
                     is_sequence=True, recording_fps=recording, numbering_step=step, numbers=numbers,
                     missing_numbers=missing, notes=notes)
    return VideoSource(info, files=files)


def _check_one_size(files):
    """(width, height) shared by all ``files``; a file of another size is refused by name.

    Sizes come from the file headers (GDAL), so the check costs milliseconds per image.
    """
    import cv2
    from osgeo import gdal

    sizes = []
    gdal.PushErrorHandler("CPLQuietErrorHandler")
    try:
        for f in files:
            try:
                ds = gdal.Open(f)
            except RuntimeError:  # GDAL with exceptions on: a file it cannot read
                ds = None
            sizes.append(None if ds is None else (ds.RasterXSize, ds.RasterYSize))
            ds = None
    finally:
        gdal.PopErrorHandler()
    # the frame size as frames() will read it (OpenCV applies a JPEG's EXIF orientation, GDAL does not)
    first = cv2.imread(files[0], cv2.IMREAD_COLOR)
    if first is None:
        raise RiverFlowError(f"Cannot read image {files[0]}. Check that it is a complete PNG/JPEG/TIFF image.")
    reference = sizes[0] or (first.shape[1], first.shape[0])
    for f, size in zip(files, sizes):
        if size is not None and size != reference:
            raise RiverFlowError(
                f"Image {f} is {size[0]}x{size[1]} px but {os.path.basename(files[0])} is "
                f"{reference[0]}x{reference[1]} px; all frames of a sequence need one size. Remove or "
                "re-export that image (or keep the sequence's images in their own folder).")
    return first.shape[1], first.shape[0]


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
