"""Benchmark riverflow:extractpatches at the paper's sizes (sec. 2.5, 3.1).

One command:

    .venv/bin/python benchmarks/extract_patches.py [--points 2] [--patch-size 512]

Builds a synthetic translating-texture frame stack big enough for 512 px
patches at 0.020 m/px, extracts K x 6 resolutions x 3 strides instances with
SEQUENCE_LENGTH 10, and writes benchmarks/results/extract_patches.md with
the time per instance, the instance size on disk, and the extrapolation to
the paper's K = 180 (3240 instances).
"""

import argparse
import os
import platform
import shutil
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.append(os.path.join(REPO, "scripts"))  # package_link: this checkout as the package riverflow


def _import_package():
    from package_link import import_checkout

    import_checkout(REPO)
    sys.path.insert(0, os.path.join(REPO, "tests"))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=2)
    ap.add_argument("--patch-size", type=int, default=512)
    ap.add_argument("--sequence-length", type=int, default=10)
    args = ap.parse_args()
    _import_package()
    from patches_fixtures import grid_box_wkt, stack_grid, write_translating_stack, write_uniform_velocity

    from riverflow.engine.patches.extract import PAPER_RESOLUTIONS, PAPER_STRIDES, extract_patches

    side = int(0.020 * args.patch_size * 1.42 / 0.01) + 100
    work = tempfile.mkdtemp(prefix="riverflow-bench-patches-")
    try:
        frames = (args.sequence_length - 1) * max(PAPER_STRIDES) + 1
        grid = stack_grid(side, side)
        t0 = time.perf_counter()
        stack = write_translating_stack(os.path.join(work, "stack.tif"), frames=frames, grid=grid)
        ref = write_uniform_velocity(os.path.join(work, "ref.tif"), grid=grid)
        t_data = time.perf_counter() - t0
        m = side // 2
        zone = grid_box_wkt(m - 20, m - 20, m + 20, m + 20, grid)
        table = []
        for compress in (False, True):
            t0 = time.perf_counter()
            result = extract_patches(stack, ref, zone, points=args.points, resolutions=PAPER_RESOLUTIONS,
                                     strides=PAPER_STRIDES, sequence_length=args.sequence_length,
                                     patch_size=args.patch_size, seed=0, survey_id="bench",
                                     output_dir=os.path.join(work, "ds"), compress=compress)
            t_extract = time.perf_counter() - t0
            n = len(result.rows)
            size = sum(os.path.getsize(os.path.join(result.dataset_dir, r["file"])) for r in result.rows)
            per = t_extract / n
            table.append(
                f"| {'yes' if compress else 'no'} | {args.points} | {len(PAPER_RESOLUTIONS)} | {len(PAPER_STRIDES)} "
                f"| {args.sequence_length} | {args.patch_size} | {n} | {t_extract:.2f} | {per:.3f} | "
                f"{size / n / 1024**2:.2f} | {180 * 18}, {180 * 18 * per / 60:.1f} min, "
                f"{180 * 18 * size / n / 1024**3:.1f} |")
        lines = [
            "# extractpatches benchmark",
            "",
            f"`{' '.join(['.venv/bin/python', 'benchmarks/extract_patches.py'] + sys.argv[1:])}` on "
            f"{platform.node()} ({os.cpu_count()} CPUs, {platform.processor() or platform.machine()}), "
            f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, load average "
            f"{os.getloadavg()[0]:.1f} (shared machine: timings are upper bounds). Synthetic blurred-noise texture;"
            " a uniform flow field (compresses better than a real one).",
            "",
            f"Stack {side} x {side} px at 0.01 m/px, {frames} gray frames (written in {t_data:.1f} s).",
            "",
            "| COMPRESS | K | resolutions | strides | N | P | instances (Eq. 8) | time s | s / instance "
            "| MiB / instance | K=180 extrapolated: instances, time, GiB |",
            "|---|---|---|---|---|---|---|---|---|---|---|",
        ] + table + [""]
        out = os.path.join(HERE, "results", "extract_patches.md")
        os.makedirs(os.path.dirname(out), exist_ok=True)
        with open(out, "w") as fh:
            fh.write("\n".join(lines))
        print("\n".join(lines))
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
