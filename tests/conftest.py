"""Test set-up: the checkout is imported as the package ``riverflow``.

The repository root is the plugin folder, whose name in a checkout is
arbitrary; QGIS installs it as ``riverflow``. We link it under that name into
a private folder and put that on ``sys.path`` (and on ``QGIS_PLUGINPATH`` for
``qgis_process`` tests), so tests import exactly what QGIS loads.
"""

import gc
import json
import os
import subprocess
import sys

import numpy as np
import pytest

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

sys.path.insert(0, os.path.join(REPO, "scripts"))
import package_link  # noqa: E402  (scripts/package_link.py: the one place that links the checkout)

sys.path.remove(os.path.join(REPO, "scripts"))
PKGROOT = package_link.import_checkout(REPO)

# pyproj (the reference of some tests) looks for PROJ's data under sys.prefix, which in the venv is
# .venv; Debian 12's pyproj 3.4 finds /usr/share/proj by itself, Debian 13's 3.7 does not.
if "PROJ_DATA" not in os.environ and os.path.isfile("/usr/share/proj/proj.db"):
    os.environ["PROJ_DATA"] = "/usr/share/proj"


@pytest.fixture(autouse=True)
def _collect_qgis_garbage():
    """Free each test's QGIS objects while QGIS is still running.

    Python wrappers of QGIS objects caught in reference cycles (contexts,
    layers, feedback) are otherwise collected by pytest's final gc pass,
    after QgsApplication.exitQgis(), and that segfaults the interpreter.
    """
    yield
    gc.collect()


@pytest.fixture(scope="session")
def riverflow_provider(qgis_processing):
    """The riverflow provider registered in the test QGIS (once per session)."""
    from riverflow.processing_provider.provider import register_provider

    return register_provider()


@pytest.fixture
def run_alg(riverflow_provider):
    """Run ``riverflow:<name>`` in-process like the toolbox does; returns the results dict."""
    import processing
    from qgis.core import QgsProcessingContext, QgsProcessingFeedback, QgsProject

    def run(alg_id, params, feedback=None):
        context = QgsProcessingContext()
        context.setProject(QgsProject.instance())
        return processing.run(alg_id, params, context=context, feedback=feedback or QgsProcessingFeedback())

    return run


@pytest.fixture(scope="session")
def qgis_process_env(tmp_path_factory):
    """Environment in which ``qgis_process.bin`` sees this checkout as plugin 'riverflow'."""
    home = tmp_path_factory.mktemp("qgis_process_home")
    # the package folder holds the plugin and nothing else: a plugin folder as QGIS expects one
    env = dict(os.environ, QT_QPA_PLATFORM="offscreen", QGIS_PLUGINPATH=PKGROOT,
               QGIS_CUSTOM_CONFIG_PATH=str(home / "profile"))
    subprocess.run(["qgis_process.bin", "plugins", "enable", "riverflow"], env=env, cwd=str(home),
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=120, check=False)
    return env


@pytest.fixture
def qgis_process(qgis_process_env):
    """Run ``qgis_process.bin run <alg> --json`` with parameters; returns the parsed JSON."""

    def run(alg_id, params, timeout=600):
        args = ["qgis_process.bin", "--json", "run", alg_id, "--"]
        args += [f"{k}={v}" for k, v in params.items()]
        proc = subprocess.run(args, env=qgis_process_env, capture_output=True, text=True, timeout=timeout)
        out = proc.stdout
        start = out.find("{")
        if proc.returncode != 0 or start < 0:
            raise AssertionError(f"qgis_process failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}")
        return json.loads(out[start:])

    return run


@pytest.fixture
def shift_matcher(monkeypatch):
    """A stand-in network for the bundled weights: the whole-pixel shift that best matches frame 1 to frame 0,
    everywhere (``velocity_fixtures.best_whole_pixel_shift``); the list it returns records the shapes of the
    windows it is fed."""
    pytest.importorskip("torch")
    from riverflow.models import inference

    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from velocity_fixtures import best_whole_pixel_shift

    seen = []

    def best_shift(frames):
        seen.append(np.asarray(frames).shape)
        return best_whole_pixel_shift(frames, reach=5)

    monkeypatch.setattr(inference, "predict_flows",
                        lambda model, windows, iterations=12, device="cpu", cache=None: [
                            best_shift(frames) for frames in windows])
    return seen
