"""Qt 6 readiness: the static check for PyQt5-only idioms, and the checkout passing it."""

import configparser
import os
import sys

from conftest import REPO

sys.path.insert(0, os.path.join(REPO, "scripts"))
import check_qt6  # noqa: E402

PYQT5_PLUGIN = '''
from PyQt5.QtCore import pyqtSignal
from qgis.PyQt.QtCore import QVariant, Qt
from qgis.PyQt.QtWidgets import QDialog, QToolButton
from qgis.PyQt import QtCore

class Dialog(QDialog):
    changed = pyqtSignal("QString")

    def run(self, button):
        button.setPopupMode(QToolButton.InstantPopup)
        self.setWindowFlags(QtCore.Qt.Tool)
        field_type = QVariant.Double
        self.setStyleSheet(Qt.red)
        return self.exec_()
'''

QT6_PLUGIN = '''
from qgis.PyQt.QtCore import QMetaType, Qt, pyqtSignal
from qgis.PyQt.QtWidgets import QDialog, QToolButton
from qgis.PyQt import QtCore

class Dialog(QDialog):
    changed = pyqtSignal(str)

    def run(self, button):
        button.setPopupMode(QToolButton.ToolButtonPopupMode.InstantPopup)
        self.setWindowFlags(QtCore.Qt.WindowType.Tool)
        field_type = QMetaType.Type.Double
        self.setStyleSheet(Qt.GlobalColor.red)
        return self.exec()
'''


def test_each_pyqt5_idiom_of_a_snippet_is_found_on_its_line():
    found = check_qt6.check_source(PYQT5_PLUGIN)
    assert found == [
        (2, "import", "from PyQt5.QtCore: import Qt through qgis.PyQt"),
        (8, "signal", "pyqtSignal('QString'): give the Python type (str, list, object)"),
        (11, "enum", "QToolButton.InstantPopup: name the enum too (QToolButton.<EnumName>.InstantPopup)"),
        (12, "enum", "Qt.Tool: name the enum too (Qt.<EnumName>.Tool)"),
        (13, "qvariant", "QVariant.Double: QVariant.Type is gone in Qt 6; "
                         "use processing_provider.field_types (QMetaType.Type on QGIS 3.38+)"),
        (14, "enum", "Qt.red: name the enum too (Qt.<EnumName>.red)"),
        (15, "exec_", "exec_(): write exec()"),
    ]


def test_the_same_snippet_in_qt6_spelling_has_no_finding():
    assert check_qt6.check_source(QT6_PLUGIN) == []


def test_an_allowed_line_is_not_reported():
    source = "from qgis.PyQt.QtCore import QVariant\nT = QVariant.Int  # qt6-check: allow (QGIS < 3.38)\n"
    assert check_qt6.check_source(source) == []


def test_the_checkout_has_no_pyqt5_only_idiom():
    findings = check_qt6.check_paths([REPO])
    assert findings == [], "\n".join(f"{p}:{line}: {rule}: {msg}" for p, line, rule, msg in findings)


def test_metadata_declares_qt6_support_resting_on_the_check():
    parser = configparser.ConfigParser(interpolation=None)
    parser.read(os.path.join(REPO, "metadata.txt"), encoding="utf-8")
    assert parser["general"]["supportsQt6"] == "True"
