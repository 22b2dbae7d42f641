"""Accuracy metrics of a velocity field against a reference (paper section 2.7).

Every function works on arrays of vector components and ignores nothing
silently: undefined values (a direction of a zero vector, a percentage of a
zero reference speed) come back as NaN and the summaries count what they
averaged.

Pixel displacements and physical velocities:
  the paper defines EPE (Eq. 9) and AAE (Eq. 11) on pixel displacements per
  frame stride and converts EPE to m/s with Eq. 10. Field points and most
  velocity rasters are in m/s; they can be turned back into pixels only with
  the ground resolution ``R`` (m/px) and frame interval ``dT`` (s) of the
  optical-flow run (:class:`PixelScale`). Without them, Eq. 11 is not
  defined (its +1 terms assume pixel units), and the plain angle between the
  two directions is what a table can show. Every summary says which one it
  holds (:attr:`MetricSummary.aae_kind`).
"""

import dataclasses
import math

import numpy as np

from .. import units
from ..errors import RiverFlowError

#: labels used in tables for the two angular errors
AAE_EQ11 = "AAE, Eq. 11 on pixel displacements (+1 terms)"
PLAIN_ANGLE = "angle between the two flow directions"

#: FL outlier thresholds (KITTI-style, as the paper uses): EPE_px > 3 px and > 5 % of |ref|
FL_PIXELS = 3.0
FL_FRACTION = 0.05

#: slower than this (m/s) a vector has no usable direction
DIRECTION_EPSILON = 1e-9


@dataclasses.dataclass(frozen=True)
class PixelScale:
    """Ground resolution ``R`` (m/px) and frame interval ``dT`` (s) of an optical-flow run.

    ``dT`` is the time between the two frames a displacement spans
    (frame stride / fps), so that ``V = d * R / dT`` (Eq. 3, 10).
    """

    resolution: float
    dt: float
    source: str = ""

    def __post_init__(self):
        if not (self.resolution > 0 and math.isfinite(self.resolution)):
            raise RiverFlowError(f"The ground resolution must be a positive number of m/px, got {self.resolution}.")
        if not (self.dt > 0 and math.isfinite(self.dt)):
            raise RiverFlowError(f"The frame interval must be a positive number of seconds, got {self.dt}.")

    def to_pixels(self, velocity_ms):
        """m/s -> px per frame stride (inverse of Eq. 10)."""
        return units.ms_to_pixels(velocity_ms, self.resolution, self.dt)

    def to_ms(self, pixels):
        """px per frame stride -> m/s (Eq. 10)."""
        return units.pixels_to_ms(pixels, self.resolution, self.dt)


# --------------------------------------------------------------------------
# Per-vector metrics
# --------------------------------------------------------------------------

def epe_px(up, vp, ur, vr):
    """Eq. 9: endpoint error, the Euclidean distance between predicted and reference vectors."""
    return np.hypot(np.asarray(up, dtype=np.float64) - ur, np.asarray(vp, dtype=np.float64) - vr)


def epe_phys(epe_pixels, resolution, dt):
    """Eq. 10: endpoint error in m/s from pixels, ``EPE_px * R / dT``."""
    return units.pixels_to_ms(epe_pixels, resolution, dt)


def aae_eq11(up, vp, ur, vr):
    """Eq. 11: angular error in degrees with the +1 terms, on pixel displacements.

    The +1 makes it the angle between the space-time vectors (u, v, 1), which
    stays defined for zero displacement; it is therefore NOT unit-free.
    """
    up, vp, ur, vr = (np.asarray(a, dtype=np.float64) for a in (up, vp, ur, vr))
    cos = (up * ur + vp * vr + 1.0) / np.sqrt((up * up + vp * vp + 1.0) * (ur * ur + vr * vr + 1.0))
    return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))


def direction_angle(up, vp, ur, vr):
    """Plain angle (degrees, 0..180) between the two flow directions; NaN where one vector is zero."""
    up, vp, ur, vr = (np.asarray(a, dtype=np.float64) for a in (up, vp, ur, vr))
    sp = np.hypot(up, vp)
    sr = np.hypot(ur, vr)
    defined = (sp > DIRECTION_EPSILON) & (sr > DIRECTION_EPSILON)
    with np.errstate(invalid="ignore", divide="ignore"):
        # atan2 of cross and dot keeps precision near 0 and 180 degrees
        angle = np.degrees(np.abs(np.arctan2(up * vr - vp * ur, up * ur + vp * vr)))
    return np.where(defined, angle, np.nan)


def absolute_percentage_error(speed_p, speed_r):
    """``|speed_p - speed_r| / speed_r * 100`` (the terms of MAPE); NaN where the reference is zero."""
    speed_p = np.asarray(speed_p, dtype=np.float64)
    speed_r = np.asarray(speed_r, dtype=np.float64)
    with np.errstate(invalid="ignore", divide="ignore"):
        ape = np.abs(speed_p - speed_r) / speed_r * 100.0
    return np.where(speed_r > 0, ape, np.nan)


