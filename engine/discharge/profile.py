"""Surface velocity along a line (riverflow:velocityprofile): stations, sampled velocity, normal component.

* **Stations** every ``spacing`` metres from the line's first vertex
  (0, spacing, 2 spacing, ...) plus the line's end, measured along the
  polyline, as riverflow:discharge counts them.
* **Velocity** ``u``, ``v`` and ``speed_std`` sampled bilinearly with the
  discharge sampler (:func:`.sections.sample_velocity`: cells without data
  drop out of the weights, a station nearer missing data than data has none);
  ``speed = hypot(u, v)`` as in the raster's speed band.
* **Normal speed** is the velocity on the line's unit normal
  (:meth:`.sections.SectionLine.normal_at`), turned "downstream" with the
  rule of riverflow:discharge (:func:`.sections.downstream_sign`): the mean
  flow through the line, each station weighted by its share of the line
  (half the distance to its neighbours), is positive. A line drawn from either
  bank therefore gives the same ``normal_speed``; flow against the mean
  (an eddy) is negative.

Geometry is in the velocity raster's CRS; the caller transforms the lines.
"""

import csv
import dataclasses
import math

import numpy as np

from ..atomic import atomic_path
from ..errors import RiverFlowError
from .sections import (SectionLine, azimuth, bank_drawn_from, downstream_sign, read_velocity_near,
                       sample_velocity)

#: the line's end is not added as a station closer than this to the last regular one (m)
_END_TOL = 1e-6
#: more stations than this on one line is a SPACING mistake (e.g. metres in degrees)
MAX_STATIONS = 1_000_000


@dataclasses.dataclass
class VelocityProfile:
    """One line's stations; per-station arrays share one length, NaN where the raster has no data."""

    line_id: str
    line: SectionLine
    spacing: float
    stations: np.ndarray
    xy: np.ndarray
    u: np.ndarray
    v: np.ndarray
    speed_std: np.ndarray
    normal: np.ndarray        # downstream unit normal per station, (n, 2)
    normal_speed: np.ndarray  # velocity on the downstream normal, m/s
    drawn_from: str           # "right bank" / "left bank", looking downstream
    normal_azimuth: float     # degrees clockwise from north, downstream; NaN without data
    flow_azimuth: float       # direction of the mean sampled velocity; NaN without data
    warnings: list = dataclasses.field(default_factory=list)

    @property
    def speed(self):
        return np.hypot(self.u, self.v)

    @property
    def direction(self):
        """Azimuth the water flows towards at each station (degrees clockwise from north); NaN without data."""
        az = np.degrees(np.arctan2(self.u, self.v)) % 360.0
        return np.where(self.speed > 0, az, np.nan)

    @property
    def measured(self):
        return np.isfinite(self.u) & np.isfinite(self.v)

    @property
    def weights(self):
        """Share of the line each station stands for (m): half the distance to each neighbour."""
        s = self.stations
        if len(s) < 2:
            return np.ones_like(s)
        return 0.5 * (np.concatenate([s[1:], s[-1:]]) - np.concatenate([s[:1], s[:-1]]))

    def mean(self, values):
        """Station-weighted mean of ``values`` over the stations with data; NaN if there are none."""
        ok = self.measured & np.isfinite(values)
        w = self.weights[ok]
        return float((values[ok] * w).sum() / w.sum()) if ok.any() and w.sum() > 0 else float("nan")

    @property
    def orientation(self):
        other = "left bank" if self.drawn_from == "right bank" else "right bank"
        return (f"line drawn from the {self.drawn_from} to the {other} (banks looking downstream); "
                f"downstream normal azimuth {self.normal_azimuth:.1f} deg, mean flow azimuth "
                f"{self.flow_azimuth:.1f} deg")


def profile_stations(length, spacing):
    """0, spacing, 2 spacing, ... up to ``length``, and ``length`` itself."""
    if not spacing > 0 or not math.isfinite(spacing):
        raise RiverFlowError(f"SPACING must be a positive distance in metres, got {spacing}.")
    count = int(math.floor(length / spacing + 1e-9)) + 1
    if count > MAX_STATIONS:
        raise RiverFlowError(
            f"A line {length:.1f} m long at SPACING {spacing:g} m gives {count} stations, over {MAX_STATIONS}. "
            "Give SPACING in metres of the velocity raster's CRS (e.g. 0.25), or shorten the line.")
    stations = np.arange(count) * float(spacing)
    if length - stations[-1] > _END_TOL:
        stations = np.append(stations, length)
    return stations


