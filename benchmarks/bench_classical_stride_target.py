"""Which displacement per stride DIS and Farneback read best: FRAME_STRIDE auto aimed at several.

One command (QGIS not needed; about 10 minutes on 2 cores with nothing cached, the scenes rendered)::

    OMP_NUM_THREADS=2 /usr/bin/python3 benchmarks/bench_classical_stride_target.py [--targets 2,3,4]

FRAME_STRIDE 0 (auto) picks the whole stride that brings the surface's motion (the motion check's DIS
probe) nearest a method's target displacement per stride (``WindowFlow.target_displacement``). For DIS
and Farneback that target was 2 px, never measured; ``bench_stride_target.py`` measured the networks'.
This benchmark runs both methods at the toolbox's defaults with the target set to each value in turn, on
the scenes of ``bench_unseen_scenes.py`` (kinds the plugin's generator does not make, exact shear-flow
truth) for two seeds: 11, the seed ``bench_stride_target.py`` chose the networks' aim on, and 7, the seed
of ``unseen_scenes.md``, which judges the choice. Scored as ``bench_unseen_scenes.score``: EPE_phys over
the water and the along-flow speed ratio over the faster 70 % of it. On the Navizence clip (real
footage, no truth; the stack of ``bench_real_footage.py``, when it exists) it reports the stride each
target gives and how the median speed over the fast and the slow water changes with FRAME_STRIDE 1-4:
there every longer stride reads lower, which the synthetic scenes (their pattern cross-fades over 6 s)
do not show; the cause is open (the reading in the result file lists what was tried).

Writes ``benchmarks/results/classical_stride_target.md``; the velocity rasters go to
``benchmarks/_work/classical_stride_target/`` (keyed by scene, method and target only: delete the folder
after changing the engine), the scene stacks stay with the benchmarks that render them.
"""

import argparse
import os
import platform
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import bench_unseen_scenes as scenes  # noqa: E402  (puts the plugin's package root on sys.path)
from markdown_results import write_keeping_reading  # noqa: E402
import bench_stride_target as networks  # noqa: E402  (its seed-11 stacks)

WORK = os.path.join(HERE, "_work", "classical_stride_target")
RESULT = os.path.join(HERE, "results", "classical_stride_target.md")
METHODS = (("dis", "DIS"), ("farneback", "Farneback"))
#: seed -> where its scene stacks live (each benchmark renders its own seed's scenes)
SEEDS = {11: networks.WORK, 7: scenes.WORK}


def run(stack, water, out, method, target):
    """One velocity raster at FRAME_STRIDE auto aimed at ``target`` px (cached; written whole or not at all)."""
    from riverflow.engine.velocity import methods
    from riverflow.engine.velocity.run import estimate_velocity

    if os.path.exists(out):
        return
    before = methods.WindowFlow.target_displacement
    try:
        methods.WindowFlow.target_displacement = float(target)
        estimate_velocity(stack, method, out + ".tmp.tif", mask=water, frame_stride=0, background="auto",
                          device="cpu")
    finally:
        methods.WindowFlow.target_displacement = before
    os.replace(out + ".tmp.tif", out)


def synthetic(targets, seeds, kinds, speeds):
    """{(seed, kind, speed, method, target): score}"""
    found = {}
    for seed in seeds:
        scenes.WORK = SEEDS[seed]
        os.makedirs(scenes.WORK, exist_ok=True)
        for kind in kinds:
            for i, umax in enumerate(speeds):
                scene, stack = scenes.scene_stack(kind, i, umax, seed)
                water = scene.truth()[2]
                for method, label in METHODS:
                    for target in targets:
                        out = os.path.join(WORK, f"{kind}_{umax:g}_{seed}_{method}_t{target:g}.tif")
                        run(stack, water, out, method, target)
                        m = scenes.score(out, scene)
                        found[(seed, kind, umax, method, target)] = m
                        scenes.log(f"seed {seed} {kind} {umax:g} m/s {label} aim {target:g} px: along "
                                   f"{m['along']:.3f}, EPE {m['epe']:.3f} m/s, stride {m['stride']}")
    return found


#: Navizence: the strides of the sweep (FRAME_STRIDE given), beside the stride each aim picks
NAVIZENCE_STRIDES = (1, 2, 3, 4)


