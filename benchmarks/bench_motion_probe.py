"""The motion check's DIS probe against the truth: how far its surface motion is off, and what tells it.

One command (QGIS not needed; a few minutes with the stacks of bench_heldout.py and
bench_unseen_scenes.py in place, which it renders when they are not)::

    OMP_NUM_THREADS=2 /usr/bin/python3 benchmarks/bench_motion_probe.py [--seeds 301,302,303]

``engine.velocity.stride.probe_motion`` reads DIS on frame pairs at two strides, the second twice the
first, over the wettest tile, and takes the surface's motion per frame from the longer one. On the
held-out surveys (bench_heldout.py, seeds never used in training) and the unseen scenes (seed 7 of
bench_unseen_scenes.py) this benchmark sets that motion against the median true speed over the
probe's own water, next to the probe's scaling (the longer stride's reading over twice the shorter's:
1 for a surface pattern that simply travels) and whether it read the frames as they are (clips over
which the pattern travels under 16 px) or after removing their temporal median. The motion check
(``run.motion_messages``) calls a probe ``pulled`` (PULLED_SCALING) when it read raw frames and its
scaling exceeds 1.02; this table is where that number comes from. Navizence (real footage) adds the
scaling alone (no truth). Writes ``benchmarks/results/motion_probe.md``; nothing is cached beyond the
stacks.
"""

import argparse
import os
import platform
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import bench_unseen_scenes as unseen  # noqa: E402  (also puts the plugin on the path as ``riverflow``)
from markdown_results import write_keeping_reading  # noqa: E402
import bench_heldout as heldout  # noqa: E402

RESULT = os.path.join(HERE, "results", "motion_probe.md")


def probe_row(stack_path, water, true_speed, res):
    """(strides, background, scaling, pulled, probe / true motion) of the probe on one stack; ``true_speed``
    (m/s on the stack grid, or None) gives the last."""
    from riverflow.engine.geotiff import FrameStack
    from riverflow.engine.velocity.run import _read_frames
    from riverflow.engine.velocity.stride import probe_motion

    stack = FrameStack(stack_path)
    try:
        probe = probe_motion(stack, water, stack.nodata, _read_frames)
        ratio = float("nan")
        if true_speed is not None:
            truth = true_speed[probe.slices]
            inside = probe.water if probe.water is not None else np.ones(truth.shape, bool)
            h, w = min(truth.shape[0], inside.shape[0]), min(truth.shape[1], inside.shape[1])
            true_per_frame = float(np.nanmedian(truth[:h, :w][inside[:h, :w]])) / stack.fps / res
            ratio = probe.per_frame / true_per_frame
        return (probe.strides, "none" if probe.raw_frames else "median", probe.scaling, probe.pulled, ratio)
    finally:
        stack.close()


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--seeds", default="301,302,303", help="held-out seeds")
    p.add_argument("--output", default=RESULT)
    args = p.parse_args(argv)
    heldout.recipe.import_package()
    from riverflow.engine.geotiff import read_grid, read_velocity_raster

    rows = []
    for preset in heldout.recipe.PRESETS:
        for seed in (int(s) for s in args.seeds.split(",")):
            name, sdir, stack, _ = heldout.prepare(preset, seed)
            grid = read_grid(stack)
            truth = read_velocity_raster(os.path.join(sdir, "true_velocity.tif"))
            rows.append(("held-out", f"{preset} {seed}")
                        + probe_row(stack, heldout.water_mask(sdir, grid), np.hypot(truth.u, truth.v), grid.res))
            unseen.log(f"{rows[-1][1]}: scaling {rows[-1][4]:.3f}, probe / true {rows[-1][6]:.3f}")
    for kind in unseen.KINDS:
        for i, umax in enumerate(unseen.SPEEDS):
            scene, stack = unseen.scene_stack(kind, i, umax)
            tu, tv, water = scene.truth()
            rows.append(("unseen", f"{kind} {umax:g} m/s") + probe_row(stack, water, np.hypot(tu, tv), scene.gsd))
            unseen.log(f"{rows[-1][1]}: scaling {rows[-1][4]:.3f}, probe / true {rows[-1][6]:.3f}")
    import bench_real_footage as real
    from riverflow.engine.velocity.water_mask import rasterize_polygons

    navizence = os.path.join(real.WORK, "stack_gsd0.025_res0.05.tif")
    if os.path.exists(navizence):
        water = rasterize_polygons(read_grid(navizence),
                                   [real.polygon_wkt([real.to_map(c, r, 0.025) for c, r in real.WATER])])
        rows.append(("real", "Navizence") + probe_row(navizence, water, None, 0.05))
    write(rows, args)
    unseen.log(f"wrote {args.output}")


def write(rows, args):
    lines = ["# The motion check's DIS probe against the truth", "",
             "Command: `OMP_NUM_THREADS=2 /usr/bin/python3 benchmarks/bench_motion_probe.py"
             + ("" if args.seeds == "301,302,303" else f" --seeds {args.seeds}") + "` "
             f"({time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}); machine: {platform.machine()}, "
             f"{os.cpu_count()} CPU cores, no GPU.", "",
             "Probe / true: the probe's surface motion per frame over the median true speed of its water, per "
             "frame (1.000 is right). Scaling: its reading at the longer stride over twice that at the shorter. "
             "Background: the probe's frames, as they are (`none`, the pattern travels under 16 px over the clip) "
             "or minus their temporal median. Pulled: raw frames and a scaling above "
             "`engine.velocity.stride.PULLED_SCALING`, where the motion check calls its verdict on a result that "
             "reads high a bound.", "",
             "| set | case | probe strides | background | scaling | pulled | probe / true |",
             "|---|---|---|---|---|---|---|"]
    for group, case, strides, background, scaling, pulled, ratio in rows:
        lines.append(f"| {group} | {case} | {strides[0]}, {strides[1]} | {background} | {scaling:.3f} | "
                     f"{'yes' if pulled else 'no'} | {'n/a' if not np.isfinite(ratio) else f'{ratio:.3f}'} |")
    lines += ["", "| probes | count | probe / true: lowest-highest |", "|---|---|---|"]
    for label, keep in (("raw frames, scaling <= 1.02", lambda b, s, pu: b == "none" and not pu),
                        ("raw frames, pulled", lambda b, s, pu: pu),
                        ("median removed", lambda b, s, pu: b == "median")):
        found = [r[6] for r in rows if np.isfinite(r[6]) and keep(r[3], r[4], r[5])]
        lines.append(f"| {label} | {len(found)} | "
                     + (f"{min(found):.3f}-{max(found):.3f}" if found else "n/a") + " |")
    write_keeping_reading(args.output, lines)


if __name__ == "__main__":
    main()
