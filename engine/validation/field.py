"""Validation of a velocity map against field measurements (paper section 3.4, Table 6).

Measured points are compared with the prediction and, when a reference
raster (e.g. the SWE-FE / FEM model) is given, in the three pairs of
Table 6 (the paper's "Measured vs MF-RAFT", "SWE-FE vs Measured",
"SWE-FE vs MF-RAFT"), named here "judged vs truth": prediction vs measured,
reference vs measured, prediction vs reference. The truth is what MAPE is
relative to and what the slowest share is removed by. All pairs use the same
points (those where every raster has data), so the rows are comparable.
"""

import dataclasses

import numpy as np

from ..errors import RiverFlowError
from ..progress import Progress
from .metrics import direction_to_components, summarize_with_low_speed_removed, vector_errors
from .rasters import pixel_scale, pixel_scale_note, read_checked_velocity
from .sampling import BILINEAR, OK, OUTSIDE, sample_band, sample_velocity


@dataclasses.dataclass
class FieldMeasurements:
    """Measured surface velocity at points: map coordinates in the raster CRS, (u, v) in m/s.

    ``names`` identifies each point in messages (feature ids).
    """

    x: np.ndarray
    y: np.ndarray
    u: np.ndarray
    v: np.ndarray
    names: list

    @classmethod
    def from_speed_direction(cls, x, y, speed, azimuth, names, speed_field="speed",
                             direction_field="direction"):
        """From speed (m/s) and azimuth (degrees clockwise from north, flowing towards)."""
        speed = np.asarray(speed, dtype=np.float64)
        azimuth = np.asarray(azimuth, dtype=np.float64)
        bad = np.isfinite(azimuth) & ~((azimuth >= 0) & (azimuth < 360))
        if bad.any():
            where = _some(names, bad)
            raise RiverFlowError(
                f"{int(bad.sum())} direction(s) in {direction_field} are outside [0, 360) degrees ({where}). "
                "Give azimuths clockwise from north, in the direction the water flows towards "
                "(0 = north, 90 = east); wrap 360 to 0 and add 360 to negative values.")
        negative = speed < 0
        if negative.any():
            raise RiverFlowError(
                f"{int(negative.sum())} speed(s) in {speed_field} are negative ({_some(names, negative)}). "
                "A speed is a magnitude; give the flow direction in the direction field instead.")
        u, v = direction_to_components(speed, azimuth)
        return cls(np.asarray(x, float), np.asarray(y, float), u, v, list(names))

    @property
    def measured(self):
        return np.isfinite(self.u) & np.isfinite(self.v)


def _some(names, mask, limit=5):
    picked = [str(n) for n, m in zip(names, mask) if m]
    more = f" and {len(picked) - limit} more" if len(picked) > limit else ""
    return "points " + ", ".join(picked[:limit]) + more


@dataclasses.dataclass
class PairComparison:
    """One row pair of Table 6: ``predicted`` judged against ``truth``."""

    label: str
    errors: object
    full: object
    filtered: object


@dataclasses.dataclass
class FieldValidation:
    measurements: FieldMeasurements
    prediction: object
    reference: object
    pred_samples: object
    ref_samples: object
    used: np.ndarray
    status: np.ndarray
    pairs: list
    scale: object
    notes: list
    percentile: float

    @property
    def main(self):
        """Prediction vs measured: the headline comparison."""
        return self.pairs[0]

    def skipped(self):
        """{reason: count} of the points left out of the metrics."""
        out = {}
        for s in self.status[~self.used]:
            out[s] = out.get(s, 0) + 1
        return out


