"""Point outputs of the toolbox (processing_provider/point_sinks.py): positions, NULLs and a clear refusal."""

import numpy as np
import pytest


class _MemorySinkAlgorithm:
    """Stands in for a Processing algorithm: its sinks are memory layers (kept to read back)."""

    def __init__(self, fail=False):
        self.fail = fail
        self.layer = None

    def parameterAsSink(self, parameters, name, context, fields, wkb_type, crs):  # noqa: N802 (QGIS API)
        from qgis.core import QgsVectorLayer

        if self.fail:
            return None, None
        self.layer = QgsVectorLayer(f"Point?crs={crs.authid()}", name, "memory")
        self.layer.dataProvider().addAttributes(fields.toList())
        self.layer.updateFields()
        return self.layer.dataProvider(), name


def test_points_keep_their_position_and_write_nan_as_null_never_as_a_number(qgis_app):
    from qgis.core import QgsCoordinateReferenceSystem, QgsProcessingException

    from riverflow.processing_provider.field_types import DOUBLE, INT, STRING
    from riverflow.processing_provider.point_sinks import point_fields, write_points

    fields = point_fields([("id", STRING), ("speed", DOUBLE), ("cells", INT)])
    rows = [(np.float64(2600000.5), np.float32(1200000.25), ["a", np.float32(1.25), np.int64(4)]),
            (2600001.0, 1200001.0, ["b", float("nan"), 0]),       # no value: NULL
            (float("nan"), 1200002.0, ["c", np.float64(np.inf), None])]  # no position: no geometry
    alg = _MemorySinkAlgorithm()
    dest = write_points(alg, {}, "OUTPUT", None, fields, QgsCoordinateReferenceSystem("EPSG:2056"), rows)
    assert dest == "OUTPUT"
    features = list(alg.layer.getFeatures())
    assert [f["id"] for f in features] == ["a", "b", "c"]
    first = features[0]
    assert first.geometry().asPoint().x() == pytest.approx(2600000.5)
    assert first.geometry().asPoint().y() == pytest.approx(1200000.25)
    assert first["speed"] == pytest.approx(1.25) and first["cells"] == 4

    def null(value):
        return value is None or (hasattr(value, "isNull") and value.isNull())

    assert null(features[1]["speed"]) and features[1]["cells"] == 0
    assert features[2].geometry().isNull() and null(features[2]["speed"])

    with pytest.raises(QgsProcessingException, match="Cannot create OUTPUT_PROFILE: check the destination"):
        write_points(_MemorySinkAlgorithm(fail=True), {}, "OUTPUT_PROFILE", None, fields,
                     QgsCoordinateReferenceSystem("EPSG:2056"), rows, required=True)
    assert write_points(_MemorySinkAlgorithm(fail=True), {}, "OUTPUT", None, fields,
                        QgsCoordinateReferenceSystem("EPSG:2056"), rows) is None
