"""A predicted velocity raster against a reference raster (paper Tables 3-5).

The comparison runs on the prediction's grid: the reference is resampled
onto it with GDAL when the grids differ (bilinear; block average when the
reference is more than twice finer, so that it is not aliased), and its
vectors are rotated by the difference of grid north when the CRSs differ.
Metrics use the cells valid in both.

Table 5 groups patches by their valid-pixel coverage. Here the prediction
grid is cut into ``WINDOW`` x ``WINDOW`` cell windows (edge windows are
smaller; their coverage is over the cells they have); a window's coverage is
the share of its cells valid in both rasters, and each cell is reported in
the group of its window: ``<60%``, ``60-80%`` (inclusive), ``>80%``. The
low-speed filter uses one threshold for the whole raster, as the paper's
tables do, and is then applied within each group.
"""

import dataclasses
import math

import numpy as np

from ..errors import RiverFlowError
from ..geotiff import NODATA, VelocityRaster
from ..progress import Progress
from .metrics import low_speed_subset_name, summarize, summarize_with_low_speed_removed, vector_errors
from .rasters import pixel_scale, pixel_scale_note, read_checked_velocity

#: (label, lower bound, upper bound, lower inclusive, upper inclusive) of Table 5's groups
COVERAGE_GROUPS = (("<60%", 0.0, 0.6, False, False),
                   ("60-80%", 0.6, 0.8, True, True),
                   (">80%", 0.8, 1.0, False, True))


@dataclasses.dataclass
class RasterComparison:
    prediction: VelocityRaster
    reference: VelocityRaster  # on the prediction grid
    errors: object             # VectorErrors of the common valid cells, in the order of ``cells``
    cells: np.ndarray          # flat indices (row-major, prediction grid) of the common valid cells
    full: object
    filtered: object
    groups: list               # [(label, windows, full summary, filtered summary)]
    coverage: np.ndarray       # per-window coverage (rows, cols of windows)
    window: int
    scale: object
    notes: list
    percentile: float

    def as_map(self, values):
        """Per-cell ``values`` (in the order of ``cells``) as a 2-D array on the prediction grid, NaN elsewhere."""
        return _as_map(self, values)


def _as_map(comparison, values):
    out = np.full(comparison.prediction.grid.width * comparison.prediction.grid.height, np.nan)
    out[comparison.cells] = values
    return out.reshape(comparison.prediction.grid.shape)


def coverage_by_window(valid, window):
    """Share of cells valid in each ``window`` x ``window`` block (edge blocks over the cells they have).

    Returns ``(coverage, cell_window_index)``: coverage per block (block rows,
    block cols) and, for each cell, the flat index of its block.
    """
    if window < 1:
        raise RiverFlowError(f"WINDOW must be at least 1 pixel, got {window}.")
    valid = np.asarray(valid, dtype=bool)
    h, w = valid.shape
    nr, nc = math.ceil(h / window), math.ceil(w / window)
    rows = np.arange(h) // window
    cols = np.arange(w) // window
    block = rows[:, None] * nc + cols[None, :]
    counts = np.bincount(block.ravel(), weights=valid.ravel().astype(np.float64), minlength=nr * nc)
    sizes = np.bincount(block.ravel(), minlength=nr * nc).astype(np.float64)
    return (counts / sizes).reshape(nr, nc), block


def coverage_group_of(coverage):
    """Table 5 group label of each coverage value (None for windows without valid cells)."""
    out = np.full(np.shape(coverage), None, dtype=object)
    for label, lo, hi, lo_in, hi_in in COVERAGE_GROUPS:
        above = coverage >= lo if lo_in else coverage > lo
        below = coverage <= hi if hi_in else coverage < hi
        out[above & below & (np.asarray(coverage) > 0)] = label
    return out


