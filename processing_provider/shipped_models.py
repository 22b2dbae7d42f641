"""Graphical models shipped in resources/models, listed in the riverflow toolbox.

Each ``.model3`` file opens in the QGIS modeler as any model does. We wrap it
so that its toolbox id is a stable ``riverflow:<file name>`` (e.g.
``riverflow:survey_to_velocity``) for ``qgis_process`` and scripts, while the
toolbox shows the model's human name ("Survey to velocity").
"""

import glob
import os

from qgis.core import QgsProcessingModelAlgorithm, QgsProcessingParameterDefinition

from .help_text import anchor_for, help_url, plain_help

MODELS_DIR = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "resources", "models")


class ShippedModel(QgsProcessingModelAlgorithm):
    def __init__(self, path):
        super().__init__()
        self._path = path
        self._id = os.path.splitext(os.path.basename(path))[0]
        if not self.fromFile(path):
            raise ValueError(f"cannot read model {path}")
        self._display = QgsProcessingModelAlgorithm.displayName(self)

    def reload(self):
        """Read the file again, now that the algorithms of its steps are in the registry.

        A model resolves its steps (and from them its outputs) through the processing registry when
        it is read. The provider reads its models while it is being added, before its own steps are
        registered: read then, a model lists no outputs in the toolbox, in `qgis_process help` and in
        docs/TOOLBOX.md, although a run (a fresh instance) has them.
        """
        if not self.fromFile(self._path):
            raise ValueError(f"cannot read model {self._path}")
        # qgis_process 3.22 checks the listed instance and calls a destination without a value missing,
        # default or not; a run writes every output it is not given to a temporary file (as a headless run
        # did before the outputs were listed), so none needs to be named
        for definition in self.destinationParameterDefinitions():
            definition.setFlags(definition.flags() | QgsProcessingParameterDefinition.FlagOptional)

    def name(self):
        return self._id

    def shortHelpString(self):  # noqa: N802 (QGIS API)
        return plain_help(QgsProcessingModelAlgorithm.shortHelpString(self))

    def helpUrl(self):  # noqa: N802 (QGIS API)
        return help_url(anchor_for(self._id))

    def displayName(self):
        return self._display

    def group(self):
        return "Workflows (models)"

    def groupId(self):
        return "workflows"

    def createInstance(self):
        return ShippedModel(self._path)


def shipped_model_algorithms():
    out = []
    for path in sorted(glob.glob(os.path.join(MODELS_DIR, "*.model3"))):
        out.append(ShippedModel(path))
    return out
