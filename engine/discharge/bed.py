"""Bed profiles along a section from the three kinds of bed data.

* survey points (x, y, elevation): each point is projected on the line
  (station of the closest point of the polyline); points farther than
  ``max_offset`` metres from the line are left out;
* a table of ``station,elevation`` (stations in metres from the line's first
  vertex), optionally with a ``section_id`` column for several sections;
* a DEM raster: sampled bilinearly along the line at half its cell size.

The profile is piecewise linear in station between the bed points
(:class:`~.sections.BedProfile`).
"""

import csv
import math
import os

import numpy as np

from ..errors import RiverFlowError
from .sections import BedProfile

_STATION_NAMES = ("station", "chainage", "distance", "offset", "s")
_ELEVATION_NAMES = ("elevation", "bed", "bed_elevation", "z", "height", "level")
_SECTION_NAMES = ("section_id", "section", "id")


def bed_from_points(line, xyz, max_offset, source="bathymetry points"):
    """Profile from survey points ``xyz`` (n, 3) in the line's CRS."""
    xyz = np.asarray(xyz, dtype=np.float64).reshape(-1, 3)
    xyz = xyz[np.all(np.isfinite(xyz), axis=1)]
    n_all = len(xyz)
    if not len(xyz):
        raise RiverFlowError(f"The {source} hold no point with coordinates and a numeric elevation. "
                             "Check ELEVATION_FIELD.")
    # a whole-reach survey can hold millions of points: keep those in the line's box, project in chunks
    lo, hi = line.xy.min(axis=0) - max_offset, line.xy.max(axis=0) + max_offset
    box = np.all((xyz[:, :2] >= lo) & (xyz[:, :2] <= hi), axis=1)
    if box.sum() >= 2:
        xyz = xyz[box]
    parts = [line.project(xyz[i:i + 20000, :2]) for i in range(0, len(xyz), 20000)]
    stations = np.concatenate([p[0] for p in parts])
    offsets = np.concatenate([p[1] for p in parts])
    near = offsets <= max_offset
    if near.sum() < 2:
        nearest = np.sort(offsets)[:2]
        raise RiverFlowError(
            f"Only {int(near.sum())} of the {n_all} {source} lie within {max_offset:g} m of section "
            f"{line.section_id} ({line.describe()}); the nearest are {', '.join(f'{d:.2f}' for d in nearest)} m away. "
            "Survey the bed along the section, raise BED_SEARCH_DISTANCE, or check the layers' CRS.")
    return BedProfile(stations[near], xyz[near, 2], f"{int(near.sum())} {source} within {max_offset:g} m")


def read_bed_table(path):
    """Rows of a station/elevation CSV: ``{section_id or None: (stations, elevations)}``.

    Header names are matched case-insensitively (station / chainage / distance;
    elevation / bed / z; optional section_id / section); the delimiter is
    sniffed (comma, semicolon, tab).
    """
    if not os.path.exists(path):
        raise RiverFlowError(f"Bed table not found: {path}")
    with open(path, newline="", encoding="utf-8-sig") as f:
        text = f.read()
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    if len(lines) < 2:
        raise RiverFlowError(f"The bed table {path} needs a header line (station,elevation) and at least two rows.")
    try:
        dialect = csv.Sniffer().sniff(lines[0], delimiters=",;\t")
    except csv.Error:
        dialect = csv.excel
    rows = list(csv.reader(lines, dialect))
    header = [h.strip().lower() for h in rows[0]]

    def column(names, what, required=True):
        for n in names:
            if n in header:
                return header.index(n)
        if required:
            raise RiverFlowError(f"The bed table {path} has no {what} column (header: {', '.join(rows[0])}). "
                                 f"Name it one of: {', '.join(names)}.")
        return None

    i_s = column(_STATION_NAMES, "station")
    i_z = column(_ELEVATION_NAMES, "elevation")
    i_id = column(_SECTION_NAMES, "section", required=False)
    out = {}
    for n, row in enumerate(rows[1:], start=2):
        # a semicolon- or tab-separated table may use decimal commas
        comma = dialect.delimiter != ","
        try:
            s, z = (float(row[i].strip().replace(",", ".") if comma else row[i]) for i in (i_s, i_z))
        except (ValueError, IndexError):
            raise RiverFlowError(f"Line {n} of the bed table {path} has no numeric station and elevation: "
                                 f"{dialect.delimiter.join(row)!r}.") from None
        key = row[i_id].strip() if i_id is not None else None
        out.setdefault(key, ([], []))
        out[key][0].append(s)
        out[key][1].append(z)
    return out


