"""The motion check: how far the water surface moves, measured before any method runs.

Every method reads some displacements per stride better than others: the
networks a few pixels inside what they were trained on (about 3 px per stride
of the stack for the bundled weights, measured), DIS and Farneback a few pixels, LSPIV a good share of its
search area. And every method can follow the wrong thing: the river bed seen
through calm clear water, fixed glare, or what the background subtraction and
the stabilisation left, none of which moves with the water.

A quick DIS probe over the wettest tile of the stack tells the two apart.
Real surface motion grows in proportion to the stride; a lock onto something
static does not. The probe measures the median displacement on frame pairs
at two strides, the second twice the first (:class:`MotionProbe`):

* both grow together (``scaling`` near 1): the per-frame motion is the
  longer stride's reading over its stride;
* the longer stride reads *more* than twice the shorter one (``scaling``
  above 1): something static pulls the readings towards zero, by a share
  that falls as the stride grows (the ``pull``, in px at the short stride);
  the per-frame motion is the longer stride's reading over its stride, a
  slight under-estimate then. On the calm survey of issue 23 (0.015 m/px,
  about 0.55 px per frame) DIS after the median background read 0.59 of the
  truth at stride 5 and 0.86 at stride 10; the probe's two strides aim at
  about 3 and 6 px;
* the longer stride reads hardly more (``scaling`` well below 1): what the
  probe follows does not move with the water, or changes faster than the
  stride; no stride can be trusted from it.

``FRAME_STRIDE 0`` (auto) chooses, per method, the whole stride that puts the
motion nearest what the method reads best, long enough that the pull costs
under a tenth of the displacement, within what the method can measure and
what the stack allows (two windows at least where it can). After the run the
method's own median displacement is compared with the probe's
(``run.motion_messages``), for every method, with the stride given or chosen.
"""

import math

import numpy as np

from ..errors import RiverFlowError
from . import preprocess
from .texture import texture_grain
from .tiling import plan_tiles

#: probe: pairs spread over the stack, on one tile of at most this size (px)
PROBE_PAIRS = 5
PROBE_TILE = 512
#: below this median displacement per frame (px) the probe found no motion to scale a stride by
PROBE_MIN_MOTION = 0.02
#: the shorter of the probe's two strides aims at this displacement (px), the longer at twice it: far enough
#: that a static pull weighs little, near enough that the surface pattern has not changed
PROBE_TARGET = 3.0
#: the probe subtracts the temporal median only where the surface pattern travels this far over the stack
#: (px): about three times the size of foam patches and ripples, as for the networks' adaptation
PROBE_MIN_TRAVEL_PX = 16.0
#: scaling of the displacement with the stride inside which the motion counts as proportional
SCALING_TOLERANCE = 0.15
#: a pull that costs more than this share of the displacement at the chosen stride is avoided / warned about
PULL_LIMIT = 0.10
#: the fast water of the probe: this percentile of the displacement over its water. FRAME_STRIDE auto keeps
#: it within what the method reads well, as well as bringing the median near the method's target
FAST_PERCENTILE = 90
#: a probe on the frames as they are (no temporal background: the clip is too short) whose reading grows
#: this much faster than the stride is itself pulled low by something static, and its surface motion is
#: too low: against the truth of the held-out surveys it read 1.5-7 % low at scalings of 1.009-1.019 and
#: 4-30 % low at 1.028-1.162 (benchmarks/results/motion_probe.md)
PULLED_SCALING = 1.02


