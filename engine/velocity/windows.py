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


def nanmedian_over_windows(a):
    """``np.nanmedian(a, axis=0)``, bit for bit (a zero median of windows holding both -0.0 and 0.0
    may differ in its sign: they sort as equals), about 3x faster (tests/test_velocity.py).

    NumPy takes the median of so few values (a stack's windows) through a masked array; here one
    sort along the windows (NaN sorts last) and the middle one or two of each cell's non-NaN values,
    averaged as NumPy averages them: ``(low + high) / 2`` in the array's precision. NaN where a cell
    has no value. On 24 windows of 2 x 384 x 512 float32: 1.06 s against 0.31 s.
    """
    a = np.asarray(a)
    if a.shape[0] == 0:
        return np.full(a.shape[1:], np.nan, dtype=a.dtype)
    ordered = np.sort(a, axis=0)
    count = np.count_nonzero(~np.isnan(a), axis=0)
    half = count // 2
    low = np.take_along_axis(ordered, np.maximum(half - 1 + (count & 1), 0)[None], axis=0)[0]
    high = np.take_along_axis(ordered, np.minimum(half, a.shape[0] - 1)[None], axis=0)[0]
    with np.errstate(invalid="ignore", over="ignore"):
        median = (low + high) / a.dtype.type(2)
    median[count == 0] = np.nan
    return median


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
    dx = nanmedian_over_windows(np.where(valid, flows[:, 0], np.nan))
    dy = nanmedian_over_windows(np.where(valid, flows[:, 1], np.nan))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN pixels stay NaN
        speed = np.where(valid, np.hypot(flows[:, 0], flows[:, 1]), np.nan)
        std = np.nanstd(speed, axis=0)
    std = np.where(count >= 2, std, np.nan)
    return dx, dy, std, count / float(flows.shape[0])


#: up to this many windows a tile keeps every window's field and takes the exact per-pixel median;
#: beyond it the windows are pooled into this many consecutive groups (see WindowAccumulator)
EXACT_MEDIAN_WINDOWS = 24


class WindowAccumulator:
    """The robust time average of a tile's windows, in memory that does not grow with the stack.

    Up to :data:`EXACT_MEDIAN_WINDOWS` windows: every field is kept and :func:`combine_windows`
    gives the exact per-pixel median. More windows (a long clip): window ``i`` of ``W`` joins group
    ``floor(i G / W)`` of ``G = EXACT_MEDIAN_WINDOWS`` consecutive groups, each holding only a
    NaN-aware running sum; the result is the per-pixel median of the group means ("median of
    means": a spoilt stretch of video, glare or a gust, spoils its own group and the median over
    groups ignores it, as the plain median ignores a spoilt window). The speed spread and the
    valid share are exact over all windows (running sums of the speed and its square, float64).
    Memory: ``G x 2`` float32 tile planes plus five float64 ones, whatever ``W``.

    ``cycle`` > 1 (a network that runs each window in one orientation, in turn): the systematic
    difference between orientations must average out, not be voted out, so the exact path takes the
    median per orientation and averages those, and the pooled path keeps whole cycles in one group.
    """

    def __init__(self, windows, shape, groups=EXACT_MEDIAN_WINDOWS, cycle=1):
        self.windows = int(windows)
        self.shape = tuple(shape)
        self.exact = self.windows <= groups
        self.groups = self.windows if self.exact else int(groups)
        #: windows come in cycles of this many that differ systematically (a network run in one orientation
        #: per window, in turn): the median is then taken per member of the cycle and those are averaged
        self.cycle = max(1, int(cycle))
        self._seen = 0
        if self.exact:
            self._flows = np.full((self.windows, 2) + self.shape, np.nan, dtype=np.float32)
        else:
            self._sum = np.zeros((self.groups, 2) + self.shape, dtype=np.float32)
            self._count = np.zeros((self.groups,) + self.shape, dtype=np.uint16)
            self._speed = np.zeros(self.shape, dtype=np.float64)
            self._speed2 = np.zeros(self.shape, dtype=np.float64)
            self._valid = np.zeros(self.shape, dtype=np.int64)

    def add(self, flow):
        """The next window's field (2, h, w), NaN where it gave none."""
        i = self._seen
        if i >= self.windows:
            raise ValueError(f"more than the {self.windows} windows announced")
        self._seen += 1
        if self.exact:
            self._flows[i] = flow
            return
        ok = np.isfinite(flow[0]) & np.isfinite(flow[1])
        # whole cycles stay in one group, so that every group mean averages the cycle's members
        cycles = -(-self.windows // self.cycle)
        g = min(self.groups - 1, (i // self.cycle) * self.groups // cycles)
        self._sum[g] += np.where(ok, flow, 0.0)
        self._count[g] += ok
        speed = np.where(ok, np.hypot(flow[0], flow[1]), 0.0).astype(np.float64)
        self._speed += speed
        self._speed2 += speed * speed
        self._valid += ok

    def result(self):
        """``(dx, dy, speed_std, valid_fraction)`` as :func:`combine_windows`."""
        if self.exact:
            dx, dy, std, valid = combine_windows(self._flows)
            if self.cycle > 1 and self.windows >= self.cycle:
                dx, dy = _mean_of_member_medians(self._flows, self.cycle)
            return dx, dy, std, valid
        with np.errstate(invalid="ignore", divide="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN pixels stay NaN
            means = np.where(self._count[:, None] > 0, self._sum / np.maximum(self._count[:, None], 1), np.nan)
            dx = nanmedian_over_windows(means[:, 0])
            dy = nanmedian_over_windows(means[:, 1])
            n = self._valid.astype(np.float64)
            mean = self._speed / np.maximum(n, 1)
            std = np.sqrt(np.maximum(self._speed2 / np.maximum(n, 1) - mean * mean, 0.0)).astype(np.float32)
        std = np.where(self._valid >= 2, std, np.nan)
        return dx, dy, std, (self._valid / float(self.windows)).astype(np.float64)


def _mean_of_member_medians(flows, cycle):
    """Per-pixel median over the windows of each member of the cycle (windows k, k + cycle, ...), then the
    NaN-aware mean over the members: robust in time, and unbiased across the members."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN pixels stay NaN
        members = np.stack([nanmedian_over_windows(flows[k::cycle]) for k in range(cycle)])
        mean = np.nanmean(members, axis=0)
    return mean[0], mean[1]
