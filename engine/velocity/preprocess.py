"""Pre-processing practitioners rely on before any velocimetry.

* Background subtraction: the temporal median (or mean) of the stack is what
  does not move: the river bed seen through clear shallow water, fixed glare,
  bank texture. Left in, it matches itself at zero displacement and pulls the
  velocities towards zero; subtracting it leaves the moving surface pattern.
* Local contrast normalisation: ``(I - local mean) / local std`` equalises
  shaded and sunlit parts of the reach so that every part of the surface
  weighs the same in the matching.

All methods then see frames in the 0..255 range ``models.inference`` expects.
"""

import functools

import numpy as np

BACKGROUNDS = ("none", "mean", "median")

#: frames sampled (evenly over the stack) for the temporal background
BACKGROUND_FRAMES = 60

#: the networks remove the temporal median only where the surface pattern travels at least this far over
#: the stack (px). The median is then the static layer alone (bed, fixed glare, standing waves), which
#: otherwise pulls a network's reading towards zero (Navizence: 0.86 of the classical methods on raw
#: frames, 0.94 with the median removed, weighted cell by cell by the local motion,
#: run._background_weight). On shorter clips the median still holds a blurred copy of the moving
#: pattern, and frames minus that copy are a pattern the networks never saw: on the held-out 1 s clips
#: (6-29 px of travel) MF-RAFT read 1.0-2.5 x the truth, on 4 s clips (60 and 115 px) 0.99 with the
#: median everywhere, 0.96-1.01 with it weighted by the local motion (benchmarks/results/heldout_long.md).
NETWORK_BACKGROUND_MIN_TRAVEL_PX = 48.0
#: below this many stack frames the background still contains the moving pattern (warned about)
BACKGROUND_MIN_FRAMES = 30

#: Gaussian sigma (px) of the local mean / std of the contrast normalisation
CONTRAST_SIGMA = 12.0

#: grey level per local standard deviation after normalisation (128 +- 3 sigma fits 0..255)
CONTRAST_GAIN = 40.0


def background_frames(frame_count, limit=BACKGROUND_FRAMES):
    """Stack frames used for the temporal background: evenly spread, at most ``limit``."""
    return np.unique(np.linspace(0, frame_count - 1, min(frame_count, limit)).round().astype(int))


def temporal_background(frames, method):
    """Per-pixel temporal median or mean of ``frames`` (k, h, w); None for ``none``."""
    if method == "none":
        return None
    if method not in BACKGROUNDS:
        raise ValueError(f"background must be one of {BACKGROUNDS}, got {method!r}")
    frames = np.asarray(frames, dtype=np.float32)
    return np.median(frames, axis=0) if method == "median" else frames.mean(axis=0)


def normalise_contrast(image, invalid=None, sigma=CONTRAST_SIGMA):
    """``(I - local mean) / local std`` with Gaussian windows; invalid pixels do not count."""
    import cv2

    image = np.asarray(image, dtype=np.float32)
    weight = np.ones_like(image) if invalid is None else (~invalid).astype(np.float32)
    img = image * weight
    ksize = (0, 0)
    # without invalid pixels the weight is all ones: its blur is the same for every frame of the shape
    wsum = _ones_blur(image.shape, float(sigma)) if invalid is None else cv2.GaussianBlur(weight, ksize, sigma) + 1e-6
    mean = cv2.GaussianBlur(img, ksize, sigma) / wsum
    sq = cv2.GaussianBlur(img * img, ksize, sigma) / wsum
    std = np.sqrt(np.maximum(sq - mean * mean, 0.0))
    # a floor on the std keeps texture-less water from being blown up into noise
    floor = max(1.0, 0.1 * float(np.median(std[weight > 0]))) if (weight > 0).any() else 1.0
    return (image - mean) / np.maximum(std, floor)


@functools.lru_cache(maxsize=4)
def _ones_blur(shape, sigma):
    import cv2

    out = cv2.GaussianBlur(np.ones(shape, dtype=np.float32), (0, 0), sigma) + 1e-6
    out.flags.writeable = False
    return out


def prepare_window(frames, background=None, contrast=True, invalid=None):
    """Frames (N, h, w) of one window ready for a method: float32 in 0..255.

    Invalid pixels (nodata in any frame) are set to the neutral grey 128 so
    that they carry no texture into the matching.
    """
    frames = np.asarray(frames, dtype=np.float32)
    out = np.empty_like(frames)
    for k, frame in enumerate(frames):
        f = frame - background if background is not None else frame
        if contrast:
            f = 128.0 + CONTRAST_GAIN * normalise_contrast(f, invalid)
        elif background is not None:
            f = 128.0 + f
        out[k] = f
    np.clip(out, 0.0, 255.0, out=out)
    if invalid is not None:
        out[:, invalid] = 128.0
    return out
