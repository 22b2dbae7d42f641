"""Point layers out of a Processing algorithm: fields, features and NULLs written one way.

Six algorithms write point outputs (velocity vectors, GCP residuals, patch
centres, validation points, discharge and profile stations). They all create
the sink only after the computation succeeded (nothing half-written), give
every point its map position, and write a missing number as NULL, never NaN
(which QGIS would show and sum as a number).
"""

import math

from qgis.core import (QgsFeature, QgsFeatureSink, QgsField, QgsFields, QgsGeometry, QgsPointXY,
                       QgsProcessingException, QgsWkbTypes)


def point_fields(spec):
    """QgsFields from ``[(name, field_type), ...]`` (types from ``field_types``) or ready QgsField objects."""
    fields = QgsFields()
    for item in spec:
        fields.append(item if isinstance(item, QgsField) else QgsField(*item))
    return fields


def attribute(value):
    """A feature attribute: numpy scalars to Python, NaN and infinities to NULL (None)."""
    if value is None:
        return None
    if hasattr(value, "item"):  # numpy scalar
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def write_points(algorithm, parameters, name, context, fields, crs, rows, required=False, feedback=None):
    """Write ``rows`` (iterable of ``(x, y, attributes)``) to the point sink ``name``; its id, or None.

    A row whose x or y is not finite gets no geometry (the attributes still say why). ``required``:
    raise a clear error when the destination cannot be created, instead of skipping the output.
    ``feedback``: checked for cancellation between features.
    """
    sink, dest = algorithm.parameterAsSink(parameters, name, context, fields, QgsWkbTypes.Point, crs)
    if sink is None:
        if required:
            raise QgsProcessingException(f"Cannot create {name}: check the destination path (a folder that "
                                         "exists and can be written, a supported vector format).")
        return None
    for x, y, attributes in rows:
        if feedback is not None and feedback.isCanceled():
            break
        feature = QgsFeature(fields)
        x, y = attribute(x), attribute(y)
        if x is not None and y is not None:
            feature.setGeometry(QgsGeometry.fromPointXY(QgsPointXY(float(x), float(y))))
        feature.setAttributes([attribute(a) for a in attributes])
        sink.addFeature(feature, QgsFeatureSink.FastInsert)
    return dest
