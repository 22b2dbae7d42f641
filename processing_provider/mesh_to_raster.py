"""riverflow:meshtoraster: a FEM (u, v) dataset of a mesh layer -> velocity raster.

QGIS's own ``native:meshrasterize`` writes only the magnitude of a vector
dataset; the direction, which MF-RAFT is supervised with (paper sections 2.2,
2.5), would be lost. This step reads node coordinates, faces and the chosen
(u, v) dataset from the mesh layer, brings them into the grid CRS and hands
plain arrays to :mod:`..engine.reference_flow`.

The grid and mask helpers here are shared with ``points_to_raster``.
"""

import os
import struct

from qgis.core import (
    QgsCoordinateReferenceSystem,
    QgsCoordinateTransform,
    QgsGeometry,
    QgsProcessing,
    QgsProcessingParameterCrs,
    QgsProcessingParameterDefinition,
    QgsProcessingParameterExtent,
    QgsProcessingParameterFeatureSource,
    QgsProcessingParameterFile,
    QgsProcessingParameterMeshLayer,
    QgsProcessingParameterNumber,
    QgsProcessingParameterRasterDestination,
    QgsProcessingParameterRasterLayer,
    QgsProcessingParameterString,
    QgsProcessingOutputNumber,
    QgsProcessingOutputString,
    QgsRectangle,
)

from ..engine.errors import RiverFlowError
from ..engine.vector_rotation import vectors_along_axes
from . import mesh_reader
from .base import RiverFlowAlgorithm, apply_style_on_load
from .run_files import layer_file

GRID_HELP = """
<h3>Output grid</h3>
<p><b>REFERENCE</b> (raster, optional): copy CRS, extent and cell size from it, e.g. the frame stack of
<i>riverflow:georeferencevideo</i>, so that reference velocities line up pixel for pixel with the imagery.
Without it: <b>RESOLUTION</b> (m/px, cell size), <b>EXTENT</b> (default: the data extent) and <b>CRS</b>
(default: the data CRS). The CRS must be projected, in metres.</p>
<p><b>MASK</b> (polygons, optional): cells whose centre is outside every polygon become nodata, e.g. the
water area between the banks.</p>
<h3>Output</h3>
<p><b>OUTPUT</b>: GeoTIFF, Float32, band 1 <i>u</i> (east, m/s), band 2 <i>v</i> (north, m/s), band 3
<i>speed</i> (m/s); nodata -9999 outside the data. Velocity components are rotated into the grid CRS
when the data come in another CRS.</p>
"""


def add_grid_parameters(alg, default_resolution=0.05):
    """REFERENCE / RESOLUTION / EXTENT / CRS / MASK, as in INTERFACE.md."""
    alg.addParameter(QgsProcessingParameterRasterLayer(
        "REFERENCE", "Reference raster (grid, extent and CRS to copy, e.g. the frame stack)", optional=True))
    alg.addParameter(QgsProcessingParameterNumber(
        "RESOLUTION", "Cell size without REFERENCE (m/px)", QgsProcessingParameterNumber.Double,
        default_resolution, optional=True, minValue=1e-6))
    alg.addParameter(QgsProcessingParameterExtent("EXTENT", "Extent without REFERENCE (default: data extent)",
                                                  optional=True))
    alg.addParameter(QgsProcessingParameterCrs("CRS", "Output CRS without REFERENCE (default: data CRS)",
                                               optional=True))
    alg.addParameter(QgsProcessingParameterFeatureSource(
        "MASK", "Mask polygons (cells outside become nodata)", [QgsProcessing.TypeVectorPolygon], optional=True))


