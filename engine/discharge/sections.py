"""Discharge through one cross-section: the velocity-area method on a surface-velocity raster.

The steps, in the order :func:`section_discharge` runs them:

1. **Stations.** Verticals every ``station_spacing`` metres along the line,
   counted from its first vertex, plus the two water's edges of each wetted
   stretch (where the bed profile crosses the water level, or where the bed
   stops while the water is still deep: a vertical wall).
2. **Depth.** ``depth = water_level - bed``, clipped at 0; at an edge the
   depth is the limit from the wet side (0 on a sloping bank, the wall depth
   at a vertical wall). A bank that reaches the water steeper than
   ``_WALL_SLOPE`` within less than half a station spacing (a concrete wall
   seen through a DEM's cells or two survey points at its top and foot) is a
   vertical wall too: the edge vertical takes the depth at the wall's foot,
   as ISO 748's mid-section method does at a wall, since verticals that far
   apart cannot resolve it (taken as a slope, a rectangular channel came out
   5 % low at the default 0.5 m spacing).
3. **Surface velocity.** ``u`` and ``v`` sampled bilinearly from the raster
   (cells without data are left out of the bilinear weights; a station whose
   valid weight is below one half has no velocity) and projected on the unit
   normal of the line at the station.
4. **Sign.** "Downstream" is the mean flow direction through the section: the
   normal is turned so that the measured discharge is positive. A line drawn
   from either bank therefore gives a positive ``Q``; the result says which way
   the line was drawn (banks named looking downstream).
5. **Gap filling.** Where the velocity is missing (outside the raster, glare,
   no texture), the velocity index ``k = v_n / d**a`` (``a`` = ``depth_exponent``,
   2/3 from Manning's law at a common slope and roughness) is interpolated
   linearly by station between measured verticals and held constant from the
   last measured vertical to the bank, then ``v_n = k * d**a``, as practised
   in LSPIV (pyorc, RIVeR). Filled velocity is therefore zero at a sloping
   water's edge.
6. **Integration.** Mid-section method (ISO 748): ``Q = sum(alpha * v_n_i * d_i * w_i)``
   with ``w_i`` half the distance between the neighbouring verticals (half
   panels at the edges); wetted area ``A = sum(d_i * w_i)``; width is the
   wetted length of the line; mean velocity ``Q / A``. The filled fraction is
   the share of ``sum(|q_i w_i|)`` carried by verticals without measured
   velocity.

Filling is linear in the measured velocities, so the result keeps the matrix
that maps measured to all verticals; :mod:`.uncertainty` reuses it for the
Monte Carlo interval.

Geometry is in the velocity raster's CRS (projected, metres); the caller
transforms lines and bed points into it.
"""

import dataclasses
import math
import os

import numpy as np

from .. import raster_sampling
from ..errors import RiverFlowError

#: verticals closer than this to an edge (m) merge into the edge
_EDGE_TOL = 1e-6
#: a bank steeper than this (rise / run) over less than half a station spacing is a vertical wall
_WALL_SLOPE = 2.0
#: water shallower than this (m) where the bed data end is the water's edge met within rounding, not a wall
_WALL_MIN_DEPTH = 1e-3


@dataclasses.dataclass
class DischargeSettings:
    """Method parameters shared by all sections (INTERFACE ``riverflow:discharge``)."""

    alpha: float = 0.85
    alpha_min: float = 0.8
    alpha_max: float = 0.9
    station_spacing: float = 0.5
    depth_exponent: float = 2.0 / 3.0
    max_filled_fraction: float = 0.5
    #: verticals shallower than this share of the deepest one do not seed the
    #: velocity index (``v / d**a`` blows up towards a dry edge)
    index_min_relative_depth: float = 0.1

    def check(self):
        if not self.station_spacing > 0:
            raise RiverFlowError(f"STATION_SPACING must be a positive distance in metres, got {self.station_spacing}.")
        if not 0 < self.alpha <= 1.5:
            raise RiverFlowError(f"ALPHA must be a ratio of depth-averaged to surface velocity (about 0.85), "
                                 f"got {self.alpha}.")
        if not (0 < self.alpha_min <= self.alpha <= self.alpha_max):
            raise RiverFlowError(f"The alpha range must hold ALPHA: ALPHA_MIN {self.alpha_min} <= ALPHA "
                                 f"{self.alpha} <= ALPHA_MAX {self.alpha_max}. Widen ALPHA_MIN / ALPHA_MAX.")
        if not 0 <= self.depth_exponent <= 2:
            raise RiverFlowError(f"DEPTH_EXPONENT must be between 0 and 2 (2/3 = Manning), got {self.depth_exponent}.")
        if not 0 <= self.max_filled_fraction <= 1:
            raise RiverFlowError(f"MAX_FILLED_FRACTION is a share between 0 and 1, got {self.max_filled_fraction}.")


