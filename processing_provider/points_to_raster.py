"""riverflow:pointstoraster: scattered velocity samples -> velocity raster.

The samples (a COMSOL export, a CSV or a point layer) are triangulated
(Delaunay; a sectionwise COMSOL export keeps its own ``%Elements``) and
interpolated linearly, the paper's path from measured / simulated points
(section 2.2).
"""

import os

from qgis.core import (
    QgsCoordinateReferenceSystem,
    QgsFeatureRequest,
    QgsProcessing,
    QgsProcessingOutputNumber,
    QgsProcessingParameterCrs,
    QgsProcessingParameterFeatureSource,
    QgsProcessingParameterField,
    QgsProcessingParameterNumber,
    QgsProcessingParameterRasterDestination,
    QgsRectangle,
    QgsWkbTypes,
)

from ..engine.errors import RiverFlowError
from .base import RiverFlowAlgorithm, apply_style_on_load
from .run_files import layer_file
from .mesh_to_raster import GRID_HELP, add_grid_parameters, mask_polygons, output_grid, to_grid_crs

TEXT_SUFFIXES = (".txt", ".csv", ".dat", ".tsv")


class PointsToRasterAlgorithm(RiverFlowAlgorithm):
    group_key = "reference"
    extra_requirements = ("scipy",)

    def name(self):
        return "pointstoraster"

    def displayName(self):
        return "Rasterize velocity points"

    def shortHelpString(self):
        return ("<p>Scattered velocity samples to a velocity raster by Delaunay triangulation with linear "
                "interpolation inside each triangle (no extrapolation outside the points' hull).</p>"
                "<h3>Points</h3>"
                "<p><b>INPUT</b>: a point layer, or a text file: a COMSOL export (spreadsheet <i>x y u v</i> "
                "rows after '%' header lines, or sectionwise with %Coordinates / %Data / %Elements blocks, whose "
                "triangles are used as given) or a CSV with a header row (columns <i>x</i>, <i>y</i> or "
                "<i>easting</i>, <i>northing</i>). <b>INPUT_CRS</b> (optional): CRS of a text file's "
                "coordinates (default: the output CRS).</p>"
                "<p><b>U_FIELD</b>, <b>V_FIELD</b>: east and north components, m/s (default: columns named "
                "u / v / vx / vy). Or <b>SPEED_FIELD</b> (m/s) + <b>DIRECTION_FIELD</b> (azimuth in degrees, "
                "clockwise from north, the direction the water flows towards: u = speed sin(az), "
                "v = speed cos(az)). COMSOL spreadsheet columns without names are c3, c4, ...</p>"
                "<p><b>MAX_EDGE</b> (m, optional, 0 = off): triangles with a longer edge are dropped, so the "
                "interpolation does not bridge gaps between survey transects or across islands.</p>" + GRID_HELP)

    def initAlgorithm(self, config=None):
        self.addParameter(QgsProcessingParameterFeatureSource(
            "INPUT", "Velocity points (point layer, COMSOL .txt export or .csv)", [QgsProcessing.TypeVectorPoint]))
        for name, label in (("U_FIELD", "u field (east, m/s)"), ("V_FIELD", "v field (north, m/s)"),
                            ("SPEED_FIELD", "Speed field (m/s)"),
                            ("DIRECTION_FIELD", "Direction field (azimuth deg, clockwise from north, towards)")):
            self.addParameter(QgsProcessingParameterField(
                name, label, parentLayerParameterName="INPUT", type=QgsProcessingParameterField.Any, optional=True))
        add_grid_parameters(self)
        self.addParameter(QgsProcessingParameterNumber(
            "MAX_EDGE", "Longest triangle edge to interpolate across (m, 0 = no limit)",
            QgsProcessingParameterNumber.Double, 0.0, optional=True, minValue=0.0))
        self.addParameter(QgsProcessingParameterCrs(
            "INPUT_CRS", "CRS of a text file's coordinates (default: output CRS)", optional=True))
        self.addParameter(QgsProcessingParameterRasterDestination("OUTPUT", "Velocity raster"))
        self.addOutput(QgsProcessingOutputNumber("VALID_CELLS", "Cells with a velocity"))
        self.addOutput(QgsProcessingOutputNumber("POINTS", "Points used"))
        self.addOutput(QgsProcessingOutputNumber("TRIANGLES", "Triangles used"))

    def checkParameterValues(self, parameters, context):  # noqa: N802 (QGIS API)
        # A COMSOL .txt export is no vector layer: the feature-source check would
        # refuse it, so INPUT text files are checked here and read by the engine.
        path = _text_file(parameters.get("INPUT"))
        if path is None:
            return super().checkParameterValues(parameters, context)
        if not os.path.exists(path):
            return False, f"INPUT file not found: {path}"
        for definition in self.parameterDefinitions():
            name = definition.name()
            if name == "INPUT" or definition.checkValueIsAcceptable(parameters.get(name), context):
                continue
            return False, f"Incorrect parameter value for {name}"
        return True, ""

    def run_step(self, parameters, context, feedback):
        import numpy as np

        from ..engine.reference_flow import components_from_speed_direction, write_points_velocity_raster

        progress = self.progress(feedback)
        fields = {k: (self.parameterAsString(parameters, k, context) or "").strip()
                  for k in ("U_FIELD", "V_FIELD", "SPEED_FIELD", "DIRECTION_FIELD")}
        if bool(fields["SPEED_FIELD"]) != bool(fields["DIRECTION_FIELD"]):
            raise RiverFlowError("Give both SPEED_FIELD and DIRECTION_FIELD (or neither, and U_FIELD / V_FIELD).")
        raw = parameters.get("INPUT")
        path = _text_file(raw)
        if path is not None:
            xy, u, v, triangles, source_crs = self._from_file(path, fields, parameters, context, progress)
            source_name = os.path.basename(path)
        else:
            xy, u, v, source_crs = self._from_layer(parameters, context, fields, feedback)
            triangles = None
            source_name = str(raw)
        if fields["SPEED_FIELD"]:
            u, v = components_from_speed_direction(u, v)
        progress.update(0.05)

        def points_extent(crs):
            gx, gy, _, _ = to_grid_crs(xy[:, 0], xy[:, 1], None, None, source_crs, crs, context)
            return QgsRectangle(float(np.nanmin(gx)), float(np.nanmin(gy)), float(np.nanmax(gx)), float(np.nanmax(gy)))

        grid, grid_crs = output_grid(self, parameters, context, source_crs, points_extent)
        if not source_crs.isValid():
            source_crs = grid_crs
        gx, gy, u, v = to_grid_crs(xy[:, 0], xy[:, 1], u, v, source_crs, grid_crs, context)
        mask = mask_polygons(self, parameters, context, grid_crs, feedback)
        max_edge = self.parameterAsDouble(parameters, "MAX_EDGE", context) or None
        output = self.parameterAsOutputLayer(parameters, "OUTPUT", context)
        progress.update(0.1)
        stats = write_points_velocity_raster(
            output, grid, np.column_stack([gx, gy]), u, v, triangles=triangles, max_edge=max_edge,
            mask_polygons=mask, progress=progress.sub(0.1, 1.0),
            metadata={"RIVERFLOW_SOURCE": source_name})
        progress.info(f"{len(u)} points, {stats['triangles']} triangles; {stats['valid_cells']} of "
                      f"{stats['cells']} cells interpolated.")
        apply_style_on_load(context, output, "velocity_speed.qml")
        return {"OUTPUT": output, "VALID_CELLS": stats["valid_cells"], "POINTS": int(len(u)),
                "TRIANGLES": stats["triangles"]}

    def _from_file(self, path, fields, parameters, context, progress):
        from ..engine.reference_flow import read_point_table
        from ..engine.reference_flow.points import U_NAMES, V_NAMES

        table = read_point_table(path)
        if fields["SPEED_FIELD"]:
            a = table.find(fields["SPEED_FIELD"], (), "SPEED_FIELD")
            b = table.find(fields["DIRECTION_FIELD"], (), "DIRECTION_FIELD")
        else:
            a = table.find(fields["U_FIELD"], U_NAMES, "U_FIELD")
            b = table.find(fields["V_FIELD"], V_NAMES, "V_FIELD")
        crs = self.parameterAsCrs(parameters, "INPUT_CRS", context)
        if table.triangles is not None:
            progress.info(f"Using the {len(table.triangles)} triangles of the export's %Elements block.")
        return table.xy, a, b, table.triangles, crs if crs.isValid() else QgsCoordinateReferenceSystem()

    def _from_layer(self, parameters, context, fields, feedback):
        import numpy as np

        source = self.parameterAsSource(parameters, "INPUT", context)
        if source is None:
            raise RiverFlowError("INPUT is neither a point layer nor a readable .txt / .csv file.")
        names = [f.name() for f in source.fields()]
        lowered = {n.lower(): n for n in names}

        def pick(wanted, candidates, role):
            for cand in ([wanted] if wanted else candidates):
                if cand and cand.lower() in lowered:
                    return lowered[cand.lower()]
            what = f"'{wanted}'" if wanted else " / ".join(candidates)
            raise RiverFlowError(f"The point layer has no field {what} for {role}. Fields found: "
                                 f"{', '.join(names) or 'none'}. Name the field in {role}.")

        from ..engine.reference_flow.points import U_NAMES, V_NAMES

        if fields["SPEED_FIELD"]:
            fa = pick(fields["SPEED_FIELD"], (), "SPEED_FIELD")
            fb = pick(fields["DIRECTION_FIELD"], (), "DIRECTION_FIELD")
        else:
            fa = pick(fields["U_FIELD"], U_NAMES, "U_FIELD")
            fb = pick(fields["V_FIELD"], V_NAMES, "V_FIELD")
        if QgsWkbTypes.geometryType(source.wkbType()) != QgsWkbTypes.PointGeometry:
            raise RiverFlowError("INPUT must be a point layer.")
        xs, ys, a, b = [], [], [], []
        request = QgsFeatureRequest().setSubsetOfAttributes([fa, fb], source.fields())
        for feature in source.getFeatures(request):
            if feedback is not None and feedback.isCanceled():
                from ..engine.errors import Cancelled

                raise Cancelled("Cancelled by the user.")
            geom = feature.geometry()
            if geom.isEmpty():
                continue
            for part in geom.constParts():
                xs.append(part.x())
                ys.append(part.y())
                a.append(_number(feature[fa]))
                b.append(_number(feature[fb]))
        if not xs:
            raise RiverFlowError("The point layer has no point with a geometry.")
        return np.column_stack([xs, ys]), np.asarray(a), np.asarray(b), source.sourceCrs()


def _text_file(value):
    """The path when INPUT names a text file (COMSOL export, CSV), else None."""
    if not isinstance(value, str):
        return None
    path = layer_file(value)
    return path if os.path.splitext(path)[1].lower() in TEXT_SUFFIXES else None


def _number(value):
    try:
        return float(value)
    except (TypeError, ValueError):
        return float("nan")
