"""What every RiverFlow algorithm shares.

Subclasses implement ``initAlgorithm`` and :meth:`RiverFlowAlgorithm.run_step`
(instead of ``processAlgorithm``; not ``run``, which is QGIS's own
``QgsProcessingAlgorithm.run`` used by ``processing.run`` and models). The
base class:

* checks the Python packages the step needs in ``canExecute`` and names the
  install command;
* turns engine errors (:class:`~..engine.errors.RiverFlowError`) into
  ``QgsProcessingException`` with the same text, and a cancel into a clear
  message (the engine has already removed anything half-written);
* before any work, refuses an output that is one of the run's inputs and an
  output whose folder cannot be written, and removes partial files a killed
  run left at the destinations (:mod:`.run_files`);
* turns OS and GDAL file errors (permission, disk full, missing folder, file
  in use) into one message naming the path and the fix, in one place;
* makes missing output folders; after a cancel or an error removes this
  run's partial files, the output files it created (QGIS sinks are written
  in place) and the folders it made;
* under ``qgis_process``, makes SIGINT / SIGTERM cancel the run as the Cancel
  button does (:mod:`.interruption`);
* gives :meth:`progress` to hand to the engine;
* passes what a user reads (the step's name, its group, its help, every
  parameter and output description) through :meth:`tr`, Qt's translation
  hook in the ``RiverFlow`` context: a translator installed by the plugin
  (``i18n/riverflow_<locale>.qm``, none shipped yet) shows them translated.

Imports of numpy / cv2 / torch happen inside ``run``, never at module level.
"""

import os
import time

from qgis.core import QgsProcessingAlgorithm, QgsProcessingException
from qgis.PyQt.QtCore import QCoreApplication
from qgis.PyQt.QtGui import QIcon

from ..engine.dependencies import CORE, install_hint, missing
from ..engine.errors import Cancelled, RiverFlowError, os_error_message
from ..engine.progress import Progress
from .help_text import anchor_for, help_url, plain_help
from .interruption import cancel_on_signals
from .run_files import RunFiles

PLUGIN_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ICON_PATH = os.path.join(PLUGIN_DIR, "resources", "icons", "riverflow.svg")
STYLES_DIR = os.path.join(PLUGIN_DIR, "resources", "styles")

#: translation context of every user-visible string of the plugin
TRANSLATION_CONTEXT = "RiverFlow"


def tr(text):
    """``text`` translated in the plugin's context (itself when no translator knows it)."""
    return QCoreApplication.translate(TRANSLATION_CONTEXT, text)


GROUPS = {
    "georeference": "1 Georeferencing",
    "reference": "2 Reference flow",
    "learning": "3 MF-RAFT learning",
    "velocity": "4 Velocity",
    "validation": "5 Validation",
    "discharge": "6 Discharge",
    "survey": "0 Synthetic survey",
}


