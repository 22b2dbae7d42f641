"""Time windows over a frame stack and their robust average.

A window is ``SEQUENCE_LENGTH`` stack frames spaced ``FRAME_STRIDE`` frames
apart (frames ``s, s+stride, ..., s+(N-1)*stride``); every method turns one
window into one displacement field in pixels per stride (paper Eq. 2: under a
stationary flow the displacement between consecutive frames of a window is the
same, so a window yields one field). Windows slide through the whole stack;
the output is the per-pixel median over windows, which is robust to the few
windows spoilt by glare, a gust of wind or a passing shadow.
"""

import warnings

import numpy as np

from ..errors import RiverFlowError


def frames_needed(sequence_length, stride):
    """Stack frames one window spans: the first plus ``N-1`` strides."""
    return 1 + (int(sequence_length) - 1) * int(stride)


def time_windows(frame_count, sequence_length, stride, step=0):
    """The stack frame indices of every window, as tuples.

    ``step`` is how many stack frames the next window starts after the last;
    0 means ``(N-1)*stride``: consecutive windows share only their end frame,
    so no frame pair is counted twice and the windows are as independent as the
    stack allows.
    """
    n, stride = int(sequence_length), int(stride)
    if n < 2:
        raise RiverFlowError(f"SEQUENCE_LENGTH is {n}; a window needs at least 2 frames to show motion.")
    if stride < 1:
        raise RiverFlowError(f"FRAME_STRIDE is {stride}; give a whole number of stack frames, 1 or more.")
    need = frames_needed(n, stride)
    if frame_count < need:
        raise RiverFlowError(
            f"The frame stack has {frame_count} frames, but one window of SEQUENCE_LENGTH={n} frames spaced "
            f"FRAME_STRIDE={stride} frames apart needs {need} frames (1 + ({n}-1) x {stride}). Use a smaller "
            "FRAME_STRIDE or SEQUENCE_LENGTH, or georeference more of the video (END_FRAME, FRAME_STEP=1).")
    step = int(step) if step and step > 0 else (n - 1) * stride
    return [tuple(s + k * stride for k in range(n)) for s in range(0, frame_count - need + 1, step)]


def time_step(stride, fps):
    """dT in seconds between the frames of a window: ``stride / fps``."""
    if not fps or fps <= 0:
        raise RiverFlowError(f"The frame rate must be positive, got {fps}. Give FPS (frames per second of the stack).")
    return float(stride) / float(fps)


def pixels_to_velocity(dx, dy, resolution, dt):
    """Paper Eq. 3 / Eq. 10 with INTERFACE signs: ``u = dx*R/dT`` (east),
    ``v = -dy*R/dT`` (north; image rows grow southwards on a north-up raster)."""
    scale = float(resolution) / float(dt)
    return np.asarray(dx) * scale, -np.asarray(dy) * scale


def combine_windows(flows):
    """Robust time average of per-window displacement fields.

    ``flows``: array (windows, 2, h, w), NaN where a window has no estimate.
    Returns ``(dx, dy, speed_std, valid_fraction)``: the per-pixel median of
    each component over windows, the standard deviation of the speed over
    windows (NaN where fewer than two windows are valid: one window says
    nothing about the spread) and the share of windows that gave an estimate.
    """
    flows = np.asarray(flows, dtype=np.float32)
    if flows.ndim != 4 or flows.shape[1] != 2:
        raise ValueError(f"flows must be (windows, 2, h, w), got {flows.shape}")
    valid = np.isfinite(flows[:, 0]) & np.isfinite(flows[:, 1])
    count = valid.sum(axis=0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN pixels stay NaN
        dx = np.nanmedian(np.where(valid, flows[:, 0], np.nan), axis=0)
        dy = np.nanmedian(np.where(valid, flows[:, 1], np.nan), axis=0)
        speed = np.where(valid, np.hypot(flows[:, 0], flows[:, 1]), np.nan)
        std = np.nanstd(speed, axis=0)
    std = np.where(count >= 2, std, np.nan)
    return dx, dy, std, count / float(flows.shape[0])
