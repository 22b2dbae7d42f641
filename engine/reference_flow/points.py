"""Scattered velocity samples -> triangles for the linear rasteriser.

The paper builds its SWE-FE geometry from "the 2D Delaunay triangulation ...
with linear shape functions" (section 2.2); the same construction turns
measured or exported point velocities into a piecewise-linear field.
"""

import re

import numpy as np

from ..errors import RiverFlowError


def components_from_speed_direction(speed, azimuth_deg):
    """(u, v) from speed and azimuth (deg clockwise from north, direction flowed towards)."""
    az = np.radians(np.asarray(azimuth_deg, dtype=np.float64))
    s = np.asarray(speed, dtype=np.float64)
    return s * np.sin(az), s * np.cos(az)


def delaunay_triangles(xy, max_edge=None):
    """Delaunay triangles (M, 3) of the points; ``max_edge`` drops longer-edged ones.

    Duplicate points are merged first (the first sample wins) so that the
    triangulation does not fail on repeated coordinates; returns
    ``(triangles, kept_point_index)`` where triangles index the kept points.
    """
    from scipy.spatial import Delaunay, QhullError

    xy = np.asarray(xy, dtype=np.float64)[:, :2]
    finite = np.all(np.isfinite(xy), axis=1)
    if finite.sum() < 3:
        raise RiverFlowError(f"Only {int(finite.sum())} point(s) with valid coordinates: at least 3 are needed "
                             "to triangulate.")
    _, first = np.unique(xy[finite], axis=0, return_index=True)
    kept = np.flatnonzero(finite)[np.sort(first)]
    pts = xy[kept]
    if len(pts) < 3:
        raise RiverFlowError("Fewer than 3 distinct point locations: at least 3 are needed to triangulate.")
    # Qhull works best near the origin: UTM coordinates are shifted first.
    shift = pts.mean(axis=0)
    try:
        tri = Delaunay(pts - shift).simplices.astype(np.int64)
    except QhullError as err:
        raise RiverFlowError("The velocity points cannot be triangulated: they are all on one line (or "
                             f"nearly so). Add points across the channel. ({str(err).splitlines()[0]})") from err
    if max_edge is not None and max_edge > 0:
        p = pts[tri]
        edges = np.stack([np.hypot(*(p[:, 1] - p[:, 0]).T), np.hypot(*(p[:, 2] - p[:, 1]).T),
                          np.hypot(*(p[:, 0] - p[:, 2]).T)], axis=1)
        tri = tri[edges.max(axis=1) <= max_edge]
        if not len(tri):
            raise RiverFlowError(f"MAX_EDGE = {max_edge} m removes every triangle: the points are further apart "
                                 "than that. Raise MAX_EDGE (or set 0 to keep all triangles).")
    return tri, kept


#: Column names tried, in order, when U_FIELD / V_FIELD / X / Y are not given.
U_NAMES = ("u", "vx", "velocity_u", "vel_u", "u_ms", "ve", "east")
V_NAMES = ("v", "vy", "velocity_v", "vel_v", "v_ms", "vn", "north")
X_NAMES = ("x", "easting", "east_m", "xcoord", "x_m", "lon", "longitude")
Y_NAMES = ("y", "northing", "north_m", "ycoord", "y_m", "lat", "latitude")


class PointTable:
    """Velocity samples read from a file: coordinates, named columns, optional triangles."""

    def __init__(self, xy, columns, triangles=None, source="", text_columns=None):
        self.xy = np.asarray(xy, dtype=np.float64)
        self.columns = dict(columns)
        self.triangles = triangles
        self.source = source
        #: columns that are not all numbers: name -> (line number, first value that is not a number)
        self.text_columns = dict(text_columns or {})

    def find(self, wanted, candidates, role, fix=None):
        """The column ``wanted`` (or the first of ``candidates``); an error lists the columns found.

        ``role`` names what the column is for (a parameter name, or e.g. "the
        x coordinate"); ``fix`` is the advice when no column fits (default:
        name the column in the ``role`` parameter).
        """
        lowered = {name.lower(): name for name in self.columns}
        text = {name.lower(): name for name in self.text_columns}
        names = [wanted] if wanted else list(candidates)
        for name in names:
            if name and name.lower() in lowered:
                return self.columns[lowered[name.lower()]]
            if name and name.lower() in text:
                column = text[name.lower()]
                line, value = self.text_columns[column]
                comma = " (a decimal comma? write numbers with a point)" if re.fullmatch(
                    r"[-+]?\d+,\d*", value.strip()) else ""
                raise RiverFlowError(
                    f"{self.source or 'The point file'}: the column '{column}' ({role}) holds text where numbers are "
                    f"expected: line {line} has '{value[:40]}'{comma}. Correct that value or remove the row.")
        found = ", ".join(list(self.columns) + [f"{n} (text)" for n in self.text_columns]) or "none"
        what = f"'{wanted}'" if wanted else "a column named " + " / ".join(candidates)
        raise RiverFlowError(
            f"{self.source or 'The point file'}: cannot find {what} for {role}. Columns found: {found}. "
            + (fix or f"Name the column in the {role} parameter."))


def read_point_table(path):
    """A COMSOL text export (``%`` headers, spreadsheet or sectionwise) or a CSV with a header row.

    COMSOL files give x and y as the first two columns and their value columns
    by the names of the last ``%`` header line (else ``c3``, ``c4``, ...).
    """
    import csv
    import os

    from ..mesh_formats import read_comsol_text

    if not os.path.exists(path):
        raise RiverFlowError(f"Point file not found: {path}")
    with open(path, encoding="utf-8-sig", errors="replace") as inp:
        first = ""
        for line in inp:
            if line.strip():
                first = line.strip()
                break
    numeric = bool(first) and _is_number(first.replace(",", " ").replace(";", " ").split()[0])
    if first.startswith("%") or numeric:
        export = read_comsol_text(path)
        columns = {name: export.values[:, i] for i, name in enumerate(export.columns)}
        return PointTable(export.xy, columns, export.triangles, os.path.basename(path))
    with open(path, encoding="utf-8-sig", errors="replace", newline="") as inp:
        sample = inp.read(4096)
        inp.seek(0)
        try:
            dialect = csv.Sniffer().sniff(sample, delimiters=",;\t ")
        except csv.Error:
            dialect = csv.excel
        reader = csv.reader(inp, dialect)
        header = [h.strip() for h in next(reader)]
        rows, line_numbers = [], []
        for r in reader:
            if any(c.strip() for c in r):
                rows.append(r)
                line_numbers.append(reader.line_num)
    columns, text_columns = {}, {}
    for i, name in enumerate(header):
        try:
            columns[name] = np.array([float(r[i]) if i < len(r) and r[i].strip() else np.nan for r in rows])
        except ValueError:  # a text column (ids, notes), or a number column with a typo: remember where
            for r, line in zip(rows, line_numbers):
                if i < len(r) and r[i].strip() and not _is_number(r[i]):
                    text_columns[name] = (line, r[i].strip())
                    break
    table = PointTable(np.zeros((len(rows), 2)), columns, None, os.path.basename(path), text_columns)
    x = table.find(None, X_NAMES, "x coordinate",
                   fix="Name the coordinate columns x and y (or easting and northing).")
    y = table.find(None, Y_NAMES, "y coordinate",
                   fix="Name the coordinate columns x and y (or easting and northing).")
    table.xy = np.column_stack([x, y])
    return table


def _is_number(text):
    try:
        float(text)
        return True
    except ValueError:
        return False
