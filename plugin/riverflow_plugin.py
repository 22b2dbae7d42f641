"""The QGIS desktop plugin: registers the provider and adds menu and toolbar entries.

``initProcessing`` registers the provider (this is what ``qgis_process`` calls,
without a GUI); ``initGui`` calls it and adds the RiverFlow menu and a toolbar
button whose drop-down opens each step's dialog. Nothing heavy is imported
here: the dependency check runs at first use of a step, not at start-up.

What a user reads goes through :func:`tr` (Qt's translation hook, context
``RiverFlow``, shared with the toolbox steps); a translation for the QGIS
locale is loaded from ``i18n/riverflow_<locale>.qm`` when one is there (none
is shipped yet).
"""

import configparser
import os

from qgis.core import QgsApplication
from qgis.PyQt.QtCore import QCoreApplication, QLocale, QSettings, QTranslator
from qgis.PyQt.QtGui import QIcon
from qgis.PyQt.QtWidgets import QAction, QMenu, QMessageBox, QToolButton

PLUGIN_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ICON_PATH = os.path.join(PLUGIN_DIR, "resources", "icons", "riverflow.svg")
I18N_DIR = os.path.join(PLUGIN_DIR, "i18n")
#: translation context of every user-visible string (processing_provider.base uses the same)
TRANSLATION_CONTEXT = "RiverFlow"


def tr(text):
    """``text`` translated in the plugin's context (itself when no translator knows it)."""
    return QCoreApplication.translate(TRANSLATION_CONTEXT, text)


def load_translation():
    """Install ``i18n/riverflow_<locale>.qm`` for QGIS's user locale when it exists; the translator or None."""
    locale = str(QSettings().value("locale/userLocale", "") or QLocale.system().name())
    for name in (locale, locale[:2]):
        path = os.path.join(I18N_DIR, f"riverflow_{name}.qm")
        if name and os.path.isfile(path):
            translator = QTranslator()
            if translator.load(path):
                QCoreApplication.installTranslator(translator)
                return translator
    return None

#: menu entries: (label, algorithm id or None for a separator)
MENU = [
    ("Create synthetic survey…", "riverflow:syntheticsurvey"),
    (None, None),
    ("Extract a video frame…", "riverflow:extractframe"),
    ("Georeference UAV video…", "riverflow:georeferencevideo"),
    ("Rasterize FEM velocity field…", "riverflow:meshtoraster"),
    ("Rasterize velocity points…", "riverflow:pointstoraster"),
    (None, None),
    ("Extract training patches…", "riverflow:extractpatches"),
    ("Train MF-RAFT model…", "riverflow:trainmodel"),
    (None, None),
    ("Estimate surface velocity…", "riverflow:estimatevelocity"),
    ("Validate against field measurements…", "riverflow:validatefield"),
    ("Compare velocity rasters…", "riverflow:comparerasters"),
    ("Discharge through cross-sections…", "riverflow:discharge"),
    ("Velocity along a line…", "riverflow:velocityprofile"),
    (None, None),
    ("Model: survey to velocity…", "riverflow:survey_to_velocity"),
    ("Model: survey to validated velocity…", "riverflow:survey_to_validated_velocity"),
    ("Model: survey to training patches…", "riverflow:survey_to_training_patches"),
]


def plugin_metadata():
    parser = configparser.ConfigParser(interpolation=None)
    parser.read(os.path.join(PLUGIN_DIR, "metadata.txt"), encoding="utf-8")
    return dict(parser["general"]) if parser.has_section("general") else {}