def velocity_profile(velocity, line, spacing):
    """The :class:`VelocityProfile` of ``line`` (a :class:`SectionLine`) on ``velocity`` (a VelocityRaster)."""
    stations = profile_stations(line.length, spacing)
    xy = line.point_at(stations)
    u, v, std = sample_velocity(velocity, xy)
    normal = line.normal_at(stations)
    vn = u * normal[:, 0] + v * normal[:, 1]
    measured = np.isfinite(vn)
    warnings = []
    profile = VelocityProfile(line.section_id, line, float(spacing), stations, xy, u, v, std, normal, vn,
                              bank_drawn_from(1.0), float("nan"), float("nan"), warnings)
    if not measured.any():
        g = velocity.grid
        xmin, ymin, xmax, ymax = g.extent
        warnings.append(
            f"No velocity at any of the {len(stations)} stations ({line.describe()}): the line misses the water "
            f"area of the velocity raster (extent {xmin:.2f}, {ymin:.2f} - {xmax:.2f}, {ymax:.2f}). Draw it across "
            "the river where the raster has velocity, or check the layers' CRS.")
        return profile
    w = profile.weights
    sign = downstream_sign(float((vn[measured] * w[measured]).sum()))
    profile.normal = normal * sign
    profile.normal_speed = vn * sign
    profile.drawn_from = bank_drawn_from(sign)
    mean_n = (profile.normal[measured] * w[measured, None]).sum(axis=0)
    profile.normal_azimuth = azimuth(*mean_n)
    mean_u, mean_v = (u[measured] * w[measured]).sum(), (v[measured] * w[measured]).sum()
    profile.flow_azimuth = azimuth(mean_u, mean_v) if np.hypot(mean_u, mean_v) > 0 else float("nan")
    missing = int((~measured).sum())
    if missing:
        warnings.append(f"No velocity at {missing} of {len(stations)} stations (outside the raster or its water "
                        "area); they are left empty, never zero.")
    if profile.mean(profile.normal_speed) == 0.0:
        warnings.append("The mean flow through the line is zero: it runs along the line, so 'downstream' is "
                        "undefined and the normal points to the right of the direction the line was drawn.")
    return profile


def velocity_profiles(velocity_path, lines, spacing, progress=None):
    """A :class:`VelocityProfile` for each ``(line_id, xy)`` of ``lines`` (xy in the raster's CRS)."""
    if not lines:
        raise RiverFlowError("The LINES layer has no line: draw at least one line across the river.")
    if not spacing > 0 or not math.isfinite(spacing):
        raise RiverFlowError(f"SPACING must be a positive distance in metres, got {spacing}.")
    ids = [str(i) for i, _ in lines]
    dupes = sorted({i for i in ids if ids.count(i) > 1})
    if dupes:
        raise RiverFlowError(f"Line ids must be unique, these repeat: {', '.join(dupes[:10])}. "
                             "Choose another ID_FIELD or leave it empty (feature ids).")
    section_lines = [SectionLine(i, xy) for i, xy in lines]
    allxy = np.concatenate([ln.xy for ln in section_lines])
    pad = 2 * spacing
    velocity = read_velocity_near(velocity_path, allxy[:, 0].min() - pad, allxy[:, 1].min() - pad,
                                  allxy[:, 0].max() + pad, allxy[:, 1].max() + pad)
    if velocity is None:
        raise RiverFlowError(
            f"The lines lie outside the velocity raster {velocity_path}. Check the layers' CRS, or draw the lines "
            "across the river inside the raster.")
    out = []
    for k, line in enumerate(section_lines):
        if progress is not None:
            progress.update(k / len(section_lines), f"line {line.section_id}")
        out.append(velocity_profile(velocity, line, spacing))
    if not any(p.measured.any() for p in out):
        raise RiverFlowError(out[0].warnings[0] if len(out) == 1 else
                             f"None of the {len(out)} lines crosses the water area of the velocity raster "
                             f"{velocity_path}. Check the layers' CRS, or draw the lines across the river.")
    if progress is not None:
        progress.update(1.0)
    return out


TABLE_COLUMNS = ["line_id", "station", "x", "y", "u", "v", "speed", "normal_speed", "direction", "speed_std"]


def table_rows(profile):
    """One dict per station (TABLE_COLUMNS); None where there is no value."""
    def val(x):
        return float(x) if np.isfinite(x) else None

    direction = profile.direction
    speed = profile.speed
    for i in range(len(profile.stations)):
        yield {"line_id": profile.line_id, "station": float(profile.stations[i]), "x": float(profile.xy[i, 0]),
               "y": float(profile.xy[i, 1]), "u": val(profile.u[i]), "v": val(profile.v[i]),
               "speed": val(speed[i]), "normal_speed": val(profile.normal_speed[i]),
               "direction": val(direction[i]), "speed_std": val(profile.speed_std[i])}


def write_profile_table(path, profiles):
    """CSV, one row per station of every line (TABLE_COLUMNS, empty where no data), written atomically."""
    with atomic_path(path) as tmp:
        with open(tmp, "w", newline="", encoding="utf-8") as f:
            writer = csv.DictWriter(f, fieldnames=TABLE_COLUMNS)
            writer.writeheader()
            for p in profiles:
                for row in table_rows(p):
                    writer.writerow({k: ("" if v is None else repr(float(v)) if isinstance(v, float) else v)
                                     for k, v in row.items()})
    return path