class RiverFlowAlgorithm(QgsProcessingAlgorithm):
    #: group key in GROUPS
    group_key = "velocity"
    #: import names the step needs beyond numpy / GDAL / OpenCV
    extra_requirements = ()

    def createInstance(self):
        return type(self)()

    def tr(self, text):
        return tr(text)

    def group(self):
        return self.tr(GROUPS[self.group_key])

    def groupId(self):
        return self.group_key

    def icon(self):
        return QIcon(ICON_PATH)

    def svgIconPath(self):
        return ICON_PATH

    def __init_subclass__(cls, **kwargs):
        # every step's help in the plain form the dialog and `qgis_process help` both read (help_text.py)
        super().__init_subclass__(**kwargs)
        own = cls.__dict__.get("shortHelpString")
        if own is not None:
            def shortHelpString(self, _own=own):  # noqa: N802 (QGIS API)
                return plain_help(self.tr(_own(self)))

            cls.shortHelpString = shortHelpString
        name = cls.__dict__.get("displayName")
        if name is not None:
            def displayName(self, _own=name):  # noqa: N802 (QGIS API)
                return self.tr(_own(self))

            cls.displayName = displayName

    def addParameter(self, parameter, createOutput=True):  # noqa: N802, N803 (QGIS API)
        # the description is what the dialog shows beside the widget (the name stays: INTERFACE.md)
        parameter.setDescription(self.tr(parameter.description()))
        return super().addParameter(parameter, createOutput)

    def addOutput(self, output):  # noqa: N802 (QGIS API)
        output.setDescription(self.tr(output.description()))
        return super().addOutput(output)

    def helpUrl(self):  # noqa: N802 (QGIS API)
        return help_url(anchor_for(self.name()))

    def canExecute(self):
        lacking = missing(tuple(CORE) + tuple(self.extra_requirements))
        if lacking:
            return False, install_hint(lacking)
        return True, ""

    def progress(self, feedback):
        """An engine :class:`Progress` that drives ``feedback``."""
        if feedback is None:  # a signal (see .interruption) still cancels
            return Progress(None, lambda: getattr(self, "_interrupted", None) is not None
                            and self._interrupted.is_set())
        return Progress(lambda pct, msg: feedback.setProgress(pct),
                        feedback.isCanceled, feedback.pushInfo)

    def processAlgorithm(self, parameters, context, feedback):
        ok, why = self.canExecute()
        if not ok:
            raise QgsProcessingException(why)
        parameters = self._temporary_for_unset_outputs(parameters)
        started = time.time()
        files = None
        try:
            with cancel_on_signals(feedback) as self._interrupted:
                files = RunFiles(self, parameters, context)
                files.refuse_overwriting_inputs()
                files.check_output_folders()
                for path in files.remove_stale_partials(started):
                    if feedback is not None:
                        feedback.pushInfo(f"Removed {path}, left half-written by an earlier run that was killed.")
                files.note_existing_outputs()
                try:
                    files.make_output_folders()
                    return self.run_step(parameters, context, feedback)
                except BaseException:
                    files.remove_partials(started)
                    files.remove_new_outputs()
                    files.remove_made_folders()
                    raise
        except Cancelled:
            raise QgsProcessingException("Cancelled by the user; no output was written.")
        except RiverFlowError as err:
            raise QgsProcessingException(str(err))
        except MemoryError:
            raise QgsProcessingException(
                "Out of memory. Use a coarser resolution, a smaller extent or fewer frames, or close other "
                "programs.") from None
        except (OSError, RuntimeError) as err:
            outputs = files.destinations() if files is not None else []
            message = os_error_message(err, outputs, files.inputs if files is not None else [])
            if message is None:
                raise
            if feedback is not None:
                import traceback

                feedback.pushDebugInfo(traceback.format_exc())
            raise QgsProcessingException(message) from None

    def _temporary_for_unset_outputs(self, parameters):
        """A required output left unset becomes a temporary file, as in the toolbox.

        Models run headless (qgis_process) pass an empty value for the model
        outputs the caller did not name; without this the step would try to
        write to the current folder.
        """
        from qgis.core import QgsProcessingOutputLayerDefinition, QgsProcessingParameterDefinition

        parameters = dict(parameters)
        for definition in self.destinationParameterDefinitions():
            if definition.flags() & QgsProcessingParameterDefinition.FlagOptional:
                continue
            value = parameters.get(definition.name())
            if isinstance(value, QgsProcessingOutputLayerDefinition):
                empty = not value.sink.staticValue()
            else:
                empty = value is None or value == ""
            if empty:
                parameters[definition.name()] = "TEMPORARY_OUTPUT"
        return parameters

    def run_step(self, parameters, context, feedback):  # pragma: no cover - abstract
        raise NotImplementedError


def style_path(name):
    """Path of a QML style shipped in resources/styles."""
    return os.path.join(STYLES_DIR, name)


def apply_style_on_load(context, output_path, qml_name, display_name=None):
    """Style an output that QGIS will load when the run finishes.

    QGIS registers destination outputs for loading itself (dialog runs, models
    with "load" ticked); we attach a post-processor that applies the shipped
    QML. Headless runs (qgis_process) load nothing, and nothing happens.
    """
    if context is None or not context.willLoadLayerOnCompletion(output_path):
        return
    details = context.layerToLoadOnCompletionDetails(output_path)
    if display_name:
        details.name = display_name
    details.setPostProcessor(_StylePostProcessor.create(style_path(qml_name)))


try:
    from qgis.core import QgsProcessingLayerPostProcessorInterface

    class _StylePostProcessor(QgsProcessingLayerPostProcessorInterface):
        # QGIS keeps only a raw pointer to post-processors: hold references.
        _alive = []

        def __init__(self, qml):
            super().__init__()
            self.qml = qml

        def postProcessLayer(self, layer, context, feedback):  # noqa: N802 (QGIS API)
            if layer is not None and os.path.exists(self.qml):
                layer.loadNamedStyle(self.qml)
                if os.path.basename(self.qml) == "velocity_speed.qml":
                    from .map_styles import fit_speed_ramp

                    fit_speed_ramp(layer)  # the river's own speeds, not the style's fixed 0-2 m/s
                layer.triggerRepaint()

        @classmethod
        def create(cls, qml):
            obj = cls(qml)
            cls._alive.append(obj)
            return obj
except ImportError:  # pragma: no cover
    _StylePostProcessor = None
