"""The metric results that riverflow:validatefield and riverflow:comparerasters both return.

Same names, same meaning (INTERFACE.md: EPE_MEAN, EPE_STD, AAE_MEAN, MAPE,
RMSE, COUNT, plus ANGLE_MEAN, FL_PCT, AAE_KIND), so models and scripts read
either step the same way.
"""

import math

from qgis.core import QgsProcessingOutputNumber, QgsProcessingOutputString


def add_metric_outputs(algorithm, count_label):
    for name, label in (("EPE_MEAN", "Mean EPE_phys (m/s)"), ("EPE_STD", "Std of EPE_phys (m/s)"),
                        ("AAE_MEAN", "Mean angular error (deg, see AAE_KIND)"), ("MAPE", "MAPE (%)"),
                        ("RMSE", "RMSE of speed (m/s)"), ("COUNT", count_label),
                        ("ANGLE_MEAN", "Mean angle between directions (deg)"), ("FL_PCT", "FL outliers (%)")):
        algorithm.addOutput(QgsProcessingOutputNumber(name, label))
    algorithm.addOutput(QgsProcessingOutputString("AAE_KIND", "Which angular error AAE_MEAN is"))


def metric_results(summary):
    """The results dict of a :class:`~..engine.validation.metrics.MetricSummary` (NaN -> None)."""
    s = summary
    return {"EPE_MEAN": _finite_or_none(s.epe_mean), "EPE_STD": _finite_or_none(s.epe_std),
            "AAE_MEAN": _finite_or_none(s.aae_mean), "MAPE": _finite_or_none(s.mape),
            "RMSE": _finite_or_none(s.rmse), "COUNT": s.count, "ANGLE_MEAN": _finite_or_none(s.angle_mean),
            "FL_PCT": _finite_or_none(s.fl_pct), "AAE_KIND": s.aae_kind}


def _finite_or_none(x):
    return float(x) if x is not None and math.isfinite(float(x)) else None