class SectionLine:
    """A cross-section polyline in map metres; stations are distances from its first vertex."""

    def __init__(self, section_id, xy):
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        if not np.all(np.isfinite(xy)):
            raise RiverFlowError(f"Section {section_id} has vertices without finite coordinates.")
        keep = np.ones(len(xy), dtype=bool)
        keep[1:] = np.hypot(*np.diff(xy, axis=0).T) > 0
        xy = xy[keep]
        if len(xy) < 2:
            raise RiverFlowError(f"Section {section_id} has no length: draw it as a line from bank to bank.")
        self.section_id = str(section_id)
        self.xy = xy
        seg = np.diff(xy, axis=0)
        self._seg_len = np.hypot(seg[:, 0], seg[:, 1])
        self._tangent = seg / self._seg_len[:, None]
        self.vertex_stations = np.concatenate([[0.0], np.cumsum(self._seg_len)])
        self.length = float(self.vertex_stations[-1])

    def point_at(self, stations):
        s = np.asarray(stations, dtype=np.float64)
        return np.stack([np.interp(s, self.vertex_stations, self.xy[:, 0]),
                         np.interp(s, self.vertex_stations, self.xy[:, 1])], axis=-1)

    def tangent_at(self, stations):
        """Unit direction of travel (first to last vertex) of the segment holding each station."""
        i = np.searchsorted(self.vertex_stations, np.asarray(stations, dtype=np.float64), side="right") - 1
        return self._tangent[np.clip(i, 0, len(self._tangent) - 1)]

    def normal_at(self, stations):
        """Right-hand unit normal of the direction of travel at each station, (n, 2).

        Not yet "downstream": :func:`downstream_sign` says whether to turn it.
        """
        tangent = self.tangent_at(stations)
        return np.stack([tangent[:, 1], -tangent[:, 0]], axis=1)

    def project(self, points):
        """Station and distance from the line of each point (closest point on the polyline)."""
        p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        a = self.xy[:-1]
        d = np.diff(self.xy, axis=0)
        # (points, segments): parameter of the foot of the perpendicular, clipped to the segment
        rel = p[:, None, :] - a[None, :, :]
        t = np.clip(np.einsum("psk,sk->ps", rel, d) / (self._seg_len ** 2)[None, :], 0.0, 1.0)
        foot = a[None] + t[..., None] * d[None]
        dist = np.hypot(*(p[:, None, :] - foot).transpose(2, 0, 1))
        best = np.argmin(dist, axis=1)
        rows = np.arange(len(p))
        stations = self.vertex_stations[best] + t[rows, best] * self._seg_len[best]
        return stations, dist[rows, best]

    def describe(self):
        (x0, y0), (x1, y1) = self.xy[0], self.xy[-1]
        return f"from ({x0:.2f}, {y0:.2f}) to ({x1:.2f}, {y1:.2f}), {self.length:.2f} m long"


