"""riverflow:validatefield: a velocity map against field measurements (paper Table 6)."""

import math
import os

from qgis.core import (QgsCoordinateTransform, QgsField, QgsFields, QgsPointXY, QgsProcessing,
                       QgsProcessingException, QgsProcessingOutputNumber, QgsProcessingParameterEnum,
                       QgsProcessingParameterFeatureSink, QgsProcessingParameterFeatureSource,
                       QgsProcessingParameterField, QgsProcessingParameterFileDestination,
                       QgsProcessingParameterNumber, QgsProcessingParameterRasterLayer, QgsWkbTypes)

from ..engine.errors import RiverFlowError
from ..engine.vector_rotation import vectors_along_axes
from .base import RiverFlowAlgorithm, apply_style_on_load
from .field_types import DOUBLE, INT, STRING
from .point_sinks import write_points
from .validation_results import add_metric_outputs, metric_results

SAMPLING_OPTIONS = ["Bilinear interpolation at the point", "Mean of the cells within SAMPLING_RADIUS"]

#: per-point output fields: name, type, what the column holds
POINT_FIELDS = [
    ("status", STRING, "ok, or why the point is left out"),
    ("cells", INT, "prediction cells used for the sample"),
    ("meas_u", DOUBLE, "measured east velocity (m/s)"),
    ("meas_v", DOUBLE, "measured north velocity (m/s)"),
    ("meas_speed", DOUBLE, "measured speed (m/s)"),
    ("meas_dir", DOUBLE, "measured azimuth (deg from north, flowing towards)"),
    ("pred_u", DOUBLE, "predicted east velocity (m/s)"),
    ("pred_v", DOUBLE, "predicted north velocity (m/s)"),
    ("pred_speed", DOUBLE, "predicted speed (m/s)"),
    ("pred_dir", DOUBLE, "predicted azimuth (deg)"),
    ("epe_ms", DOUBLE, "EPE_phys, prediction vs measured (m/s)"),
    ("ae_deg", DOUBLE, "angular error as AAE_MEAN (Eq. 11 when pixels are known, else plain angle)"),
    ("angle_deg", DOUBLE, "plain angle between the directions (deg)"),
    ("ape_pct", DOUBLE, "absolute percentage error of speed (%)"),
    ("epe_px", DOUBLE, "EPE in pixels (Eq. 9; needs R and dT)"),
    ("slow", INT, "1 if among the slowest LOW_SPEED_PERCENTILE % removed from the filtered row"),
]
REFERENCE_FIELDS = [
    ("ref_u", DOUBLE, "reference east velocity (m/s)"),
    ("ref_v", DOUBLE, "reference north velocity (m/s)"),
    ("ref_speed", DOUBLE, "reference speed (m/s)"),
    ("ref_dir", DOUBLE, "reference azimuth (deg)"),
    ("rm_epe_ms", DOUBLE, "EPE_phys, reference vs measured (m/s)"),
    ("rm_ae_deg", DOUBLE, "angular error, reference vs measured (deg)"),
    ("rp_epe_ms", DOUBLE, "EPE_phys, prediction vs reference (m/s)"),
    ("rp_ae_deg", DOUBLE, "angular error, prediction vs reference (deg)"),
]


