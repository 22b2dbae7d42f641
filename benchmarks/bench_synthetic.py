"""Benchmark: render a 5 s 1920x1080 30 fps `moderate` synthetic survey.

    /usr/bin/python3 benchmarks/bench_synthetic.py [--preset moderate] [--duration 5]

Writes benchmarks/results/synthetic.md (wall time per stage, peak memory).
Target (issue 3): under 2 minutes and 4 GB on the 2-core CI machine.
"""

import argparse
import os
import platform
import resource
import shutil
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.append(os.path.join(REPO, "scripts"))  # package_link: this checkout as the package riverflow


def _import_package():
    from package_link import import_checkout

    return import_checkout(REPO)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--preset", default="moderate")
    ap.add_argument("--duration", type=float, default=5.0)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    root = _import_package()
    from riverflow.engine.progress import Progress
    from riverflow.engine.synthetic import create_survey

    stages = []
    t0 = time.perf_counter()
    last = {"msg": None, "t": t0}

    def callback(percent, message):
        if not message:
            return   # an update inside the current stage
        name = "frame" if message.startswith("frame") else message
        if name != last["msg"]:
            now = time.perf_counter()
            if last["msg"] is not None:
                stages.append((last["msg"], now - last["t"]))
            last["msg"], last["t"] = name, now

    out = tempfile.mkdtemp(prefix="riverflow-bench-survey-")
    target = os.path.join(out, "survey")
    try:
        create_survey(target, args.preset, args.seed, progress=Progress(callback), duration=args.duration)
        total = time.perf_counter() - t0
        stages.append((last["msg"], time.perf_counter() - last["t"]))
        import json

        with open(os.path.join(target, "survey.json")) as f:
            meta = json.load(f)
        video_mb = os.path.getsize(os.path.join(target, "video.mp4")) / 1e6
    finally:
        shutil.rmtree(out, ignore_errors=True)
        shutil.rmtree(root, ignore_errors=True)
    usage = resource.getrusage(resource.RUSAGE_SELF)
    peak_gb = usage.ru_maxrss / 1024**2
    cpu = usage.ru_utime + usage.ru_stime
    load = os.getloadavg()[0]
    frames = meta["frame_count"]
    render = sum(t for name, t in stages if name in ("frame", "rendering the video"))
    lines = [
        "# Synthetic survey benchmark",
        "",
        f"`/usr/bin/python3 benchmarks/bench_synthetic.py --preset {args.preset} --duration {args.duration:g}`",
        "",
        f"Machine: {platform.node()}, {os.cpu_count()} CPU(s), Python {platform.python_version()}; "
        f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}; load average {load:.1f} at the end "
        "(wall times grow with the load on a shared machine; CPU time does not). "
        "Target: < 120 s and < 4 GB.",
        "",
        "| preset | image | fps | frames | total wall (s) | total CPU (s) | video render wall (s) | wall s / frame "
        "| peak RSS (GB) | video (MB) |",
        "|---|---|---|---|---|---|---|---|---|---|",
        f"| {args.preset} | {meta['image_width']}x{meta['image_height']} | {meta['fps']:g} | {frames} | "
        f"{total:.1f} | {cpu:.1f} | {render:.1f} | {render / frames:.2f} | {peak_gb:.2f} | {video_mb:.1f} |",
        "",
        "| stage | wall time (s) |",
        "|---|---|",
    ] + [f"| {'video frames' if name == 'frame' else name} | {t:.1f} |" for name, t in stages if t >= 0.05] + [""]
    os.makedirs(os.path.join(HERE, "results"), exist_ok=True)
    path = os.path.join(HERE, "results", "synthetic.md")
    with open(path, "w") as f:
        f.write("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