class BedProfile:
    """Bed elevation along a section: piecewise linear in station.

    Repeated stations are allowed and mean a vertical step (a wall): the
    elevations at one station are taken in the order given. ``source`` says
    where the profile came from (for messages and the report).
    """

    def __init__(self, stations, elevations, source=""):
        s = np.asarray(stations, dtype=np.float64).ravel()
        z = np.asarray(elevations, dtype=np.float64).ravel()
        ok = np.isfinite(s) & np.isfinite(z)
        s, z = s[ok], z[ok]
        order = np.argsort(s, kind="stable")
        self.stations = s[order]
        self.elevations = z[order]
        self.source = source
        if len(self.stations) < 2 or self.stations[-1] <= self.stations[0]:
            raise RiverFlowError(f"The bed profile ({source or 'bed data'}) has fewer than two distinct stations; "
                                 "give bed elevations across the whole section, bank to bank.")

    def elevation(self, stations, side="right"):
        """Bed at ``stations``; at a vertical step ``side`` picks the limit from the right or the left."""
        s = np.asarray(stations, dtype=np.float64)
        xp, fp = self.stations, self.elevations
        n = len(xp)
        if side == "right":
            i = np.clip(np.searchsorted(xp, s, side="right") - 1, 0, n - 2)
        else:
            i = np.clip(np.searchsorted(xp, s, side="left") - 1, 0, n - 2)
        # skip zero-length pieces (walls) towards the requested side
        x0, x1 = xp[i], xp[i + 1]
        span = np.where(x1 > x0, x1 - x0, 1.0)
        t = np.where(x1 > x0, (s - x0) / span, 1.0 if side == "left" else 0.0)
        return fp[i] + np.clip(t, 0.0, 1.0) * (fp[i + 1] - fp[i])

    def clipped(self, start, end):
        """The profile restricted to ``start..end`` (the part under the line)."""
        lo, hi = max(start, self.stations[0]), min(end, self.stations[-1])
        if not hi > lo:
            raise RiverFlowError(
                f"The bed profile ({self.source}) covers stations {self.stations[0]:.2f} to {self.stations[-1]:.2f} m, "
                f"which do not overlap the section (0 to {end:.2f} m). Stations are metres from the line's first "
                "vertex; check the bed data belongs to this section.")
        inner = (self.stations > lo) & (self.stations < hi)
        s = np.concatenate([[lo], self.stations[inner], [hi]])
        z = np.concatenate([self.elevation([lo], "right"), self.elevations[inner], self.elevation([hi], "left")])
        return BedProfile(s, z, self.source)


def wetted_stretches(bed, water_level):
    """Wetted intervals ``[(start, end, depth_start, depth_end)]`` of a bed profile under a water level.

    Each piece of the profile is linear, so the water's edge is where the
    piece crosses the water level; at a vertical step or at the end of the
    profile the edge depth is the wall depth.
    """
    s, z = bed.stations, bed.elevations
    pieces = []
    for k in range(len(s) - 1):
        a, b = s[k], s[k + 1]
        if b <= a:
            continue
        ha, hb = water_level - z[k], water_level - z[k + 1]
        if ha <= 0 and hb <= 0:
            continue
        if ha > 0 and hb > 0:
            pieces.append([a, b, ha, hb])
        elif ha > 0:
            pieces.append([a, a + (b - a) * ha / (ha - hb), ha, 0.0])
        else:
            pieces.append([a + (b - a) * ha / (ha - hb), b, 0.0, hb])
    stretches = []
    for p in pieces:
        if stretches and abs(stretches[-1][1] - p[0]) <= _EDGE_TOL and (stretches[-1][3] > 0 or p[2] > 0):
            stretches[-1][1], stretches[-1][3] = p[1], p[3]
        else:
            stretches.append(list(p))
    return [tuple(x) for x in stretches if x[1] - x[0] > _EDGE_TOL]