def rmse(speed_p, speed_r):
    """Root mean squared error of speed (m/s), over finite pairs; NaN when there is none."""
    d = np.asarray(speed_p, dtype=np.float64) - np.asarray(speed_r, dtype=np.float64)
    d = d[np.isfinite(d)]
    return float(np.sqrt(np.mean(d * d))) if d.size else float("nan")


def fl_outliers(epe_pixels, ur_px, vr_px):
    """FL outliers: ``EPE_px > 3`` and ``EPE_px > 5 %`` of the reference displacement length (px)."""
    epe_pixels = np.asarray(epe_pixels, dtype=np.float64)
    return (epe_pixels > FL_PIXELS) & (epe_pixels > FL_FRACTION * np.hypot(ur_px, vr_px))


def direction_to_components(speed, azimuth_deg):
    """Speed and azimuth (degrees clockwise from north, flowing towards) -> (u east, v north)."""
    az = np.radians(np.asarray(azimuth_deg, dtype=np.float64))
    speed = np.asarray(speed, dtype=np.float64)
    return speed * np.sin(az), speed * np.cos(az)


def components_to_azimuth(u, v):
    """(u east, v north) -> azimuth in [0, 360) clockwise from north; NaN for a zero vector."""
    u = np.asarray(u, dtype=np.float64)
    v = np.asarray(v, dtype=np.float64)
    az = np.degrees(np.arctan2(u, v)) % 360.0
    return np.where(np.hypot(u, v) > DIRECTION_EPSILON, az, np.nan)


def low_speed_keep(speed_r, percentile):
    """Mask that removes the slowest ``percentile`` % of the reference speeds.

    Exactly ``round(n * percentile / 100)`` of the ``n`` finite speeds are
    removed (ties broken by position, so the share is exact); returns
    ``(keep, threshold)`` where ``threshold`` is the slowest speed kept
    (the paper's "> 0.170 m/s"). Non-finite speeds are never kept.
    """
    if not (0.0 <= percentile < 100.0):
        raise RiverFlowError(f"LOW_SPEED_PERCENTILE must be in [0, 100), got {percentile}.")
    speed_r = np.asarray(speed_r, dtype=np.float64)
    finite = np.isfinite(speed_r)
    keep = finite.copy()
    n = int(finite.sum())
    if n == 0:
        return keep, float("nan")
    n_remove = int(round(n * percentile / 100.0))
    flat_idx = np.flatnonzero(finite.ravel())
    order = flat_idx[np.argsort(speed_r.ravel()[flat_idx], kind="stable")]
    keep.ravel()[order[:n_remove]] = False
    threshold = float(speed_r.ravel()[order[n_remove]]) if n_remove < n else float("nan")
    return keep, threshold


# --------------------------------------------------------------------------
# Per-point errors and summaries
# --------------------------------------------------------------------------

@dataclasses.dataclass
class VectorErrors:
    """Per-vector errors of a prediction (``*_p``) against a reference (``*_r``), velocities in m/s.

    ``epe_px``, ``aae_deg`` (Eq. 11) and ``outlier`` are ``None`` without a
    :class:`PixelScale`.
    """

    speed_p: np.ndarray
    speed_r: np.ndarray
    epe_ms: np.ndarray
    angle_deg: np.ndarray
    ape_pct: np.ndarray
    epe_px: np.ndarray = None
    aae_deg: np.ndarray = None
    outlier: np.ndarray = None
    scale: PixelScale = None

    @property
    def valid(self):
        """Vectors with both sides present."""
        return np.isfinite(self.epe_ms)

    @property
    def shown_angle(self):
        """The angular error the tables show: Eq. 11 when pixels are known, else the plain angle."""
        return self.aae_deg if self.aae_deg is not None else self.angle_deg

    @property
    def aae_kind(self):
        return AAE_EQ11 if self.aae_deg is not None else PLAIN_ANGLE


def vector_errors(up, vp, ur, vr, scale=None):
    """All per-vector errors of prediction (up, vp) against reference (ur, vr), both in m/s."""
    up, vp, ur, vr = (np.asarray(a, dtype=np.float64) for a in (up, vp, ur, vr))
    speed_p = np.hypot(up, vp)
    speed_r = np.hypot(ur, vr)
    out = VectorErrors(speed_p=speed_p, speed_r=speed_r, epe_ms=epe_px(up, vp, ur, vr),
                       angle_deg=direction_angle(up, vp, ur, vr),
                       ape_pct=absolute_percentage_error(speed_p, speed_r), scale=scale)
    if scale is not None:
        pu, pv, ru, rv = (scale.to_pixels(a) for a in (up, vp, ur, vr))
        out.epe_px = epe_px(pu, pv, ru, rv)
        out.aae_deg = aae_eq11(pu, pv, ru, rv)
        out.outlier = np.where(np.isfinite(out.epe_px), fl_outliers(out.epe_px, ru, rv), False)
    return out


