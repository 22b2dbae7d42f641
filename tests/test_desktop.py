"""The real QGIS desktop, under Xvfb, loads the plugin and opens a step's dialog.

The screenshot is saved to ``$RIVERFLOW_SCREENSHOT_DIR`` (default: the test's
temporary folder) so that a person can look at it.
"""

import json
import os
import shutil
import subprocess
import textwrap

import pytest

from conftest import PKGROOT

pytestmark = pytest.mark.desktop

STARTUP = textwrap.dedent("""
    import json
    from qgis.utils import iface, plugins
    from qgis.PyQt.QtCore import QTimer
    from qgis.PyQt.QtWidgets import QApplication
    import processing

    OUT = {out!r}
    report = {{}}

    def open_dialog():
        report["plugins"] = sorted(plugins.keys())
        bar = iface.mainWindow().menuBar()
        menus = [a.text() for a in bar.actions()]
        report["menus"] = menus
        rf = [a.menu() for a in bar.actions() if a.text().replace("&", "") == "RiverFlow"]
        report["menu_entries"] = [a.text() for a in rf[0].actions() if a.text()] if rf else []
        dlg = processing.createAlgorithmDialog("riverflow:georeferencevideo", {{}})
        report["dialog_title"] = dlg.windowTitle() if dlg else None
        if dlg:
            dlg.resize(1100, 800)
            dlg.show()
            report["dialog"] = dlg  # keep alive
        QTimer.singleShot(2500, grab)

    def grab():
        QApplication.primaryScreen().grabWindow(0).save(OUT + "/desktop.png")
        report.pop("dialog", None)
        with open(OUT + "/report.json", "w") as f:
            json.dump(report, f)
        QApplication.instance().exit(0)

    QTimer.singleShot(4000, open_dialog)
""")


@pytest.mark.skipif(shutil.which("xvfb-run") is None or shutil.which("qgis") is None,
                    reason="QGIS desktop and xvfb-run are installed by scripts/setup.sh")
def test_desktop_opens_georeference_dialog(tmp_path):
    out = os.environ.get("RIVERFLOW_SCREENSHOT_DIR", str(tmp_path))
    os.makedirs(out, exist_ok=True)
    ini = tmp_path / "profiles" / "profiles" / "default" / "QGIS" / "QGIS3.ini"
    ini.parent.mkdir(parents=True)
    ini.write_text("[PythonPlugins]\nriverflow=true\n\n[qgis]\ncheckVersion=false\nshowTips=false\n")
    code = tmp_path / "startup.py"
    code.write_text(STARTUP.format(out=out))
    env = dict(os.environ, QGIS_PLUGINPATH=PKGROOT)
    env.pop("QT_QPA_PLATFORM", None)  # a real X display (Xvfb), not offscreen
    subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 1600x1000x24", "qgis", "--profiles-path",
                    str(tmp_path / "profiles"), "--nologo", "--noversioncheck", "--code", str(code)],
                   env=env, cwd=str(tmp_path), timeout=180, capture_output=True)
    report = json.loads((open(os.path.join(out, "report.json")).read()))
    assert "riverflow" in report["plugins"]
    assert "RiverFlow" in [m.replace("&", "") for m in report["menus"]]
    assert "Georeference UAV video…" in report["menu_entries"]
    assert report["dialog_title"] and "Georeference UAV video" in report["dialog_title"]
    size = os.path.getsize(os.path.join(out, "desktop.png"))
    assert size > 20_000  # a real rendered screen, not a blank image