def output_grid(alg, parameters, context, data_crs, data_extent_in_grid_crs):
    """The :class:`Grid` of the output: from REFERENCE, or RESOLUTION + EXTENT + CRS.

    ``data_extent_in_grid_crs(crs)`` returns the data extent (QgsRectangle)
    in ``crs``, used when EXTENT is empty. Returns ``(grid, grid_crs)``.
    """
    from ..engine.geotiff import Grid, read_grid
    from ..engine.reference_flow import check_projected

    reference = alg.parameterAsRasterLayer(parameters, "REFERENCE", context)
    if reference is not None:
        path = layer_file(reference)
        grid = read_grid(path)
        crs = reference.crs()
        if not grid.crs_wkt and crs.isValid():
            grid = grid.with_crs(crs.toWkt())
        if not crs.isValid() and grid.crs_wkt:
            crs = QgsCoordinateReferenceSystem.fromWkt(grid.crs_wkt)
        check_projected(grid.crs_wkt, f"The REFERENCE raster {os.path.basename(path)}")
        return grid, crs
    crs = alg.parameterAsCrs(parameters, "CRS", context)
    if not crs.isValid():
        crs = data_crs
    wkt = crs.toWkt() if crs.isValid() else ""
    check_projected(wkt, "The output CRS" if alg.parameterAsCrs(parameters, "CRS", context).isValid()
                    else "The data CRS (used as output CRS because CRS is empty)")
    res = alg.parameterAsDouble(parameters, "RESOLUTION", context)
    if not res or res <= 0:
        raise RiverFlowError("Give RESOLUTION (m/px) or a REFERENCE raster to define the output grid.")
    extent = QgsRectangle()
    if parameters.get("EXTENT") not in (None, ""):
        extent = alg.parameterAsExtent(parameters, "EXTENT", context, crs if crs.isValid() else None)
    if extent is None or extent.isNull() or extent.isEmpty():
        extent = data_extent_in_grid_crs(crs)
    cells = (extent.width() / res) * (extent.height() / res)
    if cells > 2.5e9:
        raise RiverFlowError(
            f"RESOLUTION {res} m over {extent.width():.1f} m x {extent.height():.1f} m would give "
            f"{cells / 1e6:.0f} million cells. Use a coarser RESOLUTION or a smaller EXTENT.")
    grid = Grid.from_extent(extent.xMinimum(), extent.yMinimum(), extent.xMaximum(), extent.yMaximum(), res, wkt)
    return grid, crs


def mask_polygons(alg, parameters, context, grid_crs, feedback):
    """MASK polygons as WKT in the grid CRS (None when MASK is empty)."""
    source = alg.parameterAsSource(parameters, "MASK", context)
    if source is None:
        return None
    transform = None
    if grid_crs.isValid() and source.sourceCrs().isValid() and source.sourceCrs() != grid_crs:
        transform = QgsCoordinateTransform(source.sourceCrs(), grid_crs, context.transformContext())
    polygons = []
    for feature in source.getFeatures():
        if feedback is not None and feedback.isCanceled():
            break
        geom = QgsGeometry(feature.geometry())
        if geom.isEmpty():
            continue
        if transform is not None:
            geom.transform(transform)
        polygons.append(geom.asWkt(17))
    if not polygons:
        raise RiverFlowError("MASK has no polygon with a geometry: give the water-area polygons or leave MASK empty.")
    return polygons


def transform_coordinates(x, y, transform):
    """Transform numpy coordinate arrays with a QgsCoordinateTransform in one C++ call.

    The points travel as one WKB line string: QgsGeometry.transform runs
    through them without a Python call per node (a million nodes in ~1 s).
    """
    import numpy as np

    n = len(x)
    if n == 0:
        return x, y
    if n == 1:  # a line string needs two points
        x2, y2 = transform_coordinates(np.repeat(x, 2), np.repeat(y, 2), transform)
        return x2[:1], y2[:1]
    wkb = struct.pack("<bII", 1, 2, n) + np.column_stack([x, y]).astype("<f8").tobytes()
    geom = QgsGeometry()
    geom.fromWkb(wkb)
    if geom.transform(transform) != 0:
        raise RiverFlowError("The coordinate transformation of the data to the output CRS failed; check both CRS.")
    out = np.frombuffer(bytes(geom.asWkb()), dtype="<f8", offset=9).reshape(-1, 2)
    return out[:, 0].copy(), out[:, 1].copy()