def validate_field(measurements, prediction_path, reference_path=None, method=BILINEAR, radius=0.0,
                   percentile=15.0, resolution=None, dt=None, progress=None, min_valid_fraction=0.0):
    """Sample the rasters at the points and compute every pair of Table 6.

    ``min_valid_fraction`` > 0 keeps only points where the prediction's ``valid_fraction`` band reaches
    it (the paper's section 3.4 keeps points with more than 60 % visible surface).
    """
    progress = progress or Progress()
    prediction, notes = read_checked_velocity(prediction_path, "PREDICTION")
    reference = None
    if reference_path:
        reference, ref_notes = read_checked_velocity(reference_path, "REFERENCE")
        notes += ref_notes
    scale = pixel_scale(prediction, resolution, dt)
    notes.append(pixel_scale_note(scale))
    progress.update(0.1, "sampling the prediction")
    m = measurements
    n = m.x.size
    if n == 0:
        raise RiverFlowError("The MEASUREMENTS layer has no point. Give a layer with at least one measured point.")
    pred_samples = sample_velocity(prediction, m.x, m.y, method, radius, progress.sub(0.1, 0.45))
    status = np.where(m.measured, pred_samples.status, "no measurement").astype(object)
    status = np.where((status != OK) | ~m.measured, _prefixed(status, "prediction"), status)
    if min_valid_fraction > 0:
        if "valid_fraction" not in prediction.bands:
            raise RiverFlowError(
                f"MIN_VALID_FRACTION is {min_valid_fraction:g} but PREDICTION has no 'valid_fraction' band (bands: "
                f"{', '.join(['u', 'v'] + list(prediction.bands)) }). Set MIN_VALID_FRACTION to 0, or use a "
                "prediction written by riverflow:estimatevelocity with its valid_fraction band.")
        fraction = sample_band(prediction, "valid_fraction", m.x, m.y)
        low = (status == OK) & ~(fraction >= min_valid_fraction)
        status = np.where(low, f"valid fraction below {min_valid_fraction:g} (prediction)", status).astype(object)
    ref_samples = None
    if reference is not None:
        progress.update(0.45, "sampling the reference")
        ref_samples = _sample_in_own_crs(reference, prediction, m, method, radius, progress.sub(0.45, 0.8), notes)
        status = np.where((status == OK) & ~ref_samples.ok, _prefixed(ref_samples.status, "reference"), status)
    used = status == OK
    if not used.any():
        ext = prediction.grid.extent
        if (pred_samples.status == OUTSIDE).all():
            raise RiverFlowError(
                f"None of the {n} measurement points lies inside the prediction raster (extent x {ext[0]:.2f}.."
                f"{ext[2]:.2f}, y {ext[1]:.2f}..{ext[3]:.2f} in its CRS). Check that MEASUREMENTS and PREDICTION "
                "cover the same reach and that the layer's CRS is set correctly.")
        raise RiverFlowError(
            f"None of the {n} measurement points has data in every raster ({_reasons(status)}). Check that the "
            "points lie on the water surface the rasters cover, or use SAMPLING 'mean in radius' with a larger "
            "SAMPLING_RADIUS.")
    progress.update(0.8, "computing the metrics")
    pairs = []

    def pair(label, pu, pv, tu, tv):
        errors = vector_errors(np.where(used, pu, np.nan), np.where(used, pv, np.nan),
                               np.where(used, tu, np.nan), np.where(used, tv, np.nan), scale)
        full, filtered, _ = summarize_with_low_speed_removed(errors, percentile, label)
        pairs.append(PairComparison(label, errors, full, filtered))

    pair("Prediction vs measured", pred_samples.u, pred_samples.v, m.u, m.v)
    if ref_samples is not None:
        pair("Reference vs measured", ref_samples.u, ref_samples.v, m.u, m.v)
        pair("Prediction vs reference", pred_samples.u, pred_samples.v, ref_samples.u, ref_samples.v)
    progress.update(1.0)
    return FieldValidation(m, prediction, reference, pred_samples, ref_samples, used, status, pairs, scale,
                           notes, percentile)


def _sample_in_own_crs(reference, prediction, m, method, radius, progress, notes):
    """Sample ``reference`` at the points (given in the prediction's CRS), vectors on the prediction's axes."""
    from .compare import coordinate_transform, grid_north_rotation, same_crs

    ref_wkt, pred_wkt = reference.grid.crs_wkt, prediction.grid.crs_wkt
    if not ref_wkt or not pred_wkt or same_crs(ref_wkt, pred_wkt):
        return sample_velocity(reference, m.x, m.y, method, radius, progress)
    ct = coordinate_transform(pred_wkt, ref_wkt)
    x = np.full(m.x.shape, np.nan)
    y = np.full(m.y.shape, np.nan)
    finite = np.flatnonzero(np.isfinite(m.x) & np.isfinite(m.y))
    if finite.size:
        pts = ct.TransformPoints(np.column_stack([m.x[finite], m.y[finite]]).tolist())
        x[finite] = [p[0] for p in pts]
        y[finite] = [p[1] for p in pts]
    samples = sample_velocity(reference, x, y, method, radius, progress)
    # the reference's east/north are its grid axes; turn them onto the prediction's grid axes
    theta = grid_north_rotation(reference.grid, pred_wkt)
    c, s = np.cos(theta), np.sin(theta)
    samples.u, samples.v = samples.u * c + samples.v * s, -samples.u * s + samples.v * c
    notes.append(f"REFERENCE is in another CRS: points were transformed to it and its vectors rotated by "
                 f"{np.degrees(theta):.3f} degrees onto the prediction's grid.")
    return samples


def _prefixed(status, role):
    return np.array([s if s in (OK, "no measurement") else f"{s} ({role})" for s in status], dtype=object)


def _reasons(status):
    counts = {}
    for s in status:
        counts[s] = counts.get(s, 0) + 1
    return ", ".join(f"{k}: {v}" for k, v in sorted(counts.items()))