def navizence(targets):
    """The real clip (no truth): {"aims": [(method label, target, stride chosen)], "sweep": [(method label,
    stride, median speed over the fast water, over the slow water)]}; {} without the stack."""
    import bench_real_footage as real
    from riverflow.engine.geotiff import read_grid, read_velocity_raster
    from riverflow.engine.velocity.run import estimate_velocity
    from riverflow.engine.velocity.water_mask import rasterize_polygons

    stack = os.path.join(real.WORK, "stack_gsd0.025_res0.05.tif")
    if not os.path.exists(stack):
        scenes.log(f"{stack} not found: run benchmarks/bench_real_footage.py first; Navizence left out")
        return {}
    grid = read_grid(stack)
    water = rasterize_polygons(grid, [real.polygon_wkt([real.to_map(c, r, 0.025) for c, r in real.WATER])])
    speeds = {}
    for method, _ in METHODS:
        for stride in NAVIZENCE_STRIDES:
            out = os.path.join(WORK, f"navizence_{method}_s{stride}.tif")
            if not os.path.exists(out):
                estimate_velocity(stack, method, out + ".tmp.tif", frame_stride=stride, mask=water, device="cpu")
                os.replace(out + ".tmp.tif", out)
            speeds[(method, stride)] = read_velocity_raster(out).speed
    # the fast and the slow water as bench_real_footage.py draws them: by mean(DIS, Farneback) at its stride
    reference = np.mean([speeds[(m, real.STRIDE)] for m, _ in METHODS], axis=0)
    fast, slow = water & (reference > real.FAST), water & (reference < SLOW)
    found = {"aims": [], "sweep": []}
    for method, label in METHODS:
        for stride in NAVIZENCE_STRIDES:
            v = speeds[(method, stride)]
            found["sweep"].append((label, stride, float(np.nanmedian(v[fast])), float(np.nanmedian(v[slow]))))
            scenes.log(f"Navizence {label} stride {stride}: fast water {found['sweep'][-1][2]:.3f} m/s, "
                       f"slow water {found['sweep'][-1][3]:.3f} m/s")
        for target in targets:
            out = os.path.join(WORK, f"navizence_{method}_t{target:g}.tif")
            run(stack, water, out, method, target)
            v = read_velocity_raster(out)
            found["aims"].append((label, target, int(float(v.metadata.get("RIVERFLOW_FRAME_STRIDE", "nan")))))
    return found


#: Navizence's slow water: mean(DIS, Farneback) at the real-footage benchmark's stride below this (m/s)
SLOW = 1.0


def summary(found, seed, method, target):
    ms = [m for (s, _, _, me, t), m in found.items() if s == seed and me == method and t == target]
    along = [m["along"] for m in ms]
    return (float(np.mean([abs(a - 1.0) for a in along])), min(along), max(along),
            float(np.mean([m["rel"] for m in ms])), float(np.mean([m["epe"] for m in ms])))