def steep_banks_as_walls(stretches, bed, water_level, max_run):
    """Stretches whose sloping edges (depth 0) are steep walls get the wall's depth at the edge.

    From each such edge the bed is followed into the water while every piece
    rises faster than ``_WALL_SLOPE`` (or is vertical) and stays within
    ``max_run`` metres of the edge; the depth reached there is the wall depth.
    """
    s, z = bed.stations, bed.elevations

    def wall_depth(edge, direction):
        order = np.flatnonzero(s > edge + _EDGE_TOL) if direction > 0 else np.flatnonzero(s < edge - _EDGE_TOL)[::-1]
        prev_s, depth = edge, 0.0
        for k in order:
            if abs(s[k] - edge) > max_run + _EDGE_TOL:
                break
            d = water_level - z[k]
            run = abs(s[k] - prev_s)
            if d <= depth or (run > _EDGE_TOL and (d - depth) / run < _WALL_SLOPE):
                break
            prev_s, depth = s[k], d
        return depth

    out = []
    for a, b, da, db in stretches:
        if da == 0.0:
            da = wall_depth(a, +1)
        if db == 0.0:
            db = wall_depth(b, -1)
        out.append((a, b, da, db))
    return out


def sample_velocity(velocity, xy):
    """Bilinear ``u``, ``v`` and ``speed_std`` at map points; NaN where there is no data.

    The engine's one bilinear rule (``engine/raster_sampling.py``): cells without data drop out of
    the weights; a point whose valid weight is below 0.5 (closer to missing data than to data), or
    off the raster, has no value. ``speed_std`` is NaN everywhere when the raster has no such band.
    """
    fc, fr = raster_sampling.cell_coordinates(velocity.grid, xy[:, 0], xy[:, 1])
    valid = velocity.valid
    (u, v), _ = raster_sampling.bilinear([velocity.u, velocity.v], fc, fr, valid)
    std = velocity.bands.get("speed_std")
    if std is None:
        return u, v, np.full(len(xy), np.nan)
    (s,), _ = raster_sampling.bilinear([std], fc, fr, valid & np.isfinite(std))
    return u, v, s


@dataclasses.dataclass
class SectionDischarge:
    """Everything computed for one section (per vertical arrays share one length)."""

    section_id: str
    line: SectionLine
    water_level: float
    alpha: float
    alpha_range: tuple
    depth_exponent: float
    stations: np.ndarray
    xy: np.ndarray
    bed: np.ndarray
    depth: np.ndarray
    panel_width: np.ndarray
    u: np.ndarray           # measured surface velocity (NaN where filled)
    v: np.ndarray
    speed_std: np.ndarray   # NaN where the raster has none
    normal: np.ndarray      # downstream unit normal per vertical, (n, 2)
    v_normal: np.ndarray    # surface velocity on the downstream normal, measured or filled
    filled: np.ndarray      # True where the velocity was filled
    unit_q: np.ndarray      # alpha * v_normal * depth, m2/s
    fill_matrix: np.ndarray  # (n, measured): v_normal = fill_matrix @ v_normal[~filled]
    discharge: float
    area: float
    width: float
    mean_velocity: float
    mean_surface_velocity: float
    filled_fraction: float
    max_depth: float
    drawn_from: str         # "right bank" or "left bank" (looking downstream)
    normal_azimuth: float   # degrees clockwise from north, downstream
    flow_azimuth: float     # discharge-weighted mean surface flow direction
    bed_source: str
    bed_profile: BedProfile = None  # the whole bed under the line, banks included (for plots)
    warnings: list = dataclasses.field(default_factory=list)
    interval: object = None  # uncertainty.DischargeInterval, set by the caller

    @property
    def orientation(self):
        other = "left bank" if self.drawn_from == "right bank" else "right bank"
        return (f"line drawn from the {self.drawn_from} to the {other} (banks looking downstream); "
                f"downstream normal azimuth {self.normal_azimuth:.1f} deg, mean surface flow azimuth "
                f"{self.flow_azimuth:.1f} deg")

    @property
    def flow_angle(self):
        """Angle between the mean surface flow and the section normal, degrees (0 = perpendicular crossing)."""
        d = (self.flow_azimuth - self.normal_azimuth + 180.0) % 360.0 - 180.0
        return abs(d)


def azimuth(dx, dy):
    """Degrees clockwise from north of the vector (dx east, dy north)."""
    return math.degrees(math.atan2(dx, dy)) % 360.0


