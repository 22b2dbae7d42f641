"""The plugin loads in QGIS, as the desktop and qgis_process load it."""

import configparser
import os
import subprocess

import pytest

from conftest import REPO


def test_metadata_declares_processing_provider_and_minimum_version():
    md = configparser.ConfigParser(interpolation=None)
    md.read(os.path.join(REPO, "metadata.txt"))
    general = md["general"]
    assert general["hasProcessingProvider"] == "yes"
    assert general["qgisMinimumVersion"] == "3.22"
    for key in ("name", "description", "about", "version", "author", "email", "tags", "icon",
                "tracker", "repository", "homepage"):
        assert general.get(key), key
    assert os.path.exists(os.path.join(REPO, general["icon"]))


def test_package_imports_without_qgis_heavy_modules():
    """Importing the plugin package must not import torch or cv2 (QGIS start-up stays light)."""
    code = ("import sys, riverflow, riverflow.engine.geotiff;"
            "print(int('torch' in sys.modules), int('cv2' in sys.modules))")
    from conftest import PKGROOT

    out = subprocess.run(["/usr/bin/python3", "-c", code], env=dict(os.environ, PYTHONPATH=PKGROOT),
                         capture_output=True, text=True, check=True).stdout.split()
    assert out == ["0", "0"]


def test_provider_id_and_name(riverflow_provider):
    assert riverflow_provider.id() == "riverflow"
    assert riverflow_provider.name() == "RiverFlow (UAV river velocimetry)"


@pytest.mark.qgis_process
def test_qgis_process_lists_the_provider(qgis_process_env):
    out = subprocess.run(["qgis_process.bin", "list"], env=qgis_process_env, capture_output=True,
                         text=True, timeout=120).stdout
    assert "RiverFlow (UAV river velocimetry)" in out


def test_loading_the_provider_imports_no_heavy_module():
    """QGIS start-up registers every step without importing torch, OpenCV, GDAL or matplotlib."""
    from conftest import PKGROOT

    code = ("import sys\n"
            "from qgis.core import QgsApplication\n"
            "app = QgsApplication([], False); app.initQgis()\n"
            "from riverflow.processing_provider.provider import RiverFlowProvider\n"
            "p = RiverFlowProvider(); QgsApplication.processingRegistry().addProvider(p)\n"
            "print(len(p.algorithms()), *[int(m in sys.modules) for m in ('torch', 'cv2', 'matplotlib', 'osgeo.gdal')])\n"
            "app.exitQgis()\n")
    env = dict(os.environ, PYTHONPATH=PKGROOT, QT_QPA_PLATFORM="offscreen")
    out = subprocess.run(["/usr/bin/python3", "-c", code], env=env, capture_output=True, text=True,
                         check=True, timeout=120).stdout.split()
    assert out == ["15", "0", "0", "0", "0"]  # 12 steps + 3 shipped models
