"""Issue 18: no input can crash the plugin, corrupt a result or destroy a file.

Each row states the input, the message the user reads, and that no file was
left behind or destroyed (the folder's files are byte for byte the same
before and after the refused run).
"""

import errno
import hashlib
import os

import pytest

from discharge_fixtures import E0, N0, WATER_LEVEL, line_layer, rectangular_bed_table, rectangular_channel

RECT_LINE = [(E0, N0 + 5.0), (E0 + 14.0, N0 + 5.0)]


def snapshot(folder):
    """{relative path: sha1} of every file under ``folder`` (partial files included)."""
    out = {}
    for root, _, names in os.walk(folder):
        for name in names:
            path = os.path.join(root, name)
            with open(path, "rb") as f:
                out[os.path.relpath(path, folder)] = hashlib.sha1(f.read()).hexdigest()
    return out


def _gauging(tmp_path, **extra):
    """riverflow:discharge on the rectangular channel; returns its parameters."""
    params = {"VELOCITY": rectangular_channel(tmp_path / "v.tif"),
              "SECTIONS": line_layer([(RECT_LINE, {})], gpkg=tmp_path / "sections.gpkg"),
              "BED_TABLE": rectangular_bed_table(tmp_path / "bed.csv"), "WATER_LEVEL": WATER_LEVEL,
              "OUTPUT_PROFILE": "TEMPORARY_OUTPUT", "OUTPUT_TABLE": str(tmp_path / "q.csv"),
              "OUTPUT_REPORT": str(tmp_path / "q.html"), "MC_SAMPLES": 500}
    params.update({k: (v(tmp_path) if callable(v) else v) for k, v in extra.items()})
    return params


def _points_csv(tmp_path):
    path = tmp_path / "points.csv"
    path.write_text("x,y,u,v\n" + "".join(f"{E0 + x},{N0 + y},1.0,0.5\n"
                                          for x in (0, 4, 8) for y in (0, 4, 8)))
    return str(path)


def _link(kind, target_name, link_name):
    def make(tmp_path):
        link = tmp_path / link_name
        (os.symlink if kind == "symlink" else os.link)(tmp_path / target_name, link)
        return str(link)
    return make


# (algorithm, parameters from tmp_path, message)
OVERWRITE_ROWS = {
    "table output is the bed table": (
        "riverflow:discharge", lambda t: _gauging(t, OUTPUT_TABLE=lambda t: str(t / "bed.csv")),
        r"OUTPUT_TABLE \(.*bed\.csv\) is the input BED_TABLE itself: the run would overwrite the file it reads"),
    "report output is a symbolic link to the bed table": (
        "riverflow:discharge", lambda t: _gauging(t, OUTPUT_REPORT=_link("symlink", "bed.csv", "report.html")),
        r"OUTPUT_REPORT \(.*report\.html\) is the input BED_TABLE itself"),
    "profile layer output is the sections GeoPackage": (
        "riverflow:discharge", lambda t: _gauging(t, OUTPUT_PROFILE=lambda t: str(t / "sections.gpkg")),
        r"OUTPUT_PROFILE \(.*sections\.gpkg\) is the input SECTIONS itself"),
    "profile layer written into the sections table of its GeoPackage": (
        "riverflow:discharge",
        lambda t: _gauging(t, OUTPUT_PROFILE=lambda t: f"ogr:dbname='{t / 'sections.gpkg'}' table=\"sections\" (geom)"),
        r"OUTPUT_PROFILE \(.*sections\.gpkg\) is the input SECTIONS itself"),
    "table output is a hard link to the velocity raster": (
        "riverflow:discharge", lambda t: _gauging(t, OUTPUT_TABLE=_link("hardlink", "v.tif", "table.csv")),
        r"OUTPUT_TABLE \(.*table\.csv\) is the input VELOCITY itself"),
    "two outputs on one file": (
        "riverflow:discharge", lambda t: _gauging(t, OUTPUT_REPORT=lambda t: str(t / "q.csv")),
        r"OUTPUT_TABLE and OUTPUT_REPORT are the same file \(.*q\.csv\): each output needs its own file name"),
    "raster output is the reference raster": (
        "riverflow:pointstoraster",
        lambda t: {"INPUT": _points_csv(t), "REFERENCE": rectangular_channel(t / "v.tif"), "OUTPUT": str(t / "v.tif")},
        r"OUTPUT \(.*v\.tif\) is the input REFERENCE itself"),
    "raster output is the point file": (
        "riverflow:pointstoraster",
        lambda t: {"INPUT": _points_csv(t), "RESOLUTION": 0.5, "U_FIELD": "u", "V_FIELD": "v",
                   "OUTPUT": str(t / "points.csv")},
        r"OUTPUT \(.*points\.csv\) is the input INPUT itself"),
    "velocity raster output is the Selafin mesh": (
        "riverflow:meshtoraster", lambda t: {"INPUT": _small_mesh(t)["slf"], "RESOLUTION": 0.5,
                                             "OUTPUT": str(t / "mesh.slf")},
        r"OUTPUT \(.*mesh\.slf\) is the input INPUT itself"),
    "velocity raster output is the mesh's dataset file": (
        "riverflow:meshtoraster", lambda t: {"INPUT": _small_mesh(t)["2dm"], "DATASET_FILE": str(t / "mesh.dat"),
                                             "RESOLUTION": 0.5, "OUTPUT": str(t / "mesh.dat")},
        r"OUTPUT \(.*mesh\.dat\) is the input DATASET_FILE itself"),
    "comparison table is the prediction": (
        "riverflow:comparerasters",
        lambda t: {"PREDICTION": rectangular_channel(t / "p.tif"), "REFERENCE": rectangular_channel(t / "r.tif"),
                   "OUTPUT_TABLE": str(t / "p.tif"), "OUTPUT_REPORT": str(t / "c.html")},
        r"OUTPUT_TABLE \(.*p\.tif\) is the input PREDICTION itself"),
}