def downstream_sign(flux):
    """+1 if ``flux`` through the line's right-hand normal is >= 0, else -1.

    "Downstream" is the mean flow direction through the line: turning the
    normal by this sign makes the flow through it positive, whichever bank
    the line was drawn from (riverflow:discharge's Q, riverflow:velocityprofile's
    normal_speed).
    """
    return 1.0 if flux >= 0 else -1.0


def bank_drawn_from(sign):
    """The bank a line starts from, looking downstream, given :func:`downstream_sign`.

    Sign +1: the flow goes to the right of the direction of travel, so travel
    runs from the right bank to the left bank.
    """
    return "right bank" if sign > 0 else "left bank"


def _verticals(stretches, spacing):
    """Stations of the verticals and the index range of each wetted stretch."""
    stations, depth_edges, spans = [], [], []
    for a, b, da, db in stretches:
        k0, k1 = math.floor(a / spacing) + 1, math.ceil(b / spacing) - 1
        inner = [k * spacing for k in range(k0, k1 + 1) if a + _EDGE_TOL < k * spacing < b - _EDGE_TOL]
        start = len(stations)
        stations += [a] + inner + [b]
        depth_edges.append((start, da, start + len(inner) + 1, db))
        spans.append((start, len(stations)))
    return np.array(stations), depth_edges, spans


def _mid_section_widths(stations, spans):
    w = np.zeros(len(stations))
    for i0, i1 in spans:
        s = stations[i0:i1]
        w[i0:i1] = 0.5 * (np.concatenate([s[1:], s[-1:]]) - np.concatenate([s[:1], s[:-1]]))
    return w


def _fill_matrix(stations, depth, measured, seeds, exponent):
    """Linear map from measured normal velocities to all verticals (velocity-index filling)."""
    n = len(stations)
    meas_idx = np.flatnonzero(measured)
    col_of = {int(j): c for c, j in enumerate(meas_idx)}
    m = np.zeros((n, len(meas_idx)))
    for j in meas_idx:
        m[j, col_of[int(j)]] = 1.0
    seed_idx = np.flatnonzero(seeds)
    dpow = np.power(np.maximum(depth, 0.0), exponent)
    for i in np.flatnonzero(~measured):
        if dpow[i] == 0.0:
            continue  # dry or edge vertical: v = k * 0
        s = stations[i]
        left = seed_idx[stations[seed_idx] < s]
        right = seed_idx[stations[seed_idx] > s]
        if len(left) and len(right):
            l, r = left[-1], right[0]
            t = (s - stations[l]) / (stations[r] - stations[l])
            m[i, col_of[int(l)]] += (1 - t) * dpow[i] / dpow[l]
            m[i, col_of[int(r)]] += t * dpow[i] / dpow[r]
        else:
            # beyond the last measured vertical: the index is held to the bank
            j = left[-1] if len(left) else right[0]
            m[i, col_of[int(j)]] += dpow[i] / dpow[j]
    return m


def _station_ranges(stations, xy, mask):
    """'0.0-2.5 m (x, y)-(x, y)' for each run of True in ``mask``."""
    out = []
    idx = np.flatnonzero(mask)
    if not len(idx):
        return out
    runs = np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1)
    for run in runs:
        a, b = run[0], run[-1]
        out.append(f"stations {stations[a]:.2f}-{stations[b]:.2f} m "
                   f"(({xy[a, 0]:.2f}, {xy[a, 1]:.2f}) to ({xy[b, 0]:.2f}, {xy[b, 1]:.2f}))")
    return out


