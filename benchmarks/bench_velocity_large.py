"""Wall time and peak memory of MF-RAFT on a full-size stack on the CPU (issue 6, item 5).

    OMP_NUM_THREADS=2 /usr/bin/python3 benchmarks/bench_velocity_large.py [--passes 4,1]

A 2000 x 1500 px frame stack of 20 frames (a texture advected by the smooth
channel profile of ``tests/velocity_fixtures.py``, 0.01 m/px, 25 fps) is run
through ``engine.velocity.run.estimate_velocity`` with the bundled MF-RAFT
weights at the plugin's defaults (128 px tiles, 32 px overlap, raw frames,
contrast normalisation) and FRAME_STRIDE 3, so that one 6-frame window spans
16 of the 20 frames. One process per row, so that the peak memory is its own.
Writes benchmarks/results/velocity_large.md.
"""

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import textwrap

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
SHAPE = (1500, 2000)
FRAMES = 20
STRIDE = 3
FPS = 25.0
RES = 0.01

RUN = textwrap.dedent("""
    import json, resource, sys, time
    sys.path[:0] = [{root!r}]
    from riverflow.engine.velocity.run import estimate_velocity
    import riverflow.models.flow_methods  # noqa: F401 (registers MF-RAFT and RAFT with the engine)
    base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    t = time.perf_counter()
    r = estimate_velocity({stack!r}, "mf-raft", {out!r}, frame_stride={stride}, device="cpu", symmetries={passes})
    sec = time.perf_counter() - t
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    print(json.dumps(dict(seconds=sec, peak_mib=peak / 1024, increment_mib=(peak - base) / 1024,
                          windows=r.windows, tiles=r.tiles)))
""")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--passes", default="4,1", help="orientation-averaging passes to time, comma separated")
    ap.add_argument("--output", default=os.path.join(HERE, "results", "velocity_large.md"))
    args = ap.parse_args()
    from bench_velocity import _pkgroot  # the benchmarks' shared package link (this folder is on sys.path)

    root = _pkgroot()
    sys.path[:0] = [root, os.path.join(REPO, "tests")]
    from velocity_fixtures import moving_frames, shear_field, write_stack

    work = tempfile.mkdtemp(prefix="bench-velocity-large-")
    stack = os.path.join(work, "stack.tif")
    dx, dy = shear_field(SHAPE, 1.0, 0.2, 20.0)
    write_stack(stack, moving_frames(SHAPE, FRAMES, dx, dy), res=RES, fps=FPS)
    rows = []
    for passes in (int(p) for p in args.passes.split(",")):
        code = RUN.format(root=root, stack=stack, out=os.path.join(work, f"v{passes}.tif"), stride=STRIDE,
                          passes=passes)
        proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
        if proc.returncode != 0:
            rows.append((passes, None, (proc.stderr.strip().splitlines() or ["failed"])[-1][:160]))
            continue
        rows.append((passes, json.loads(proc.stdout.strip().splitlines()[-1]), ""))
        print(passes, rows[-1][1], flush=True)
    mpx = SHAPE[0] * SHAPE[1] / 1e6
    lines = ["# MF-RAFT on a full-size stack (CPU)", "",
             f"Command: `OMP_NUM_THREADS={os.environ.get('OMP_NUM_THREADS', '')} /usr/bin/python3 "
             "benchmarks/bench_velocity_large.py`  ",
             f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPU cores, no GPU; "
             f"Python {platform.python_version()}.  ",
             f"Stack: {SHAPE[1]} x {SHAPE[0]} px ({mpx:.1f} Mpx), {FRAMES} frames, FRAME_STRIDE {STRIDE}, "
             f"{FPS:g} fps, {RES} m/px; bundled MF-RAFT weights, the plugin's defaults otherwise (128 px tiles, "
             "32 px overlap). Peak = peak resident memory of the process; increment = above the process after "
             "its imports.", "",
             "| orientation passes | windows | tiles | seconds | minutes | peak MiB | increment MiB | note |",
             "|---:|---:|---:|---:|---:|---:|---:|---|"]
    for passes, stats, note in rows:
        if stats is None:
            lines.append(f"| {passes} | | | | | | | {note} |")
        else:
            lines.append(f"| {passes} | {stats['windows']} | {stats['tiles']} | {stats['seconds']:.1f} | "
                         f"{stats['seconds'] / 60:.1f} | {stats['peak_mib']:.0f} | {stats['increment_mib']:.0f} | "
                         f"{note} |")
    with open(args.output, "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")
    print("wrote", args.output)


if __name__ == "__main__":
    main()
