"""MF-RAFT's CPU time on the real-footage benchmark's stack, where it goes, and old against new (issue 22).

    /usr/bin/python3 benchmarks/bench_mfraft_speed.py [--baseline REV] [--settings window10,every]

The stack is the Navizence clip georeferenced as ``bench_real_footage.py`` does
(960 x 540 cells at 0.05 m/px, 100 frames; made by that script's ``prepare`` when
missing, which needs the clip under ``../shared/data/real/``). Each run is a fresh
Python process calling ``estimate_velocity`` with METHOD MF-RAFT at the real-footage
benchmark's settings (FRAME_STRIDE 2, the plugin's defaults otherwise: 4 orientations
in turn, the background rule, the consensus and known-answer checks with DIS; no
adaptation), with a timer around each of these, so the table says where the time goes:

* network: ``models.inference.predict_flow(s)`` (the forward passes);
* DIS referee: the consensus check's DIS pass (frame pairs at the run's stride), the background weight's
  DIS pass and the known-answer check (``classical.dis_window``);
* pre-processing: ``preprocess.prepare_window`` (background, contrast);
* reading: ``FrameStack.read_frame``.

Settings: ``window10`` = one window every 10 frames (the real-footage table's MF-RAFT
row, 9 windows), ``every`` = every window one stride apart (the toolbox's default,
45 windows). ``--baseline REV`` runs commit REV's code on the same stack in the same
run (``git archive``, ``scripts/package_link.py``; repeat it for several), and the table gives the
largest difference of each velocity raster from the first one's, in px per stride. Writes
``benchmarks/results/mfraft_speed.md``; outputs under ``benchmarks/_work/mfraft_speed/``.
The code of a ``--baseline`` commit does not change, so its timing is measured once and
reused by later runs (the table gives when and at what load each row was measured).
"""

import argparse
import json
import os
import platform
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.append(os.path.join(REPO, "scripts"))  # package_link: this checkout as the package riverflow
sys.path.insert(0, HERE)
WORK = os.path.join(REPO, "benchmarks", "_work", "mfraft_speed")
RESULT = os.path.join(REPO, "benchmarks", "results", "mfraft_speed.md")

SETTINGS = {"window10": {"window_step": 10}, "every": {}}

#: time summed into each column: (module, attribute) wrapped by a timer (the outermost call counts)
PARTS = {
    "network": [("riverflow.models.inference", "predict_flows"), ("riverflow.models.inference", "predict_flow")],
    "DIS referee": [("riverflow.engine.velocity.classical", "dis_window")],
    "pre-processing": [("riverflow.engine.velocity.preprocess", "prepare_window")],
    "reading": [("riverflow.engine.geotiff", "FrameStack.read_frame")],
}

RUN = r"""
import functools, importlib, json, sys, time
sys.path.insert(0, {root!r})
from riverflow.engine.velocity.run import estimate_velocity
import riverflow.models.flow_methods  # noqa: F401
parts = {{}}
for name, wanted in {parts!r}.items():
    parts[name] = 0.0
    depth = [0]
    for module_name, attribute in wanted:
        owner = importlib.import_module(module_name)
        *path, leaf = attribute.split(".")
        for step in path:
            owner = getattr(owner, step)
        if not hasattr(owner, leaf):
            continue  # an older code without that function
        def timed(*args, _f=getattr(owner, leaf), _name=name, _depth=depth, **kw):
            _depth[0] += 1
            began = time.perf_counter()
            try:
                return _f(*args, **kw)
            finally:
                _depth[0] -= 1
                if _depth[0] == 0:
                    parts[_name] += time.perf_counter() - began
        setattr(owner, leaf, functools.wraps(getattr(owner, leaf))(timed))
began = time.perf_counter()
estimate_velocity({stack!r}, "mf-raft", {out!r}, frame_stride=2, device="cpu", adaptation_steps=0, **{kw!r})
print(json.dumps({{"wall": time.perf_counter() - began, "parts": parts}}))
"""