class ProbeTile:
    """The probe's tile of a stack: its water, its temporal background, DIS readings at any stride."""

    def __init__(self, stack, mask, nodata, read_frames):
        from .classical import dis_window

        self._dis = dis_window
        tiles = plan_tiles(stack.grid.shape, PROBE_TILE, 0, mask)
        if not tiles:
            raise RiverFlowError("The water MASK covers no cell of the stack; give a MASK over the river.")
        if mask is not None:
            self.tile = max(tiles, key=lambda t: int(mask[t.slices].sum()))
            self.water = mask[self.tile.slices]
        else:
            self.tile, self.water = tiles[len(tiles) // 2], None
        self.stack, self.nodata, self._read = stack, nodata, read_frames
        #: stride -> the FAST_PERCENTILE of the DIS displacement over the water (px per stride)
        self.fast = {}
        frames, _ = read_frames(stack, preprocess.background_frames(stack.frame_count), self.tile, None)
        self.background = preprocess.temporal_background(frames, "median")
        #: the surface texture's grain (px, ``texture.texture_grain``): NETWORK_SCALE auto reads it
        self.grain = texture_grain(frames, self.background, self.water)
        del frames
        # The median of a stack over which the surface pattern travels little still holds that pattern:
        # subtracted, it would pull the probe itself towards zero. Such stacks are probed as they are.
        travel = self.displacement(1) * (stack.frame_count - 1)
        if stack.frame_count < preprocess.BACKGROUND_MIN_FRAMES or not travel >= PROBE_MIN_TRAVEL_PX:
            self.background = None
        #: the probe reads the frames as they are, static bed and glare included
        self.raw = self.background is None

    def displacement(self, stride):
        """Median DIS displacement (px per ``stride`` stack frames) over the water; NaN where none.

        The FAST_PERCENTILE of the displacement at that stride is kept in ``fast[stride]``."""
        count = self.stack.frame_count
        if stride < 1 or stride > count - 1:
            return math.nan
        starts = np.unique(np.linspace(0, count - 1 - stride, min(PROBE_PAIRS, count - stride)).astype(int))
        found, fast = [], []
        for k in starts:
            pair, invalid = self._read(self.stack, (int(k), int(k) + stride), self.tile, self.nodata)
            prepared = preprocess.prepare_window(pair, self.background, True, invalid if invalid.any() else None)
            flow = self._dis(prepared)
            d = np.hypot(flow[0], flow[1])
            keep = ~invalid if self.water is None else (self.water & ~invalid)
            if keep.any():
                found.append(float(np.median(d[keep])))
                fast.append(float(np.percentile(d[keep], FAST_PERCENTILE)))
        self.fast[int(stride)] = float(np.median(fast)) if fast else math.nan
        return float(np.median(found)) if found else math.nan


def probe_displacement(stack, mask, nodata, read_frames, stride=1):
    """Median DIS displacement (px per ``stride`` stack frames) over the water of the wettest tile."""
    return ProbeTile(stack, mask, nodata, read_frames).displacement(stride) / stride


class MotionProbe:
    """DIS readings over the probe's water (median px per stride): two strides, the longer twice the
    shorter, and any further stride asked for (:meth:`reading`)."""

    def __init__(self, tile, strides, displacements):
        self._tile = tile
        self.strides = tuple(strides)
        self.displacements = tuple(displacements)
        self._readings = dict(zip(self.strides, self.displacements))

    @property
    def slices(self):
        """The probe's tile (numpy slices on the stack grid)."""
        return self._tile.tile.slices

    @property
    def water(self):
        """The probe tile's water (bool array), or None: all of it."""
        return self._tile.water

    def reading(self, stride):
        """The DIS reading at ``stride`` (px per stride), measured once."""
        stride = int(stride)
        if stride not in self._readings:
            self._readings[stride] = self._tile.displacement(stride)
        return self._readings[stride]

    @property
    def grain(self):
        """The surface texture's grain over the probe's water (px; NaN where it could not be measured)."""
        return getattr(self._tile, "grain", math.nan)  # (a tile stand-in of the tests may not measure it)

    @property
    def found_motion(self):
        short, long_ = self.displacements
        return bool(np.isfinite(short) and np.isfinite(long_) and long_ / self.strides[1] >= PROBE_MIN_MOTION
                    and short > 0)

    @property
    def scaling(self):
        """(reading at the long stride / at the short one) / (long stride / short one): 1 for real motion."""
        if not self.found_motion:
            return math.nan
        return (self.displacements[1] / self.displacements[0]) / (self.strides[1] / self.strides[0])

    @property
    def frozen(self):
        """The displacement hardly grows with the stride: the probe followed something that does not move."""
        return self.found_motion and self.scaling < 1.0 - SCALING_TOLERANCE

    @property
    def per_frame(self):
        """The surface's motion (px per stack frame), from the longer stride: a static pull weighs least there."""
        if not self.found_motion:
            return math.nan
        return self.displacements[1] / self.strides[1]

    @property
    def fast_per_frame(self):
        """The fast water's motion (px per stack frame, the FAST_PERCENTILE at the longer stride); NaN where
        it was not measured."""
        fast = getattr(self._tile, "fast", {}).get(self.strides[1], math.nan)  # (test stand-ins have none)
        if not self.found_motion or not np.isfinite(fast):
            return math.nan
        return fast / self.strides[1]

    @property
    def raw_frames(self):
        """The probe read the frames as they are: the clip was too short for a temporal background."""
        return bool(getattr(self._tile, "raw", False))  # (test stand-ins say so, or remove a background)

    @property
    def pulled(self):
        """The probe read the frames as they are and its reading grew faster than the stride
        (PULLED_SCALING): something static pulls it, so the surface moves faster than it says."""
        return self.raw_frames and self.found_motion and self.scaling > PULLED_SCALING

    def expected(self, stride):
        """The surface's displacement at ``stride`` (px)."""
        return self.per_frame * stride

    def pull_share(self, stride):
        """Share of the surface's displacement at ``stride`` missing from DIS's reading there (0: none)."""
        expected = self.expected(stride)
        if not expected > 0:
            return math.nan
        return max(0.0, 1.0 - self.reading(stride) / expected)

    def describe(self):
        return ", ".join(f"stride {k}: {d:.2f} px" for k, d in sorted(self._readings.items()))


def probe_motion(stack, mask, nodata, read_frames):
    """The motion check's probe, or None for a stack too short for two strides (3 frames)."""
    if stack.frame_count < 3:
        return None
    tile = ProbeTile(stack, mask, nodata, read_frames)
    rough = tile.displacement(1)
    longest_short = (stack.frame_count - 1) // 2
    if np.isfinite(rough) and rough >= PROBE_MIN_MOTION:
        short = int(min(max(1, round(PROBE_TARGET / rough)), longest_short))
    else:
        short = longest_short
    readings = (rough if short == 1 else tile.displacement(short), tile.displacement(2 * short))
    return MotionProbe(tile, (short, 2 * short), readings)


def largest_stride(frame_count, sequence_length):
    """The longest stride that leaves two windows (one where even that is impossible)."""
    n = int(sequence_length)
    if (int(frame_count) - 1) // (n - 1) < 1:
        raise RiverFlowError(f"FRAME_STRIDE 0 (auto): the stack has {frame_count} frames, too few for one window "
                             f"of {n} frames. Georeference more of the video.")
    return max(1, (int(frame_count) - 1) // n)  # two windows one stride apart: 1 + n x stride frames


def choose_stride(probe, target, frame_count, sequence_length, largest_displacement):
    """FRAME_STRIDE 0: the stride for the probed motion, and the reason in words.

    Nearest ``target`` px per stride, but no longer than keeps the fast water (the probe's
    FAST_PERCENTILE) within ``largest_displacement`` px; then, while DIS reads more than PULL_LIMIT
    less than the surface's motion at that stride (something static pulls it down), half as long
    again, as long as the displacement stays within ``largest_displacement`` px and the stack leaves
    two windows.
    """
    largest = largest_stride(frame_count, sequence_length)
    per_frame = probe.per_frame
    stride = int(min(max(1, round(target / per_frame)), largest))
    reason = f"about {target:g} px per stride, what the method reads best"
    fast = probe.fast_per_frame
    if np.isfinite(fast) and fast > 0 and stride > 1 and stride * fast > largest_displacement:
        # On real white water (Navizence: the probe reads 1.05 px per frame median, 2.3 px in its fastest
        # tenth) the bundled network read the fast water 0.94 of the classical methods at stride 3, where that
        # tenth moved about 7 px, beyond the 5.3 px it reads well at NETWORK_SCALE 1.5; at stride 2, 0.97-0.99.
        capped = max(1, int(largest_displacement // fast))
        if capped < stride:
            stride = capped
            reason = (f"shorter than the median's {target:g} px would ask: the fastest "
                      f"{100 - FAST_PERCENTILE} % of the water moves about {fast * stride:.1f} px per stride "
                      f"here, and the method reads up to {largest_displacement:.1f} px well")
    first_pull = probe.pull_share(stride)
    lengthened = False
    # (the pull is a share of the median's displacement, so the lengthening is bounded by the median's)
    while probe.pull_share(stride) > PULL_LIMIT:
        longer = max(stride + 1, int(math.ceil(1.5 * stride)))
        if longer > largest or longer * per_frame > largest_displacement:
            break
        stride, lengthened = longer, True
    if lengthened:
        reason = (f"longer than the {int(min(max(1, round(target / per_frame)), largest))} that would give "
                  f"{target:g} px: there the probe read {100 * first_pull:.0f} % less than the surface's motion "
                  "(something static pulled it down), at this stride "
                  f"{100 * probe.pull_share(stride):.0f} %")
    if round(target / per_frame) > largest:
        reason += f"; {largest} is the longest stride that leaves two windows in the stack"
    return stride, reason
