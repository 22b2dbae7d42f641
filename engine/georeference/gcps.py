"""Ground control points: QGIS Georeferencer ``.points`` files and CSV tables.

* ``.points`` (QGIS Georeferencer): optional ``#CRS: <WKT>`` line, header
  ``mapX,mapY,sourceX,sourceY,enable,dX,dY,residual``; ``sourceY`` is MINUS
  the row. QGIS places an ungeoreferenced image with its top-left *corner*
  at (0, 0), one unit per pixel, so the centre of the top-left pixel is
  ``sourceX, sourceY = 0.5, -0.5``. Rows with ``enable = 0`` are skipped as
  in the Georeferencer.
* CSV: header required, columns ``x,y,z,col,row`` and optionally ``id``
  (any order, comma / semicolon / tab separated, ``z`` may be empty). ``col``
  and ``row`` are OpenCV pixel coordinates: the centre of the top-left pixel
  is (0, 0). A ``#CRS: <WKT or EPSG:code>`` comment line is honoured.

In memory every pixel coordinate follows the OpenCV convention.
"""

import csv
import dataclasses
import io
import os

import numpy as np

from ..errors import RiverFlowError

#: QGIS Georeferencer source coordinates are corner-based; OpenCV is centre-based.
POINTS_PIXEL_OFFSET = 0.5


@dataclasses.dataclass
class GcpSet:
    ids: list
    #: map coordinates (n, 3): x, y, z (z NaN when the file has none)
    world: np.ndarray
    #: image coordinates (n, 2): col, row (OpenCV convention), distorted (as measured)
    pixels: np.ndarray
    crs_wkt: str = ""
    source: str = ""

    def __len__(self):
        return len(self.ids)

    @property
    def has_z(self):
        return bool(len(self)) and bool(np.all(np.isfinite(self.world[:, 2])))


def read_gcps(path):
    """Read a ``.points`` or CSV GCP file (by content, not only by extension)."""
    if not path:
        raise RiverFlowError("No GCP file given. Choose a QGIS Georeferencer .points file or a CSV "
                             "with columns x,y,z,col,row.")
    if not os.path.exists(path):
        raise RiverFlowError(f"GCP file not found: {path}.")
    try:
        with open(path, encoding="utf-8-sig") as f:
            text = f.read()
    except UnicodeDecodeError:
        raise RiverFlowError(f"GCP file {path} is not a text file (UTF-8). Export it as CSV or .points.") from None
    lines = text.splitlines()
    first_data = next((ln for ln in lines if ln.strip() and not ln.lstrip().startswith("#")), "")
    if path.lower().endswith(".points") or first_data.replace(" ", "").lower().startswith("mapx,mapy"):
        gcps = _parse_points(lines, path)
    else:
        gcps = _parse_csv(lines, path)
    if len(gcps) == 0:
        raise RiverFlowError(f"GCP file {path} holds no enabled ground control point.")
    return gcps


def _crs_line(line):
    return line.split(":", 1)[1].strip() if line.lstrip().upper().startswith("#CRS:") else None


def _number(text, line_no, column, path):
    try:
        value = float(text)
    except (TypeError, ValueError):
        raise RiverFlowError(
            f"GCP file {os.path.basename(path)}, line {line_no}: '{text}' in column {column} is not a "
            "number. Fix or delete that line (decimal point '.', no thousands separators).") from None
    if not np.isfinite(value):
        raise RiverFlowError(f"GCP file {os.path.basename(path)}, line {line_no}: column {column} is {text}.")
    return value