@pytest.mark.parametrize("row", list(OVERWRITE_ROWS), ids=list(OVERWRITE_ROWS))
def test_an_output_on_an_input_is_refused_before_any_work(run_alg, tmp_path, row):
    from qgis.core import QgsProcessingException

    alg, make, message = OVERWRITE_ROWS[row]
    params = make(tmp_path)
    before = snapshot(tmp_path)
    with pytest.raises(QgsProcessingException, match=message):
        run_alg(alg, params)
    assert snapshot(tmp_path) == before


def test_a_folder_output_holding_an_input_is_refused(run_alg, tmp_path):
    """Folder outputs are replaced as a whole: extractpatches into the folder of its frame stack."""
    from qgis.core import QgsProcessingException, QgsVectorLayer

    data = tmp_path / "survey"
    data.mkdir()
    frames = rectangular_channel(data / "frames.tif")
    zone = QgsVectorLayer("Polygon?crs=EPSG:32634", "zone", "memory")
    before = snapshot(tmp_path)
    with pytest.raises(QgsProcessingException, match=r"The folder OUTPUT_DIR \(.*survey\) holds the input FRAMES "
                                                      r"\(.*frames\.tif\), and the output folder is replaced"):
        run_alg("riverflow:extractpatches", {"FRAMES": frames, "REFERENCE_FLOW": frames, "ZONE": zone,
                                             "OUTPUT_DIR": str(data), "OUTPUT_POINTS": "TEMPORARY_OUTPUT"})
    assert snapshot(tmp_path) == before


# ------------------------------------------------------------------ OS and GDAL errors
def _fail_final_move(error):
    """Make the atomic writer's final move raise ``error(partial path)``, as a failing disk does."""
    from riverflow.engine import atomic

    real = atomic.os.replace

    def replace(src, dst, *a, **kw):
        if ".partial-" in os.path.basename(str(src)):
            raise error(str(src))
        return real(src, dst, *a, **kw)
    return replace


OS_ERROR_ROWS = {
    "disk full": (lambda p: OSError(errno.ENOSPC, "No space left on device", p),
                  r"The disk is full: writing OUTPUT_TABLE \(.*q\.csv\) failed \(No space left on device\)\. "
                  r"Free space on that disk"),
    "permission denied": (lambda p: PermissionError(errno.EACCES, "Permission denied", p),
                          r"Cannot access OUTPUT_TABLE \(.*q\.csv\): permission denied\. Choose a file in a folder "
                          r"you can write to"),
    "file in use": (lambda p: OSError(errno.EBUSY, "Device or resource busy", p),
                    r"OUTPUT_TABLE \(.*q\.csv\) is in use by another program .* Close it there"),
    "folder gone": (lambda p: FileNotFoundError(errno.ENOENT, "No such file or directory", p),
                    r"Cannot find OUTPUT_TABLE \(.*q\.csv\) or its folder .* create the folder, or choose an "
                    r"existing one"),
}


@pytest.mark.parametrize("row", list(OS_ERROR_ROWS), ids=list(OS_ERROR_ROWS))
def test_os_errors_while_writing_are_one_message_naming_the_output(run_alg, tmp_path, monkeypatch, row):
    from qgis.core import QgsProcessingException

    from riverflow.engine import atomic

    make_error, message = OS_ERROR_ROWS[row]
    params = _gauging(tmp_path)
    before = snapshot(tmp_path)
    monkeypatch.setattr(atomic.os, "replace", _fail_final_move(make_error))
    with pytest.raises(QgsProcessingException, match=message):
        run_alg("riverflow:discharge", params)
    monkeypatch.undo()
    assert snapshot(tmp_path) == before  # no q.csv, no partial file


