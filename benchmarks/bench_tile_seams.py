"""Tile seams of the networks on real footage, measured against themselves (issue 16, item 3).

    /usr/bin/python3 benchmarks/bench_tile_seams.py [--tiles 128/32x1,128/32,192/64x1,192/64]

A network runs on tiles; if its reading depends on where a cell lies in its tile,
the velocity map has seams along the tile grid. Comparing with another method
mixes that with real differences between methods that vary along the river, so
this benchmark compares MF-RAFT with itself: the Navizence stack of
``bench_real_footage.py`` and a copy of it cropped by a quarter of the tile step
(the tile grid then falls that far further along the river) go through the same call, and the ratio
of the two speeds on the same ground cell, binned by the cell's column phase in
the first run's tile step, shows the seam with the river's own variation divided
out. A seam-free method gives 1.000 in every bin. Over the fast water (mean of DIS
and Farneback above 1.5 m/s), MF-RAFT at FRAME_STRIDE 2, one window every 10
frames (the real-footage table's MF-RAFT row), the plugin's defaults otherwise.
``TILE/OVERLAPxG``: G tile grids (``xG`` left out: the network's default, 2 grids half a
step apart with the windows dealt to them in turn; ``x1``: one grid, as before 2026-12-22).
A quarter step, not half: two grids half a step apart moved by half a step are the same two
grids again.

For each tile size the table also gives MF-RAFT's reading of an exact translation
at that window size (``bench_exact_motion.py``'s spectral and Navizence textures,
1.5 / 3 / 6 px per stride: the known answer is 1.000), because a larger tile also
changes what the network reads everywhere, and the median speed / mean(DIS,
Farneback) over the fast water. Writes ``benchmarks/results/tile_seams.md``;
outputs under ``benchmarks/_work/seams/`` (reused while the stack is the same).
"""

import argparse
import os
import platform
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.append(os.path.join(REPO, "scripts"))  # package_link: this checkout as the package riverflow
sys.path.insert(0, HERE)
WORK = os.path.join(REPO, "benchmarks", "_work", "seams")
RESULT = os.path.join(REPO, "benchmarks", "results", "tile_seams.md")
#: the second run's stack is cropped by this share of the tile step (columns)
SHIFT_OF_STEP = 0.25
FAST = 1.5
PHASE_BIN = 8


def shifted_stack(stack, shift):
    from osgeo import gdal

    out = os.path.join(WORK, f"shifted{shift}_" + os.path.basename(stack))
    if not os.path.exists(out):
        ds = gdal.Open(stack)
        gdal.Translate(out, ds, srcWin=[shift, 0, ds.RasterXSize - shift, ds.RasterYSize],
                       creationOptions=["COMPRESS=DEFLATE", "TILED=YES"])
    return out


def network_speed(stack, key, tile, overlap, grids=None, scale=0.0):
    from riverflow.engine.geotiff import read_velocity_raster
    from riverflow.engine.velocity.run import estimate_velocity
    import riverflow.models.flow_methods  # noqa: F401 (registers MF-RAFT with the engine)

    import bench_real_footage

    out = os.path.join(WORK, f"mfraft_{key}_t{tile}o{overlap}g{grids or 'default'}s{scale:g}.tif")
    if not os.path.exists(out):
        began = time.time()
        estimate_velocity(stack, "mf-raft", out, frame_stride=bench_real_footage.STRIDE, device="cpu",
                          window_step=bench_real_footage.WINDOW_STEP, tile_size=tile, tile_overlap=overlap,
                          tile_grids=grids, network_scale=scale)
        print(f"MF-RAFT tile {tile}/{overlap} x{grids or 'default'} on {os.path.basename(stack)}: "
              f"{time.time() - began:.0f} s", flush=True)
    return read_velocity_raster(out).speed


def phase_of_columns(width, tile, overlap):
    """Each column's phase in the tile step (-1 on the last tile, which is moved inwards)."""
    step = tile - overlap
    phase = np.full(width, -1)
    for start in range(0, width - tile, step):
        phase[start:start + step] = np.arange(step)
    return phase


