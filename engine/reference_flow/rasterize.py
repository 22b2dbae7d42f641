"""Linear interpolation of a FEM velocity field onto a raster grid.

The paper supervises MF-RAFT with SWE-FE velocity vectors linked to the
georeferenced imagery (sections 2.2, 2.5); the FE solution is linear inside
each triangle (linear shape functions), so barycentric interpolation of the
node values reproduces it exactly. Cells whose centre lies outside every face
stay NaN: nothing is extrapolated beyond the mesh.

The scan is vectorised per block of raster rows: every triangle that touches
the block is cut into row spans (the columns whose centres its edges
enclose), and the plane of each span is spread over its cells with
difference arrays and cumulative sums (see :func:`scan_block`). Memory is
bounded by ``block_cells`` (cells per block, about 60 bytes each) plus the
spans of the triangles in the block, not by the size of the grid.
"""

import dataclasses
import os

import numpy as np

from ..errors import RiverFlowError
from ..progress import NO_PROGRESS

#: Barycentric tolerance: a cell centre on an edge (to rounding) belongs to the face.
INSIDE_TOLERANCE = 1e-9

DEFAULT_BLOCK_CELLS = 1_000_000


@dataclasses.dataclass
class Triangulation:
    """Triangles ready for the scan: (M, 3) node indices plus the face each came from.

    ``source_face`` maps each triangle to its face in the original mesh (quads
    give two triangles), for face-centred data. ``dropped_degenerate`` counts
    zero-area faces left out.
    """

    triangles: np.ndarray
    source_face: np.ndarray
    dropped_degenerate: int = 0


def triangulate_faces(nodes_xy, faces):
    """Split faces into triangles; drop zero-area ones.

    ``faces`` (M, 3) or (M, 4); in a (M, 4) array a negative 4th index marks a
    triangle. Quads are split along the diagonal 0-2, as QGIS's triangular
    mesh does; a field linear over the quad is reproduced exactly either way.
    """
    xy = np.asarray(nodes_xy, dtype=np.float64)[:, :2]
    faces = np.asarray(faces, dtype=np.int64)
    if faces.ndim != 2 or faces.shape[1] not in (3, 4):
        raise RiverFlowError(f"Faces must have 3 or 4 nodes each; got an array of shape {faces.shape}.")
    if faces.size and (faces[:, :3].min() < 0 or faces.max() >= len(xy)):
        raise RiverFlowError(f"The mesh faces refer to nodes outside 0..{len(xy) - 1}: the mesh file is corrupt.")
    ids = np.arange(len(faces))
    tris = [faces[:, :3]]
    src = [ids]
    if faces.shape[1] == 4:
        quad = faces[:, 3] >= 0
        q = faces[quad]

        def twice_area(a, b, c):
            pa, pb, pc = xy[q[:, a]], xy[q[:, b]], xy[q[:, c]]
            return (pb[:, 0] - pa[:, 0]) * (pc[:, 1] - pa[:, 1]) - (pc[:, 0] - pa[:, 0]) * (pb[:, 1] - pa[:, 1])

        use_13 = np.sign(twice_area(0, 1, 2)) != np.sign(twice_area(0, 2, 3))
        tris[0] = tris[0].copy()
        first = np.flatnonzero(quad)[use_13]
        tris[0][first] = q[use_13][:, [0, 1, 3]]
        tris.append(np.where(use_13[:, None], q[:, [1, 2, 3]], q[:, [0, 2, 3]]))
        src.append(ids[quad])
    tris = np.concatenate(tris)
    src = np.concatenate(src)
    p0, p1, p2 = xy[tris[:, 0]], xy[tris[:, 1]], xy[tris[:, 2]]
    area2 = (p1[:, 0] - p0[:, 0]) * (p2[:, 1] - p0[:, 1]) - (p2[:, 0] - p0[:, 0]) * (p1[:, 1] - p0[:, 1])
    # relative to the squared edge length: a sliver with a 1e-12 aspect ratio is degenerate too
    scale = np.maximum.reduce([_squared_length(p1 - p0), _squared_length(p2 - p1), _squared_length(p0 - p2)])
    good = np.abs(area2) > 1e-12 * scale
    good &= np.isfinite(area2)
    return Triangulation(tris[good], src[good], int((~good).sum()))