def test_gdal_write_failure_is_a_disk_full_message_and_leaves_no_file(run_alg, tmp_path, monkeypatch):
    from osgeo import gdal
    from qgis.core import QgsProcessingException

    params = {"INPUT": _points_csv(tmp_path), "RESOLUTION": 0.5, "U_FIELD": "u", "V_FIELD": "v",
              "OUTPUT": str(tmp_path / "out.tif")}
    before = snapshot(tmp_path)

    def full(*args, **kwargs):
        raise RuntimeError("TIFFAppendToStrip:Write error at scanline 0")

    monkeypatch.setattr(gdal.Band, "WriteArray", full)
    with pytest.raises(QgsProcessingException, match=r"Writing OUTPUT \(.*out\.tif\) failed: the disk is full or "
                                                      r"the write was refused \(TIFFAppendToStrip"):
        run_alg("riverflow:pointstoraster", params)
    monkeypatch.undo()
    assert snapshot(tmp_path) == before


def test_an_output_under_a_file_is_refused_before_any_work(run_alg, tmp_path):
    from qgis.core import QgsProcessingException

    params = _gauging(tmp_path, OUTPUT_TABLE=lambda t: str(t / "bed.csv" / "q.csv"))
    before = snapshot(tmp_path)
    with pytest.raises(QgsProcessingException, match=r"Cannot write OUTPUT_TABLE \(.*bed\.csv/q\.csv\): .*bed\.csv "
                                                      r"is a file, not a folder"):
        run_alg("riverflow:discharge", params)
    assert snapshot(tmp_path) == before


@pytest.mark.skipif(os.access("/proc/sys", os.W_OK), reason="needs a read-only folder (/proc/sys in containers)")
def test_an_output_in_a_read_only_folder_is_refused_before_any_work(run_alg, tmp_path):
    from qgis.core import QgsProcessingException

    params = _gauging(tmp_path, OUTPUT_TABLE="/proc/sys/q.csv")
    before = snapshot(tmp_path)
    with pytest.raises(QgsProcessingException, match=r"Cannot write OUTPUT_TABLE \(/proc/sys/q\.csv\): the folder "
                                                      r"/proc/sys is read-only for you"):
        run_alg("riverflow:discharge", params)
    assert snapshot(tmp_path) == before and not os.path.exists("/proc/sys/q.csv")


# ------------------------------------------------------------------ interruption under qgis_process
def _start_long_survey(env, folder, cwd):
    """qgis_process rendering a 240 s survey (a wide window on a fast machine); returns the process once it writes."""
    import subprocess
    import time

    proc = subprocess.Popen(["qgis_process.bin", "run", "riverflow:syntheticsurvey", "--", "PRESET=0", "SEED=1",
                             "DURATION=240", f"OUTPUT_DIR={folder}"], env=env, cwd=str(cwd),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    deadline = time.time() + 120
    # wait for the partial survey folder to hold its first file (the run is then mid-way, whatever the
    # machine's speed: waiting for one particular file lost the race on a quiet machine). Only this
    # process's own partial folder counts: a caller's decoy '.survey.partial-notmine' may come first in
    # the listing (directory order is the file system's; taking the first match failed on QGIS 3.40)
    mine = f".{folder.name}.partial-{proc.pid}-"
    while time.time() < deadline and proc.poll() is None:
        partial = [p for p in os.listdir(folder.parent) if p.startswith(mine)]
        try:
            if partial and os.listdir(folder.parent / partial[0]):
                return proc
        except FileNotFoundError:
            pass  # renamed into place meanwhile: the loop sees the process end
        time.sleep(0.05)
    proc.kill()
    raise AssertionError(f"the survey never started writing:\n{proc.communicate()[0]}")


@pytest.mark.qgis_process
@pytest.mark.parametrize("signal_name", ["SIGTERM", "SIGINT"])
def test_a_signal_cancels_a_qgis_process_run_and_removes_its_partial_files(qgis_process_env, tmp_path, signal_name):
    import signal

    folder = tmp_path / "survey"
    proc = _start_long_survey(qgis_process_env, folder, tmp_path)
    proc.send_signal(getattr(signal, signal_name))
    out, _ = proc.communicate(timeout=120)
    assert proc.returncode == 1, out
    assert f"{signal_name} received: cancelling the run" in out
    assert "Cancelled by the user; no output was written." in out and "Traceback" not in out
    assert sorted(os.listdir(tmp_path)) == []  # neither the survey nor a partial folder


@pytest.mark.qgis_process
def test_partial_files_of_a_killed_run_are_removed_by_the_next_run(qgis_process_env, qgis_process, tmp_path):
    import signal

    folder = tmp_path / "survey"
    (tmp_path / ".survey.partial-notmine").mkdir()  # not the exact pattern: kept
    (tmp_path / "notes.txt").write_text("mine")
    proc = _start_long_survey(qgis_process_env, folder, tmp_path)
    proc.send_signal(signal.SIGKILL)
    proc.communicate(timeout=60)
    left = [p for p in os.listdir(tmp_path) if p.startswith(f".survey.partial-{proc.pid}-")]
    assert len(left) == 1  # SIGKILL cannot be caught: the killed run's folder stays ...
    qgis_process("riverflow:syntheticsurvey", {"PRESET": 0, "SEED": 1, "OUTPUT_DIR": str(folder)})
    # ... until the next run to the same destination removes it
    assert sorted(os.listdir(tmp_path)) == [".survey.partial-notmine", "notes.txt", "survey"]
    assert (tmp_path / "notes.txt").read_text() == "mine"
    assert "survey.json" in os.listdir(folder)


def test_in_qgis_itself_the_signal_handlers_are_left_alone(run_alg, tmp_path):
    """Outside qgis_process (QGIS desktop, its Python console, scripts) SIGINT keeps its own handler."""
    import signal

    from qgis.core import QgsProcessingFeedback

    before = signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)
    seen = []

    class Watch(QgsProcessingFeedback):
        def setProgressText(self, text):
            seen.append((signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)))

        def pushInfo(self, info):
            seen.append((signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)))

    run_alg("riverflow:discharge", _gauging(tmp_path), feedback=Watch())
    assert seen and set(seen) == {before}


