"""Which displacement per stride the bundled MF-RAFT reads best: FRAME_STRIDE auto aimed at several.

One command (QGIS not needed)::

    OMP_NUM_THREADS=2 /usr/bin/python3 benchmarks/bench_stride_target.py [--targets 1.4,3,4.5] [--seed 11]

FRAME_STRIDE 0 (auto) picks the whole stride that brings the surface's motion (the motion check's DIS
probe) nearest a method's target displacement per stride. For the networks that target was the median
of the training targets (1.4 px) until this benchmark measured it. It renders the scenes of
``bench_unseen_scenes.py`` (kinds the plugin's generator does not make, exact truth) for another seed
than that table's, so that the choice is not fitted to the table it is then judged on, and runs MF-RAFT
at the toolbox's defaults with the target set to each value in turn (the shipped weights' constant
``models.flow_methods.SHIPPED_TRAINED_DISPLACEMENT``), next to DIS and Farneback at their own auto.
Scored as ``bench_unseen_scenes.score``: EPE_phys over the water and the along-flow speed ratio over the
faster 70 % of it. Writes ``benchmarks/results/stride_target.md``; stacks and outputs under
``benchmarks/_work/stride_target/`` (keyed by scene and target only: delete the folder after changing
the engine or the weights).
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

WORK = os.path.join(os.path.dirname(HERE), "benchmarks", "_work", "stride_target")
RESULT = os.path.join(os.path.dirname(HERE), "benchmarks", "results", "stride_target.md")
REFERENCES = ("dis", "farneback")


def run(stack, water, out, method, target=None):
    """One velocity raster (cached); the network with FRAME_STRIDE auto aiming at ``target`` px."""
    import riverflow.models.flow_methods as flow_methods
    from riverflow.engine.velocity.run import estimate_velocity

    if os.path.exists(out):
        with open(out + ".seconds") as f:
            return float(f.read())
    shipped = flow_methods.SHIPPED_TRAINED_DISPLACEMENT
    began = time.time()
    try:
        if target is not None:
            flow_methods.SHIPPED_TRAINED_DISPLACEMENT = (shipped[0], shipped[1], float(target))
        settings = dict(mask=water, frame_stride=0, background="auto", device="cpu")
        if method == "mf-raft":
            settings.update(adaptation_steps=-1, symmetries=4, consensus_check=False)
        estimate_velocity(stack, method, out + ".tmp.tif", **settings)
    finally:
        flow_methods.SHIPPED_TRAINED_DISPLACEMENT = shipped
    os.replace(out + ".tmp.tif", out)
    seconds = time.time() - began
    with open(out + ".seconds", "w") as f:
        f.write(f"{seconds:.1f}")
    return seconds


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--targets", default="1.4,3,4.5", help="px per stride FRAME_STRIDE auto aims MF-RAFT at")
    p.add_argument("--kinds", default=",".join(scenes.KINDS))
    p.add_argument("--speeds", default=",".join(str(v) for v in scenes.SPEEDS), help="centre-line speeds, m/s")
    p.add_argument("--seed", type=int, default=11, help="scene seed (bench_unseen_scenes' table uses 7)")
    p.add_argument("--output", default=RESULT)
    p.add_argument("--no-real", dest="real", action="store_false",
                   help="leave out the Navizence clip (real footage, no truth)")
    args = p.parse_args(argv)
    import riverflow.models.flow_methods  # noqa: F401 (registers the networks)

    scenes.WORK = WORK  # the stacks of this seed live with this benchmark's outputs
    os.makedirs(WORK, exist_ok=True)
    targets = [float(t) for t in args.targets.split(",")]
    columns = [f"MF-RAFT, aim {t:g} px" for t in targets] + ["DIS", "Farneback"]
    rows = []
    for kind in args.kinds.split(","):
        for i, umax in enumerate(float(v) for v in args.speeds.split(",")):
            scene, stack = scenes.scene_stack(kind, i, umax, args.seed)
            water = scene.truth()[2]
            cells = {}
            for label, method, target in ([(c, "mf-raft", t) for c, t in zip(columns, targets)]
                                          + [(c, m, None) for c, m in zip(columns[len(targets):], REFERENCES)]):
                tag = f"t{target:g}" if target is not None else method
                out = os.path.join(WORK, f"{kind}_{umax:g}_{scene.seed}_{tag}.tif")
                seconds = run(stack, water, out, method, target)
                m = scenes.score(out, scene)
                m["seconds"] = seconds
                cells[label] = m
                scenes.log(f"{kind} {umax:g} m/s, {label}: along {m['along']:.3f}, EPE {m['epe']:.3f} m/s, "
                           f"stride {m['stride']}, {seconds:.0f} s")
            rows.append((kind, umax, umax / scene.gsd / scene.fps, cells))
    real = navizence(targets) if args.real else []
    write(rows, columns, args, real)


def navizence(targets):
    """MF-RAFT at FRAME_STRIDE auto on the real clip's stack (bench_real_footage.py builds it; no truth):
    the median ratio of its speed to mean(DIS, Farneback) at that benchmark's stride over the fast water,
    and its spread over the column phase in the tile step (a seam shows there). [] without the stack."""
    import bench_real_footage as real
    from riverflow.engine.geotiff import read_grid, read_velocity_raster
    from riverflow.engine.velocity.water_mask import rasterize_polygons

    stack = os.path.join(real.WORK, "stack_gsd0.025_res0.05.tif")
    if not os.path.exists(stack):
        scenes.log(f"{stack} not found: run benchmarks/bench_real_footage.py first; Navizence left out")
        return []
    grid = read_grid(stack)
    water = rasterize_polygons(grid, [real.polygon_wkt([real.to_map(c, r, 0.025) for c, r in real.WATER])])
    from riverflow.engine.velocity.run import estimate_velocity

    fields = {}
    for method in REFERENCES:
        out = os.path.join(WORK, f"navizence_{method}_s{real.STRIDE}.tif")
        if not os.path.exists(out):
            estimate_velocity(stack, method, out, frame_stride=real.STRIDE, device="cpu")
        fields[method] = read_velocity_raster(out)
    ref = np.mean([fields[m].speed for m in REFERENCES], axis=0)
    fast = water & (ref > real.FAST)
    step = real.tile_step("MF-RAFT")
    phase = np.arange(grid.width) % step
    found = []
    for target in targets:
        out = os.path.join(WORK, f"navizence_t{target:g}.tif")
        import riverflow.models.flow_methods as flow_methods

        shipped = flow_methods.SHIPPED_TRAINED_DISPLACEMENT
        began = time.time()
        if not os.path.exists(out):
            try:
                flow_methods.SHIPPED_TRAINED_DISPLACEMENT = (shipped[0], shipped[1], float(target))
                # the real-footage benchmark's networks: one window every WINDOW_STEP frames
                estimate_velocity(stack, "mf-raft", out + ".tmp.tif", frame_stride=0, mask=water,
                                  window_step=real.WINDOW_STEP, device="cpu", consensus_check=False)
            finally:
                flow_methods.SHIPPED_TRAINED_DISPLACEMENT = shipped
            os.replace(out + ".tmp.tif", out)
        v = read_velocity_raster(out)
        ratio = v.speed / ref
        by_phase = [np.nanmedian(ratio[:, phase == k][fast[:, phase == k]]) for k in range(0, step, 8)]
        found.append({"target": target, "stride": int(float(v.metadata.get("RIVERFLOW_FRAME_STRIDE", "nan"))),
                      "ratio": float(np.nanmedian(ratio[fast])), "phase": (float(np.nanmin(by_phase)),
                                                                           float(np.nanmax(by_phase))),
                      "median": float(np.nanmedian(v.speed[water & np.isfinite(v.speed)]))})
        scenes.log(f"Navizence, aim {target:g} px: stride {found[-1]['stride']}, {found[-1]['ratio']:.3f} of the "
                   f"classical methods ({time.time() - began:.0f} s)")
    return found


def _other_options(args):
    """The scene options a run changed from their defaults, for the table's command line (a table made on
    other kinds, speeds or without the real clip says so)."""
    out = ""
    if args.kinds != ",".join(scenes.KINDS):
        out += f" --kinds {args.kinds}"
    if args.speeds != ",".join(str(v) for v in scenes.SPEEDS):
        out += f" --speeds {args.speeds}"
    if not args.real:
        out += " --no-real"
    return out


def write(rows, columns, args, real=()):
    lines = ["# FRAME_STRIDE auto for MF-RAFT: which displacement per stride to aim at", "",
             f"Command: `OMP_NUM_THREADS=2 /usr/bin/python3 benchmarks/bench_stride_target.py --targets "
             f"{args.targets} --seed {args.seed}{_other_options(args)}` "
             f"({time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}); machine: "
             f"{platform.machine()}, {os.cpu_count()} CPU cores, no GPU.", "",
             f"The scenes of `bench_unseen_scenes.py` (foam streaks, low-contrast boils, dense seeding, coarse "
             f"debris; exact shear-flow truth) rendered for seed {args.seed}, not the seed of "
             "`unseen_scenes.md`. MF-RAFT at the toolbox's defaults (NETWORK_SCALE auto, adaptation auto, 4 "
             "orientations, every window) with FRAME_STRIDE auto aimed at each displacement; DIS and Farneback "
             "at their own auto (2 px). Cells: along-flow speed ratio (median over the faster 70 % of the water, "
             "1.000 is right) / EPE_phys (m/s) (stride used).", "",
             "| scene | centre-line speed (m/s) | px per frame | " + " | ".join(columns) + " |",
             "|---|---|---|" + "---|" * len(columns)]
    for kind, umax, px, cells in rows:
        lines.append(f"| {kind} | {umax:g} | {px:.2f} | " + " | ".join(
            f"{cells[c]['along']:.3f} / {cells[c]['epe']:.3f} (s{cells[c]['stride']})" for c in columns) + " |")
    lines += ["", "| method | mean \\|along - 1\\| | lowest / highest along | mean EPE / mean speed (%) | "
              "mean time (s) |", "|---|---|---|---|---|"]
    for c in columns:
        ms = [cells[c] for *_, cells in rows]
        along = [m["along"] for m in ms]
        lines.append(f"| {c} | {np.mean([abs(a - 1) for a in along]):.3f} | {min(along):.3f} / {max(along):.3f} | "
                     f"{100 * np.mean([m['rel'] for m in ms]):.1f} | {np.mean([m['seconds'] for m in ms]):.0f} |")
    if real:
        lines += ["", "**Navizence** (real white water, no truth; the stack of `bench_real_footage.py`, its water "
                  "polygon as MASK, its networks' window step): MF-RAFT at FRAME_STRIDE auto against mean(DIS, "
                  "Farneback) at that benchmark's stride 2, over the water where that mean exceeds 1.5 m/s.", "",
                  "| aim | stride chosen | MF-RAFT / mean(DIS, Farneback) | by tile phase: lowest-highest | "
                  "median speed over the water (m/s) |", "|---|---|---|---|---|"]
        for r in real:
            lines.append(f"| {r['target']:g} px | {r['stride']} | {r['ratio']:.3f} | {r['phase'][0]:.3f}-"
                         f"{r['phase'][1]:.3f} | {r['median']:.2f} |")
    write_keeping_reading(args.output, lines)  # the hand-written reading stays
    scenes.log(f"wrote {args.output}")


if __name__ == "__main__":
    main()