def _squared_length(d):
    # the two columns added as np.sum(d ** 2, 1) adds them, without a reduction along a length-2 axis
    return d[:, 0] ** 2 + d[:, 1] ** 2


def check_overlap(grid, nodes_xy, what="The mesh"):
    """Refuse a grid that does not overlap the nodes' extent, naming both extents."""
    xy = np.asarray(nodes_xy, dtype=np.float64)
    xmin, ymin = np.nanmin(xy[:, 0]), np.nanmin(xy[:, 1])
    xmax, ymax = np.nanmax(xy[:, 0]), np.nanmax(xy[:, 1])
    gx0, gy0, gx1, gy1 = grid.extent
    if xmax < gx0 or xmin > gx1 or ymax < gy0 or ymin > gy1:
        raise RiverFlowError(
            f"{what} ({xmin:.3f}, {ymin:.3f}) - ({xmax:.3f}, {ymax:.3f}) does not overlap the output grid "
            f"({gx0:.3f}, {gy0:.3f}) - ({gx1:.3f}, {gy1:.3f}) in the grid CRS. Check that REFERENCE / EXTENT "
            "covers the river reach and that the mesh CRS is set correctly.")


class _TriangleTable:
    """Per-triangle plane coefficients, row spans geometry and cell-row ranges, sorted by first row."""

    def __init__(self, grid, xy, triangles):
        xs = xy[:, 0][triangles]
        ys = xy[:, 1][triangles]
        # Cell rows whose centre line can cross the triangle (centre row r at y0 - (r + .5) res).
        # the extremes of three columns element-wise: a reduction along a length-3 axis is several times slower
        r0 = np.maximum(np.ceil((grid.y0 - _max3(ys)) / grid.res - 0.5 - INSIDE_TOLERANCE), 0)
        r1 = np.minimum(np.floor((grid.y0 - _min3(ys)) / grid.res - 0.5 + INSIDE_TOLERANCE), grid.height - 1)
        c0 = np.ceil((_min3(xs) - grid.x0) / grid.res - 0.5 - INSIDE_TOLERANCE)
        c1 = np.floor((_max3(xs) - grid.x0) / grid.res - 0.5 + INSIDE_TOLERANCE)
        keep = (r1 >= r0) & (c1 >= np.maximum(c0, 0)) & (np.minimum(c1, grid.width - 1) >= c0)
        keep_index = np.flatnonzero(keep)
        # whole rows as integers: the stable sort is then the same order, faster on a mesh stored row-wise
        keep_index = keep_index[np.argsort(r0[keep_index].astype(np.int32), kind="stable")]
        del c0, c1, keep
        self.xy = xy
        self.keep_index = keep_index
        # int32 rows and nodes: a million-node mesh costs ~100 bytes a triangle here
        self.r0 = r0[keep_index].astype(np.int32)
        self.r1 = r1[keep_index].astype(np.int32)
        del r0, r1
        self.r1_running_max = np.maximum.accumulate(self.r1) if len(self.r1) else self.r1
        self.triangles = triangles[keep_index].astype(np.int32)
        xs, ys = xs[keep_index], ys[keep_index]
        # Vertices ordered top (largest y; tie: smallest x), mid, bottom: every edge
        # then runs from its upper end, the same way in both faces that share it.
        sx, sy = _top_mid_bottom(xs, ys)
        # one contiguous array per coordinate: the scan gathers them span by span
        self.top_x, self.top_y = sx[:, 0].copy(), sy[:, 0].copy()
        self.mid_x, self.mid_y = sx[:, 1].copy(), sy[:, 1].copy()
        self.slope_long = _slope(sx[:, 0], sy[:, 0], sx[:, 2], sy[:, 2])
        self.slope_top_mid = _slope(sx[:, 0], sy[:, 0], sx[:, 1], sy[:, 1])
        self.slope_mid_bottom = _slope(sx[:, 1], sy[:, 1], sx[:, 2], sy[:, 2])

    def planes(self, idx, values):
        """Per triangle ``idx`` and band: value at node 0 and gradient (d/dx, d/dy).

        Barycentric l1, l2 of q solve [p1-p0, p2-p0] [l1 l2]^T = q - p0; the
        interpolant v0 + l1 (v1 - v0) + l2 (v2 - v0) is then a plane. Relative
        to p0, so UTM-sized coordinates lose no digits.
        """
        nodes = self.triangles[idx]
        p0 = self.xy[nodes[:, 0]]
        e1 = self.xy[nodes[:, 1]] - p0
        e2 = self.xy[nodes[:, 2]] - p0
        det = e1[:, 0] * e2[:, 1] - e2[:, 0] * e1[:, 1]
        v0 = values[nodes[:, 0]]
        d1 = values[nodes[:, 1]] - v0
        d2 = values[nodes[:, 2]] - v0
        gx = (e2[:, 1, None] * d1 - e1[:, 1, None] * d2) / det[:, None]
        gy = (e1[:, 0, None] * d2 - e2[:, 0, None] * d1) / det[:, None]
        return p0, v0, gx, gy

    def in_rows(self, row0, row1):
        """Indices of triangles whose cell rows meet [row0, row1)."""
        # r0 is sorted: triangles starting below the block are a suffix cut off.
        # (the row as the arrays' int32: a Python int would have numpy convert the whole array at each call)
        end = np.searchsorted(self.r0, np.int32(row1), side="left")
        # r1_running_max is sorted too: the prefix that ended above the block is skipped.
        start = np.searchsorted(self.r1_running_max[:end], np.int32(row0), side="left") if end else 0
        idx = np.arange(start, end)
        return idx[self.r1[idx] >= row0]


