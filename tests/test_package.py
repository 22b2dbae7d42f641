"""The plugin zip installs into a fresh QGIS profile and runs from there."""

import json
import os
import subprocess
import sys
import zipfile

import pytest

from conftest import REPO

sys.path.insert(0, os.path.join(REPO, "scripts"))
import build_plugin_zip  # noqa: E402


def test_zip_holds_one_riverflow_folder_with_runtime_files_only(tmp_path):
    path = build_plugin_zip.build(str(tmp_path / "riverflow.zip"))
    names = zipfile.ZipFile(path).namelist()
    assert all(n.startswith("riverflow/") for n in names)
    for needed in ("riverflow/__init__.py", "riverflow/metadata.txt", "riverflow/LICENSE",
                   "riverflow/processing_provider/provider.py", "riverflow/engine/geotiff.py",
                   "riverflow/models/mfraft.py", "riverflow/resources/styles/velocity_arrows.qml"):
        assert needed in names, needed
    for banned in ("tests/", "benchmarks/", "scripts/", ".ci/", "__pycache__", ".venv", ".git/"):
        assert not any(banned in n for n in names), banned
    # of docs/, only the toolbox reference the help buttons open (helpUrl)
    assert sorted(n for n in names if "/docs/" in n) == ["riverflow/docs/TOOLBOX.md", "riverflow/docs/toolbox.html"]
    weights = [n for n in names if n.endswith(".safetensors")]
    if os.path.exists(os.path.join(REPO, "models", "mfraft_bundled.safetensors")):
        assert "riverflow/models/mfraft_bundled.safetensors" in weights


@pytest.mark.qgis_process
def test_zip_installed_in_fresh_profile_runs_an_algorithm(tmp_path):
    path = build_plugin_zip.build(str(tmp_path / "riverflow.zip"))
    profile = tmp_path / "profile"
    plugins = profile / "profiles" / "default" / "python" / "plugins"
    plugins.mkdir(parents=True)
    zipfile.ZipFile(path).extractall(plugins)  # what "Install from ZIP" does
    env = dict(os.environ, QT_QPA_PLATFORM="offscreen", QGIS_CUSTOM_CONFIG_PATH=str(profile))
    env.pop("QGIS_PLUGINPATH", None)
    subprocess.run(["qgis_process.bin", "plugins", "enable", "riverflow"], env=env, cwd=str(tmp_path),
                   capture_output=True, timeout=120)
    # A known answer through the installed copy: a prediction 0.1 m/s east of the reference.
    import numpy as np

    from riverflow.engine.geotiff import Grid, write_velocity_raster

    wkt = 'PROJCS["LKS94",GEOGCS["LKS94",DATUM["Lithuania_1994_ETRS89",SPHEROID["GRS 1980",6378137,298.257222101]],PRIMEM["Greenwich",0],UNIT["degree",0.0174532925199433]],PROJECTION["Transverse_Mercator"],PARAMETER["latitude_of_origin",0],PARAMETER["central_meridian",24],PARAMETER["scale_factor",0.9998],PARAMETER["false_easting",500000],PARAMETER["false_northing",0],UNIT["metre",1],AUTHORITY["EPSG","3346"]]'
    grid = Grid(500000.0, 6100000.0, 0.1, 40, 30, wkt)
    u = np.full(grid.shape, 0.3)
    v = np.full(grid.shape, 0.4)
    a = write_velocity_raster(str(tmp_path / "a.tif"), grid, u, v, metadata={"RIVERFLOW_RESOLUTION": 0.1})
    b = write_velocity_raster(str(tmp_path / "b.tif"), grid, u + 0.1, v, metadata={"RIVERFLOW_RESOLUTION": 0.1})
    proc = subprocess.run(["qgis_process.bin", "--json", "run", "riverflow:comparerasters", "--",
                           f"PREDICTION={b}", f"REFERENCE={a}", f"OUTPUT_TABLE={tmp_path / 't.csv'}"],
                          env=env, cwd=str(tmp_path), capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    result = json.loads(proc.stdout[proc.stdout.find("{"):])
    assert result["algorithm_details"]["id"] == "riverflow:comparerasters"
    assert result["results"]["EPE_MEAN"] == pytest.approx(0.1, abs=1e-5)
    assert result["results"]["COUNT"] == 40 * 30


def test_the_engine_and_the_models_never_import_qgis_or_qt():
    """The numeric engine and the network run without QGIS (command lines, benchmarks, CI of the math):
    no module under engine/ or models/ imports qgis or PyQt, and the engine never imports models/."""
    import ast

    repo = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    offenders = []
    for package in ("engine", "models"):
        for folder, _, files in os.walk(os.path.join(repo, package)):
            for name in files:
                if not name.endswith(".py"):
                    continue
                path = os.path.join(folder, name)
                tree = ast.parse(open(path, encoding="utf-8").read())
                for node in ast.walk(tree):
                    if isinstance(node, ast.Import):
                        modules = [a.name for a in node.names]
                    elif isinstance(node, ast.ImportFrom):
                        modules = [("." * node.level) + (node.module or "")]
                    else:
                        continue
                    for module in modules:
                        top = module.lstrip(".").split(".")[0]
                        upward = package == "engine" and module.startswith("..") and "models" in module.split(".")
                        if top in ("qgis", "PyQt5", "PyQt6") or upward:
                            offenders.append(f"{os.path.relpath(path, repo)}: {module}")
    assert not offenders, offenders
