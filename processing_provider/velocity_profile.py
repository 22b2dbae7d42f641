"""riverflow:velocityprofile — surface velocity sampled along lines (engine.discharge.profile)."""

from qgis.core import (QgsCoordinateTransform, QgsField, QgsFields, QgsGeometry, QgsProcessing,
                       QgsProcessingException, QgsProcessingParameterFeatureSink,
                       QgsProcessingParameterFeatureSource, QgsProcessingParameterField,
                       QgsProcessingParameterFileDestination, QgsProcessingParameterNumber,
                       QgsProcessingParameterRasterLayer, QgsWkbTypes)

from .base import RiverFlowAlgorithm, apply_style_on_load
from .field_types import DOUBLE, STRING
from .point_sinks import write_points
from .run_files import layer_file

HELP = """Samples a surface-velocity raster along lines (a cross-section, a transect, the thalweg) and gives the velocity profile: points every SPACING metres with u, v, speed, the component normal to the line and speed_std, as a layer, a CSV and an HTML report with the profile plot.

<b>Sign convention of normal_speed</b>: the velocity component on the line's unit normal, positive downstream, exactly as riverflow:discharge counts its v_normal and Q: "downstream" is the mean flow direction through the line (stations weighted by the length of line they stand for), so a line drawn from either bank gives the same normal_speed, and flow against the mean (an eddy) is negative. The log and the report say which bank each line was drawn from (banks named looking downstream). For a line drawn along the flow normal_speed is close to zero: use speed.

<b>Parameters</b>
<ul>
<li><b>VELOCITY</b>: velocity raster (band u east, v north, m/s; optional speed_std band; nodata -9999), in a projected CRS in metres, e.g. the output of riverflow:estimatevelocity or riverflow:meshtoraster. Sampled bilinearly between cell centres; cells without data drop out of the weights and a station nearer missing data than data is left empty (NULL), never zero.</li>
<li><b>LINES</b>: line layer, one profile per line (single-part lines; any CRS: transformed to the raster's). Stations are metres along the line from its first vertex.</li>
<li><b>ID_FIELD</b> (optional): field naming the lines in the outputs (default: feature id).</li>
<li><b>SPACING</b>: metres between stations (0.25): stations at 0, SPACING, 2 SPACING, ... and at the line's end. Finer than the raster's cell size only interpolates.</li>
<li><b>OUTPUT</b>: station points with line_id, station (m), u, v, speed (m/s), normal_speed (m/s, downstream positive), direction (degrees clockwise from north, the heading of the water) and speed_std (m/s; empty when the raster has no such band); styled as arrows when loaded.</li>
<li><b>OUTPUT_TABLE</b>: the same per station as CSV (with x, y in the raster's CRS).</li>
<li><b>OUTPUT_REPORT</b>: HTML with a summary per line (mean and maximum speed, mean normal speed, orientation) and the profile plot of speed, normal speed, u and v against station, with the speed_std band.</li>
</ul>"""