def write(found, real, args, targets, seeds, kinds, speeds):
    options = "" if args.targets == "2,3,4" else f" --targets {args.targets}"
    options += "" if args.seeds == "11,7" else f" --seeds {args.seeds}"
    options += "" if args.kinds == ",".join(scenes.KINDS) else f" --kinds {args.kinds}"
    options += "" if args.speeds == ",".join(str(v) for v in scenes.SPEEDS) else f" --speeds {args.speeds}"
    options += "" if args.real else " --no-real"
    lines = ["# FRAME_STRIDE auto for DIS and Farneback: which displacement per stride to aim at", "",
             f"Command: `OMP_NUM_THREADS=2 /usr/bin/python3 benchmarks/bench_classical_stride_target.py{options}` "
             f"({time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}); machine: {platform.machine()}, "
             f"{os.cpu_count()} CPU cores, no GPU.", "",
             "The scenes of `bench_unseen_scenes.py` (foam streaks, low-contrast boils, dense seeding, coarse "
             "debris at three centre-line speeds; exact shear-flow truth) for seed 11 (where "
             "`bench_stride_target.py` chose the networks' aim) and seed 7 (the seed of `unseen_scenes.md`). "
             "DIS and Farneback at the toolbox's defaults (SUBTRACT_BACKGROUND auto, every window, the fast-water "
             "ceiling of 8 px) with FRAME_STRIDE auto aimed at each displacement. The along-flow speed ratio "
             "is the median over the faster 70 % of the water (1.000 is right); EPE_phys is the mean over the "
             "water, in m/s and as a share of the scene's mean speed.", "",
             "## Summary", "",
             "| seed | method | aim (px per stride) | mean \\|along - 1\\| | lowest / highest along | "
             "mean EPE / mean speed | mean EPE (m/s) |", "|---|---|---|---|---|---|---|"]
    for seed in seeds:
        for method, label in METHODS:
            for target in targets:
                dev, low, high, rel, epe = summary(found, seed, method, target)
                lines.append(f"| {seed} | {label} | {target:g} | {dev:.4f} | {low:.3f} / {high:.3f} | "
                             f"{100 * rel:.1f} % | {epe:.4f} |")
    lines += ["", "## Scene by scene", "",
              "Cells: along-flow ratio / EPE_phys (m/s) (stride).", "",
              "| seed | scene | centre-line speed (m/s) | "
              + " | ".join(f"{label}, aim {t:g} px" for _, label in METHODS for t in targets) + " |",
              "|---|---|---|" + "---|" * (len(METHODS) * len(targets))]
    for seed in seeds:
        for kind in kinds:
            for umax in speeds:
                cells = []
                for method, _ in METHODS:
                    for t in targets:
                        m = found[(seed, kind, umax, method, t)]
                        cells.append(f"{m['along']:.3f} / {m['epe']:.3f} ({m['stride']})")
                lines.append(f"| {seed} | {kind} | {umax:g} | " + " | ".join(cells) + " |")
    if real:
        chosen = {(label, target): stride for label, target, stride in real["aims"]}
        lines += ["", "## Navizence (real footage, no truth)", "",
                  "The stack of `bench_real_footage.py` (0.05 m cells, 25 fps, white water). Median speed over the "
                  f"fast water (where mean(DIS, Farneback) at that benchmark's stride 2 exceeds 1.5 m/s) and over "
                  f"the slow water (below {SLOW:g} m/s) at each FRAME_STRIDE given, and the share of the stride-1 "
                  "reading; the strides the aims pick: "
                  + "; ".join(f"{label} " + ", ".join(f"{t:g} px -> {chosen[(label, t)]}" for t in targets)
                              for _, label in METHODS) + ".", "",
                  "| method | FRAME_STRIDE | fast water (m/s) | of stride 1 | slow water (m/s) | of stride 1 |",
                  "|---|---|---|---|---|---|"]
        first = {label: (f, s) for label, stride, f, s in real["sweep"] if stride == NAVIZENCE_STRIDES[0]}
        for label, stride, f, s in real["sweep"]:
            lines.append(f"| {label} | {stride} | {f:.3f} | {f / first[label][0]:.3f} | {s:.3f} | "
                         f"{s / first[label][1]:.3f} |")
    write_keeping_reading(args.output, lines)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--targets", default="2,3,4", help="px per stride FRAME_STRIDE auto aims DIS and Farneback at")
    p.add_argument("--seeds", default="11,7", help="scene seeds (of " + ", ".join(map(str, SEEDS)) + ")")
    p.add_argument("--kinds", default=",".join(scenes.KINDS))
    p.add_argument("--speeds", default=",".join(str(v) for v in scenes.SPEEDS), help="centre-line speeds, m/s")
    p.add_argument("--output", default=RESULT)
    p.add_argument("--no-real", dest="real", action="store_false",
                   help="leave out the Navizence clip (real footage, no truth)")
    args = p.parse_args(argv)
    seeds = [int(s) for s in args.seeds.split(",")]
    unknown = set(seeds) - set(SEEDS)
    if unknown:
        p.error(f"seeds {sorted(unknown)}: this benchmark reads the scenes of seeds {sorted(SEEDS)}")
    targets = [float(t) for t in args.targets.split(",")]
    kinds = args.kinds.split(",")
    speeds = [float(v) for v in args.speeds.split(",")]
    os.makedirs(WORK, exist_ok=True)
    found = synthetic(targets, seeds, kinds, speeds)
    real = navizence(targets) if args.real else {}
    write(found, real, args, targets, seeds, kinds, speeds)
    scenes.log(f"wrote {args.output}")


if __name__ == "__main__":
    main()