def _max3(a):
    return np.maximum(np.maximum(a[:, 0], a[:, 1]), a[:, 2])


def _min3(a):
    return np.minimum(np.minimum(a[:, 0], a[:, 1]), a[:, 2])


def _top_mid_bottom(xs, ys):
    """Per row of (M, 3) vertex coordinates: the vertices sorted by y descending, then x ascending, then
    index, as (M, 3) x and y arrays.

    Three compare-exchanges (a sorting network for three) on whole columns; with the index as the last
    key the order is total, so it is exactly that of stable sorts by x and then by -y (finite coordinates:
    triangles with a NaN vertex are left out as degenerate).
    """
    cols = [(xs[:, j], ys[:, j], np.full(len(xs), j, dtype=np.int8)) for j in range(3)]

    def exchange(p, q):
        (xa, ya, ia), (xb, yb, ib) = cols[p], cols[q]
        after = (ya < yb) | ((ya == yb) & ((xa > xb) | ((xa == xb) & (ia > ib))))
        first, second = cols[p], cols[q]
        cols[p] = tuple(np.where(after, b, a) for a, b in zip(first, second))
        cols[q] = tuple(np.where(after, a, b) for a, b in zip(first, second))

    exchange(0, 1)
    exchange(1, 2)
    exchange(0, 1)
    return np.stack([c[0] for c in cols], 1), np.stack([c[1] for c in cols], 1)


def _slope(xa, ya, xb, yb):
    """dx/dy of the edge from the upper end a to the lower end b; 0 for horizontal edges."""
    dy = yb - ya
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(dy != 0, (xb - xa) / np.where(dy != 0, dy, 1.0), 0.0)


def _row_spans(grid, table, tri, rows):
    """First and last column of the cell centres inside triangle ``tri`` on each row ``rows``.

    The row's centre line meets the triangle in one segment between the long
    edge (top to bottom vertex) and one of the two short edges. Each edge is
    evaluated from its upper end with its own slope, so two faces sharing an
    edge compute the same crossing to the bit and no cell between them is lost.
    """
    y = grid.y0 - (rows + 0.5) * grid.res
    xt, yt = table.top_x[tri], table.top_y[tri]
    xm, ym = table.mid_x[tri], table.mid_y[tri]
    x_long = xt + (y - yt) * table.slope_long[tri]
    x_short = np.where(y > ym, xt + (y - yt) * table.slope_top_mid[tri], xm + (y - ym) * table.slope_mid_bottom[tri])
    xl = np.minimum(x_long, x_short)
    xr = np.maximum(x_long, x_short)
    # centre col c at x0 + (c + .5) res; INSIDE_TOLERANCE keeps centres exactly on an edge
    c0 = np.ceil((xl - grid.x0) / grid.res - 0.5 - INSIDE_TOLERANCE)
    c1 = np.floor((xr - grid.x0) / grid.res - 0.5 + INSIDE_TOLERANCE)
    np.maximum(c0, 0, out=c0)
    np.minimum(c1, grid.width - 1, out=c1)
    return c0.astype(np.int64), c1.astype(np.int64)


