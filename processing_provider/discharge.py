"""riverflow:discharge — Discharge through cross-sections (velocity-area method, ISO 748 mid-section)."""

from qgis.core import (QgsCoordinateReferenceSystem, QgsCoordinateTransform, QgsField, QgsFields, QgsGeometry,
                       QgsProcessing, QgsProcessingException, QgsProcessingOutputNumber,
                       QgsProcessingParameterBoolean, QgsProcessingParameterFeatureSink,
                       QgsProcessingParameterFeatureSource, QgsProcessingParameterField,
                       QgsProcessingParameterFile, QgsProcessingParameterFileDestination,
                       QgsProcessingParameterNumber, QgsProcessingParameterRasterLayer, QgsWkbTypes)

from ..engine.errors import RiverFlowError
from .base import RiverFlowAlgorithm, apply_style_on_load
from .field_types import DOUBLE, INT, STRING
from .point_sinks import write_points
from .run_files import layer_file

RESULTS = ("DISCHARGE", "DISCHARGE_LOW", "DISCHARGE_HIGH", "AREA", "WIDTH", "MEAN_VELOCITY", "FILLED_FRACTION")

HELP = """Discharge (m3/s) through each cross-section line from a surface-velocity raster and the bed, by the velocity-area method with mid-section integration (ISO 748): Q = sum(alpha * v_n * d * w).

<b>Sign convention</b>: Q is positive downstream, "downstream" being the mean flow direction through the section, so a line drawn from either bank gives a positive Q. The log and the table say which way each line was drawn (banks named looking downstream: drawn_from = right bank or left bank). Upstream flow in eddies counts negative.

<b>Parameters</b>
<ul>
<li><b>VELOCITY</b>: velocity raster (band u east, v north, m/s; optional speed_std band), in a projected CRS in metres. Sampled bilinearly at each station; the component normal to the line is used.</li>
<li><b>SECTIONS</b>: line layer, one discharge per line (single-part lines, any CRS: transformed to the raster's). Stations are metres from the line's first vertex.</li>
<li><b>ID_FIELD</b> (optional): field naming the sections (default: feature id); also matches the section_id column of BED_TABLE.</li>
<li><b>ALPHA_FIELD</b> (optional): per-section alpha; empty values use ALPHA.</li>
<li><b>WATER_LEVEL_FIELD</b> (optional): per-section water level (m); empty values use WATER_LEVEL.</li>
<li><b>BATHYMETRY</b> + <b>ELEVATION_FIELD</b>: bed survey points (elevation in m; without ELEVATION_FIELD the points' Z). Points within BED_SEARCH_DISTANCE m of a line are projected on it; the bed is linear between them.</li>
<li><b>BED_SEARCH_DISTANCE</b>: metres (1.0) a bathymetry point may lie off the line.</li>
<li><b>BED_TABLE</b>: CSV with columns station,elevation (m; stations from the line's first vertex), optional section_id. A repeated station with two elevations is a vertical wall.</li>
<li><b>BED_DEM</b>: bed elevation raster (any CRS), sampled along the line at half its cell size. Give exactly one of BATHYMETRY, BED_TABLE, BED_DEM.</li>
<li><b>WATER_LEVEL</b>: water-surface elevation, m, same vertical datum as the bed. Depth = WATER_LEVEL - bed, clipped at 0.</li>
<li><b>ALPHA</b>: velocity index, depth-averaged / surface velocity (0.85). <b>ALPHA_MIN</b>, <b>ALPHA_MAX</b> (0.8, 0.9): its uncertainty range (scaled with a per-section alpha).</li>
<li><b>STATION_SPACING</b>: metres between verticals (0.5); the water's edges are added.</li>
<li><b>DEPTH_EXPONENT</b>: a in the velocity index v/d^a used to fill stations without velocity (2/3, Manning): interpolated between measured stations, held constant to the banks.</li>
<li><b>MAX_FILLED_FRACTION</b>: refuse a section whose filled stations carry more than this share of Q (0.5).</li>
<li><b>REFUSAL_AS_WARNING</b> (false): a refused section (too much filled, no bed, no water) is a warning and the discharge results are NaN instead of an error; the shipped model sets it, so that a refused section does not discard the velocity and validation before it.</li>
<li><b>MC_SAMPLES</b> (2000), <b>SEED</b> (0), <b>CONFIDENCE</b> (90 %: the 5-95 % interval), <b>STD_CORRELATION</b> (1 = one common velocity error per section, 0 = independent stations): Monte Carlo over alpha (uniform in its range) and the surface velocity (normal with speed_std, when the raster has that band).</li>
<li><b>OUTPUT_PROFILE</b>: station points with section_id, station (m), bed, depth (m), v_surface (measured surface speed, m/s, empty where filled), v_normal (surface velocity normal to the section, downstream positive, m/s), unit_q (alpha v_normal depth, m2/s), panel_width (m), filled (1 = velocity filled).</li>
<li><b>OUTPUT_TABLE</b>: CSV, one row per section. <b>OUTPUT_REPORT</b>: HTML with the profile plots and the uncertainty statement.</li>
</ul>
Results: DISCHARGE (m3/s), DISCHARGE_LOW / DISCHARGE_HIGH (interval bounds), AREA (m2), WIDTH (m, wetted), MEAN_VELOCITY (Q/AREA, m/s), FILLED_FRACTION (share of Q from filled stations); for several sections the first, the table has all."""