def compare_rasters(prediction_path, reference_path, window=64, percentile=15.0, resolution=None, dt=None,
                    progress=None):
    progress = progress or Progress()
    prediction, notes = read_checked_velocity(prediction_path, "PREDICTION")
    reference, ref_notes = read_checked_velocity(reference_path, "REFERENCE")
    notes += ref_notes
    progress.update(0.1, "aligning the reference with the prediction grid")
    reference = on_grid_of(reference, prediction, notes, reference_path, prediction_path)
    progress.update(0.4, "computing the metrics")
    scale = pixel_scale(prediction, resolution, dt)
    notes.append(pixel_scale_note(scale))
    common = prediction.valid & reference.valid
    if not common.any():
        raise RiverFlowError(
            f"PREDICTION and REFERENCE overlap, but no cell has data in both ({int(prediction.valid.sum())} valid "
            f"prediction cells, {int(reference.valid.sum())} valid reference cells on the prediction grid). Check "
            "that both cover the same water surface (masks, nodata -9999).")
    # metrics on the common cells only (1-D): memory follows the water, not the raster
    cells = np.flatnonzero(common.ravel())
    errors = vector_errors(prediction.u.ravel()[cells], prediction.v.ravel()[cells],
                           reference.u.ravel()[cells], reference.v.ravel()[cells], scale)
    label = "Prediction vs reference"
    full, filtered, keep = summarize_with_low_speed_removed(errors, percentile, label, all_label="all cells")
    progress.update(0.7, "grouping by valid-pixel coverage")
    coverage, block = coverage_by_window(common, int(window))
    group_of_block = coverage_group_of(coverage).ravel()
    block_of_cell = block.ravel()[cells]
    groups = []
    for g_label, *_ in COVERAGE_GROUPS:
        blocks = group_of_block == g_label
        in_group = blocks[block_of_cell]
        g_full = summarize(errors, in_group, label, "all cells", g_label)
        g_filtered = summarize(errors, in_group & keep, label, low_speed_subset_name(percentile), g_label)
        g_filtered.speed_threshold = filtered.speed_threshold
        g_filtered.removed = g_full.count - g_filtered.count
        g_full.windows = g_filtered.windows = int(blocks.sum())
        groups.append((g_label, int(blocks.sum()), g_full, g_filtered))
    progress.update(1.0)
    return RasterComparison(prediction, reference, errors, cells, full, filtered, groups, coverage, int(window),
                            scale, notes, percentile)


def same_crs(wkt_a, wkt_b):
    if not wkt_a or not wkt_b:
        return True
    from osgeo import osr

    a, b = osr.SpatialReference(), osr.SpatialReference()
    a.ImportFromWkt(wkt_a)
    b.ImportFromWkt(wkt_b)
    return bool(a.IsSame(b))


def coordinate_transform(src_wkt, dst_wkt):
    from osgeo import osr

    osr.UseExceptions()
    src, dst = osr.SpatialReference(), osr.SpatialReference()
    src.ImportFromWkt(src_wkt)
    dst.ImportFromWkt(dst_wkt)
    for s in (src, dst):
        s.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
    return osr.CoordinateTransformation(src, dst)


def _extent_in(grid, dst_wkt):
    """Extent of ``grid`` in ``dst_wkt`` (from its edges, densified)."""
    xmin, ymin, xmax, ymax = grid.extent
    if not grid.crs_wkt or not dst_wkt or same_crs(grid.crs_wkt, dst_wkt):
        return xmin, ymin, xmax, ymax
    ct = coordinate_transform(grid.crs_wkt, dst_wkt)
    t = np.linspace(0, 1, 21)
    xs = np.concatenate([xmin + t * (xmax - xmin), np.full(21, xmax), xmax - t * (xmax - xmin), np.full(21, xmin)])
    ys = np.concatenate([np.full(21, ymin), ymin + t * (ymax - ymin), np.full(21, ymax), ymax - t * (ymax - ymin)])
    pts = ct.TransformPoints(np.column_stack([xs, ys]).tolist())
    px = [p[0] for p in pts]
    py = [p[1] for p in pts]
    return min(px), min(py), max(px), max(py)