class RiverFlowPlugin:
    def __init__(self, iface):
        self.iface = iface
        self.provider = None
        self.menu = None
        self.toolbar_button = None
        self.toolbar_action = None
        self._deps_checked = False
        self.translator = load_translation()  # kept: Qt does not own it

    # -- Processing (also headless) ----------------------------------------
    def initProcessing(self):  # noqa: N802 (QGIS API)
        from ..processing_provider.provider import RiverFlowProvider

        if self.provider is None:
            self.provider = RiverFlowProvider()
            QgsApplication.processingRegistry().addProvider(self.provider)

    # -- Desktop -------------------------------------------------------------
    def initGui(self):  # noqa: N802 (QGIS API)
        self.initProcessing()
        icon = QIcon(ICON_PATH)
        window = self.iface.mainWindow()
        self.menu = QMenu(tr("&RiverFlow"), window)
        for label, alg_id in MENU:
            if label is None:
                self.menu.addSeparator()
                continue
            action = QAction(icon, tr(label), window)
            action.setObjectName(alg_id)
            action.triggered.connect(lambda _checked=False, a=alg_id: self.open_dialog(a))
            self.menu.addAction(action)
        self.menu.addSeparator()
        check = QAction(tr("Check dependencies…"), window)
        check.triggered.connect(lambda: self.check_dependencies(always_report=True))
        self.menu.addAction(check)
        about = QAction(tr("About RiverFlow…"), window)
        about.triggered.connect(self.show_about)
        self.menu.addAction(about)
        menubar = window.menuBar()
        menubar.insertMenu(self.iface.firstRightStandardMenu().menuAction(), self.menu)

        self.toolbar_button = QToolButton(window)
        self.toolbar_button.setIcon(icon)
        self.toolbar_button.setToolTip(tr("RiverFlow: UAV river velocimetry"))
        self.toolbar_button.setMenu(self.menu)
        self.toolbar_button.setPopupMode(QToolButton.ToolButtonPopupMode.InstantPopup)
        self.toolbar_action = self.iface.addToolBarWidget(self.toolbar_button)

    def unload(self):
        if self.menu is not None:
            self.menu.menuAction().setVisible(False)
            self.menu.deleteLater()
            self.menu = None
        if self.toolbar_action is not None:
            self.iface.removeToolBarIcon(self.toolbar_action)
            self.toolbar_action = None
        if self.provider is not None:
            QgsApplication.processingRegistry().removeProvider(self.provider)
            self.provider = None

    # -- Actions ---------------------------------------------------------------
    def open_dialog(self, alg_id):
        if not self._deps_checked:
            self._deps_checked = True
            if not self.check_dependencies(always_report=False):
                return
        import processing

        if QgsApplication.processingRegistry().algorithmById(alg_id) is None:
            QMessageBox.warning(self.iface.mainWindow(), "RiverFlow",
                                tr("The step {step} is not available; see the RiverFlow log "
                                   "(View > Panels > Log Messages) for why.").format(step=alg_id))
            return
        processing.execAlgorithmDialog(alg_id, {})

    def check_dependencies(self, always_report=False):
        """Tell what is missing and how to install it; True when all is there."""
        from ..engine.dependencies import CORE, PACKAGES, install_hint, missing

        lacking = missing(list(CORE) + ["torch", "matplotlib"])
        if lacking:
            QMessageBox.warning(self.iface.mainWindow(), tr("RiverFlow: missing packages"),
                                install_hint(lacking) + "\n\n" + tr("Restart QGIS after installing."))
        elif always_report:
            names = ", ".join(PACKAGES[m][0] for m in list(CORE) + ["torch", "matplotlib"])
            QMessageBox.information(self.iface.mainWindow(), "RiverFlow",
                                    tr("All dependencies found: {names}.").format(names=names))
        # Core packages missing blocks the dialogs; torch / matplotlib only some steps.
        return not any(m in CORE for m in lacking)

    def show_about(self):
        md = plugin_metadata()
        QMessageBox.about(
            self.iface.mainWindow(), tr("About RiverFlow"),
            f"<h3>RiverFlow {md.get('version', '')}</h3>"
            f"<p>{md.get('description', '')}</p>"
            + "<p>" + tr("Implements UAV river velocity estimation with optical flow and a FEM-supported "
                         "multi-frame RAFT (MF-RAFT) with a Fuse-GRU before the correlation volume.") + "</p>"
            f"<p>Home page: {md.get('homepage', '')}<br>Issues: {md.get('tracker', '')}<br>"
            f"Source: {md.get('repository', '')}</p>")
