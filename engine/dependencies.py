"""Which Python packages a step needs, whether they import, and how to install them.

Used by ``canExecute()`` of every algorithm and by the desktop plugin's
first-use check. Nothing is imported at QGIS start-up: the check imports a
module only when asked.
"""

import importlib
import os
import platform
import sys

#: import name -> (what it is, Debian/Ubuntu package, OSGeo4W package, pip name)
PACKAGES = {
    "numpy": ("NumPy", "python3-numpy", "python3-numpy", "numpy"),
    "osgeo.gdal": ("GDAL Python bindings", "python3-gdal", "python3-gdal", "GDAL"),
    "cv2": ("OpenCV", "python3-opencv", "python3-opencv", "opencv-python-headless"),
    "torch": ("PyTorch (for MF-RAFT)", "python3-torch", None, "torch"),
    "matplotlib": ("Matplotlib (report plots)", "python3-matplotlib", "python3-matplotlib", "matplotlib"),
    "scipy": ("SciPy", "python3-scipy", "python3-scipy", "scipy"),
}

#: the packages every step needs
CORE = ("numpy", "osgeo.gdal", "cv2")


def missing(modules):
    """The subset of ``modules`` (import names) that cannot be imported."""
    out = []
    for name in modules:
        try:
            importlib.import_module(name)
        except Exception:  # a broken install is as missing as an absent one
            out.append(name)
    return out


def install_hint(modules):
    """A sentence naming what is missing and the command that installs it here."""
    if not modules:
        return ""
    names = ", ".join(PACKAGES.get(m, (m,))[0] for m in modules)
    system = platform.system()
    lines = [f"RiverFlow needs {names}, which this QGIS Python cannot import."]
    if system == "Linux" and os.path.exists("/etc/debian_version"):
        debs = " ".join(PACKAGES[m][1] for m in modules if m in PACKAGES)
        lines.append(f"Install with: sudo apt-get install {debs}")
    elif system == "Windows":
        osgeo = [PACKAGES[m][2] for m in modules if m in PACKAGES and PACKAGES[m][2]]
        if osgeo:
            lines.append("In the OSGeo4W installer (Advanced install), add: " + " ".join(osgeo))
        pips = [PACKAGES[m][3] for m in modules if m in PACKAGES and not PACKAGES[m][2]]
        if pips:
            lines.append("In the OSGeo4W Shell: python -m pip install " + " ".join(pips))
    else:
        pips = " ".join(PACKAGES[m][3] for m in modules if m in PACKAGES)
        lines.append(f"Install into QGIS's Python with: \"{sys.executable}\" -m pip install {pips}")
    return " ".join(lines)