class DischargeAlgorithm(RiverFlowAlgorithm):
    group_key = "discharge"
    extra_requirements = ("matplotlib",)

    def name(self):
        return "discharge"

    def displayName(self):
        return "Discharge through cross-sections"

    def shortHelpString(self):
        return HELP

    def initAlgorithm(self, config=None):
        P = QgsProcessingParameterNumber
        self.addParameter(QgsProcessingParameterRasterLayer("VELOCITY", "Velocity raster (u, v in m/s)"))
        self.addParameter(QgsProcessingParameterFeatureSource(
            "SECTIONS", "Cross-section lines", [QgsProcessing.TypeVectorLine]))
        self.addParameter(QgsProcessingParameterField(
            "ID_FIELD", "Section id field", parentLayerParameterName="SECTIONS", optional=True))
        self.addParameter(QgsProcessingParameterField(
            "ALPHA_FIELD", "Per-section alpha field", parentLayerParameterName="SECTIONS",
            type=QgsProcessingParameterField.Numeric, optional=True))
        self.addParameter(QgsProcessingParameterField(
            "WATER_LEVEL_FIELD", "Per-section water level field (m)", parentLayerParameterName="SECTIONS",
            type=QgsProcessingParameterField.Numeric, optional=True))
        self.addParameter(QgsProcessingParameterFeatureSource(
            "BATHYMETRY", "Bed survey points", [QgsProcessing.TypeVectorPoint], optional=True))
        self.addParameter(QgsProcessingParameterField(
            "ELEVATION_FIELD", "Bed elevation field (m; empty: point Z)", parentLayerParameterName="BATHYMETRY",
            type=QgsProcessingParameterField.Numeric, optional=True))
        self.addParameter(P("BED_SEARCH_DISTANCE", "Max distance of bed points from a section (m)",
                            P.Double, 1.0, minValue=0.0))
        self.addParameter(QgsProcessingParameterFile(
            "BED_TABLE", "Bed table CSV (station,elevation[,section_id])", QgsProcessingParameterFile.File,
            fileFilter="CSV files (*.csv *.txt)", optional=True))
        self.addParameter(QgsProcessingParameterRasterLayer("BED_DEM", "Bed DEM raster", optional=True))
        self.addParameter(P("WATER_LEVEL", "Water level (m, bed datum)", P.Double))
        self.addParameter(P("ALPHA", "Alpha: depth-averaged / surface velocity", P.Double, 0.85, minValue=0.01))
        self.addParameter(P("ALPHA_MIN", "Alpha range: minimum", P.Double, 0.8, minValue=0.01))
        self.addParameter(P("ALPHA_MAX", "Alpha range: maximum", P.Double, 0.9, minValue=0.01))
        self.addParameter(P("STATION_SPACING", "Station spacing (m)", P.Double, 0.5, minValue=0.001))
        self.addParameter(P("DEPTH_EXPONENT", "Depth exponent of the gap-filling velocity index v/d^a",
                            P.Double, 2.0 / 3.0, minValue=0.0, maxValue=2.0))
        self.addParameter(P("MAX_FILLED_FRACTION", "Max share of Q from filled stations", P.Double, 0.5,
                            minValue=0.0, maxValue=1.0))
        self.addParameter(QgsProcessingParameterBoolean(
            "REFUSAL_AS_WARNING", "A refused section is a warning, not an error (models: keep what ran before)",
            defaultValue=False))
        self.addParameter(P("MC_SAMPLES", "Monte Carlo samples", P.Integer, 2000, minValue=10))
        self.addParameter(P("SEED", "Random seed", P.Integer, 0))
        self.addParameter(P("CONFIDENCE", "Interval confidence (%)", P.Double, 90.0, minValue=1.0, maxValue=99.9))
        self.addParameter(P("STD_CORRELATION", "Correlation of velocity errors along a section (0-1)",
                            P.Double, 1.0, minValue=0.0, maxValue=1.0))
        self.addParameter(QgsProcessingParameterFeatureSink(
            "OUTPUT_PROFILE", "Section profiles (stations)", QgsProcessing.TypeVectorPoint))
        self.addParameter(QgsProcessingParameterFileDestination(
            "OUTPUT_TABLE", "Discharge table (CSV)", "CSV files (*.csv)", optional=True, createByDefault=True))
        self.addParameter(QgsProcessingParameterFileDestination(
            "OUTPUT_REPORT", "Discharge report (HTML)", "HTML files (*.html)", optional=True, createByDefault=True))
        for key, text in (("DISCHARGE", "Discharge (m3/s)"), ("DISCHARGE_LOW", "Discharge, interval low (m3/s)"),
                          ("DISCHARGE_HIGH", "Discharge, interval high (m3/s)"), ("AREA", "Wetted area (m2)"),
                          ("WIDTH", "Wetted width (m)"), ("MEAN_VELOCITY", "Mean velocity Q/A (m/s)"),
                          ("FILLED_FRACTION", "Share of Q from filled stations")):
            self.addOutput(QgsProcessingOutputNumber(key, text))

    # ------------------------------------------------------------------
    def run_step(self, parameters, context, feedback):
        from ..engine.discharge import gauging
        from ..engine.discharge.report import write_report, write_table
        from ..engine.discharge.sections import DischargeSettings

        progress = self.progress(feedback)
        velocity = self.parameterAsRasterLayer(parameters, "VELOCITY", context)
        if velocity is None or not velocity.isValid():
            raise QgsProcessingException("VELOCITY is not a readable raster: give a velocity GeoTIFF "
                                         "(riverflow:estimatevelocity or riverflow:meshtoraster output).")
        velocity_path = layer_file(velocity)
        target_crs = velocity.crs()
        sections_src = self.parameterAsSource(parameters, "SECTIONS", context)
        if sections_src is None:
            raise QgsProcessingException("SECTIONS is not a readable line layer.")
        if not target_crs.isValid():
            target_crs = sections_src.sourceCrs()
            feedback.pushWarning("The velocity raster has no CRS; the sections are taken to be in its coordinates.")
        if target_crs.isValid() and target_crs.isGeographic():
            raise QgsProcessingException(
                f"The velocity raster is in a geographic CRS ({target_crs.authid()}); discharge needs metres. "
                "Reproject the raster to a projected CRS (e.g. the local UTM zone).")

        settings = DischargeSettings(
            alpha=self.parameterAsDouble(parameters, "ALPHA", context),
            alpha_min=self.parameterAsDouble(parameters, "ALPHA_MIN", context),
            alpha_max=self.parameterAsDouble(parameters, "ALPHA_MAX", context),
            station_spacing=self.parameterAsDouble(parameters, "STATION_SPACING", context),
            depth_exponent=self.parameterAsDouble(parameters, "DEPTH_EXPONENT", context),
            max_filled_fraction=self.parameterAsDouble(parameters, "MAX_FILLED_FRACTION", context))
        monte_carlo = gauging.MonteCarlo(
            samples=self.parameterAsInt(parameters, "MC_SAMPLES", context),
            seed=self.parameterAsInt(parameters, "SEED", context),
            confidence=self.parameterAsDouble(parameters, "CONFIDENCE", context),
            correlation=self.parameterAsDouble(parameters, "STD_CORRELATION", context))
        water_level = self.parameterAsDouble(parameters, "WATER_LEVEL", context)

        try:
            sections = self._sections(parameters, context, sections_src, target_crs)
            bed = self._bed(parameters, context, target_crs)
            progress.update(0.02)
            results = gauging.gauge_sections(velocity_path, sections, bed, water_level, settings, monte_carlo,
                                             progress.sub(0.02, 0.85))
        except (RiverFlowError, QgsProcessingException) as err:
            if not self.parameterAsBool(parameters, "REFUSAL_AS_WARNING", context):
                raise
            return self._refused(parameters, context, target_crs, str(err), feedback)
        for r in results:
            iv = r.interval
            feedback.pushInfo(
                f"Section {r.section_id}: Q = {r.discharge:.4f} m3/s [{iv.low:.4f}, {iv.high:.4f}] "
                f"({iv.describe()}); area {r.area:.3f} m2, width {r.width:.2f} m, mean velocity "
                f"{r.mean_velocity:.3f} m/s, filled share {100 * r.filled_fraction:.1f} %; {r.orientation}.")
            for w in r.warnings:
                feedback.pushWarning(f"Section {r.section_id}: {w}")

        # Outputs only now that every section succeeded.
        out = {}
        table_path = self.parameterAsFileOutput(parameters, "OUTPUT_TABLE", context)
        report_path = self.parameterAsFileOutput(parameters, "OUTPUT_REPORT", context)
        if table_path:
            out["OUTPUT_TABLE"] = write_table(table_path, results)
        progress.update(0.88)
        if report_path:
            out["OUTPUT_REPORT"] = write_report(
                report_path, results, settings,
                {"velocity": velocity_path, "bed": bed.describe()}, progress)
        progress.update(0.95)
        def stations():
            for r in results:
                for i in range(len(r.stations)):
                    speed = None if bool(r.filled[i]) else float((r.u[i] ** 2 + r.v[i] ** 2) ** 0.5)
                    yield (r.xy[i, 0], r.xy[i, 1],
                           [r.section_id, r.stations[i], r.bed[i], r.depth[i], speed, r.v_normal[i], r.unit_q[i],
                            r.panel_width[i], int(bool(r.filled[i]))])

        dest = self._write_profile(parameters, context, target_crs, stations(), feedback)
        progress.check_cancelled()
        out["OUTPUT_PROFILE"] = dest
        apply_style_on_load(context, dest, "discharge_profile.qml", "Discharge profile stations")
        first = results[0]
        out.update({"DISCHARGE": first.discharge, "DISCHARGE_LOW": first.interval.low,
                    "DISCHARGE_HIGH": first.interval.high, "AREA": first.area, "WIDTH": first.width,
                    "MEAN_VELOCITY": first.mean_velocity, "FILLED_FRACTION": first.filled_fraction})
        progress.update(1.0)
        return out

    def _refused(self, parameters, context, target_crs, message, feedback):
        """REFUSAL_AS_WARNING: the reason once, as a warning; an empty profile and a table that says why.

        A refused section (MAX_FILLED_FRACTION, no water, no bed) and a bed or section input that cannot be
        used both end here.

        In a model the steps before (velocity, validation, the frame stack) keep their outputs and the
        model finishes; the discharge results are NaN.
        """
        feedback.pushWarning(f"Warning: no discharge: {message}")
        out = {}
        table_path = self.parameterAsFileOutput(parameters, "OUTPUT_TABLE", context)
        if table_path:
            from ..engine.atomic import atomic_path

            with atomic_path(table_path) as tmp, open(tmp, "w", encoding="utf-8", newline="") as f:
                f.write("section_id,discharge,refused\n")
                f.write('all,,"' + message.replace('"', "'") + '"\n')
            out["OUTPUT_TABLE"] = table_path
        dest = self._write_profile(parameters, context, target_crs, (), feedback)
        out["OUTPUT_PROFILE"] = dest
        nan = float("nan")
        out.update({name: nan for name in ("DISCHARGE", "DISCHARGE_LOW", "DISCHARGE_HIGH", "AREA", "WIDTH",
                                            "MEAN_VELOCITY", "FILLED_FRACTION")})
        return out

    # ------------------------------------------------------------------
    def _sections(self, parameters, context, source, target_crs):
        from ..engine.discharge.gauging import SectionInput
        import numpy as np

        id_field = self.parameterAsString(parameters, "ID_FIELD", context)
        alpha_field = self.parameterAsString(parameters, "ALPHA_FIELD", context)
        wl_field = self.parameterAsString(parameters, "WATER_LEVEL_FIELD", context)
        transform = QgsCoordinateTransform(source.sourceCrs(), target_crs, context.transformContext()) \
            if source.sourceCrs().isValid() and target_crs.isValid() and source.sourceCrs() != target_crs else None
        out = []
        for feat in source.getFeatures():
            sid = str(feat[id_field]) if id_field and feat[id_field] not in (None, "") else str(feat.id())
            geom = QgsGeometry(feat.geometry())
            if geom.isNull() or geom.isEmpty():
                raise QgsProcessingException(f"Section {sid} has no geometry: draw it or delete the feature.")
            if QgsWkbTypes.isCurvedType(geom.wkbType()):
                geom = QgsGeometry(geom.constGet().segmentize())
            if geom.isMultipart():
                parts = geom.asMultiPolyline()
                if len(parts) != 1:
                    raise QgsProcessingException(
                        f"Section {sid} has {len(parts)} parts; one discharge needs one line. Split it with "
                        "'Multipart to singleparts' or merge the parts.")
            if transform is not None:
                geom.transform(transform)
            xy = np.array([[p.x(), p.y()] for p in geom.vertices()])
            out.append(SectionInput(sid, xy, _number(feat, alpha_field, sid), _number(feat, wl_field, sid)))
        return out

    def _bed(self, parameters, context, target_crs):
        import numpy as np

        from ..engine.discharge.gauging import BedSource

        points_src = self.parameterAsSource(parameters, "BATHYMETRY", context)
        table = self.parameterAsFile(parameters, "BED_TABLE", context)
        dem = self.parameterAsRasterLayer(parameters, "BED_DEM", context)
        given = [n for n, v in (("BATHYMETRY", points_src), ("BED_TABLE", table), ("BED_DEM", dem)) if v]
        if len(given) != 1:
            raise QgsProcessingException(
                "Give exactly one bed source: BATHYMETRY (point layer with ELEVATION_FIELD), BED_TABLE (CSV "
                f"station,elevation) or BED_DEM (raster); got {', '.join(given) if given else 'none'}.")
        wkt = target_crs.toWkt(QgsCoordinateReferenceSystem.WKT_PREFERRED) if target_crs.isValid() else ""
        if dem is not None:
            return BedSource(dem=layer_file(dem), crs_wkt=wkt)
        if table:
            return BedSource(table=table)
        field = self.parameterAsString(parameters, "ELEVATION_FIELD", context)
        src_crs = points_src.sourceCrs()
        transform = QgsCoordinateTransform(src_crs, target_crs, context.transformContext()) \
            if src_crs.isValid() and target_crs.isValid() and src_crs != target_crs else None
        if not field and not QgsWkbTypes.hasZ(points_src.wkbType()) and points_src.fields().indexOf("elevation") >= 0:
            field = "elevation"  # the documented default (a model run headless leaves the field empty)
        if not field and not QgsWkbTypes.hasZ(points_src.wkbType()):
            raise QgsProcessingException("The BATHYMETRY points have no Z: set ELEVATION_FIELD to the field "
                                         "holding the bed elevation (m).")
        xyz = []
        for feat in points_src.getFeatures():
            geom = QgsGeometry(feat.geometry())
            if geom.isNull() or geom.isEmpty():
                continue
            value = feat[field] if field else None
            if transform is not None:
                geom.transform(transform)
            for p in geom.vertices():
                z = p.z() if not field else value
                try:
                    xyz.append((p.x(), p.y(), float(z)))
                except (TypeError, ValueError):
                    continue  # NULL elevation: not a bed point
        return BedSource(points=np.array(xyz, dtype=float).reshape(-1, 3),
                         max_offset=self.parameterAsDouble(parameters, "BED_SEARCH_DISTANCE", context))

    def _write_profile(self, parameters, context, crs, rows, feedback):
        return write_points(self, parameters, "OUTPUT_PROFILE", context, sink_fields(), crs, rows, required=True,
                            feedback=feedback)


def sink_fields():
    fields = QgsFields()
    fields.append(QgsField("section_id", STRING))
    for name in ("station", "bed", "depth", "v_surface", "v_normal", "unit_q", "panel_width"):
        fields.append(QgsField(name, DOUBLE))
    fields.append(QgsField("filled", INT))
    return fields


def _number(feature, field, sid):
    if not field:
        return None
    value = feature[field]
    if value is None or (hasattr(value, "isNull") and value.isNull()):
        return None
    try:
        return float(value)
    except (TypeError, ValueError):
        raise QgsProcessingException(f"Section {sid}: field {field} holds {value!r}, not a number.") from None