def on_grid_of(reference, prediction, notes, reference_path="REFERENCE", prediction_path="PREDICTION"):
    """``reference`` resampled onto the grid of ``prediction`` (returned as is when the grids match)."""
    pg, rg = prediction.grid, reference.grid
    one_crs = same_crs(pg.crs_wkt, rg.crs_wkt)
    if bool(pg.crs_wkt) != bool(rg.crs_wkt):
        notes.append("One of the rasters has no CRS; both are taken to be in the same CRS.")
    tol = 1e-6 * pg.res
    if one_crs and (rg.width, rg.height) == (pg.width, pg.height) and abs(rg.res - pg.res) < tol \
            and abs(rg.x0 - pg.x0) < tol and abs(rg.y0 - pg.y0) < tol:
        return reference
    pe = pg.extent
    re = _extent_in(rg, pg.crs_wkt if not one_crs else "")
    if re[0] >= pe[2] or re[2] <= pe[0] or re[1] >= pe[3] or re[3] <= pe[1]:
        raise RiverFlowError(
            f"PREDICTION and REFERENCE do not overlap: the prediction covers x {pe[0]:.2f}..{pe[2]:.2f}, "
            f"y {pe[1]:.2f}..{pe[3]:.2f}; the reference covers x {re[0]:.2f}..{re[2]:.2f}, y {re[1]:.2f}..{re[3]:.2f}"
            " (in the prediction's CRS). Check that both rasters show the same reach and carry the right CRS.")
    from osgeo import gdal

    gdal.UseExceptions()
    u, v = reference.u, reference.v
    if not one_crs:
        # u, v are along the reference grid's east/north; the target grid's north differs
        # by the meridian convergence between the two projections (rotate once, at the centre).
        theta = grid_north_rotation(rg, pg.crs_wkt)
        c, s = math.cos(theta), math.sin(theta)
        u, v = u * c + v * s, -u * s + v * c
        notes.append(f"REFERENCE was reprojected to the prediction's CRS; its vectors were rotated by "
                     f"{math.degrees(theta):.3f} degrees (difference of grid north).")
    src = gdal.GetDriverByName("MEM").Create("", rg.width, rg.height, 2, gdal.GDT_Float64)
    src.SetGeoTransform(rg.geotransform)
    if rg.crs_wkt:
        src.SetProjection(rg.crs_wkt)
    for i, arr in enumerate((u, v), start=1):
        band = src.GetRasterBand(i)
        band.SetNoDataValue(NODATA)
        band.WriteArray(np.where(np.isfinite(arr), arr, NODATA))
    algorithm = "average" if rg.res < pg.res / 2 else "bilinear"
    out = gdal.Warp("", src, format="MEM", outputBounds=pg.extent, width=pg.width, height=pg.height,
                    srcSRS=rg.crs_wkt or pg.crs_wkt or None, dstSRS=pg.crs_wkt or rg.crs_wkt or None,
                    resampleAlg=algorithm, srcNodata=NODATA, dstNodata=NODATA, outputType=gdal.GDT_Float64)
    arrays = []
    for i in (1, 2):
        a = out.GetRasterBand(i).ReadAsArray().astype(np.float64)
        a[a == NODATA] = np.nan
        arrays.append(a)
    notes.append(f"REFERENCE ({rg.width} x {rg.height} cells of {rg.res:g}) was resampled ({algorithm}) onto the "
                 f"prediction grid ({pg.width} x {pg.height} cells of {pg.res:g}).")
    return VelocityRaster(pg, arrays[0], arrays[1], {}, dict(reference.metadata))


def grid_north_rotation(src_grid, dst_wkt):
    """Angle (radians, clockwise) of the source grid's north as seen in the destination CRS."""
    ct = coordinate_transform(src_grid.crs_wkt, dst_wkt)
    xmin, ymin, xmax, ymax = src_grid.extent
    cx, cy = (xmin + xmax) / 2, (ymin + ymax) / 2
    step = max(src_grid.res, (ymax - ymin) / 100)
    a = ct.TransformPoint(cx, cy)
    b = ct.TransformPoint(cx, cy + step)
    return math.atan2(b[0] - a[0], b[1] - a[1])
