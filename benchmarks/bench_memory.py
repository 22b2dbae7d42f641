"""Peak memory of riverflow:estimatevelocity against the length of the clip (issue 18, item 1).

One command (QGIS not needed)::

    /usr/bin/python3 benchmarks/bench_memory.py [--frames 30,120,400,1600] [--methods dis,mf-raft]

Each case runs in its own Python process on a synthetic frame stack (a
texture moving 0.8 px per frame), every method at the plugin's defaults with
FRAME_STRIDE 1, and reports the process's peak resident memory (``ru_maxrss``
of the child) and the time. DIS runs on a 544 x 414 px stack (the size of the
issue's measurement), MF-RAFT on a 128 x 128 px stack (one tile) with one orientation pass
(the network's cost per window would otherwise make the 1,600-frame case take
hours on the CPU; memory per window and the aggregation code are the same).
Writes benchmarks/results/memory.md; stacks under benchmarks/_work/memory/.
"""

import argparse
import json
import os
import platform
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.append(os.path.join(REPO, "scripts"))  # package_link: this checkout as the package riverflow
WORK = os.path.join(REPO, "benchmarks", "_work", "memory")
RESULT = os.path.join(REPO, "benchmarks", "results", "memory.md")
SHAPES = {"dis": (414, 544), "mf-raft": (128, 128)}

CHILD = r"""
import json, resource, sys, time
sys.path.insert(0, sys.argv[1]); sys.path.insert(0, sys.argv[2])
from velocity_fixtures import moving_frames, write_stack
import os
stack, method, frames, h, w = sys.argv[3], sys.argv[4], int(sys.argv[5]), int(sys.argv[6]), int(sys.argv[7])
if not os.path.exists(stack):  # written by its own process: the frames in memory do not count below
    write_stack(stack, moving_frames((h, w), frames, 0.8, 0.3, seed=1), res=0.02, fps=25.0)
    sys.exit(0)
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
from riverflow.engine.velocity.run import estimate_velocity
import riverflow.models.flow_methods  # noqa: F401
t = time.time()
kw = {"symmetries": 1, "adaptation_steps": 0, "consensus_check": False} if method == "mf-raft" else {}
res = estimate_velocity(stack, method, stack + f".{method}.v.tif", frame_stride=1, background="none", device="cpu", **kw)
print(json.dumps({"windows": res.windows, "seconds": time.time() - t,
                  "peak_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
                  "before_mib": before / 1024.0}))
"""


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--frames", default="30,120,400,1600")
    p.add_argument("--methods", default="dis,mf-raft")
    p.add_argument("--output", default=RESULT)
    args = p.parse_args(argv)
    os.makedirs(WORK, exist_ok=True)
    from package_link import package_root

    root = package_root()
    rows = []
    for method in args.methods.split(","):
        h, w = SHAPES[method]
        for frames in (int(f) for f in args.frames.split(",")):
            stack = os.path.join(WORK, f"stack_{frames}_{h}x{w}.tif")
            command = [sys.executable, "-c", CHILD, root, os.path.join(REPO, "tests"), stack, method, str(frames),
                       str(h), str(w)]
            if not os.path.exists(stack):
                subprocess.run(command, check=True)
            out = subprocess.run(command, capture_output=True, text=True, check=True)
            row = json.loads(out.stdout.strip().splitlines()[-1])
            row.update({"method": method, "frames": frames, "shape": f"{w} x {h}"})
            rows.append(row)
            print(f"{method} {frames} frames: {row['windows']} windows, peak {row['peak_mib']:.0f} MiB, "
                  f"{row['seconds']:.0f} s", flush=True)
            write_table(args, rows)  # after every case: a stopped run keeps what it measured
    print(f"wrote {args.output}")


def write_table(args, rows):
    lines = ["# Peak memory of estimatevelocity against clip length", "",
             f"Command: `/usr/bin/python3 benchmarks/bench_memory.py --frames {args.frames} --methods "
             f"{args.methods}`  ",
             f"Machine: {platform.machine()} {platform.system()}, {os.cpu_count()} CPU cores, no GPU; "
             f"{time.strftime('%Y-%m-%d', time.gmtime())}.", "",
             "FRAME_STRIDE 1, every window (WINDOW_STEP 0), no background subtraction; MF-RAFT one orientation "
             "pass, no adaptation, no consensus check. Peak = the child process's maximum resident set (Python, "
             "GDAL, OpenCV and, for MF-RAFT, torch and the weights included).", "",
             "| method | stack | frames | windows | peak memory (MiB) | time (s) |", "|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['method']} | {r['shape']} px | {r['frames']} | {r['windows']} | {r['peak_mib']:.0f} | "
                     f"{r['seconds']:.0f} |")
    lines += ["", "Windows are aggregated as they come (`engine/velocity/windows.py`, `WindowAccumulator`): up to "
              "24 by their exact median, beyond that by the median of 24 consecutive group means, so the "
              "per-tile state is 24 x 2 planes whatever the clip's length."]
    with open(args.output, "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