def to_grid_crs(x, y, u, v, source_crs, grid_crs, context):
    """Coordinates and velocity components of the data in the grid CRS.

    (u, v) are m/s east / north of the source CRS. Grid north differs between
    CRS (convergence, rotated local grids), so each vector is rebuilt from the
    transformed local east and north directions at its own point; the speed is
    kept (it is a physical m/s, not a map length).
    """
    import numpy as np

    if not (source_crs.isValid() and grid_crs.isValid()) or source_crs == grid_crs:
        return x, y, u, v
    transform = QgsCoordinateTransform(source_crs, grid_crs, context.transformContext())
    step = 1e-6 if source_crs.isGeographic() else 0.01
    gx, gy = transform_coordinates(x, y, transform)
    ex, ey = transform_coordinates(x + step, y, transform)
    nx, ny = transform_coordinates(x, y + step, transform)
    if u is None:
        return gx, gy, None, None
    east = np.column_stack([ex - gx, ey - gy])
    north = np.column_stack([nx - gx, ny - gy])
    u, v = vectors_along_axes(u, v, east, north)
    return gx, gy, u, v


_CHECKED = {}


def check_mesh_file_once(path):
    """:func:`..engine.mesh_formats.check_mesh_file`, remembered per file version.

    QGIS checks the parameters on one algorithm instance and runs another, so
    the memory is per process: (path, size, mtime) -> checked.
    """
    from ..engine.mesh_formats import check_mesh_file

    try:
        st = os.stat(path)
    except OSError:
        return
    key = (os.path.realpath(path), st.st_size, st.st_mtime_ns)
    if key in _CHECKED:
        return
    check_mesh_file(path)
    if len(_CHECKED) > 64:
        _CHECKED.clear()
    _CHECKED[key] = True


class CheckedMeshLayerParameter(QgsProcessingParameterMeshLayer):
    """A mesh layer parameter that does not let QGIS open a corrupt mesh file to validate it.

    qgis_process validates each parameter by loading the layer (MDAL), which
    segfaults on e.g. a 2DM cut off mid-element. A file that fails
    :func:`check_mesh_file_once` is passed here unopened, and the algorithm's
    ``checkParameterValues`` reports what is wrong with it.
    """

    def checkValueIsAcceptable(self, value, context=None):  # noqa: N802 (QGIS API)
        if isinstance(value, str) and value.strip():
            try:
                check_mesh_file_once(layer_file(value))
            except RiverFlowError:
                return True
        return super().checkValueIsAcceptable(value, context)

    def clone(self):
        copy = CheckedMeshLayerParameter(self.name(), self.description(), self.defaultValue(),
                                         bool(self.flags() & QgsProcessingParameterDefinition.FlagOptional))
        copy.setFlags(self.flags())
        copy.setHelp(self.help())
        return copy