def _parse_points(lines, path):
    crs, ids, world, pixels = "", [], [], []
    header_seen = False
    row = 0  # GCP number as in the Georeferencer's table, disabled rows counted
    for no, raw in enumerate(lines, start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            crs = _crs_line(line) or crs
            continue
        fields = [f.strip() for f in line.split(",")]
        if not header_seen and fields[0].lower() == "mapx":
            header_seen = True
            continue
        if len(fields) < 4:
            raise RiverFlowError(
                f"GCP file {os.path.basename(path)}, line {no}: {len(fields)} values, a .points row needs "
                "at least mapX,mapY,sourceX,sourceY.")
        mx, my, sx, sy = (_number(fields[i], no, name, path)
                          for i, name in enumerate(("mapX", "mapY", "sourceX", "sourceY")))
        row += 1
        if len(fields) > 4 and fields[4] != "" and _number(fields[4], no, "enable", path) == 0:
            continue
        ids.append(str(row))
        world.append((mx, my, np.nan))
        pixels.append((sx - POINTS_PIXEL_OFFSET, -sy - POINTS_PIXEL_OFFSET))
    return GcpSet(ids, np.array(world, dtype=np.float64).reshape(-1, 3),
                  np.array(pixels, dtype=np.float64).reshape(-1, 2), crs, path)


def _parse_csv(lines, path):
    crs = ""
    body = []
    for no, raw in enumerate(lines, start=1):
        if raw.lstrip().startswith("#"):
            crs = _crs_line(raw) or crs
            continue
        if raw.strip():
            body.append((no, raw))
    if not body:
        raise RiverFlowError(f"GCP file {path} is empty.")
    header_line = body[0][1]
    delimiter = max((",", ";", "\t"), key=header_line.count)
    header = [h.strip().lower() for h in next(csv.reader(io.StringIO(header_line), delimiter=delimiter))]
    required = ("x", "y", "col", "row")
    lacking = [c for c in required if c not in header]
    if lacking:
        raise RiverFlowError(
            f"GCP file {os.path.basename(path)}, line {body[0][0]}: the header {header} lacks "
            f"{', '.join(lacking)}. A GCP CSV needs the header x,y,z,col,row (id optional), with col/row "
            "the image pixel (0,0 = centre of the top-left pixel); or use a QGIS .points file.")
    at = {name: header.index(name) for name in header}
    ids, world, pixels = [], [], []
    for no, raw in body[1:]:
        fields = [f.strip() for f in next(csv.reader(io.StringIO(raw), delimiter=delimiter))]
        if len(fields) < len(header):
            raise RiverFlowError(
                f"GCP file {os.path.basename(path)}, line {no}: {len(fields)} values for the "
                f"{len(header)} columns {header}. Fix or delete that line.")
        x, y, col, row = (_number(fields[at[c]], no, c, path) for c in required)
        z = np.nan
        if "z" in at and fields[at["z"]] != "":
            z = _number(fields[at["z"]], no, "z", path)
        ids.append(fields[at["id"]] if "id" in at and fields[at["id"]] else str(len(ids) + 1))
        world.append((x, y, z))
        pixels.append((col, row))
    return GcpSet(ids, np.array(world, dtype=np.float64).reshape(-1, 3),
                  np.array(pixels, dtype=np.float64).reshape(-1, 2), crs, path)


def write_gcps_csv(path, gcps):
    """Write a GCP CSV (x,y,z,col,row,id) in the convention :func:`read_gcps` reads."""
    from ..atomic import atomic_path

    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8", newline="") as f:
            if gcps.crs_wkt:
                f.write(f"#CRS: {gcps.crs_wkt}\n")
            w = csv.writer(f)
            w.writerow(["id", "x", "y", "z", "col", "row"])
            for i, (x, y, z), (c, r) in zip(gcps.ids, gcps.world, gcps.pixels):
                w.writerow([i, repr(float(x)), repr(float(y)), "" if not np.isfinite(z) else repr(float(z)),
                            repr(float(c)), repr(float(r))])
    return path


def write_points(path, gcps):
    """Write a QGIS Georeferencer ``.points`` file (sourceY = minus the row, corner-based)."""
    from ..atomic import atomic_path

    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8") as f:
            if gcps.crs_wkt:
                f.write(f"#CRS: {gcps.crs_wkt}\n")
            f.write("mapX,mapY,sourceX,sourceY,enable,dX,dY,residual\n")
            for (x, y, _), (c, r) in zip(gcps.world, gcps.pixels):
                f.write(f"{float(x)!r},{float(y)!r},{float(c + POINTS_PIXEL_OFFSET)!r},"
                        f"{float(-(r + POINTS_PIXEL_OFFSET))!r},1,0,0,0\n")
    return path


# ----------------------------------------------------------------------
# Checks with messages for the user
# ----------------------------------------------------------------------

def check_gcp_geometry(gcps, minimum, method):
    """Enough GCPs, not collinear on the ground nor in the image."""
    n = len(gcps)
    if n < minimum:
        raise RiverFlowError(
            f"{n} ground control point(s) found but the {method} needs at least {minimum}. Add GCPs "
            "spread around the area (e.g. on both banks, upstream and downstream).")
    for what, pts, unit in (("on the ground", gcps.world[:, :2], "m"), ("in the image", gcps.pixels, "px")):
        centred = pts - pts.mean(axis=0)
        s = np.linalg.svd(centred, compute_uv=False)
        if s[0] == 0 or s[1] / s[0] < 1e-3:
            spread = s[1] / np.sqrt(n) if n else 0.0
            raise RiverFlowError(
                f"The ground control points lie on one line {what} (spread across that line "
                f"{spread:.3g} {unit}): their geometry cannot fix a plane mapping. Add GCPs away from "
                "that line, e.g. on the other bank.")


def check_inside_image(gcps, width, height):
    c, r = gcps.pixels[:, 0], gcps.pixels[:, 1]
    outside = (c < -0.5) | (c > width - 0.5) | (r < -0.5) | (r > height - 0.5)
    if np.any(outside):
        bad = ", ".join(f"{gcps.ids[i]} (col {c[i]:.1f}, row {r[i]:.1f})" for i in np.flatnonzero(outside))
        raise RiverFlowError(
            f"GCP(s) {bad} lie outside the {width}x{height} px frame. Check that the GCP file belongs to "
            "this video and its pixel coordinates (in a .points file sourceY is minus the row).")


def check_metric_crs(crs_wkt, what="GCP"):
    """A projected CRS in metres (ground resolution is in m/px); returns the WKT."""
    if not crs_wkt:
        raise RiverFlowError(
            f"No coordinate reference system for the {what} coordinates. Set the CRS parameter (a projected "
            "CRS in metres, e.g. a UTM zone or the national grid), or add a '#CRS: EPSG:xxxx' line to the GCP file.")
    from osgeo import osr

    srs = osr.SpatialReference()
    try:
        if srs.SetFromUserInput(crs_wkt) != 0:
            raise RuntimeError
    except RuntimeError:
        raise RiverFlowError(f"Cannot read the coordinate reference system '{crs_wkt[:80]}'. "
                             "Give it as EPSG:code or WKT.") from None
    if srs.IsGeographic():
        name = srs.GetName() or "a geographic CRS"
        raise RiverFlowError(
            f"The CRS is {name}, geographic (degrees). Orthorectification needs a metric projected CRS, "
            "because RESOLUTION is in metres per pixel and velocities in m/s: reproject the GCPs to the "
            "local UTM zone or national grid (e.g. EPSG:3346 in Lithuania) and set CRS.")
    if srs.IsProjected() or srs.IsLocal():
        units = srs.GetLinearUnits()
        if abs(units - 1.0) > 1e-6:
            raise RiverFlowError(
                f"The CRS {srs.GetName()} has units of {srs.GetLinearUnitsName()} ({units} m); RiverFlow "
                "needs metres. Use a metric projected CRS.")
    else:
        raise RiverFlowError(f"The CRS {srs.GetName()} is not a projected CRS. Use a metric projected CRS.")
    return srs.ExportToWkt()
