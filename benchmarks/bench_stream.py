"""The on-the-fly stream against the file-based chain: the same statistics (issue 21, item 1).

One command (QGIS not needed; the file side needs GDAL, the stream side does not)::

    OMP_NUM_THREADS=1 /usr/bin/python3 benchmarks/bench_stream.py [--worlds 30] [--points 12]

* file side: the recipe of the bundled weights (scripts/train_bundled_weights.py, stages a-b): one
  training survey per preset (seed FILE_SEED, with the recipe's randomisation), video -> georeferenced
  GeoTIFF stack -> FEM raster -> extract_patches (``--points`` per survey, 3 resolutions x 2 strides);
* stream side: ``engine.patches.synthetic.world_instances`` of the first ``--worlds`` training worlds
  of seed 0 (what ``models.stream`` trains on), without the loader's crops and augmentation (neither
  side has them here: both are applied the same way at training time).

Both: 6 frames of 96 px. Statistics over the valid pixels: target displacement percentiles (px per
stride), per preset; valid share; texture of the frames (grey mean and spread, gradient, Laplacian,
frame-to-frame change, nodata share). Writes benchmarks/results/stream.md and a side-by-side picture
benchmarks/results/stream_vs_files.png; data under benchmarks/_work/stream/ (git-ignored).
"""

import argparse
import json
import os
import platform
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(REPO, "scripts"))
import train_bundled_weights as recipe  # noqa: E402

WORK = os.path.join(REPO, "benchmarks", "_work", "stream")
RESULT = os.path.join(REPO, "benchmarks", "results", "stream.md")
PICTURE = os.path.join(REPO, "benchmarks", "results", "stream_vs_files.png")
#: a training seed of the recipe (its surveys are built again here, with today's engine)
FILE_SEED = 101
PERCENTILES = (1, 5, 50, 95, 99)


def log(msg):
    print(time.strftime("%H:%M:%S", time.gmtime()), msg, flush=True)


def file_instances(points):
    """Instances of one recipe survey per preset (built if missing), as dicts like the stream's."""
    import numpy as np

    from riverflow.engine.patches import dataset_format

    out = []
    for preset in recipe.PRESETS:
        name = f"train_{preset}_{FILE_SEED}"
        sdir = os.path.join(WORK, "surveys", name)
        stack = os.path.join(WORK, "stacks", name + ".tif")
        fem = os.path.join(WORK, "fem", name + ".tif")
        pdir = os.path.join(WORK, "patches", f"{name}_p{points}")
        for d in ("surveys", "stacks", "fem", "patches"):
            os.makedirs(os.path.join(WORK, d), exist_ok=True)
        began = time.time()
        recipe.make_survey(preset, FILE_SEED, sdir, recipe.randomisation(preset, FILE_SEED))
        if not os.path.exists(stack):
            recipe.georeference(sdir, stack)
        if not os.path.exists(fem):
            recipe.fem_raster(sdir, stack, fem)
        if not os.path.exists(os.path.join(pdir, "dataset.json")):
            recipe.patches(sdir, stack, fem, pdir, preset, FILE_SEED, points, name)
            log(f"{name}: file chain {time.time() - began:.0f} s")
        for row in dataset_format.read_index(pdir):
            inst = dataset_format.load_instance(pdir, row)
            out.append({"frames": inst["frames"], "flow": inst["flow"], "valid": inst["valid"],
                        "meta": {"preset": preset, "stride": int(row["stride"]),
                                 "resolution": float(row["resolution"])}})
    return out


def stream_instances(worlds):
    from riverflow.engine.patches.synthetic import InstanceSampling, world_instances
    from riverflow.models.stream import world_seed

    out, seconds = [], 0.0
    for c in range(worlds):
        began = time.time()
        out.extend(world_instances(world_seed(0, "train", c), InstanceSampling()))
        seconds += time.time() - began
    return out, seconds


def statistics(instances):
    import cv2
    import numpy as np

    disp, per_preset = [], {}
    tex = {k: [] for k in ("mean", "std", "gradient", "laplacian", "change", "nodata", "valid")}
    for inst in instances:
        v = inst["valid"] > 0
        tex["valid"].append(v.mean())
        f = inst["frames"].astype(np.float32)
        tex["nodata"].append(float((inst["frames"][0] == 0).mean()))
        if not v.any():
            continue
        d = np.hypot(inst["flow"][0], inst["flow"][1])[v]
        disp.append(d)
        per_preset.setdefault(inst["meta"]["preset"], []).append(d)
        f0 = f[0]
        gx = cv2.Sobel(f0, cv2.CV_32F, 1, 0, ksize=3) / 8.0
        gy = cv2.Sobel(f0, cv2.CV_32F, 0, 1, ksize=3) / 8.0
        lap = cv2.Laplacian(f0, cv2.CV_32F)
        inner = v.copy()
        inner[:2], inner[-2:], inner[:, :2], inner[:, -2:] = False, False, False, False
        if not inner.any():
            continue
        tex["mean"].append(f0[v].mean())
        tex["std"].append(f0[v].std())
        tex["gradient"].append(np.hypot(gx, gy)[inner].mean())
        tex["laplacian"].append(np.abs(lap)[inner].mean())
        tex["change"].append(np.abs(f[1] - f[0])[v].mean())
    d = np.concatenate(disp)
    return {"count": len(instances), "pixels": int(d.size),
            "percentiles": [float(np.percentile(d, q)) for q in PERCENTILES], "max": float(d.max()),
            "mean": float(d.mean()),
            "per_preset": {k: (float(np.median(np.concatenate(v))), float(np.percentile(np.concatenate(v), 95)),
                               len(v)) for k, v in sorted(per_preset.items())},
            "texture": {k: (float(np.median(v)), float(np.percentile(v, 10)), float(np.percentile(v, 90)))
                        for k, v in tex.items()}}


