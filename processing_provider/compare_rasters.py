"""riverflow:comparerasters: a predicted velocity raster against a reference raster (paper Tables 3-5)."""

import os

from qgis.core import (QgsProcessingParameterFileDestination, QgsProcessingParameterNumber,
                       QgsProcessingParameterRasterLayer)

from ..engine.errors import RiverFlowError
from .base import RiverFlowAlgorithm
from .validation_results import add_metric_outputs, metric_results


class CompareRastersAlgorithm(RiverFlowAlgorithm):
    group_key = "validation"
    extra_requirements = ("matplotlib",)

    def name(self):
        return "comparerasters"

    def displayName(self):
        return "Compare velocity rasters"

    def shortHelpString(self):
        return (
            "<p>Compares a predicted velocity raster with a reference velocity raster (e.g. MF-RAFT against the "
            "FEM model rasterized with riverflow:meshtoraster) with the metrics of the MF-RAFT paper (section "
            "2.7, Tables 3-5): EPE_phys, MAPE, angular error, RMSE of speed and FL outliers, overall, with the "
            "slowest share removed, and grouped by valid-pixel coverage.</p>"
            "<p><b>PREDICTION</b>, <b>REFERENCE</b>: velocity rasters in m/s (band 1 u east, band 2 v north, "
            "nodata -9999). A raster that does not say it is in m/s (no RIVERFLOW_UNITS metadata and bands not "
            "named u, v) is refused. The comparison runs on the prediction's grid, on the cells valid in both; "
            "the reference is resampled onto it when the grids differ (bilinear, or block average when it is "
            "much finer) and reprojected when the CRSs differ.</p>"
            "<p><b>WINDOW</b> (px, default 64): the prediction grid is cut into windows of this size; each "
            "window's coverage is the share of its cells valid in both rasters, and the cells are grouped as "
            "in Table 5: &lt;60 %, 60-80 %, &gt;80 %.</p>"
            "<p><b>LOW_SPEED_PERCENTILE</b> (%, default 15): also report with this share of the slowest "
            "reference cells removed (one threshold for the whole raster).</p>"
            "<p><b>GROUND_RESOLUTION</b> (m/px) and <b>FRAME_INTERVAL</b> (s): pixel scale of the flow run; "
            "0 = from the prediction's RIVERFLOW_RESOLUTION / RIVERFLOW_DT metadata. With them the angular "
            "error is Eq. 11 on pixel displacements and FL outliers are counted; otherwise the plain angle "
            "between directions is shown (the report says which).</p>"
            "<p>Outputs: <b>OUTPUT_TABLE</b> CSV of every table row; <b>OUTPUT_REPORT</b> HTML report that "
            "opens offline. Results: EPE_MEAN, EPE_STD (m/s), AAE_MEAN (deg), MAPE (%), RMSE (m/s), COUNT "
            "(cells), plus ANGLE_MEAN, AAE_KIND, FL_PCT.</p>")

    def initAlgorithm(self, config=None):
        self.addParameter(QgsProcessingParameterRasterLayer("PREDICTION", "Predicted velocity raster (m/s)"))
        self.addParameter(QgsProcessingParameterRasterLayer("REFERENCE", "Reference velocity raster (m/s)"))
        self.addParameter(QgsProcessingParameterNumber(
            "WINDOW", "Coverage window (px)", QgsProcessingParameterNumber.Integer, 64, False, 1))
        self.addParameter(QgsProcessingParameterNumber(
            "LOW_SPEED_PERCENTILE", "Also report with the slowest share removed (%)",
            QgsProcessingParameterNumber.Double, 15.0, False, 0.0, 99.0))
        self.addParameter(QgsProcessingParameterNumber(
            "GROUND_RESOLUTION", "Ground resolution R of the flow run (m/px, 0 = from metadata)",
            QgsProcessingParameterNumber.Double, 0.0, True, 0.0))
        self.addParameter(QgsProcessingParameterNumber(
            "FRAME_INTERVAL", "Frame interval dT of the flow run (s, 0 = from metadata)",
            QgsProcessingParameterNumber.Double, 0.0, True, 0.0))
        self.addParameter(QgsProcessingParameterFileDestination(
            "OUTPUT_TABLE", "Comparison table (CSV)", "CSV files (*.csv)", optional=True))
        self.addParameter(QgsProcessingParameterFileDestination(
            "OUTPUT_REPORT", "Comparison report (HTML)", "HTML files (*.html)", optional=True))
        add_metric_outputs(self, "Cells compared")

    def run_step(self, parameters, context, feedback):
        from ..engine.validation.compare import compare_rasters
        from ..engine.validation.report import raster_summaries, write_csv_table, write_raster_report

        progress = self.progress(feedback)
        prediction = self.parameterAsRasterLayer(parameters, "PREDICTION", context)
        reference = self.parameterAsRasterLayer(parameters, "REFERENCE", context)
        if prediction is None or reference is None:
            raise RiverFlowError("PREDICTION and REFERENCE must both be readable rasters (GeoTIFF velocity rasters).")
        pred_path, ref_path = prediction.source(), reference.source()
        window = self.parameterAsInt(parameters, "WINDOW", context)
        percentile = self.parameterAsDouble(parameters, "LOW_SPEED_PERCENTILE", context)
        resolution = self.parameterAsDouble(parameters, "GROUND_RESOLUTION", context) or None
        dt = self.parameterAsDouble(parameters, "FRAME_INTERVAL", context) or None
        result = compare_rasters(pred_path, ref_path, window, percentile, resolution, dt, progress.sub(0.0, 0.7))
        for note in result.notes:
            feedback.pushInfo(note)
        table_path = self.parameterAsFileOutput(parameters, "OUTPUT_TABLE", context)
        report_path = self.parameterAsFileOutput(parameters, "OUTPUT_REPORT", context)
        settings = [("Prediction", pred_path), ("Reference", ref_path), ("Coverage window", f"{window} px"),
                    ("Low-speed share removed", f"{percentile:g} %"),
                    ("Pixel scale", result.scale.source if result.scale else "unknown (no RIVERFLOW_DT)")]
        progress.update(0.75, "writing the table")
        if table_path:
            write_csv_table(table_path, raster_summaries(result))
        progress.update(0.8, "writing the report")
        if report_path:
            write_raster_report(report_path, result, os.path.basename(pred_path), os.path.basename(ref_path),
                                settings)
        progress.update(1.0)
        s = result.full
        feedback.pushInfo(f"Prediction vs reference on {s.count} cells: EPE_phys {s.epe_mean:.3f} ± {s.epe_std:.3f}"
                          f" m/s, MAPE {s.mape:.1f} %, {s.aae_kind} {s.aae_mean:.2f} deg, RMSE {s.rmse:.3f} m/s.")
        return dict(metric_results(s), OUTPUT_TABLE=table_path or None, OUTPUT_REPORT=report_path or None)