def exact_motion_reading(tile, scale=0.0):
    """(lowest, highest) median reading of an exact translation by MF-RAFT on a ``tile`` px window, seen at
    NETWORK_SCALE ``scale`` (0: the engine's auto)."""
    import bench_exact_motion as exact
    from riverflow.engine.velocity import preprocess
    from riverflow.models.flow_methods import NetworkFlow
    from riverflow.models.inference import default_model_path

    exact.WINDOWS = tuple(sorted(set(exact.WINDOWS) | {tile}))
    images, _ = exact.scenes()
    net = NetworkFlow(default_model_path(), "cpu", 12, symmetries=4, scale=scale)
    n = net.sequence_length

    def run(frames, static):
        return net(preprocess.prepare_window(frames, None, True))
    readings = []
    for scene in exact.WINDOW_SCENES:
        if scene not in images:
            continue
        for d in exact.WINDOW_DISPLACEMENTS:
            flow = run(exact.to_grey(exact.move(images[scene], d, n, tile)), None)
            readings.append(float(np.median(np.hypot(flow[0], flow[1]) / d)))
    return min(readings), max(readings)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--tiles", default="128/32x1,128/32,192/64x1,192/64",
                   help="TILE_SIZE/TILE_OVERLAP[xGRIDS], comma separated (no xGRIDS: the network's default)")
    p.add_argument("--network-scale", type=float, default=0.0,
                   help="NETWORK_SCALE of every run (0: the engine's auto, 1.5 for the bundled weights; the rows "
                        "before 2026-12-22 ran at 1)")
    p.add_argument("--output", default=RESULT)
    args = p.parse_args(argv)
    from package_link import package_root

    sys.path.insert(0, package_root())
    import bench_real_footage

    stack, key, _, _ = bench_real_footage.prepare(bench_real_footage.VIDEO, 0.025, 0.05)
    os.makedirs(WORK, exist_ok=True)
    from riverflow.engine.geotiff import read_velocity_raster

    reference = np.mean([read_velocity_raster(bench_real_footage.run_method(label, stack, key)[0]).speed
                         for label in ("DIS", "Farneback")], axis=0)
    fast = np.isfinite(reference) & (reference > FAST)
    rows = []
    for spec in args.tiles.split(","):
        size, _, grids = spec.partition("x")
        tile, overlap = (int(v) for v in size.split("/"))
        grids = int(grids) if grids else None
        shift = int(round(SHIFT_OF_STEP * (tile - overlap)))
        first = network_speed(stack, key, tile, overlap, grids, args.network_scale)
        second = network_speed(shifted_stack(stack, shift), key + f"_shift{shift}", tile, overlap, grids,
                               args.network_scale)
        ratio = first[:, shift:] / second
        keep = fast[:, shift:] & np.isfinite(ratio)
        phase = phase_of_columns(first.shape[1], tile, overlap)[shift:]
        bins = []
        for k in range(0, tile - overlap, PHASE_BIN):
            cells = keep & ((phase >= k) & (phase < k + PHASE_BIN))[None, :]
            bins.append(float(np.median(ratio[cells])))
        low, high = exact_motion_reading(tile, args.network_scale)
        rows.append({"tile": tile, "overlap": overlap, "grids": grids, "shift": shift, "bins": bins,
                     "difference": float(np.median(np.abs(ratio[keep] - 1.0))),
                     "consensus": float(np.nanmedian(first[fast] / reference[fast])), "exact": (low, high)})
        print(rows[-1], flush=True)
    write_markdown(rows, args)


def _grids(r):
    return "2 (default)" if r["grids"] is None else str(r["grids"])


def write_markdown(rows, args):
    lines = ["# Tile seams of MF-RAFT on real footage, against itself", "",
             f"Command: `/usr/bin/python3 benchmarks/bench_tile_seams.py --tiles {args.tiles} --network-scale "
             f"{args.network_scale:g}` "
             f"({time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}); machine: {platform.machine()}, "
             f"{os.cpu_count()} CPU cores, no GPU.", "",
             "The Navizence stack and the same stack cropped by a quarter of the tile step (the tile grid that "
             "far further along the river), MF-RAFT on both at the real-footage benchmark's settings; per ground "
             "cell the ratio of the two speeds over the fast water, by the cell's column phase in the first run's "
             f"tile step (bins of {PHASE_BIN} px; the tile overlap is phases 0 to the overlap). A seam-free method "
             "reads 1.000 in every bin. Grids: 1 = one tile grid; 2 = two grids half a step apart, the windows "
             "dealt to them in turn and the maps averaged (the networks' default since 2026-12-22; each window "
             "still runs once). 'Exact translation': the reading of a known uniform motion on a window of the "
             "tile size (spectral and Navizence textures, 1.5 / 3 / 6 px per stride; 1.000 is right). Tile and "
             "overlap in stack px; the network sees them resampled by the NETWORK_SCALE of the command.", "",
             "| tile / overlap (px) | grids | shift (px) | ratio by phase: lowest-highest | median \\|difference\\| | "
             "speed / mean(DIS, Farneback) | exact translation read | cost per cell (tile area / step area) |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        cost = r["tile"] ** 2 / float((r["tile"] - r["overlap"]) ** 2)
        lines.append(f"| {r['tile']} / {r['overlap']} | {_grids(r)} | {r['shift']} | "
                     f"{min(r['bins']):.3f}-{max(r['bins']):.3f} | {100 * r['difference']:.1f} % | "
                     f"{r['consensus']:.3f} | {r['exact'][0]:.3f}-{r['exact'][1]:.3f} | {cost:.2f} |")
    lines += ["", "Ratio by phase, every bin:", ""]
    for r in rows:
        lines.append(f"- {r['tile']} / {r['overlap']}, grids {_grids(r)}: " + ", ".join(f"{b:.3f}" for b in r["bins"]))
    with open(args.output, "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")
    print("wrote", args.output)


if __name__ == "__main__":
    main()
