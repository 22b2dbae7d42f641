"""Attribute field types for ``QgsField``, on every QGIS the plugin supports.

QGIS 3.38 deprecated ``QgsField(name, QVariant.Type)`` for
``QgsField(name, QMetaType.Type)``; Qt 6 (QGIS 4) has no ``QVariant.Type`` at
all, while QGIS before 3.38 accepts only ``QVariant.Type``. The algorithms
name the three types they write through this module, so this is the only
place that knows which of the two the running QGIS takes.
"""

from qgis.core import Qgis

#: first QGIS whose QgsField takes QMetaType.Type
QMETATYPE_FROM = 33800

if Qgis.QGIS_VERSION_INT >= QMETATYPE_FROM:
    from qgis.PyQt.QtCore import QMetaType

    DOUBLE = QMetaType.Type.Double
    INT = QMetaType.Type.Int
    STRING = QMetaType.Type.QString
else:  # QGIS 3.22-3.36 (Qt 5 only): QVariant.Type, the same numbers
    from qgis.PyQt.QtCore import QVariant

    DOUBLE = QVariant.Double  # qt6-check: allow (QGIS < 3.38 only)
    INT = QVariant.Int  # qt6-check: allow (QGIS < 3.38 only)
    STRING = QVariant.String  # qt6-check: allow (QGIS < 3.38 only)