def section_discharge(velocity, line, bed, water_level, settings, alpha=None, progress=None):
    """Discharge through ``line`` (a :class:`SectionLine`) over ``bed`` (a :class:`BedProfile`).

    ``velocity`` is an :class:`~..geotiff.VelocityRaster` in the same CRS as
    the line. ``alpha`` overrides ``settings.alpha`` for this section; its
    Monte Carlo range scales with it (``alpha * alpha_min / settings.alpha``
    to ``alpha * alpha_max / settings.alpha``).

    Three steps: the wetted geometry of the verticals (:func:`_section_geometry`), the surface
    velocity sampled there and filled where it is missing (:func:`_integrate`), and what a
    hydrologist must be told about the result (:func:`_result_warnings`).
    """
    settings.check()
    sid = line.section_id
    alpha, alpha_range = _section_alpha(sid, settings, alpha)
    if not math.isfinite(water_level):
        raise RiverFlowError(f"Section {sid} has no water level: give WATER_LEVEL (same vertical datum as the bed).")
    warnings = []
    bed = bed.clipped(0.0, line.length)
    geometry = _section_geometry(line, bed, water_level, settings, warnings)
    if progress is not None:
        progress.update(0.3)
    flow = _integrate(velocity, line, geometry, settings, alpha, warnings)
    if progress is not None:
        progress.update(0.7)
    _result_warnings(sid, geometry, flow, settings, warnings)

    stations, depth, widths, measured, wet = (geometry["stations"], geometry["depth"], geometry["widths"],
                                               flow["measured"], geometry["depth"] > 0)
    u, v = flow["u"], flow["v"]
    speed_meas = np.hypot(u, v)
    mean_surface = float((speed_meas[measured & wet] * (widths * depth)[measured & wet]).sum()
                         / max((widths * depth)[measured & wet].sum(), 1e-300))
    discharge, area = flow["discharge"], flow["area"]
    return SectionDischarge(
        section_id=sid, line=line, water_level=float(water_level), alpha=alpha, alpha_range=alpha_range,
        depth_exponent=settings.depth_exponent, stations=stations, xy=geometry["xy"], bed=geometry["bed_z"],
        depth=depth, panel_width=widths, u=np.where(measured, u, np.nan), v=np.where(measured, v, np.nan),
        speed_std=flow["std"], normal=flow["normal"], v_normal=flow["v_normal"], filled=~measured,
        unit_q=flow["unit_q"], fill_matrix=flow["fill"], discharge=discharge, area=area, width=geometry["width"],
        mean_velocity=discharge / area if area > 0 else float("nan"), mean_surface_velocity=mean_surface,
        filled_fraction=flow["filled_fraction"], max_depth=float(depth.max()), drawn_from=flow["drawn_from"],
        normal_azimuth=flow["normal_azimuth"], flow_azimuth=flow["flow_azimuth"], bed_source=bed.source,
        bed_profile=bed, warnings=warnings)


def _section_alpha(sid, settings, alpha):
    """The section's velocity index and its Monte Carlo range, checked."""
    alpha = settings.alpha if alpha is None else float(alpha)
    if not 0 < alpha <= 1.5 or not math.isfinite(alpha):
        raise RiverFlowError(f"Section {sid} has alpha {alpha}; the velocity index is a ratio of depth-averaged "
                             "to surface velocity, about 0.85. Fix the ALPHA_FIELD value.")
    return alpha, (alpha * settings.alpha_min / settings.alpha, alpha * settings.alpha_max / settings.alpha)


def _section_geometry(line, bed, water_level, settings, warnings):
    """Wetted stretches, verticals, their depths and mid-section widths along the line."""
    sid = line.section_id
    stretches = wetted_stretches(bed, water_level)
    if not stretches:
        raise RiverFlowError(
            f"Section {sid} does not cross the water: its bed ({bed.source}) lies between "
            f"{bed.elevations.min():.3f} and {bed.elevations.max():.3f} m, at or above the water level "
            f"{water_level:.3f} m everywhere along the line ({line.describe()}). Check that WATER_LEVEL uses the "
            "bed's vertical datum, and that the section is drawn across the river.")
    for name, s_end, depth_end in (("start", bed.stations[0], stretches[0][2]),
                                   ("end", bed.stations[-1], stretches[-1][3])):
        at_end = abs((stretches[0][0] if name == "start" else stretches[-1][1]) - s_end) <= _EDGE_TOL
        if at_end and depth_end >= _WALL_MIN_DEPTH:
            warnings.append(
                f"The water is {depth_end:.3f} m deep at the {name} of the bed profile (station {s_end:.2f} m): "
                "the section is taken to end at a vertical wall there. If that is not a wall, extend the line "
                "and the bed data to the dry bank.")

    stretches = steep_banks_as_walls(stretches, bed, water_level, 0.5 * settings.station_spacing)
    stations, depth_edges, spans = _verticals(stretches, settings.station_spacing)
    bed_z = bed.elevation(stations, "right")
    for i0, d0, i1, d1 in depth_edges:  # the edges take the bed of their wet side
        bed_z[i0], bed_z[i1] = water_level - d0, water_level - d1
    depth = np.maximum(water_level - bed_z, 0.0)
    return {"stretches": stretches, "stations": stations, "bed_z": bed_z, "depth": depth,
            "widths": _mid_section_widths(stations, spans), "xy": line.point_at(stations),
            "width": float(sum(b - a for a, b, _, _ in stretches))}