class MeshToRasterAlgorithm(RiverFlowAlgorithm):
    group_key = "reference"

    def name(self):
        return "meshtoraster"

    def displayName(self):
        return "Rasterize FEM velocity field"

    def shortHelpString(self):
        return ("<p>Turns a vector (u, v) dataset of a mesh layer (any format QGIS opens through MDAL: 2DM with a "
                ".dat, UGRID NetCDF, Selafin/TELEMAC, ...) into a velocity raster, by exact linear interpolation "
                "inside each face. Cells outside the mesh stay nodata: nothing is extrapolated. Quads are split "
                "into two triangles; face-centred data are constant over each face; faces flagged inactive (dry) "
                "and degenerate faces give nodata. Use it to build the SWE-FE reference flow of the paper "
                "(sections 2.2 and 2.5) on the grid of the frame stack.</p>"
                "<h3>Mesh</h3>"
                "<p><b>INPUT</b>: the mesh layer. <b>DATASET_FILE</b> (optional): an extra dataset file to attach "
                "first (e.g. the .dat beside a .2dm). <b>DATASET_GROUP</b>: name of the vector dataset group "
                "(default: the first vector group). <b>TIME_INDEX</b>: 0-based time step, -1 = the last one "
                "(the stationary state). <b>MESH_CRS</b> (optional): CRS of the mesh when the file has none "
                "(2DM files carry none; a .prj beside the mesh is used when present).</p>" + GRID_HELP)

    def initAlgorithm(self, config=None):
        self.addParameter(CheckedMeshLayerParameter("INPUT", "Mesh layer"))
        self.addParameter(QgsProcessingParameterString(
            "DATASET_GROUP", "Vector dataset group name (default: first vector group)", "", optional=True))
        self.addParameter(QgsProcessingParameterFile(
            "DATASET_FILE", "Extra dataset file to attach first (e.g. .dat)", optional=True))
        self.addParameter(QgsProcessingParameterNumber(
            "TIME_INDEX", "Time index (-1 = last)", QgsProcessingParameterNumber.Integer, -1))
        add_grid_parameters(self)
        self.addParameter(QgsProcessingParameterCrs(
            "MESH_CRS", "CRS of the mesh if the file has none", optional=True))
        self.addParameter(QgsProcessingParameterRasterDestination("OUTPUT", "Velocity raster"))
        self.addOutput(QgsProcessingOutputNumber("VALID_CELLS", "Cells with a velocity"))
        self.addOutput(QgsProcessingOutputString("DATASET_GROUP", "Dataset group used"))
        self.addOutput(QgsProcessingOutputNumber("TIME_HOURS", "Time of the dataset used (hours)"))

    def checkParameterValues(self, parameters, context):  # noqa: N802 (QGIS API)
        # before QGIS opens the mesh to validate INPUT: MDAL can crash on a corrupt file
        message = self._broken_mesh_files(parameters, context)
        if message:
            return False, message
        return super().checkParameterValues(parameters, context)

    def _broken_mesh_files(self, parameters, context):
        """The error of a corrupt INPUT or DATASET_FILE given as a path (None when they look sound)."""
        for name in ("INPUT", "DATASET_FILE"):
            value = parameters.get(name)
            if isinstance(value, str) and value.strip():
                path = layer_file(value)
                try:
                    check_mesh_file_once(path)
                except RiverFlowError as err:
                    return f"{name}: {err}"
        return None

    def run_step(self, parameters, context, feedback):
        import numpy as np

        from ..engine.reference_flow import write_mesh_velocity_raster

        progress = self.progress(feedback)
        # models run child steps without checkParameterValues: check here too (cached, so read once)
        message = self._broken_mesh_files(parameters, context)
        if message:
            raise RiverFlowError(message)
        layer = self.parameterAsMeshLayer(parameters, "INPUT", context)
        if layer is None or not layer.isValid():
            raise RiverFlowError("INPUT is not a valid mesh layer. Open the mesh (2DM, Selafin, UGRID ...) in QGIS "
                                 "first, or give the path of a file MDAL reads.")
        dataset_file = self.parameterAsFile(parameters, "DATASET_FILE", context)
        mesh_layer, provider = mesh_reader.private_copy(layer, dataset_file)
        group, name = self._dataset_group(provider, self.parameterAsString(parameters, "DATASET_GROUP", context))
        meta = provider.datasetGroupMetadata(group)
        index, t, count, time_hours = mesh_reader.time_step(provider, group, name,
                                                            self.parameterAsInt(parameters, "TIME_INDEX", context))
        progress.info(f"Dataset group '{name}', time step {t} of {count} (t = {time_hours:g} h).")
        xs, ys, faces = mesh_reader.geometry(provider, progress)
        u, v, faces, on_vertices = mesh_reader.vector_values(provider, index, name, t, meta, len(xs), faces,
                                                             progress)

        mesh_crs = self._mesh_crs(mesh_layer, parameters, context, progress)

        def mesh_extent(crs):
            gx, gy, _, _ = to_grid_crs(xs, ys, None, None, mesh_crs, crs, context)
            return QgsRectangle(float(gx.min()), float(gy.min()), float(gx.max()), float(gy.max()))

        grid, grid_crs = output_grid(self, parameters, context, mesh_crs, mesh_extent)
        if on_vertices:
            gx, gy, u, v = to_grid_crs(xs, ys, u, v, mesh_crs, grid_crs, context)
        else:
            gx, gy, _, _ = to_grid_crs(xs, ys, None, None, mesh_crs, grid_crs, context)
            centres_x = np.nanmean(np.where(faces >= 0, xs[faces], np.nan), axis=1)
            centres_y = np.nanmean(np.where(faces >= 0, ys[faces], np.nan), axis=1)
            _, _, u, v = to_grid_crs(centres_x, centres_y, u, v, mesh_crs, grid_crs, context)
        mask = mask_polygons(self, parameters, context, grid_crs, feedback)
        progress.update(0.2)
        output = self.parameterAsOutputLayer(parameters, "OUTPUT", context)
        stats = write_mesh_velocity_raster(
            output, grid, np.column_stack([gx, gy]), faces, u, v,
            location="vertices" if on_vertices else "faces",
            mask_polygons=mask, progress=progress.sub(0.2, 1.0),
            metadata={"RIVERFLOW_SOURCE": os.path.basename(layer_file(layer)),
                      "RIVERFLOW_DATASET_GROUP": name, "RIVERFLOW_TIME_HOURS": repr(time_hours)})
        progress.info(f"{stats['valid_cells']} of {stats['cells']} cells inside the mesh"
                      + (" and the mask." if mask else "."))
        apply_style_on_load(context, output, "velocity_speed.qml")
        return {"OUTPUT": output, "VALID_CELLS": stats["valid_cells"], "DATASET_GROUP": name,
                "TIME_HOURS": time_hours}

    @staticmethod
    def _dataset_group(provider, wanted):
        groups = []
        for i in range(provider.datasetGroupCount()):
            meta = provider.datasetGroupMetadata(i)
            groups.append((i, meta.name(), meta.isVector()))
        listing = ", ".join(f"'{n}' ({'vector' if vec else 'scalar'})" for _, n, vec in groups) or "none"
        if wanted:
            for i, n, vec in groups:
                if n == wanted or n.lower() == wanted.lower():
                    if not vec:
                        raise RiverFlowError(
                            f"The dataset group '{n}' is scalar; a velocity raster needs a vector (u, v) group. "
                            f"Groups in this mesh: {listing}.")
                    return i, n
            raise RiverFlowError(f"The mesh has no dataset group '{wanted}'. Groups in this mesh: {listing}. "
                                 "Give one of the vector groups in DATASET_GROUP (or attach the file holding it "
                                 "with DATASET_FILE).")
        for i, n, vec in groups:
            if vec:
                return i, n
        raise RiverFlowError(f"The mesh has no vector dataset group, so there is no (u, v) velocity to rasterize. "
                             f"Groups in this mesh: {listing}. Attach the velocity dataset with DATASET_FILE "
                             "(e.g. the .dat of the 2DM) or export u and v as a vector group.")

    def _mesh_crs(self, mesh_layer, parameters, context, progress):
        crs = mesh_layer.crs()
        if crs.isValid():
            return crs
        crs = self.parameterAsCrs(parameters, "MESH_CRS", context)
        if crs.isValid():
            return crs
        prj = os.path.splitext(layer_file(mesh_layer))[0] + ".prj"
        if os.path.exists(prj):
            with open(prj, encoding="utf-8", errors="replace") as inp:
                crs = QgsCoordinateReferenceSystem.fromWkt(inp.read())
            if crs.isValid():
                progress.info(f"Mesh CRS read from {os.path.basename(prj)}: {crs.authid() or crs.description()}.")
                return crs
        progress.info("The mesh has no CRS (no MESH_CRS, no .prj beside it): its coordinates are taken to be in "
                      "the output CRS.")
        return QgsCoordinateReferenceSystem()