def picture(files, stream, path, count=8):
    import matplotlib

    matplotlib.use("Agg")
    import numpy as np
    from matplotlib.figure import Figure

    rng = np.random.default_rng(0)
    fig = Figure(figsize=(2.0 * count, 8.4), dpi=72)
    for row, (label, items) in enumerate((("file chain", files), ("stream", stream))):
        pick = rng.choice(len(items), size=count, replace=False)
        for i, k in enumerate(pick):
            inst = items[int(k)]
            ax = fig.add_subplot(4, count, row * 2 * count + i + 1)
            ax.imshow(inst["frames"][0], cmap="gray", vmin=0, vmax=255)
            ax.set_title(f"{label}: {inst['meta']['preset']}\nstride {inst['meta']['stride']}", fontsize=8)
            ax.axis("off")
            ax = fig.add_subplot(4, count, row * 2 * count + count + i + 1)
            mag = np.where(inst["valid"] > 0, np.hypot(*inst["flow"]), np.nan)
            ax.imshow(mag, cmap="viridis", vmin=0, vmax=6)
            step = 12
            yy, xx = np.mgrid[step // 2:mag.shape[0]:step, step // 2:mag.shape[1]:step]
            ax.quiver(xx, yy, inst["flow"][0][yy, xx], -inst["flow"][1][yy, xx], color="w", scale=40, width=0.01)
            ax.set_title("target |flow| 0-6 px", fontsize=7)
            ax.axis("off")
    fig.tight_layout()
    fig.savefig(path, format="png")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--worlds", type=int, default=30)
    p.add_argument("--points", type=int, default=12, help="target points per file-chain survey")
    args = p.parse_args(argv)
    recipe.import_package()
    import cv2

    cv2.setNumThreads(1)
    files = file_instances(args.points)
    log(f"file chain: {len(files)} instances")
    stream, seconds = stream_instances(args.worlds)
    log(f"stream: {len(stream)} instances in {seconds:.0f} s")
    a, b = statistics(files), statistics(stream)
    picture(files, stream, PICTURE)
    lines = ["# The synthetic stream against the file-based chain", "",
             f"Command: `OMP_NUM_THREADS=1 /usr/bin/python3 benchmarks/bench_stream.py --worlds {args.worlds} "
             f"--points {args.points}`  ",
             f"Machine: {platform.machine()}, {os.cpu_count()} CPU cores shared with other jobs, one thread. "
             f"Date: {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}", "",
             f"File chain: the bundled weights' recipe (video, georeferenced GeoTIFF stack, FEM raster, "
             f"extract_patches) on one training survey per preset (seed {FILE_SEED}, rebuilt today), "
             f"{args.points} points x 3 resolutions x 2 strides each. Stream: `engine.patches.synthetic."
             f"world_instances` of training worlds 0-{args.worlds - 1} of seed 0 (preset drawn per world), "
             "2 points x 3 resolutions x 2 strides each, in memory. Both 6 frames of 96 px, before the "
             "loader's crops and augmentation (applied alike to both at training time).", "",
             "## Target displacement over the valid pixels (px per stride)", "",
             "| data | instances | valid px | " + " | ".join(f"p{q}" for q in PERCENTILES) + " | max | mean |",
             "|---|---:|---:|" + "---:|" * (len(PERCENTILES) + 2)]
    for label, s in (("file chain", a), ("stream", b)):
        lines.append(f"| {label} | {s['count']} | {s['pixels']:,} | " + " | ".join(f"{x:.2f}" for x in s["percentiles"])
                     + f" | {s['max']:.1f} | {s['mean']:.2f} |")
    lines += ["", "Per preset: median / 95th percentile (px per stride), instances.", "",
              "| preset | file chain | stream |", "|---|---|---|"]
    for preset in recipe.PRESETS:
        cells = []
        for s in (a, b):
            v = s["per_preset"].get(preset)
            cells.append(f"{v[0]:.2f} / {v[1]:.2f} ({v[2]})" if v else "-")
        lines.append(f"| {preset} | {cells[0]} | {cells[1]} |")
    names = {"mean": "grey mean (water)", "std": "grey spread, std (water)",
             "gradient": "gradient magnitude, grey levels / px", "laplacian": "mean abs Laplacian",
             "change": "mean abs change frame 0 -> 1 (water)", "nodata": "nodata share of frame 0",
             "valid": "valid share"}
    lines += ["", "## Texture of frame 0 (per instance: median, 10th-90th percentile)", "",
              "| statistic | file chain | stream |", "|---|---|---|"]
    for key, name in names.items():
        x, y = a["texture"][key], b["texture"][key]
        lines.append(f"| {name} | {x[0]:.3g} ({x[1]:.3g}-{x[2]:.3g}) | {y[0]:.3g} ({y[1]:.3g}-{y[2]:.3g}) |")
    lines += ["", f"Stream cost here: {seconds / max(len(stream), 1):.2f} s per instance on one shared core "
              f"({seconds / max(args.worlds, 1):.1f} s per world of 12).", "",
              "Picture: `benchmarks/results/stream_vs_files.png` (frame 0 and the target magnitude with its "
              "vectors, 8 random instances of each).", ""]
    with open(RESULT, "w", encoding="utf-8") as f:
        f.write("\n".join(lines))
    with open(os.path.join(WORK, "stats.json"), "w", encoding="utf-8") as f:
        json.dump({"files": a, "stream": b, "stream_seconds": seconds}, f, indent=1)
    log(f"wrote {RESULT}")


if __name__ == "__main__":
    sys.exit(main())
