#!/usr/bin/env python3
"""Static check for PyQt5-only idioms, the ones that break under Qt 6 (QGIS 4).

    /usr/bin/python3 scripts/check_qt6.py [FILE_OR_FOLDER ...]   # default: the whole checkout

Prints one line per finding (``path:line: rule: what to write instead``) and
exits 1 when there is any. It reads the source only (``ast``), so it runs
without QGIS. ``tests/test_qt6_readiness.py`` runs it on the checkout; the
plugin's ``supportsQt6=True`` in metadata.txt rests on it finding nothing.

Rules:
  import    Qt imported other than through ``qgis.PyQt`` (PyQt5, PyQt6, sip, PySide)
  exec_     ``exec_()`` / ``print_()``: Qt 6 has only ``exec()`` / ``print()``
  enum      a Qt enum member without its enum's name (``QToolButton.InstantPopup``;
            PyQt6 knows only ``QToolButton.ToolButtonPopupMode.InstantPopup``,
            which PyQt5 5.11+ takes too)
  qvariant  ``QVariant.Double`` and the other ``QVariant.Type`` members (gone in
            Qt 6; QGIS 3.38+ takes ``QMetaType.Type``: processing_provider/field_types.py)
  signal    old-style signals (``SIGNAL()``, ``SLOT()``), ``QString`` / ``QStringList``
            (PyQt API v1) and C++ type names as strings in ``pyqtSignal``/``pyqtSlot``

A line that must keep an idiom (the QGIS < 3.38 branch of field_types.py)
carries the comment ``# qt6-check: allow`` with the reason.
"""

import ast
import os
import sys

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SKIP_DIRS = {".git", ".venv", "__pycache__", "build", "dist", ".qgis-settings", "benchmarks/_work"}
ALLOW = "qt6-check: allow"

#: modules that must not be imported directly (qgis.PyQt picks the right one)
DIRECT_QT = ("PyQt5", "PyQt6", "PySide2", "PySide6", "sip")
#: Qt's lower-case enum members (Qt.GlobalColor), which the upper-case rule misses
GLOBAL_COLORS = {"white", "black", "red", "darkRed", "green", "darkGreen", "blue", "darkBlue", "cyan",
                 "darkCyan", "magenta", "darkMagenta", "yellow", "darkYellow", "gray", "darkGray",
                 "lightGray", "transparent", "color0", "color1"}
OLD_STYLE = {"SIGNAL", "SLOT", "QString", "QStringList", "pyqtSignature"}
CPP_TYPE_STRINGS = {"QString", "QStringList", "QVariant", "QVariantList", "QVariantMap", "PyQt_PyObject"}


def _qt_names(tree):
    """Names bound by ``from qgis.PyQt.X import Name`` (and ``import qgis.PyQt.X as m``)."""
    classes, modules = set(), set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("qgis.PyQt"):
            for alias in node.names:
                bound = alias.asname or alias.name
                (modules if node.module == "qgis.PyQt" else classes).add(bound)
    return classes, modules


def _root_name(node):
    """``QtWidgets.QToolButton`` -> ("QtWidgets", "QToolButton"); ``Qt`` -> (None, "Qt")."""
    if isinstance(node, ast.Name):
        return None, node.id
    if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name):
        return node.value.id, node.attr
    return None, None


def check_source(source, path="<string>"):
    """Findings in one file's source: a list of (line, rule, message)."""
    tree = ast.parse(source, filename=path)
    lines = source.splitlines()
    classes, modules = _qt_names(tree)
    parents = {}
    for node in ast.walk(tree):
        for child in ast.iter_child_nodes(node):
            parents[child] = node
    found = []

    def add(node, rule, message):
        text = lines[node.lineno - 1] if 0 < node.lineno <= len(lines) else ""
        if ALLOW not in text:
            found.append((node.lineno, rule, message))

    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] in DIRECT_QT:
                    add(node, "import", f"import {alias.name}: import Qt through qgis.PyQt")
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            if node.module.split(".")[0] in DIRECT_QT:
                add(node, "import", f"from {node.module}: import Qt through qgis.PyQt")
            if node.module.startswith("qgis.PyQt"):
                for alias in node.names:
                    if alias.name in OLD_STYLE:
                        add(node, "signal", f"{alias.name} is PyQt API v1 / old-style signals")
        elif isinstance(node, ast.Attribute):
            if node.attr in ("exec_", "print_"):
                add(node, "exec_", f"{node.attr}(): write {node.attr[:-1]}()")
                continue
            module, owner = _root_name(node.value)
            is_qt = owner in classes or (module in modules and owner is not None)
            if not is_qt:
                continue
            if owner == "QVariant" and node.attr[:1].isupper():
                add(node, "qvariant", f"QVariant.{node.attr}: QVariant.Type is gone in Qt 6; "
                                      "use processing_provider.field_types (QMetaType.Type on QGIS 3.38+)")
                continue
            member = node.attr[:1].isupper() or (owner == "Qt" and node.attr in GLOBAL_COLORS)
            # Owner.Enum.Member is scoped: the Attribute whose value this node is names the member
            parent = parents.get(node)
            scoped = isinstance(parent, ast.Attribute) and parent.value is node
            if member and not scoped:
                add(node, "enum", f"{owner}.{node.attr}: name the enum too ({owner}.<EnumName>.{node.attr})")
        elif isinstance(node, ast.Name) and node.id in OLD_STYLE and isinstance(parents.get(node), ast.Call):
            add(node, "signal", f"{node.id}(): old-style signal/slot; connect to the bound signal")
        elif isinstance(node, ast.Call):
            _, name = _root_name(node.func)
            if name in ("pyqtSignal", "pyqtSlot"):
                for arg in node.args:
                    if isinstance(arg, ast.Constant) and arg.value in CPP_TYPE_STRINGS:
                        add(node, "signal", f"{name}('{arg.value}'): give the Python type (str, list, object)")
    return sorted(found)


def python_files(paths):
    for path in paths:
        if os.path.isfile(path):
            yield path
            continue
        for folder, dirs, files in os.walk(path):
            rel = os.path.relpath(folder, path)
            dirs[:] = sorted(d for d in dirs if d not in SKIP_DIRS
                             and os.path.normpath(os.path.join(rel, d)) not in SKIP_DIRS)
            for name in sorted(files):
                if name.endswith(".py"):
                    yield os.path.join(folder, name)


def check_paths(paths):
    """Findings in every .py file under ``paths``: a list of (path, line, rule, message)."""
    out = []
    for path in python_files(paths):
        with open(path, encoding="utf-8") as f:
            source = f.read()
        out += [(path, line, rule, message) for line, rule, message in check_source(source, path)]
    return out


def main(argv):
    findings = check_paths(argv or [REPO])
    for path, line, rule, message in findings:
        print(f"{os.path.relpath(path, REPO)}:{line}: {rule}: {message}")
    print(f"check_qt6: {len(findings)} PyQt5-only idiom(s)")
    return 1 if findings else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
