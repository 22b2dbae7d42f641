"""The ``riverflow`` Processing provider (toolbox, modeler, qgis_process)."""

import importlib
import os

from qgis.core import QgsApplication, QgsMessageLog, QgsProcessingProvider, Qgis
from qgis.PyQt.QtGui import QIcon

from .base import tr

PLUGIN_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ICON_PATH = os.path.join(PLUGIN_DIR, "resources", "icons", "riverflow.svg")

#: (module in this package, class): the toolbox steps, in pipeline order.
ALGORITHMS = [
    ("georeference_video", "GeoreferenceVideoAlgorithm"),
    ("extract_frame", "ExtractFrameAlgorithm"),
    ("synthetic_survey", "SyntheticSurveyAlgorithm"),
    ("mesh_to_raster", "MeshToRasterAlgorithm"),
    ("points_to_raster", "PointsToRasterAlgorithm"),
    ("extract_patches", "ExtractPatchesAlgorithm"),
    ("train_model", "TrainModelAlgorithm"),
    ("estimate_velocity", "EstimateVelocityAlgorithm"),
    ("validate_field", "ValidateFieldAlgorithm"),
    ("compare_rasters", "CompareRastersAlgorithm"),
    ("discharge", "DischargeAlgorithm"),
    ("velocity_profile", "VelocityProfileAlgorithm"),
]


class RiverFlowProvider(QgsProcessingProvider):
    def id(self):
        return "riverflow"

    def name(self):
        return tr("RiverFlow (UAV river velocimetry)")

    def longName(self):
        return tr("RiverFlow: UAV river surface velocimetry with MF-RAFT")

    def icon(self):
        return QIcon(ICON_PATH)

    def svgIconPath(self):
        return ICON_PATH

    def loadAlgorithms(self):
        for module_name, class_name in ALGORITHMS:
            try:
                module = importlib.import_module(f"{__package__}.{module_name}")
            except Exception as err:  # noqa: BLE001 (any failure of one step)
                # A step whose module cannot load must not take the other steps
                # down with it; the log says which and why.
                QgsMessageLog.logMessage(f"RiverFlow: step {module_name} unavailable: {err}",
                                         "RiverFlow", Qgis.Warning)
                continue
            self.addAlgorithm(getattr(module, class_name)())
        self._load_models()

    def _load_models(self):
        """The graphical models shipped in resources/models, listed in the toolbox."""
        try:
            from .shipped_models import shipped_model_algorithms
        except ImportError:
            return
        models = shipped_model_algorithms()
        for alg in models:
            self.addAlgorithm(alg)
        registry = QgsApplication.processingRegistry()
        if registry.providerById(self.id()) is self:  # a refresh: the steps are registered already
            for alg in models:
                alg.reload()
        else:
            self._models_to_reload = models
            registry.providerAdded.connect(self._reload_models)

    def _reload_models(self, provider_id):
        """Once the provider is in the registry, its models can resolve their steps and outputs."""
        if provider_id != self.id():
            return
        QgsApplication.processingRegistry().providerAdded.disconnect(self._reload_models)
        for alg in getattr(self, "_models_to_reload", ()):
            alg.reload()
        self._models_to_reload = ()


def register_provider():
    """Add the provider to the registry once; returns it."""
    registry = QgsApplication.processingRegistry()
    existing = registry.providerById("riverflow")
    if existing is not None:
        return existing
    provider = RiverFlowProvider()
    registry.addProvider(provider)
    return provider