# ------------------------------------------------------------------ the synthetic survey's folder
@pytest.fixture(scope="module")
def earlier_survey(tmp_path_factory):
    from riverflow.engine.synthetic import create_survey

    folder = tmp_path_factory.mktemp("earlier") / "survey"
    create_survey(str(folder), "small", seed=1, duration=0.3)
    return folder


def _user_file(name, text="mine"):
    def put(folder):
        path = folder / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return put


# (start from the earlier survey?, what the user put there, message)
SURVEY_FOLDER_ROWS = {
    "a user's file beside an earlier survey": (
        True, _user_file("notes.txt"), r"is not empty: it holds notes\.txt, which the survey does not write"),
    "a user's folder beside an earlier survey": (
        True, _user_file("photos/p1.jpg"), r"it holds photos, which the survey does not write"),
    "a user's QGIS project beside an earlier survey": (
        True, _user_file("survey.qgz"), r"it holds survey\.qgz, which the survey does not write"),
    "only a README of the user's own": (
        False, _user_file("README.md"), r"it holds README\.md but no survey\.json of an earlier survey"),
    "a survey.json that is not a survey": (
        False, _user_file("survey.json", '{"site": "my river"}'),
        r"it holds survey\.json but no survey\.json of an earlier survey"),
}


@pytest.mark.parametrize("row", list(SURVEY_FOLDER_ROWS), ids=list(SURVEY_FOLDER_ROWS))
def test_the_survey_refuses_a_folder_holding_anything_else(earlier_survey, tmp_path, row):
    import shutil

    from riverflow.engine.errors import RiverFlowError
    from riverflow.engine.synthetic import create_survey

    from_survey, put, message = SURVEY_FOLDER_ROWS[row]
    folder = tmp_path / "survey"
    if from_survey:
        shutil.copytree(earlier_survey, folder)
    else:
        folder.mkdir()
    put(folder)
    before = snapshot(tmp_path)
    with pytest.raises(RiverFlowError, match=message + r".*Choose a new or empty folder"):
        create_survey(str(folder), "small", seed=2, duration=0.3)
    assert snapshot(tmp_path) == before


def test_an_earlier_survey_is_rewritten_with_its_side_cars(earlier_survey, tmp_path):
    import json
    import shutil

    from riverflow.engine.synthetic import create_survey
    from riverflow.engine.synthetic.survey import survey_file_names

    folder = tmp_path / "survey"
    shutil.copytree(earlier_survey, folder)
    (folder / "true_velocity.tif.aux.xml").write_text("<PAMDataset/>")  # QGIS computed statistics
    create_survey(str(folder), "small", seed=2, duration=0.3)
    assert sorted(os.listdir(folder)) == survey_file_names() and len(survey_file_names()) == 18
    with open(folder / "survey.json") as f:
        meta = json.load(f)
    assert meta["seed"] == 2 and meta["written_by"] == "riverflow:syntheticsurvey"
    assert os.listdir(tmp_path) == ["survey"]