def scan_block(grid, table, idx, row0, row1, values, out, per_triangle=False):
    """Interpolate the triangles ``idx`` of ``table`` into ``out`` (k, row1-row0, width).

    ``values``: (N, k) node values, or with ``per_triangle`` (T, k) one value
    per triangle of ``table`` (constant over the face).

    Inside a triangle the linear (barycentric) interpolant is a plane, so on
    one raster row it is a straight line over the span of columns the row
    crosses: zero second difference inside the span. Each span therefore puts
    four numbers into a second-difference array (``np.bincount``), and two
    cumulative sums along the rows give every cell its value without a
    per-cell gather. A constant 1 done the same way counts the covering spans:
    cells with none are nodata, and a centre exactly on an edge shared by two
    faces takes the mean of two equal values.
    """
    k = values.shape[1]
    height = row1 - row0
    if not len(idx):
        return
    # Plane of each triangle and component: value(x, y) = v0 + gx (x - x0') + gy (y - y0').
    if per_triangle:
        origin = table.xy[table.triangles[idx, 0]]
        v0 = values[idx]
        gx = np.zeros_like(v0)
        gy = np.zeros_like(v0)
    else:
        origin, v0, gx, gy = table.planes(idx, values)
    # A face with a NaN node (dry, no data) covers nothing: its cells stay nodata, and its
    # NaN never enters the running sums of its row.
    finite = np.ones(len(idx), dtype=bool)
    for band in range(k):
        finite &= np.isfinite(v0[:, band]) & np.isfinite(gx[:, band]) & np.isfinite(gy[:, band])
    if not finite.all():
        idx, origin, v0, gx, gy = idx[finite], origin[finite], v0[finite], gx[finite], gy[finite]
    r0 = np.maximum(table.r0[idx], row0)
    r1 = np.minimum(table.r1[idx], row1 - 1)
    nrows = np.maximum(r1 - r0 + 1, 0)
    n_pairs = int(nrows.sum())
    if n_pairs == 0:
        return
    local = np.repeat(np.arange(len(idx)), nrows)
    rows = r0[local] + (np.arange(n_pairs) - np.repeat(np.cumsum(nrows) - nrows, nrows))
    c0, c1 = _row_spans(grid, table, idx[local], rows)
    keep = c1 >= c0
    local, rows, c0, c1 = local[keep], rows[keep], c0[keep], c1[keep]
    if not len(c0):
        return
    # Second differences along each row, two spare columns so that "after the last" (+1) never
    # spills into the next row; one layer a band, and the count of covering spans beside them.
    stride = grid.width + 2
    size = height * stride
    first = (rows - row0) * stride + c0
    after = first + (c1 - c0 + 1)
    # value on the span: alpha at its first cell, + slope per column, to end at its last cell
    # gathers from contiguous per-triangle columns (a 1-D take is cheaper than a [local, band] gather)
    dx = grid.x0 + (c0 + 0.5) * grid.res - np.ascontiguousarray(origin[:, 0])[local]
    dy = grid.y0 - (rows + 0.5) * grid.res - np.ascontiguousarray(origin[:, 1])[local]
    span = (c1 - c0).astype(np.float64)
    where = np.concatenate([first, first + 1, after, after + 1])
    # The count of covering spans: a span is a run of ones, so its first differences (+1 at its first
    # cell, -1 one past its last) and one cumulative sum give it, in integers, the same numbers as the
    # second differences would. Each band's layer on its own, the entries of a cell in the same order.
    count = np.bincount(first, minlength=size)
    count -= np.bincount(after, minlength=size)
    count = np.cumsum(count.reshape(height, stride), axis=1)[:, :grid.width]
    del first, after
    sums = np.empty((k, height, stride))
    for band in range(k):
        gx_span = np.ascontiguousarray(gx[:, band])[local]
        slope = gx_span * grid.res
        alpha = np.ascontiguousarray(v0[:, band])[local] + gx_span * dx + np.ascontiguousarray(gy[:, band])[local] * dy
        del gx_span
        end = alpha + slope * span
        sums[band] = np.bincount(where, np.concatenate([alpha, slope - alpha, -end - slope, end]),
                                 minlength=size).reshape(height, stride)
    del dx, dy, span, where
    np.cumsum(sums, axis=2, out=sums)
    np.cumsum(sums, axis=2, out=sums)
    uncovered = count == 0
    # only centres exactly on a shared edge are covered twice: there, take the mean
    shared = bool(count.max() > 1)
    for band in range(k):
        plane = sums[band, :, :grid.width]
        if shared:
            with np.errstate(invalid="ignore", divide="ignore"):
                plane /= count
        np.copyto(out[band], plane, casting="unsafe")
        np.copyto(out[band], np.nan, where=uncovered)