def run_once(root, stack, out, kw):
    code = RUN.format(root=root, stack=stack, out=out, kw=kw, parts=PARTS)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    if proc.returncode != 0:
        raise SystemExit(f"run failed ({root}):\n{proc.stderr[-3000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def displacement_px(path):
    """(dx, dy) in px per stride from a velocity raster (Eq. 10 inverted)."""
    from riverflow.engine.geotiff import read_velocity_raster

    vel = read_velocity_raster(path)
    from osgeo import gdal

    meta = gdal.Open(path).GetMetadata()
    scale = float(meta["RIVERFLOW_DT"]) / float(meta["RIVERFLOW_RESOLUTION"])
    return vel.u * scale, -vel.v * scale


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--baseline", metavar="REV", action="append", default=[],
                   help="also run commit REV on the same stack (repeat for several); a commit's timing is kept "
                        "under benchmarks/_work/mfraft_speed/ and reused by later runs (its code does not change), "
                        "the table says when it was measured")
    p.add_argument("--settings", default="window10,every", help="comma separated: " + ", ".join(SETTINGS))
    args = p.parse_args(argv)
    from package_link import baseline_root, package_root

    sys.path.insert(0, package_root())
    import bench_real_footage

    stack, _, _, _ = bench_real_footage.prepare(bench_real_footage.VIDEO, 0.025, 0.05)
    os.makedirs(WORK, exist_ok=True)
    codes = []
    for rev in args.baseline:
        root, label = baseline_root(rev)
        codes.append((f"commit {label}", root, label))
    codes.append(("this checkout", package_root(), None))
    rows = []
    for setting in args.settings.split(","):
        outputs = []
        for label, root, commit in codes:
            out = os.path.join(WORK, f"velocity_{setting}_{commit or 'now'}.tif")
            kept = os.path.join(WORK, f"timing_{setting}_{commit}.json") if commit else None
            if kept and os.path.exists(kept) and os.path.exists(out):
                with open(kept, encoding="utf-8") as f:
                    result = json.load(f)
            else:
                result = run_once(root, stack, out, SETTINGS[setting])
                result["measured"] = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
                result["load"] = os.getloadavg()[0]
                if kept:
                    with open(kept, "w", encoding="utf-8") as f:
                        json.dump(result, f)
            outputs.append(out)
            print(f"{setting} {label}: {result['wall']:.1f} s {result['parts']}", flush=True)
            if len(outputs) > 1:
                a, b = displacement_px(outputs[0]), displacement_px(out)
                result = dict(result, diff_px=float(np.nanmax(np.hypot(a[0] - b[0], a[1] - b[1]))))
            rows.append((setting, label, result))
    write_markdown(args, rows)


def write_markdown(args, rows):
    lines = ["# MF-RAFT's CPU time on the real-footage stack, and where it goes", "",
             f"Command: `/usr/bin/python3 benchmarks/bench_mfraft_speed.py --settings {args.settings}"
             f"{''.join(' --baseline ' + rev for rev in args.baseline)}` "
             f"({time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())})",
             "",
             f"Machine: {platform.machine()} {platform.system()}, {os.cpu_count()} CPU cores, no GPU; load average "
             f"at the end {os.getloadavg()[0]:.1f}.", "",
             "Stack: the Navizence clip as `bench_real_footage.py` georeferences it (960 x 540 cells, 100 frames). "
             "MF-RAFT at FRAME_STRIDE 2 with the plugin's defaults but ADAPTATION_STEPS 0: 128 px tiles, 4 "
             "orientations in turn, the background rule, the consensus and known-answer checks with DIS. "
             "Columns: seconds inside each function (a timer around it, the outermost call counted); the rest "
             "of the wall time is the motion probe, tiling, the window median, blending and writing. 'max "
             "difference': between the two codes' velocity rasters, in px per stride, over every cell.", "",
             "'speed-up': against the first row of the setting; 'max difference': against the first row's raster.", "",
             "| windows | code | measured (load) | wall (s) | network (s) | DIS referee (s) | pre-processing (s) | "
             "reading (s) | speed-up | max difference (px) |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    first = {}
    for setting, label, result in rows:
        first.setdefault(setting, result["wall"])
        parts = result["parts"]
        speedup = first[setting] / result["wall"]
        diff = f"{result['diff_px']:.2e}" if "diff_px" in result else ""
        load = f" ({result['load']:.1f})" if "load" in result else ""
        lines.append(f"| {setting} | {label} | {result.get('measured', '')}{load} | "
                     f"{result['wall']:.1f} | {parts['network']:.1f} | "
                     f"{parts['DIS referee']:.1f} | {parts['pre-processing']:.1f} | {parts['reading']:.1f} | "
                     f"{speedup:.2f}x | {diff} |")
    with open(RESULT, "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")
    print("wrote", RESULT)


if __name__ == "__main__":
    main()