def _integrate(velocity, line, geometry, settings, alpha, warnings):
    """Surface velocity at the verticals, filled by the velocity index where missing, and the discharge.

    The section's normal is turned so that the discharge is positive (downstream)."""
    sid = line.section_id
    stations, depth, widths, xy = geometry["stations"], geometry["depth"], geometry["widths"], geometry["xy"]
    u, v, std = sample_velocity(velocity, xy)
    measured = np.isfinite(u) & np.isfinite(v)
    wet = depth > 0
    if not np.any(measured & wet):
        g = velocity.grid
        xmin, ymin, xmax, ymax = g.extent
        raise RiverFlowError(
            f"Section {sid} has no velocity at any of its {int(wet.sum())} wetted stations "
            f"({', '.join(_station_ranges(stations, xy, wet))}): it does not cross the water area of the velocity "
            f"raster (extent {xmin:.2f}, {ymin:.2f} - {xmax:.2f}, {ymax:.2f}, in its CRS). Draw the section across "
            "the river where the raster has velocity, or check the layers' CRS.")

    normal = line.normal_at(stations)  # turned below so that Q > 0
    seed_depth = settings.index_min_relative_depth * depth.max()
    seeds = measured & wet & (depth >= seed_depth)
    if not np.any(seeds):
        seeds = measured & wet
    fill = _fill_matrix(stations, depth, measured, seeds, settings.depth_exponent)
    vn_meas = (u * normal[:, 0] + v * normal[:, 1])[measured]
    coef = alpha * widths * depth
    q_raw = float(coef @ (fill @ vn_meas))
    sign = downstream_sign(q_raw)
    if q_raw == 0.0:
        warnings.append("The measured flow through the section is zero: the flow runs along the line. "
                        "Draw the section across the flow.")
    normal = normal * sign
    vn_meas = vn_meas * sign
    v_normal = fill @ vn_meas
    unit_q = alpha * v_normal * depth
    panel_q = unit_q * widths
    total_abs = float(np.abs(panel_q).sum())
    filled = ~measured
    filled_fraction = float(np.abs(panel_q[filled]).sum() / total_abs) if total_abs > 0 else 0.0

    # Mean directions: discharge-weighted over the measured verticals.
    wq = (widths * depth)[measured]
    mean_n = (normal[measured] * wq[:, None]).sum(axis=0)
    mean_flow = np.array([(u[measured] * wq).sum(), (v[measured] * wq).sum()])
    return {"u": u, "v": v, "std": std, "measured": measured, "normal": normal, "fill": fill,
            "v_normal": v_normal, "unit_q": unit_q, "discharge": float(panel_q.sum()),
            "area": float((depth * widths).sum()), "filled_fraction": filled_fraction,
            "normal_azimuth": azimuth(*mean_n), "flow_azimuth": azimuth(*mean_flow),
            "drawn_from": bank_drawn_from(sign)}