class ValidateFieldAlgorithm(RiverFlowAlgorithm):
    group_key = "validation"
    extra_requirements = ("matplotlib",)

    def name(self):
        return "validatefield"

    def displayName(self):
        return "Validate against field measurements"

    def shortHelpString(self):
        return (
            "<p>Compares a velocity raster with velocities measured in the field (current meter, ADCP, float "
            "tracks), with the metrics of the MF-RAFT paper (section 2.7, Table 6). With a REFERENCE raster "
            "(e.g. the FEM model) it makes the three-way comparison: prediction vs measured, reference vs "
            "measured, prediction vs reference (the second of each pair is the truth), all on the same "
            "points.</p>"
            "<p><b>MEASUREMENTS</b>: point layer, any CRS (points are transformed to the prediction's CRS, and "
            "their vectors rotated with it). Give either <b>SPEED_FIELD</b> (m/s) + <b>DIRECTION_FIELD</b> "
            "(azimuth in degrees clockwise from north, the direction the water flows towards, in [0, 360)), or "
            "<b>U_FIELD</b> + <b>V_FIELD</b> (east and north components, m/s). Points with empty values are "
            "skipped and listed.</p>"
            "<p><b>PREDICTION</b>: velocity raster in m/s (band 1 u east, band 2 v north, nodata -9999), e.g. "
            "from riverflow:estimatevelocity. A raster that does not say it is in m/s (no RIVERFLOW_UNITS "
            "metadata and bands not named u, v) is refused, as pixel displacements would give wrong numbers. "
            "<b>REFERENCE</b> (optional): a second velocity raster, e.g. from riverflow:meshtoraster.</p>"
            "<p><b>SAMPLING</b>: bilinear interpolation at the point, or the mean over the cells within "
            "<b>SAMPLING_RADIUS</b> metres (for meters that integrate over an area). Points outside the raster "
            "or on nodata are reported and skipped, never taken as zero.</p>"
            "<p><b>LOW_SPEED_PERCENTILE</b> (%, default 15): the tables also show the metrics with this share "
            "of the slowest measured points removed (MAPE is large for slow water).</p>"
            "<p><b>MIN_VALID_FRACTION</b> (0-1, default 0): skip points where the prediction's valid_fraction "
            "band (share of valid pixels behind each estimate) is lower; the paper keeps points above 0.6.</p>"
            "<p><b>GROUND_RESOLUTION</b> (m/px) and <b>FRAME_INTERVAL</b> (s, frame stride / fps): the pixel "
            "scale of the optical-flow run; 0 = read RIVERFLOW_RESOLUTION / RIVERFLOW_DT from the prediction. "
            "With them the angular error is Eq. 11 on pixel displacements (+1 terms) and FL outliers are "
            "counted; without them the plain angle between directions is shown. The report says which.</p>"
            "<p>Outputs: <b>OUTPUT</b> the points with sampled values and per-point errors (epe_ms m/s, ae_deg, "
            "angle_deg, ape_pct %, status); <b>OUTPUT_REPORT</b> an HTML report that opens offline (tables, "
            "speed scatter, angular error histogram, error map); <b>OUTPUT_TABLE</b> the tables as CSV. "
            "Results: EPE_MEAN, EPE_STD (m/s), AAE_MEAN (deg), MAPE (%), RMSE (m/s), COUNT (points used), "
            "plus ANGLE_MEAN, AAE_KIND, FL_PCT, SKIPPED.</p>")

    def initAlgorithm(self, config=None):
        self.addParameter(QgsProcessingParameterFeatureSource(
            "MEASUREMENTS", "Field measurements (points)", [QgsProcessing.TypeVectorPoint]))
        for name, label in (("SPEED_FIELD", "Speed field (m/s)"),
                            ("DIRECTION_FIELD", "Direction field (azimuth, deg clockwise from north, towards)"),
                            ("U_FIELD", "East velocity field u (m/s)"), ("V_FIELD", "North velocity field v (m/s)")):
            self.addParameter(QgsProcessingParameterField(name, label, None, "MEASUREMENTS",
                                                          QgsProcessingParameterField.Any, False, True))
        self.addParameter(QgsProcessingParameterRasterLayer("PREDICTION", "Predicted velocity raster (m/s)"))
        self.addParameter(QgsProcessingParameterRasterLayer(
            "REFERENCE", "Reference velocity raster, e.g. FEM (optional)", optional=True))
        self.addParameter(QgsProcessingParameterNumber(
            "LOW_SPEED_PERCENTILE", "Also report with the slowest share removed (%)",
            QgsProcessingParameterNumber.Double, 15.0, False, 0.0, 99.0))
        self.addParameter(QgsProcessingParameterEnum("SAMPLING", "Sampling", SAMPLING_OPTIONS, False, 0))
        self.addParameter(QgsProcessingParameterNumber(
            "SAMPLING_RADIUS", "Sampling radius (m, for the mean)", QgsProcessingParameterNumber.Double, 0.25,
            False, 0.0))
        self.addParameter(QgsProcessingParameterNumber(
            "GROUND_RESOLUTION", "Ground resolution R of the flow run (m/px, 0 = from metadata)",
            QgsProcessingParameterNumber.Double, 0.0, True, 0.0))
        self.addParameter(QgsProcessingParameterNumber(
            "FRAME_INTERVAL", "Frame interval dT of the flow run (s, 0 = from metadata)",
            QgsProcessingParameterNumber.Double, 0.0, True, 0.0))
        self.addParameter(QgsProcessingParameterNumber(
            "MIN_VALID_FRACTION", "Skip points where the prediction's valid_fraction is below (0-1, 0 = keep all)",
            QgsProcessingParameterNumber.Double, 0.0, True, 0.0, 1.0))
        self.addParameter(QgsProcessingParameterFeatureSink(
            "OUTPUT", "Validation points", QgsProcessing.TypeVectorPoint))
        self.addParameter(QgsProcessingParameterFileDestination(
            "OUTPUT_REPORT", "Validation report (HTML)", "HTML files (*.html)", optional=True))
        self.addParameter(QgsProcessingParameterFileDestination(
            "OUTPUT_TABLE", "Validation table (CSV)", "CSV files (*.csv)", optional=True))
        add_metric_outputs(self, "Points compared")
        self.addOutput(QgsProcessingOutputNumber("SKIPPED", "Points skipped"))

    # ------------------------------------------------------------------
    def run_step(self, parameters, context, feedback):
        from ..engine.validation.field import validate_field
        from ..engine.validation.metrics import components_to_azimuth

        progress = self.progress(feedback)
        source, prediction, pred_path, ref_path = self._layers(parameters, context)
        self._ignored = None
        mode = self._value_fields(parameters, context, source)
        if self._ignored:
            feedback.pushWarning(self._ignored)
        raster_crs = prediction.crs()
        measurements, features, notes = self._read_measurements(source, mode, raster_crs, context,
                                                                progress.sub(0.0, 0.1))
        sampling = self._sampling(parameters, context)
        result = validate_field(measurements, pred_path, ref_path, sampling["method"], sampling["radius"],
                                sampling["percentile"], sampling["resolution"], sampling["dt"],
                                progress.sub(0.1, 0.75), sampling["min_fraction"])
        result.notes[:0] = notes
        for reason, count in result.skipped().items():
            feedback.pushWarning(f"{count} point(s) skipped: {reason}.")

        progress.update(0.8, "writing the report")
        report_path, table_path = self._write_report_and_table(parameters, context, source, pred_path, ref_path,
                                                               mode, sampling, result)
        progress.update(0.9, "writing the points")
        dest_id = self._write_points(parameters, context, source, features, result, raster_crs,
                                     components_to_azimuth)
        if dest_id:
            apply_style_on_load(context, dest_id, "field_points_error.qml", "Field validation errors")
        progress.update(1.0)
        s = result.main.full
        out = dict(metric_results(s), OUTPUT=dest_id, OUTPUT_REPORT=report_path or None,
                   OUTPUT_TABLE=table_path or None, SKIPPED=int((~result.used).sum()))
        feedback.pushInfo(f"Prediction vs measured on {s.count} points: EPE_phys {s.epe_mean:.3f} ± "
                          f"{s.epe_std:.3f} m/s, MAPE {s.mape:.1f} %, {s.aae_kind} {s.aae_mean:.2f} deg, "
                          f"RMSE {s.rmse:.3f} m/s.")
        return out

    def _layers(self, parameters, context):
        """(measurement source, prediction layer, prediction path, reference path or None), checked."""
        source = self.parameterAsSource(parameters, "MEASUREMENTS", context)
        if source is None:
            raise QgsProcessingException("MEASUREMENTS is not a readable point layer. Give a point layer.")
        prediction = self.parameterAsRasterLayer(parameters, "PREDICTION", context)
        if prediction is None:
            raise RiverFlowError("PREDICTION is not a readable raster. Give a velocity raster (GeoTIFF).")
        reference = self.parameterAsRasterLayer(parameters, "REFERENCE", context)
        return source, prediction, prediction.source(), reference.source() if reference is not None else None

    def _read_measurements(self, source, mode, raster_crs, context, progress):
        """The points as ``FieldMeasurements`` in the prediction's CRS (vectors rotated with the
        transformation), the features in the same order, and the notes for the report."""
        import numpy as np

        from ..engine.validation.field import FieldMeasurements

        layer_crs = source.sourceCrs()
        transform = None
        notes = []
        if raster_crs.isValid() and layer_crs.isValid() and raster_crs != layer_crs:
            transform = QgsCoordinateTransform(layer_crs, raster_crs, context.transformContext())
            notes.append(f"MEASUREMENTS were transformed from {layer_crs.authid() or layer_crs.description()} "
                         f"to {raster_crs.authid() or raster_crs.description()}.")
        elif not layer_crs.isValid() or not raster_crs.isValid():
            notes.append("MEASUREMENTS or PREDICTION has no CRS; both are taken to be in the same CRS.")
        xs, ys, us, vs, names, features = [], [], [], [], [], []
        total = source.featureCount() or 1
        for k, feat in enumerate(source.getFeatures()):
            if k % 100 == 0:
                progress.update(k / total, "reading the measurements")
            features.append(feat)
            names.append(feat.id())
            x, y, u, v = self._measurement(feat, mode, transform, layer_crs)
            xs.append(x)
            ys.append(y)
            us.append(u)
            vs.append(v)
        x, y, u, v = (np.array(a, dtype=np.float64) for a in (xs, ys, us, vs))
        if mode[0] == "speed":
            # here u holds the speeds and v the azimuths, as read
            measurements = FieldMeasurements.from_speed_direction(x, y, u, v, names, mode[1], mode[2])
        else:
            measurements = FieldMeasurements(x, y, u, v, names)
        if transform is not None and mode[0] == "speed":
            measurements.u, measurements.v = self._rotate(measurements, transform, layer_crs, features, mode)
        return measurements, features, notes

    def _sampling(self, parameters, context):
        """How the prediction is sampled and judged: SAMPLING and the numbers that go with it."""
        from ..engine.validation.sampling import BILINEAR, RADIUS

        return {"method": RADIUS if self.parameterAsEnum(parameters, "SAMPLING", context) == 1 else BILINEAR,
                "radius": self.parameterAsDouble(parameters, "SAMPLING_RADIUS", context),
                "percentile": self.parameterAsDouble(parameters, "LOW_SPEED_PERCENTILE", context),
                "resolution": self.parameterAsDouble(parameters, "GROUND_RESOLUTION", context) or None,
                "dt": self.parameterAsDouble(parameters, "FRAME_INTERVAL", context) or None,
                "min_fraction": self.parameterAsDouble(parameters, "MIN_VALID_FRACTION", context)}

    def _write_report_and_table(self, parameters, context, source, pred_path, ref_path, mode, sampling, result):
        """OUTPUT_REPORT (HTML) and OUTPUT_TABLE (CSV) where asked for; returns their paths ('' if not)."""
        from ..engine.validation.report import field_summaries, write_csv_table, write_field_report
        from ..engine.validation.sampling import RADIUS

        report_path = self.parameterAsFileOutput(parameters, "OUTPUT_REPORT", context)
        table_path = self.parameterAsFileOutput(parameters, "OUTPUT_TABLE", context)
        method, radius, min_fraction = sampling["method"], sampling["radius"], sampling["min_fraction"]
        settings = [("Measurements", source.sourceName() if hasattr(source, "sourceName") else ""),
                    ("Prediction", pred_path), ("Reference", ref_path or "none"),
                    ("Values", "speed + direction" if mode[0] == "speed" else "u + v"),
                    ("Fields", ", ".join(mode[1:])),
                    ("Sampling", SAMPLING_OPTIONS[1 if method == RADIUS else 0]
                     + (f", radius {radius:g} m" if method == RADIUS else "")),
                    ("Low-speed share removed", f"{sampling['percentile']:g} %"),
                    ("Minimum valid fraction", f"{min_fraction:g}" if min_fraction > 0 else "none"),
                    ("Pixel scale", result.scale.source if result.scale else "unknown (no RIVERFLOW_DT)")]
        if table_path:
            write_csv_table(table_path, field_summaries(result))
        if report_path:
            write_field_report(report_path, result, os.path.basename(pred_path),
                               os.path.basename(ref_path) if ref_path else None, settings)
        return report_path, table_path

    # ------------------------------------------------------------------
    def _value_fields(self, parameters, context, source):
        """('speed', SPEED_FIELD, DIRECTION_FIELD) or ('uv', U_FIELD, V_FIELD), checked against the layer."""
        names = {k: (self.parameterAsString(parameters, k, context) or "").strip()
                 for k in ("SPEED_FIELD", "DIRECTION_FIELD", "U_FIELD", "V_FIELD")}
        fields = source.fields()
        found = ", ".join(f"{f.name()} ({f.typeName()})" for f in fields) or "none"
        if names["U_FIELD"] or names["V_FIELD"]:
            mode = ("uv", "U_FIELD", "V_FIELD")
            if names["SPEED_FIELD"] or names["DIRECTION_FIELD"]:
                self._ignored = "U_FIELD and V_FIELD are used; SPEED_FIELD and DIRECTION_FIELD are ignored."
        elif names["SPEED_FIELD"] or names["DIRECTION_FIELD"]:
            mode = ("speed", "SPEED_FIELD", "DIRECTION_FIELD")
        elif fields.indexOf("speed") >= 0 and fields.indexOf("direction") >= 0:
            # none given (a model run headless without them): the names the synthetic survey and the
            # toolbox documentation use
            mode = ("speed", "SPEED_FIELD", "DIRECTION_FIELD")
            names.update(SPEED_FIELD="speed", DIRECTION_FIELD="direction")
        elif fields.indexOf("u") >= 0 and fields.indexOf("v") >= 0:
            mode = ("uv", "U_FIELD", "V_FIELD")
            names.update(U_FIELD="u", V_FIELD="v")
        else:
            raise RiverFlowError(
                "No measurement fields given. Set SPEED_FIELD and DIRECTION_FIELD (m/s and azimuth in degrees), or "
                f"U_FIELD and V_FIELD (east and north m/s). Fields found in MEASUREMENTS: {found}.")
        chosen = []
        for param in mode[1:]:
            name = names[param]
            if not name:
                raise RiverFlowError(f"{param} is empty; {' and '.join(mode[1:])} go together. Fields found in "
                                     f"MEASUREMENTS: {found}.")
            idx = fields.lookupField(name)
            if idx < 0:
                raise RiverFlowError(f"{param} '{name}' is not a field of MEASUREMENTS. Fields found: {found}.")
            if not fields.at(idx).isNumeric():
                numeric = ", ".join(f.name() for f in fields if f.isNumeric()) or "none"
                raise RiverFlowError(
                    f"{param} '{name}' is a {fields.at(idx).typeName()} field, not a number. Pick a numeric field "
                    f"(numeric fields found: {numeric}) or convert it with the Field calculator (to_real).")
            chosen.append(name)
        return (mode[0], chosen[0], chosen[1])

    @staticmethod
    def _value(feat, name):
        val = feat[name]
        try:
            val = float(val)
        except (TypeError, ValueError):
            return float("nan")  # NULL
        return val

    def _measurement(self, feat, mode, transform, layer_crs):
        geom = feat.geometry()
        if geom is None or geom.isEmpty():
            return float("nan"), float("nan"), float("nan"), float("nan")
        if QgsWkbTypes.isMultiType(geom.wkbType()):
            point = geom.asMultiPoint()[0]
        else:
            point = geom.asPoint()
        a, b = self._value(feat, mode[1]), self._value(feat, mode[2])
        u, v = a, b
        if transform is not None:
            p = transform.transform(QgsPointXY(point))
            if mode[0] == "uv":
                u, v = self._rotate_vector(point, a, b, transform, layer_crs)
            point = p
        return point.x(), point.y(), u, v

    @staticmethod
    def _rotate_vector(point, u, v, transform, layer_crs):
        """(u, v) along the layer CRS's east/north -> along the raster CRS's axes, speed kept.

        The layer's east and north directions at the point are mapped separately and each normalised,
        so unequal scales (degrees of longitude vs latitude, the ellipsoid) do not bend the vector.
        """
        speed = math.hypot(u, v)
        if not (speed > 0):
            return u, v
        step = 1e-6 if layer_crs.isGeographic() else 0.01
        p0 = transform.transform(QgsPointXY(point))
        pe = transform.transform(QgsPointXY(point.x() + step, point.y()))
        pn = transform.transform(QgsPointXY(point.x(), point.y() + step))
        rx, ry = vectors_along_axes(u, v, (pe.x() - p0.x(), pe.y() - p0.y()), (pn.x() - p0.x(), pn.y() - p0.y()))
        return float(rx), float(ry)

    def _rotate(self, measurements, transform, layer_crs, features, mode):
        """Rotate speed/azimuth-derived vectors (computed in the layer CRS) into the raster CRS."""
        import numpy as np

        u = measurements.u.copy()
        v = measurements.v.copy()
        for i, feat in enumerate(features):
            geom = feat.geometry()
            if geom is None or geom.isEmpty() or not (np.isfinite(u[i]) and np.isfinite(v[i])):
                continue
            pt = geom.asMultiPoint()[0] if QgsWkbTypes.isMultiType(geom.wkbType()) else geom.asPoint()
            u[i], v[i] = self._rotate_vector(pt, u[i], v[i], transform, layer_crs)
        return u, v

    def _write_points(self, parameters, context, source, features, result, raster_crs, azimuth):
        import numpy as np

        new = POINT_FIELDS + (REFERENCE_FIELDS if result.reference is not None else [])
        new_names = {n for n, _, _ in new}
        fields = QgsFields()
        kept = []
        for f in source.fields():
            copy = QgsField(f)
            if f.name().lower() in new_names:
                copy.setName("orig_" + f.name())
            fields.append(copy)
            kept.append(f.name())
        for name, typ, comment in new:
            field = QgsField(name, typ)
            field.setComment(comment)
            fields.append(field)
        crs = raster_crs if raster_crs.isValid() else source.sourceCrs()
        m = result.measurements
        main = result.main.errors
        pred = result.pred_samples
        _, _, keep = _filtered_keep(result)

        def val(a, i):
            return None if a is None else a[i]

        pred_dir = azimuth(pred.u, pred.v)
        meas_dir = azimuth(m.u, m.v)
        cols = [None, None, m.u, m.v, np.hypot(m.u, m.v), meas_dir, pred.u, pred.v, pred.speed, pred_dir,
                main.epe_ms, main.shown_angle, main.angle_deg, main.ape_pct, main.epe_px]
        if result.reference is not None:
            ref = result.ref_samples
            rm, rp = result.pairs[1].errors, result.pairs[2].errors
            ref_cols = [ref.u, ref.v, ref.speed, azimuth(ref.u, ref.v), rm.epe_ms, rm.shown_angle, rp.epe_ms,
                        rp.shown_angle]

        def rows():
            for i, feat in enumerate(features):
                attrs = [feat[name] for name in kept]
                attrs += [str(result.status[i]), int(pred.cells[i])]
                attrs += [val(c, i) for c in cols[2:]]
                attrs.append(int(bool(result.used[i]) and not bool(keep[i])) if result.used[i] else None)
                if result.reference is not None:
                    attrs += [val(c, i) for c in ref_cols]
                yield m.x[i], m.y[i], attrs

        return write_points(self, parameters, "OUTPUT", context, fields, crs, rows())


def _filtered_keep(result):
    from ..engine.validation.metrics import summarize_with_low_speed_removed

    return summarize_with_low_speed_removed(result.main.errors, result.percentile)
