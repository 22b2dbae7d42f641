"""RiverFlow: UAV river surface velocimetry for QGIS.

QGIS calls :func:`classFactory` when the plugin is enabled. Nothing heavy is
imported here: the numeric engine (numpy, OpenCV, GDAL, torch) is imported by
the algorithms when they run, so QGIS starts even where those are missing.
"""


def classFactory(iface):  # noqa: N802 (QGIS API name)
    from .plugin.riverflow_plugin import RiverFlowPlugin

    return RiverFlowPlugin(iface)