def _result_warnings(sid, geometry, flow, settings, warnings):
    """Filled stations, the MAX_FILLED_FRACTION refusal, upstream flow, an oblique section."""
    stations, xy, depth = geometry["stations"], geometry["xy"], geometry["depth"]
    wet = depth > 0
    filled_fraction = flow["filled_fraction"]
    missing_wet = ~flow["measured"] & wet
    if np.any(missing_wet):
        warnings.append(f"No velocity at {int(missing_wet.sum())} of {int(wet.sum())} wetted stations, filled with "
                        f"the velocity index v/d^{settings.depth_exponent:.3g}: "
                        + "; ".join(_station_ranges(stations, xy, missing_wet))
                        + f". They carry {100 * filled_fraction:.1f} % of the discharge.")
    if filled_fraction > settings.max_filled_fraction:
        raise RiverFlowError(
            f"Section {sid}: {100 * filled_fraction:.1f} % of the discharge would be filled rather than measured, "
            f"over MAX_FILLED_FRACTION = {settings.max_filled_fraction:g}. Velocity is missing at "
            + "; ".join(_station_ranges(stations, xy, missing_wet))
            + ". Move the section to where the velocity raster covers the water, or raise MAX_FILLED_FRACTION.")
    reverse = wet & (flow["unit_q"] < 0)
    if np.any(reverse):
        warnings.append(f"Upstream (negative) flow at {int(reverse.sum())} stations: "
                        + "; ".join(_station_ranges(stations, xy, reverse)) + " (eddy or wrong vectors).")
    angle = abs((flow["flow_azimuth"] - flow["normal_azimuth"] + 180.0) % 360.0 - 180.0)
    if angle > 45.0:
        warnings.append(f"The mean flow crosses the section at {angle:.0f} deg from its normal; only the normal "
                        "component counts. Draw the section perpendicular to the flow (ISO 748).")


def read_velocity_near(path, xmin, ymin, xmax, ymax, margin=2.0):
    """The part of a velocity raster around a bounding box (plus ``margin`` cells), as a VelocityRaster.

    Same band conventions as :func:`~..geotiff.read_velocity_raster` (u, v,
    optional ``speed_std`` found by band description), but reads only the
    window the sections need: orthomosaic velocity rasters at 1 cm are large.
    Returns ``None`` when the box misses the raster entirely.
    """
    from osgeo import gdal

    from ..geotiff import Grid, VelocityRaster, read_grid, read_velocity_raster

    gdal.UseExceptions()
    grid = read_grid(path)
    c0 = int(math.floor((xmin - grid.x0) / grid.res - margin))
    c1 = int(math.ceil((xmax - grid.x0) / grid.res + margin))
    r0 = int(math.floor((grid.y0 - ymax) / grid.res - margin))
    r1 = int(math.ceil((grid.y0 - ymin) / grid.res + margin))
    c0, r0 = max(c0, 0), max(r0, 0)
    c1, r1 = min(c1, grid.width), min(r1, grid.height)
    if c1 <= c0 or r1 <= r0:
        return None
    if (c1 - c0) * (r1 - r0) >= 0.5 * grid.width * grid.height:
        return read_velocity_raster(path)
    # The shared reader (units check, bands by description) on a VRT window: no pixels are copied.
    import shutil
    import tempfile

    folder = tempfile.mkdtemp(prefix="riverflow-discharge-")
    try:
        vrt = os.path.join(folder, "window.vrt")
        src = gdal.Open(path)
        ds = gdal.Translate(vrt, src, format="VRT", srcWin=[c0, r0, c1 - c0, r1 - r0])
        for i in range(1, src.RasterCount + 1):  # keep band names and metadata on the window
            ds.GetRasterBand(i).SetDescription(src.GetRasterBand(i).GetDescription())
        ds.SetMetadata(src.GetMetadata() or {})
        ds = None
        vel = read_velocity_raster(vrt)
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    sub = Grid(grid.x0 + c0 * grid.res, grid.y0 - r0 * grid.res, grid.res, c1 - c0, r1 - r0, grid.crs_wkt)
    return VelocityRaster(sub, vel.u, vel.v, vel.bands, vel.metadata)