def interpolate_on_grid(grid, nodes_xy, faces, values, location="vertices", block_sink=None,
                        progress=NO_PROGRESS, block_cells=DEFAULT_BLOCK_CELLS,
                        dtype=np.float32, threads=None):
    """Linear interpolation of mesh data onto ``grid``, block of rows by block.

    ``values``: (N, k) node values (``location="vertices"``) or (M, k) face
    values (``location="faces"``, constant inside each face). NaN values stay
    NaN. ``block_sink(row0, block)`` receives each (k, rows, width) block in
    order; without it the full (k, height, width) array is returned. ``threads``: blocks scanned at
    once (default one per CPU core; numpy releases the GIL in the scan's array work), each result the
    same as a block scanned alone, handed on in row order.
    Raises :class:`RiverFlowError` on a grid that misses the mesh.
    """
    xy = np.asarray(nodes_xy, dtype=np.float64)[:, :2]
    values = np.asarray(values, dtype=np.float64)
    if values.ndim == 1:
        values = values[:, None]
    tri = triangulate_faces(xy, faces)
    if location == "vertices":
        if len(values) != len(xy):
            raise RiverFlowError(f"{len(values)} node values for {len(xy)} nodes: the dataset does not belong "
                                 "to this mesh.")
    elif location == "faces":
        n_faces = len(np.asarray(faces))
        if len(values) != n_faces:
            raise RiverFlowError(f"{len(values)} face values for {n_faces} faces: the dataset does not belong "
                                 "to this mesh.")
    else:
        raise ValueError(f"location must be 'vertices' or 'faces', not {location!r}")
    if not len(tri.triangles):
        raise RiverFlowError("The mesh has no face with a non-zero area: every face is degenerate "
                             "(collinear or repeated nodes). Check the mesh file.")
    if tri.dropped_degenerate:
        progress.info(f"{tri.dropped_degenerate} degenerate (zero-area) face(s) left out of the interpolation.")
    used = np.zeros(len(xy), dtype=bool)
    used[tri.triangles.ravel()] = True  # the nodes of some face (a mask, not np.unique's sort)
    check_overlap(grid, xy[used])
    table = _TriangleTable(grid, xy, tri.triangles)
    per_triangle = location == "faces"
    tri_values = values[tri.source_face[table.keep_index]] if per_triangle else values
    k = values.shape[1]
    block_rows = int(max(1, min(grid.height, block_cells // max(grid.width, 1))))
    full = None if block_sink is not None else np.full((k,) + grid.shape, np.nan, dtype=dtype)
    threads = max(1, int(threads)) if threads else max(1, os.cpu_count() or 1)

    def scan(row0):
        row1 = min(grid.height, row0 + block_rows)
        block = np.full((k, row1 - row0, grid.width), np.nan, dtype=dtype)
        scan_block(grid, table, table.in_rows(row0, row1), row0, row1, tri_values, block, per_triangle)
        return block

    def deliver(row0, block):
        progress.update(row0 / grid.height, "interpolating")
        if block_sink is not None:
            block_sink(row0, block)
        else:
            full[:, row0:row0 + block.shape[1]] = block

    starts = range(0, grid.height, block_rows)
    if threads == 1 or len(starts) == 1:
        for row0 in starts:
            progress.update(row0 / grid.height, "interpolating")
            deliver(row0, scan(row0))
    else:
        from collections import deque
        from concurrent.futures import ThreadPoolExecutor

        # at most ``threads`` blocks in flight: memory stays that of ``threads`` blocks
        with ThreadPoolExecutor(threads) as pool:
            pending = deque()
            for row0 in starts:
                if len(pending) >= threads:
                    done_row0, future = pending.popleft()
                    deliver(done_row0, future.result())
                pending.append((row0, pool.submit(scan, row0)))
            while pending:
                done_row0, future = pending.popleft()
                deliver(done_row0, future.result())
    progress.update(1.0)
    return full