def bed_from_table(table, section_id, path=""):
    """The profile of ``section_id`` from :func:`read_bed_table` output (a table without ids serves every section)."""
    if None in table:
        s, z = table[None]
    elif str(section_id) in table:
        s, z = table[str(section_id)]
    else:
        raise RiverFlowError(f"The bed table {path} has no rows for section {section_id} (it has "
                             f"{', '.join(sorted(table))}). Add them, or set ID_FIELD to the field that holds "
                             "these ids.")
    return BedProfile(s, z, f"bed table {os.path.basename(path)}")


def bed_from_dem(line, dem_path, line_crs_wkt="", step=None):
    """Profile sampled bilinearly from a DEM along ``line`` (coordinates in ``line_crs_wkt``)."""
    from osgeo import gdal, osr

    gdal.UseExceptions()
    if not os.path.exists(dem_path):
        raise RiverFlowError(f"Bed DEM not found: {dem_path}")
    ds = gdal.Open(dem_path)
    gt = ds.GetGeoTransform()
    if abs(gt[2]) > 1e-12 or abs(gt[4]) > 1e-12:
        raise RiverFlowError(f"The bed DEM {dem_path} is rotated; warp it north-up with gdalwarp first.")
    res = min(abs(gt[1]), abs(gt[5]))
    step = step or res / 2.0
    n = max(int(math.ceil(line.length / step)), 1)
    stations = np.linspace(0.0, line.length, n + 1)
    xy = line.point_at(stations)
    dem_wkt = ds.GetProjection()
    if line_crs_wkt and dem_wkt:
        src, dst = osr.SpatialReference(), osr.SpatialReference()
        src.ImportFromWkt(line_crs_wkt)
        dst.ImportFromWkt(dem_wkt)
        if not src.IsSame(dst):
            for ref in (src, dst):
                ref.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
            tr = osr.CoordinateTransformation(src, dst)
            xy = np.array(tr.TransformPoints(xy.tolist()))[:, :2]
    band = ds.GetRasterBand(1)
    nodata = band.GetNoDataValue()
    # read only the window under the line
    cols = (xy[:, 0] - gt[0]) / gt[1] - 0.5
    rows = (xy[:, 1] - gt[3]) / gt[5] - 0.5
    c_lo = max(int(math.floor(cols.min())), 0)
    r_lo = max(int(math.floor(rows.min())), 0)
    c_hi = min(int(math.floor(cols.max())) + 2, ds.RasterXSize)
    r_hi = min(int(math.floor(rows.max())) + 2, ds.RasterYSize)
    if c_hi <= c_lo or r_hi <= r_lo:
        raise RiverFlowError(f"Section {line.section_id} ({line.describe()}) lies outside the bed DEM {dem_path}. "
                             "Check the DEM covers the section and its CRS.")
    z = band.ReadAsArray(c_lo, r_lo, c_hi - c_lo, r_hi - r_lo).astype(np.float64)
    if nodata is not None:
        z[z == nodata] = np.nan
    c, r = cols - c_lo, rows - r_lo
    c0, r0 = np.floor(c).astype(int), np.floor(r).astype(int)
    fc, fr = c - c0, r - r0
    acc = np.zeros(len(xy))
    wsum = np.zeros(len(xy))
    for dr, dc, w in ((0, 0, (1 - fr) * (1 - fc)), (0, 1, (1 - fr) * fc), (1, 0, fr * (1 - fc)), (1, 1, fr * fc)):
        rr, cc = r0 + dr, c0 + dc
        inside = (rr >= 0) & (rr < z.shape[0]) & (cc >= 0) & (cc < z.shape[1])
        rr, cc = np.where(inside, rr, 0), np.where(inside, cc, 0)
        val = z[rr, cc]
        ok = inside & np.isfinite(val)
        w = np.where(ok, w, 0.0)
        wsum += w
        acc += np.where(ok, w * val, 0.0)
    elev = np.where(wsum >= 0.5, acc / np.where(wsum > 0, wsum, 1.0), np.nan)
    ok = np.isfinite(elev)
    if ok.sum() < 2:
        raise RiverFlowError(f"The bed DEM {dem_path} has no data along section {line.section_id} "
                             f"({line.describe()}). Check the DEM covers the section and its CRS.")
    return BedProfile(stations[ok], elev[ok], f"DEM {os.path.basename(dem_path)}")


def dem_gaps(profile, min_gap):
    """Stretches longer than ``min_gap`` without bed data (bridged linearly): [(start, end)]."""
    s = profile.stations
    d = np.diff(s)
    return [(float(s[i]), float(s[i + 1])) for i in np.flatnonzero(d > min_gap)]