@dataclasses.dataclass
class MetricSummary:
    """One table row: the paper's metrics over a set of vectors.

    Means and (population) standard deviations; ``None`` where the metric is
    undefined for this set (no pixel scale, no vectors).
    """

    label: str
    subset: str
    count: int
    epe_mean: float
    epe_std: float
    mape: float
    mape_std: float
    angle_mean: float
    angle_std: float
    rmse: float
    epe_px_mean: float = None
    epe_px_std: float = None
    aae11_mean: float = None
    aae11_std: float = None
    fl_pct: float = None
    mape_count: int = 0
    angle_count: int = 0
    speed_threshold: float = None
    removed: int = 0
    group: str = ""
    windows: int = None

    @property
    def aae_mean(self):
        """The AAE a table shows: Eq. 11 when pixels are known, else the plain angle."""
        return self.aae11_mean if self.aae11_mean is not None else self.angle_mean

    @property
    def aae_std(self):
        return self.aae11_std if self.aae11_mean is not None else self.angle_std

    @property
    def aae_kind(self):
        return AAE_EQ11 if self.aae11_mean is not None else PLAIN_ANGLE

    def as_row(self):
        """A flat dict for the CSV table (units in the column names)."""
        def num(x):
            return "" if x is None or (isinstance(x, float) and not math.isfinite(x)) else x

        return {
            "comparison": self.label, "subset": self.subset, "coverage_group": self.group,
            "windows": num(self.windows), "count": self.count, "removed_slowest": self.removed,
            "kept_speed_min_ms": num(self.speed_threshold),
            "epe_phys_mean_ms": num(self.epe_mean), "epe_phys_std_ms": num(self.epe_std),
            "mape_pct": num(self.mape), "mape_std_pct": num(self.mape_std),
            "aae_mean_deg": num(self.aae_mean), "aae_std_deg": num(self.aae_std), "aae_kind": self.aae_kind,
            "angle_mean_deg": num(self.angle_mean), "angle_std_deg": num(self.angle_std),
            "aae_eq11_mean_deg": num(self.aae11_mean), "aae_eq11_std_deg": num(self.aae11_std),
            "rmse_speed_ms": num(self.rmse), "epe_px_mean": num(self.epe_px_mean),
            "epe_px_std": num(self.epe_px_std), "fl_outliers_pct": num(self.fl_pct),
        }


def _mean_std(values):
    values = values[np.isfinite(values)]
    if values.size == 0:
        return float("nan"), float("nan"), 0
    return float(values.mean()), float(values.std()), int(values.size)


def summarize(errors, mask=None, label="", subset="all points", group=""):
    """:class:`MetricSummary` of ``errors`` over ``mask`` (default: every valid vector)."""
    sel = errors.valid if mask is None else (np.asarray(mask, dtype=bool) & errors.valid)
    epe_mean, epe_std, count = _mean_std(errors.epe_ms[sel])
    mape, mape_std, mape_count = _mean_std(errors.ape_pct[sel])
    angle_mean, angle_std, angle_count = _mean_std(errors.angle_deg[sel])
    out = MetricSummary(label=label, subset=subset, group=group, count=count, epe_mean=epe_mean,
                        epe_std=epe_std, mape=mape, mape_std=mape_std, angle_mean=angle_mean,
                        angle_std=angle_std, rmse=rmse(errors.speed_p[sel], errors.speed_r[sel]),
                        mape_count=mape_count, angle_count=angle_count)
    if errors.scale is not None:
        out.epe_px_mean, out.epe_px_std, _ = _mean_std(errors.epe_px[sel])
        out.aae11_mean, out.aae11_std, _ = _mean_std(errors.aae_deg[sel])
        out.fl_pct = float(100.0 * errors.outlier[sel].mean()) if count else float("nan")
    return out


def low_speed_subset_name(percentile):
    return f"slowest {percentile:g} % removed"


def summarize_with_low_speed_removed(errors, percentile, label="", mask=None, all_label="all points"):
    """(all vectors, slowest ``percentile`` % of reference speeds removed), as Tables 3-5.

    Returns the two summaries and the keep mask of the filtered set, so that
    callers apply the same dataset-wide threshold to sub-groups (Table 5).
    """
    sel = errors.valid if mask is None else (np.asarray(mask, dtype=bool) & errors.valid)
    full = summarize(errors, sel, label, all_label)
    keep, threshold = low_speed_keep(np.where(sel, errors.speed_r, np.nan), percentile)
    filtered = summarize(errors, keep, label, low_speed_subset_name(percentile))
    filtered.speed_threshold = threshold
    filtered.removed = full.count - filtered.count
    return full, filtered, keep