class VelocityProfileAlgorithm(RiverFlowAlgorithm):
    group_key = "discharge"
    extra_requirements = ("matplotlib",)

    def name(self):
        return "velocityprofile"

    def displayName(self):
        return "Velocity along a line"

    def shortHelpString(self):
        return HELP

    def initAlgorithm(self, config=None):
        self.addParameter(QgsProcessingParameterRasterLayer("VELOCITY", "Velocity raster (u, v in m/s)"))
        self.addParameter(QgsProcessingParameterFeatureSource(
            "LINES", "Lines (profiles)", [QgsProcessing.TypeVectorLine]))
        self.addParameter(QgsProcessingParameterField(
            "ID_FIELD", "Line id field", parentLayerParameterName="LINES", optional=True))
        self.addParameter(QgsProcessingParameterNumber(
            "SPACING", "Station spacing (m)", QgsProcessingParameterNumber.Double, 0.25, minValue=0.0001))
        self.addParameter(QgsProcessingParameterFeatureSink(
            "OUTPUT", "Velocity profile (stations)", QgsProcessing.TypeVectorPoint))
        self.addParameter(QgsProcessingParameterFileDestination(
            "OUTPUT_TABLE", "Velocity profile table (CSV)", "CSV files (*.csv)", optional=True,
            createByDefault=True))
        self.addParameter(QgsProcessingParameterFileDestination(
            "OUTPUT_REPORT", "Velocity profile report (HTML)", "HTML files (*.html)", optional=True,
            createByDefault=True))

    def run_step(self, parameters, context, feedback):
        from ..engine.discharge.profile import table_rows, velocity_profiles, write_profile_table
        from ..engine.discharge.profile_report import write_profile_report

        progress = self.progress(feedback)
        velocity = self.parameterAsRasterLayer(parameters, "VELOCITY", context)
        if velocity is None or not velocity.isValid():
            raise QgsProcessingException("VELOCITY is not a readable raster: give a velocity GeoTIFF "
                                         "(riverflow:estimatevelocity or riverflow:meshtoraster output).")
        velocity_path = layer_file(velocity)
        source = self.parameterAsSource(parameters, "LINES", context)
        if source is None:
            raise QgsProcessingException("LINES is not a readable line layer.")
        target_crs = velocity.crs()
        if not target_crs.isValid():
            target_crs = source.sourceCrs()
            feedback.pushWarning("The velocity raster has no CRS; the lines are taken to be in its coordinates.")
        if target_crs.isValid() and target_crs.isGeographic():
            raise QgsProcessingException(
                f"The velocity raster is in a geographic CRS ({target_crs.authid()}); stations need metres. "
                "Reproject the raster to a projected CRS (e.g. the local UTM zone).")
        spacing = self.parameterAsDouble(parameters, "SPACING", context)

        lines = self._lines(parameters, context, source, target_crs)
        progress.update(0.05)
        profiles = velocity_profiles(velocity_path, lines, spacing, progress.sub(0.05, 0.7))
        for p in profiles:
            if p.measured.any():
                feedback.pushInfo(
                    f"Line {p.line_id}: {len(p.stations)} stations over {p.line.length:.2f} m, "
                    f"{int(p.measured.sum())} with velocity; mean speed {p.mean(p.speed):.3f} m/s, mean normal "
                    f"speed {p.mean(p.normal_speed):.3f} m/s; {p.orientation}.")
            for w in p.warnings:
                feedback.pushWarning(f"Line {p.line_id}: {w}")

        # Outputs only now that every line was sampled.
        out = {}
        table_path = self.parameterAsFileOutput(parameters, "OUTPUT_TABLE", context)
        report_path = self.parameterAsFileOutput(parameters, "OUTPUT_REPORT", context)
        if table_path:
            out["OUTPUT_TABLE"] = write_profile_table(table_path, profiles)
        progress.update(0.75)
        if report_path:
            out["OUTPUT_REPORT"] = write_profile_report(
                report_path, profiles, {"velocity": velocity_path, "lines": source.sourceName()}, progress)
        progress.update(0.9)
        rows = (row for p in profiles for row in table_rows(p))
        dest = write_points(self, parameters, "OUTPUT", context, sink_fields(), target_crs,
                            ((row["x"], row["y"], [row[name] for name in FIELDS]) for row in rows), required=True,
                            feedback=feedback)
        progress.check_cancelled()
        out["OUTPUT"] = dest
        apply_style_on_load(context, dest, "velocity_arrows.qml", "Velocity profile stations")
        progress.update(1.0)
        return out

    def _lines(self, parameters, context, source, target_crs):
        import numpy as np

        id_field = self.parameterAsString(parameters, "ID_FIELD", context)
        transform = QgsCoordinateTransform(source.sourceCrs(), target_crs, context.transformContext()) \
            if source.sourceCrs().isValid() and target_crs.isValid() and source.sourceCrs() != target_crs else None
        out = []
        for feat in source.getFeatures():
            lid = str(feat[id_field]) if id_field and feat[id_field] not in (None, "") else str(feat.id())
            geom = QgsGeometry(feat.geometry())
            if geom.isNull() or geom.isEmpty():
                raise QgsProcessingException(f"Line {lid} has no geometry: draw it or delete the feature.")
            if QgsWkbTypes.isCurvedType(geom.wkbType()):
                geom = QgsGeometry(geom.constGet().segmentize())
            if geom.isMultipart() and len(geom.asMultiPolyline()) != 1:
                raise QgsProcessingException(
                    f"Line {lid} has {len(geom.asMultiPolyline())} parts; one profile needs one line. Split it "
                    "with 'Multipart to singleparts' or merge the parts.")
            if transform is not None:
                geom.transform(transform)
            out.append((lid, np.array([[p.x(), p.y()] for p in geom.vertices()])))
        return out


#: attribute order of OUTPUT (names as in engine.discharge.profile.TABLE_COLUMNS)
FIELDS = ("line_id", "station", "u", "v", "speed", "normal_speed", "direction", "speed_std")


def sink_fields():
    fields = QgsFields()
    fields.append(QgsField("line_id", STRING))
    for name in FIELDS[1:]:
        fields.append(QgsField(name, DOUBLE))
    return fields
