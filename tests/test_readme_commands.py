"""Every `qgis_process` command line of the README runs as written (issue 23).

The lines are read from the README's ``sh`` code blocks (continuation lines joined), the paths under
/tmp/survey and /tmp/out moved into this test's folder, and each is run as an argument list (no shell):
the survey the README makes first is the one the later lines use.
"""

import csv
import os
import re
import shlex
import subprocess

import pytest

from conftest import REPO

pytestmark = pytest.mark.qgis_process


def readme_qgis_process_lines():
    text = open(os.path.join(REPO, "README.md"), encoding="utf-8").read()
    lines = []
    for block in re.findall(r"```sh\n(.*?)```", text, flags=re.S):
        for line in block.replace("\\\n", " ").splitlines():
            line = line.split(" # ")[0].strip()
            if line.startswith("bash scripts/qgis-process.sh"):
                lines.append(re.sub(r"\s+", " ", line))
    return lines


def test_the_readme_shows_the_survey_model_and_profile_commands():
    lines = readme_qgis_process_lines()
    assert any("riverflow:syntheticsurvey" in line for line in lines)
    assert any("riverflow:survey_to_velocity" in line for line in lines)
    assert any("riverflow:velocityprofile" in line for line in lines)
    assert any("riverflow:extractframe" in line for line in lines)
    assert lines[1].startswith("bash scripts/qgis-process.sh run riverflow:syntheticsurvey")  # made first


def test_every_readme_qgis_process_line_runs_as_written(tmp_path, qgis_process_env):
    env = dict(qgis_process_env, RIVERFLOW_QGIS_HOME=str(tmp_path / "qgis_home"))
    survey, out = str(tmp_path / "survey"), str(tmp_path / "out")
    os.makedirs(out)
    ran = []
    for line in readme_qgis_process_lines():
        command, _, filter_ = line.partition(" | ")
        command = command.replace("/tmp/survey", survey).replace("/tmp/out", out)
        proc = subprocess.run(shlex.split(command), cwd=REPO, env=env, capture_output=True, text=True, timeout=900)
        assert proc.returncode == 0, f"{line}\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
        if filter_:  # `| grep riverflow`
            word = shlex.split(filter_)[-1]
            assert word in proc.stdout, line
        ran.append(line)
    assert os.path.exists(os.path.join(survey, "survey.json"))
    for name in ("frame0.png", "frames.tif", "velocity.tif", "arrows.gpkg", "profile.csv", "profile.html"):
        assert os.path.exists(os.path.join(out, name)), name
    # the profile along the gauging section crosses the river (and the dry banks, where it has no speed):
    # the speeds it found are those of the survey's water (mean 0.4 m/s, faster mid-river)
    import json

    import numpy as np

    mean_speed = json.load(open(os.path.join(survey, "survey.json")))["flow"]["mean_speed"]
    rows = list(csv.DictReader(open(os.path.join(out, "profile.csv"))))
    speeds = [float(r["speed"]) for r in rows if r["speed"] not in ("", "nan")]
    assert len(speeds) >= 5
    assert 0.5 * mean_speed < float(np.median(speeds)) < 1.6 * mean_speed
    assert len(ran) == len(readme_qgis_process_lines())