@pytest.mark.qgis_process
def test_qgis_process_survey_into_a_folder_with_user_files_says_why(qgis_process_env, earlier_survey, tmp_path):
    import shutil
    import subprocess

    folder = tmp_path / "survey"
    shutil.copytree(earlier_survey, folder)
    (folder / "thesis.docx").write_text("precious")
    before = snapshot(tmp_path)
    proc = subprocess.run(["qgis_process.bin", "run", "riverflow:syntheticsurvey", "--", "PRESET=0",
                           f"OUTPUT_DIR={folder}"], env=qgis_process_env, cwd=str(tmp_path),
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 1
    assert "is not empty: it holds thesis.docx, which the survey does not write" in proc.stdout + proc.stderr
    assert snapshot(tmp_path) == before


# ------------------------------------------------------------------ corrupt mesh files
def _small_mesh(folder):
    """A 4 x 4 node grid (18 triangles) with a (u, v) dataset, as 2DM + DAT and as Selafin."""
    import numpy as np

    from riverflow.engine.mesh_formats import write_2dm, write_dat_vector, write_selafin

    x, y = np.meshgrid(np.arange(4.0), np.arange(4.0))
    nodes = np.column_stack([E0 + x.ravel(), N0 + y.ravel(), np.zeros(16)])
    tri = []
    for r in range(3):
        for c in range(3):
            a = r * 4 + c
            tri += [[a, a + 1, a + 5], [a, a + 5, a + 4]]
    tri = np.array(tri)
    u, v = np.full(16, 0.5), np.full(16, 0.2)
    files = {"2dm": write_2dm(str(folder / "mesh.2dm"), nodes, tri),
             "dat": write_dat_vector(str(folder / "mesh.dat"), "velocity", [0.0, 60.0],
                                     np.stack([np.stack([u, v], -1)] * 2), n_faces=len(tri)),
             "slf": write_selafin(str(folder / "mesh.slf"), nodes, tri,
                                  {"VELOCITY U": np.stack([u, u]), "VELOCITY V": np.stack([v, v])}, [0.0, 60.0])}
    return files


def _cut_bytes(name, keep):
    def corrupt(files):
        with open(files[name], "rb") as f:
            data = f.read()
        with open(files[name], "wb") as f:
            f.write(data[:keep(data)])
    return corrupt


def _edit_line(name, line_no, edit):
    def corrupt(files):
        with open(files[name]) as f:
            lines = f.read().splitlines(True)
        lines[line_no - 1] = edit(lines[line_no - 1])
        with open(files[name], "w") as f:
            f.write("".join(lines))
    return corrupt


def _selafin_element_out_of_range(files):
    import struct

    with open(files["slf"], "r+b") as f:
        data = f.read()
        at = data.index(struct.pack(">iiii", 18, 16, 3, 1)) + 16 + 4  # first IKLE value after its marker
        f.seek(at + 4)
        f.write(struct.pack(">i", 17))  # node 17 of 16


# (file the run uses as INPUT, DATASET_FILE or None, corruption, message)
MESH_ROWS = {
    "2dm cut off mid-element (QGIS crashed, exit 139)": (
        "2dm", None, _cut_bytes("2dm", lambda d: d.index(b"E3T 18 ") + 6),
        r"INPUT: .*mesh\.2dm, line 19: the E3T element has 0 of its 3 node ids - the file ends there, cut off: "
        r"'E3T 18'\. Export the mesh again"),
    "2dm cut off mid-node (QGIS crashed)": (
        "2dm", None, _cut_bytes("2dm", lambda d: d.index(b"ND 5 ") + 8),
        r"line 24: the node line has 2 of its 4 values \(id x y z\) - the file ends there, cut off"),
    "2dm element refers to a node that does not exist": (
        "2dm", None, _edit_line("2dm", 5, lambda line: "E3T 4 2 3 99 1\n"),
        r"mesh\.2dm, line 5: an element refers to node 99, which has no ND line \(the file defines 16 nodes, "
        r"ids 1\.\.16\)"),
    "2dm node coordinate that is not a number": (
        "2dm", None, _edit_line("2dm", 21, lambda line: "ND 2 500001 6100000 abc\n"),
        r"mesh\.2dm, line 21: the node line holds a value that is not a number: 'ND 2 500001 6100000 abc'"),
    "dat cut off inside a time step": (
        "2dm", "dat", _cut_bytes("dat", lambda d: d.index(b"TS 0 60") + 40),
        r"DATASET_FILE: .*mesh\.dat, line 25: time step 2 should hold 16 value rows, but the file ends at row 2: it is cut off"),
    "dat without its ENDDS line": (
        "2dm", "dat", _cut_bytes("dat", lambda d: d.index(b"ENDDS")),
        r"mesh\.dat: the last dataset has no ENDDS line: the file is cut off after 2 time step\(s\)"),
    "selafin cut off in the last time step": (
        "slf", None, _cut_bytes("slf", lambda d: len(d) - 30),
        r"mesh\.slf: time step 2 is cut off at byte \d+ \(the file holds 1 whole time steps of 156 bytes and "
        r"126 bytes more\)"),
    "selafin cut off in the coordinates": (
        "slf", None, _cut_bytes("slf", lambda d: 650),
        r"mesh\.slf: the y coordinates record at byte 624 declares 64 bytes, past the end of the file \(650 bytes\)"),
    "selafin element refers to a node out of range": (
        "slf", None, _selafin_element_out_of_range, r"mesh\.slf: element 1 refers to node 17, outside 1\.\.16"),
}


@pytest.mark.parametrize("row", list(MESH_ROWS), ids=list(MESH_ROWS))
def test_a_corrupt_mesh_file_names_the_line_before_qgis_opens_it(run_alg, tmp_path, row):
    from qgis.core import QgsProcessingException

    mesh, dataset, corrupt, message = MESH_ROWS[row]
    files = _small_mesh(tmp_path)
    corrupt(files)
    params = {"INPUT": files[mesh], "RESOLUTION": 0.5, "OUTPUT": str(tmp_path / "out.tif")}
    if dataset:
        params["DATASET_FILE"] = files[dataset]
    before = snapshot(tmp_path)
    with pytest.raises(QgsProcessingException, match=message):
        run_alg("riverflow:meshtoraster", params)
    assert snapshot(tmp_path) == before


def test_the_sound_small_mesh_rasterises(run_alg, tmp_path):
    """The pre-checks pass the files the corrupt rows start from: u = 0.5, v = 0.2 m/s everywhere inside."""
    import numpy as np

    from riverflow.engine.geotiff import read_velocity_raster

    files = _small_mesh(tmp_path)
    for inputs in ({"INPUT": files["2dm"], "DATASET_FILE": files["dat"]}, {"INPUT": files["slf"]}):
        run_alg("riverflow:meshtoraster", dict(inputs, RESOLUTION=0.5, OUTPUT=str(tmp_path / "out.tif")))
        r = read_velocity_raster(str(tmp_path / "out.tif"))
        assert np.nanmax(np.abs(r.u - 0.5)) < 1e-6 and np.nanmax(np.abs(r.v - 0.2)) < 1e-6
        assert np.count_nonzero(np.isfinite(r.u)) == 36  # 3 m x 3 m at 0.5 m


@pytest.mark.qgis_process
def test_qgis_process_names_the_cut_line_of_a_2dm_instead_of_crashing(qgis_process_env, tmp_path):
    import subprocess

    files = _small_mesh(tmp_path)
    MESH_ROWS["2dm cut off mid-element (QGIS crashed, exit 139)"][2](files)
    proc = subprocess.run(["qgis_process.bin", "run", "riverflow:meshtoraster", "--", f"INPUT={files['2dm']}",
                           "RESOLUTION=0.5", f"OUTPUT={tmp_path / 'out.tif'}"], env=qgis_process_env,
                          cwd=str(tmp_path), capture_output=True, text=True, timeout=300)
    assert proc.returncode == 1, (proc.returncode, proc.stdout, proc.stderr)  # was 139 (segfault)
    assert "line 19: the E3T element has 0 of its 3 node ids - the file ends there, cut off" in proc.stdout + proc.stderr
    assert not (tmp_path / "out.tif").exists()


# ------------------------------------------------------------------ a text cell in a number column
CSV_ROWS = {
    "a word in the x column": (
        "x,y,u,v\n0,0,1,0.5\n1,0,1,0.5\nn/a,1,1,0.5\n0,1,1,0.5\n", {},
        r"points\.csv: the column 'x' \(x coordinate\) holds text where numbers are expected: line 4 has 'n/a'\. "
        r"Correct that value or remove the row\."),
    "a decimal comma in the u column": (
        "x;y;u;v\n0;0;1.0;0.5\n1;0;1,5;0.5\n0;1;1.0;0.5\n", {"U_FIELD": "u", "V_FIELD": "v"},
        r"the column 'u' \(U_FIELD\) holds text where numbers are expected: line 3 has '1,5' \(a decimal comma\? "
        r"write numbers with a point\)"),
    "no coordinate column at all": (
        "east,north,u,v\n0,0,1,0.5\n1,0,1,0.5\n0,1,1,0.5\n", {},
        r"cannot find a column named x / easting .* for x coordinate\. Columns found: east, north, u, v\. "
        r"Name the coordinate columns x and y \(or easting and northing\)\."),
}


@pytest.mark.parametrize("row", list(CSV_ROWS), ids=list(CSV_ROWS))
def test_a_point_file_with_text_in_a_number_column_names_the_row_and_value(run_alg, tmp_path, row):
    from qgis.core import QgsProcessingException

    text, fields, message = CSV_ROWS[row]
    (tmp_path / "points.csv").write_text(text)
    before = snapshot(tmp_path)
    with pytest.raises(QgsProcessingException, match=message) as err:
        run_alg("riverflow:pointstoraster", dict(fields, INPUT=str(tmp_path / "points.csv"), RESOLUTION=0.5,
                                                 CRS="EPSG:32634", OUTPUT=str(tmp_path / "out.tif")))
    assert "the the" not in str(err.value) and "cannot find a column named x" not in str(err.value) or \
        row == "no coordinate column at all"
    assert snapshot(tmp_path) == before


# ------------------------------------------------------------------ discharge at a vertical wall
def _wall_dem(path, res):
    """DEM of the rectangular channel: bed 99 between the walls at x = 2 and 12, banks 101; cell edges on the walls."""
    import numpy as np
    from osgeo import gdal

    from discharge_fixtures import utm34_wkt

    nx = int(round(18 / res))
    x = -2.0 + (np.arange(nx) + 0.5) * res
    ny = int(round(10 / res))  # y from N0 to N0 + 10: the section runs at N0 + 5
    ds = gdal.GetDriverByName("GTiff").Create(str(path), nx, ny, 1, gdal.GDT_Float64)
    ds.SetGeoTransform((E0 - 2.0, res, 0, N0 + 10.0, 0, -res))
    ds.SetProjection(utm34_wkt())
    ds.GetRasterBand(1).WriteArray(np.tile(np.where((x > 2) & (x < 12), 99.0, 101.0), (ny, 1)))
    ds = None
    return str(path)


def _wall_points(gap):
    """Survey points every 0.25 m, and the top and foot of each wall ``gap`` metres apart."""
    import numpy as np

    xs = [x for x in np.arange(0.0, 14.01, 0.25) if abs(x - 2) > 1e-9 and abs(x - 12) > 1e-9]
    pts = [(x, 99.0 if 2 < x < 12 else 101.0) for x in xs]
    pts += [(2 - gap / 2, 101.0), (2 + gap / 2, 99.0), (12 - gap / 2, 99.0), (12 + gap / 2, 101.0)]
    return np.array([(E0 + x, N0 + 5.0, z) for x, z in pts])


WALL_ROWS = {
    "DEM of 0.1 m cells": lambda t: {"dem": _wall_dem(t / "dem.tif", 0.1), "crs_wkt": ""},
    "DEM of 0.5 m cells": lambda t: {"dem": _wall_dem(t / "dem.tif", 0.5), "crs_wkt": ""},
    "survey points 1 cm apart at top and foot": lambda t: {"points": _wall_points(0.01), "max_offset": 1.0},
    "survey points 10 cm apart at top and foot": lambda t: {"points": _wall_points(0.10), "max_offset": 1.0},
}


@pytest.mark.parametrize("row", list(WALL_ROWS), ids=list(WALL_ROWS))
def test_a_concrete_channel_is_integrated_with_the_wall_depth_at_its_edges(tmp_path, row):
    """Rectangle 10 m wide, 1 m deep, 1.2 m/s: Q = 0.85 * 1.2 * 10 = 10.2 m3/s at the default 0.5 m spacing.

    Taken as a slope from depth 0 at the water's edge, the bank cost half a panel of depth on each side:
    Q came out 5.0 % low (9.69 m3/s) for every row.
    """
    import numpy as np

    from riverflow.engine.discharge.gauging import BedSource, MonteCarlo, SectionInput, gauge_sections
    from riverflow.engine.discharge.sections import DischargeSettings

    vel = rectangular_channel(tmp_path / "v.tif")
    r = gauge_sections(vel, [SectionInput("s", np.array(RECT_LINE))], BedSource(**WALL_ROWS[row](tmp_path)),
                       WATER_LEVEL, DischargeSettings(), MonteCarlo(samples=200))[0]
    assert r.discharge == pytest.approx(10.2, rel=0.01)
    assert r.discharge == pytest.approx(10.2, rel=1e-6)  # in fact exact: the walls sit on the edges
    assert r.area == pytest.approx(10.0, rel=1e-9) and r.width == pytest.approx(10.0, abs=0.01)
    assert r.depth[0] == pytest.approx(1.0) and r.depth[-1] == pytest.approx(1.0)
    assert not any("vertical wall" in w for w in r.warnings)  # walls inside the bed data: nothing to warn


def test_a_sloping_bank_keeps_depth_zero_at_the_water_edge(tmp_path):
    """The trapezoid's 1:2 banks are no walls: edge depth 0, Q = 0.85 * 1.2 * 8 m2 (unchanged)."""
    import numpy as np

    from riverflow.engine.discharge.gauging import BedSource, MonteCarlo, SectionInput, gauge_sections
    from riverflow.engine.discharge.sections import DischargeSettings

    table = tmp_path / "trapezoid.csv"
    table.write_text("station,elevation\n0,101\n4,99\n10,99\n14,101\n")
    r = gauge_sections(rectangular_channel(tmp_path / "v.tif"), [SectionInput("s", np.array(RECT_LINE))],
                       BedSource(table=str(table)), WATER_LEVEL, DischargeSettings(), MonteCarlo(samples=200))[0]
    assert r.depth[0] == 0.0 and r.depth[-1] == 0.0
    assert r.discharge == pytest.approx(0.85 * 1.2 * 8.0, rel=1e-6)


@pytest.mark.parametrize("end_depth, warned", [(1e-9, False), (0.0004, False), (0.002, True), (1.0, True)])
def test_the_vertical_wall_warning_tolerates_rounding(tmp_path, end_depth, warned):
    """Bed data that end where the water is 0.000 m deep meet the water's edge; from 1 mm on it is a wall."""
    import numpy as np

    from riverflow.engine.discharge.gauging import BedSource, MonteCarlo, SectionInput, gauge_sections
    from riverflow.engine.discharge.sections import DischargeSettings

    table = tmp_path / "bed.csv"
    table.write_text(f"station,elevation\n2,{float(WATER_LEVEL - end_depth)!r}\n2.5,99\n11.5,99\n12,{float(WATER_LEVEL - end_depth)!r}\n")
    r = gauge_sections(rectangular_channel(tmp_path / "v.tif"), [SectionInput("s", np.array(RECT_LINE))],
                       BedSource(table=str(table)), WATER_LEVEL, DischargeSettings(), MonteCarlo(samples=200))[0]
    walls = [w for w in r.warnings if "vertical wall" in w]
    assert len(walls) == (2 if warned else 0), r.warnings
    if warned:
        assert f"The water is {end_depth:.3f} m deep at the start of the bed profile" in walls[0]


def test_missing_output_folders_are_made_and_removed_again_when_the_run_fails(run_alg, tmp_path):
    """QGIS's vector writer needs the folder: it is made before the run, and gone again after a refusal."""
    from qgis.core import QgsProcessingException, QgsVectorLayer

    params = _gauging(tmp_path, OUTPUT_PROFILE=lambda t: str(t / "new" / "deeper" / "p.gpkg"),
                      OUTPUT_TABLE=lambda t: str(t / "tables" / "q.csv"))
    res = run_alg("riverflow:discharge", params)
    assert QgsVectorLayer(res["OUTPUT_PROFILE"], "p", "ogr").featureCount() == 21
    assert (tmp_path / "tables" / "q.csv").exists()
    high = tmp_path / "high.csv"
    high.write_text("station,elevation\n0,101\n14,101\n")
    dry = _gauging(tmp_path, BED_TABLE=str(high), OUTPUT_PROFILE=lambda t: str(t / "other" / "p.gpkg"),
                   OUTPUT_TABLE=lambda t: str(t / "other2" / "sub" / "q.csv"))
    before = snapshot(tmp_path)
    with pytest.raises(QgsProcessingException, match="does not cross the water"):
        run_alg("riverflow:discharge", dry)
    assert snapshot(tmp_path) == before and not (tmp_path / "other").exists() and not (tmp_path / "other2").exists()


def test_a_run_that_fails_at_its_last_output_removes_the_outputs_it_wrote(run_alg, tmp_path, monkeypatch):
    """discharge writes the table and the report, then the profile layer cannot be created: nothing stays."""
    from qgis.core import QgsProcessingException

    from riverflow.processing_provider.discharge import DischargeAlgorithm

    def no_sink(self, parameters, context, crs, rows, feedback):
        assert (tmp_path / "q.csv").exists() and (tmp_path / "q.html").exists()  # written already
        raise QgsProcessingException("Could not create layer profile.gpkg: Creation of data source failed")

    monkeypatch.setattr(DischargeAlgorithm, "_write_profile", no_sink)
    params = _gauging(tmp_path, OUTPUT_PROFILE=lambda t: str(t / "profile.gpkg"))
    before = snapshot(tmp_path)
    with pytest.raises(QgsProcessingException, match="Could not create layer profile.gpkg"):
        run_alg("riverflow:discharge", params)
    assert snapshot(tmp_path) == before  # no q.csv, no q.html


def test_only_stale_partial_files_of_the_same_destination_are_removed(tmp_path):
    """A killed run's partials go; a live run's, a newer one, and other names stay."""
    import subprocess
    import sys
    import time

    from riverflow.engine.atomic import atomic_path

    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    dead_pid = int(dead.stdout)
    live = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        names = {f".out.partial-{dead_pid}-abcdefgh.tif": False,           # killed run: removed
                 f".out.partial-{dead_pid}-abcdefgh.tif.aux.xml": False,   # ... with its GDAL side-car
                 ".out.partial-k3j4h5g6.tif": False,                       # written before pids were in the name
                 f".out.partial-{live.pid}-abcdefgh.tif": True,            # a run still going
                 f".out.partial-{dead_pid}-abcdefgh.gpkg": True,           # another destination (out.gpkg)
                 f".output.partial-{dead_pid}-abcdefgh.tif": True,         # another destination (output.tif)
                 "out.partial-notours.tif": True}
        old = time.time() - 3600
        for name in names:
            (tmp_path / name).write_text("x")
            os.utime(tmp_path / name, (old, old))
        newer = tmp_path / f".out.partial-{dead_pid}-zzzzzzzz.tif"
        with atomic_path(str(tmp_path / "out.tif")) as tmp:
            newer.write_text("x")  # modified after this run started: not stale (yet)
            with open(tmp, "w") as f:
                f.write("result")
        kept = {name for name, keep in names.items() if keep} | {newer.name, "out.tif"}
        assert set(os.listdir(tmp_path)) == kept
    finally:
        live.kill()
        live.wait()
