"""Held-out evaluation of the bundled MF-RAFT weights (issue 5, item 5; paper Tables 3-4).

One command (QGIS not needed)::

    /usr/bin/python3 benchmarks/bench_heldout.py [--seeds 301] [--strides 5] [--methods ...]

    # other weights (e.g. from riverflow:trainmodel) in place of the bundled ones, own table:
    /usr/bin/python3 benchmarks/bench_heldout.py --weights mine.safetensors \
        [--two-frame-weights mine2.safetensors] --output /tmp/mine.md

For every survey preset, synthetic surveys with seeds never used in training
or validation (HELDOUT_SEEDS; the recipe scripts/train_bundled_weights.py uses
101-106 and 201) at the preset's own look (no domain randomisation), the same
clip size as the training data, are pushed through the engine:
``georeference_video`` -> frame stack, the FEM mesh -> raster on the stack grid,
``engine.velocity.run.estimate_velocity`` with MF-RAFT (bundled weights), RAFT
(2 frames, models/raft2_baseline.safetensors), DIS, Farneback and LSPIV, and
``engine.validation.compare.compare_rasters`` against the TRUE field
(true_velocity.tif) and against the FEM reference, over the water cells the
camera sees (the stack's nodata, cells outside the view, gives nodata). Writes
benchmarks/results/heldout.md; generated data under benchmarks/_work/heldout/
(git-ignored). Every stage skips work whose outputs exist; the network outputs
are keyed by the weights file's digest and every output by the stack's, so new
weights or a new stack are evaluated anew.
"""

import argparse
import hashlib
import json
import math
import os
import platform
import shlex
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(REPO, "scripts"))
import train_bundled_weights as recipe  # noqa: E402  (presets, clip size, chain functions)
from markdown_results import write_keeping_reading  # noqa: E402

WORK = os.path.join(REPO, "benchmarks", "_work", "heldout")
RESULT = os.path.join(REPO, "benchmarks", "results", "heldout.md")
HELDOUT_SEEDS = (301,)
#: GSD of the held-out clips of the big presets (middle of the training range recipe.GSD_RANGE)
HELDOUT_GSD = 0.033
#: 30 frames: one 6-frame MF-RAFT window at stride 5 spans frames 0-25, the very frames the pairwise
#: methods (5 windows of 2 frames) see; the small preset: 16 frames at 10 fps (stride 3)
HELDOUT_DURATION = 1.0
SMALL_DURATION = 1.6
#: classical methods: one tile over the whole held-out grid (about 760 x 670 cells), no tile seams
TILE_SIZE = 800
#: networks: the engine's own tiles (TILE_SIZE 0, TILE_OVERLAP -1: the network sees 128 px tiles, 32 px
#: overlap, at the trained patch scale: 85 / 21 stack px at NETWORK_SCALE 1.5, 128 / 32 at 1). On one 800 px
#: tile the all-pairs correlation offers matches far beyond any training displacement and the two-frame
#: network put 1 % of the cells above 16 m/s. --network-tile SIZE/OVERLAP gives others (stack px).
NETWORK_TILE = None
NETWORK_OVERLAP = None
BUNDLED = os.path.join(REPO, "models", "mfraft_bundled.safetensors")
RAFT2 = os.path.join(REPO, "models", "raft2_baseline.safetensors")
#: --weights / --two-frame-weights: bundled path -> the file evaluated in its place
WEIGHTS_IN_USE = {}
#: label -> (engine method, weights, preprocessing (background, contrast), orientation-averaging passes,
#: other engine settings)
METHODS = {
    # the networks with the plugin's defaults for them: SUBTRACT_BACKGROUND auto (weights trained on raw
    # frames see raw frames on these clips, whose pattern travels under 48 px; on --duration 4 clips the
    # median is removed weighted by the local motion, which the "(median background)" row, the median
    # removed everywhere, approximates; weights trained with the median removed get it removed
    # everywhere), contrast normalisation,
    # every window one stride apart with the 4 orientations spread over the windows, and the toolbox's
    # default self-supervised adaptation (ADAPTATION_STEPS -1) or none
    "MF-RAFT (adapted)": ("mf-raft", BUNDLED, ("auto", True), 4, {"adaptation_steps": -1}),
    "MF-RAFT": ("mf-raft", BUNDLED, ("auto", True), 4, {}),
    # adaptation forced (auto does not adapt the bundled weights at their NETWORK_SCALE 1.5): what the
    # self-supervised loss does to them
    "MF-RAFT (adapted 60 steps)": ("mf-raft", BUNDLED, ("auto", True), 4, {"adaptation_steps": 60}),
    "MF-RAFT (1 pass)": ("mf-raft", BUNDLED, ("auto", True), 1, {}),
    # SUBTRACT_BACKGROUND none whatever the weights ask for (raw frames to weights trained on them or not)
    "MF-RAFT (no background)": ("mf-raft", BUNDLED, ("none", True), 4, {}),
    # the network on the stack's own pixels (NETWORK_SCALE 1), the default before 2026-12-22
    "MF-RAFT (scale 1)": ("mf-raft", BUNDLED, ("auto", True), 4, {"network_scale": 1.0}),
    "RAFT 2-frame (adapted)": ("raft", RAFT2, ("none", True), 4, {"adaptation_steps": -1}),
    "RAFT 2-frame (1 pass)": ("raft", RAFT2, ("none", True), 1, {}),
    "MF-RAFT (median background)": ("mf-raft", BUNDLED, ("median", True), 4, {}),
    "DIS": ("dis", None, ("median", True), 1, {}),
    "Farneback": ("farneback", None, ("median", True), 1, {}),
    "LSPIV": ("lspiv", None, ("median", True), 1, {}),
    # the classical methods on the raw frames the networks see (on 30-frame clips the temporal median
    # still holds part of the moving pattern, so the default background subtraction can hurt them)
    "DIS (raw frames)": ("dis", None, ("none", False), 1, {}),
    "Farneback (raw frames)": ("farneback", None, ("none", False), 1, {}),
}
#: "MF-RAFT (median background)" is left out: the weights were trained on raw frames, and on the
#: background-subtracted, contrast-normalised frames 1 % of the moderate survey's cells came out above
#: 17 m/s (compare_rasters refuses such a raster)
DEFAULT_METHODS = ("MF-RAFT (adapted)", "MF-RAFT", "DIS", "Farneback", "LSPIV")
#: the velocity engine's network defaults changed (w1: every window, orientations spread over the windows;
#: w2: two tile grids with the windows dealt to them in turn; w3: NETWORK_SCALE auto, the shipped weights see
#: the tiles at 1.5 x): outputs cached under an older key are not reused
ENGINE_TAG = "w3"
#: the rule of ADAPTATION_STEPS -1 changed (auto adapts only where the pattern travels 16 px or more over
#: the stack, engine/velocity/run.py; a3: and not at all for weights run at a NETWORK_SCALE other than 1):
#: adapted outputs cached before it are not reused
ADAPTATION_TAG = "a3"


def log(msg):
    print(time.strftime("%H:%M:%S", time.gmtime()), msg, flush=True)


def digest(path):
    """SHA-256 (12 hex) of the tensor bytes of a safetensors file: the metadata (creation time) left out."""
    import struct

    h = hashlib.sha256()
    with open(path, "rb") as f:
        (n,) = struct.unpack("<Q", f.read(8))
        f.seek(8 + n)
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()[:12]


#: --duration: clip length of the big presets (s); the small preset's is scaled by the same factor
DURATION = {"value": HELDOUT_DURATION}
#: --bed-visibility: every preset's bed_visibility replaced (None: the preset's own). The same survey with
#: the bed made invisible (0) is the diagnosis of how much of a method's error the static bed causes: the
#: seed draws the same river, flow, tracers and camera, only the bed's share of each frame changes
BED_VISIBILITY = {"value": None}


def overrides(preset):
    scale = DURATION["value"] / HELDOUT_DURATION
    bed = {} if BED_VISIBILITY["value"] is None else {"bed_visibility": BED_VISIBILITY["value"]}
    if preset == "small":
        return {"duration": SMALL_DURATION * scale, **bed}
    return {"image_width": recipe.CLIP["image_width"], "image_height": recipe.CLIP["image_height"],
            "duration": DURATION["value"], "gsd": HELDOUT_GSD, **bed}


def survey_name(preset, seed):
    """Clips of another length are other surveys (their own folders and cached outputs)."""
    suffix = "" if DURATION["value"] == HELDOUT_DURATION else f"_d{DURATION['value']:g}"
    if BED_VISIBILITY["value"] is not None:
        suffix += f"_bed{BED_VISIBILITY['value']:g}"
    return f"heldout_{preset}_{seed}{suffix}"


def water_mask(survey_dir, grid):
    from riverflow.engine.patches.sampling import target_mask

    water, boulders = recipe.read_areas(os.path.join(survey_dir, "areas.gpkg"))
    return target_mask(water, boulders or None, grid)


def prepare(preset, seed):
    name = survey_name(preset, seed)
    sdir = os.path.join(WORK, "surveys", name)
    stack = os.path.join(WORK, "stacks", name + ".tif")
    fem = os.path.join(WORK, "fem", name + ".tif")
    for d in ("surveys", "stacks", "fem", "velocity"):
        os.makedirs(os.path.join(WORK, d), exist_ok=True)
    if recipe.make_survey(preset, seed, sdir, overrides(preset)):
        log(f"{name}: survey written")
    if os.path.exists(stack) and not declares_nodata(stack):
        # stacks cached before frame stacks declared nodata 0: their cells outside the camera view read as
        # black data, and every method returned velocities there (the networks up to 2 m/s of nonsense)
        log(f"{name}: cached stack declares no nodata; georeferencing it again")
        os.remove(stack)
        if os.path.exists(fem):
            os.remove(fem)
    if not os.path.exists(stack):
        recipe.georeference(sdir, stack)
        log(f"{name}: georeferenced")
    if not os.path.exists(fem):
        recipe.fem_raster(sdir, stack, fem)
    return name, sdir, stack, fem


def declares_nodata(stack):
    from osgeo import gdal

    ds = gdal.Open(stack)
    return ds is not None and ds.GetRasterBand(1).GetNoDataValue() is not None


def weights_tag(method):
    """``_w<digest>`` of the bundled weights a network row of ``method`` runs, else '': benchmarks that key
    their outputs by row label add it, so that new bundled weights are run anew."""
    if method not in ("mf-raft", "raft"):
        return ""
    from riverflow.models.inference import default_model_path, default_two_frame_model_path

    return "_w" + digest(default_model_path() if method == "mf-raft" else default_two_frame_model_path())


def file_digest(path):
    """SHA-256 (12 hex) of a whole file: velocity outputs are keyed by the stack they came from."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()[:12]


def strides_for(preset, strides):
    # the small preset runs at 10 fps: its stride in frames is smaller for the same time step
    return tuple(max(1, round(s * 0.6)) for s in strides) if preset == "small" else strides


def run_method(label, name, sdir, stack, stack_digest, stride, mask):
    from riverflow.engine.velocity.run import estimate_velocity
    import riverflow.models.flow_methods  # noqa: F401 (registers MF-RAFT and RAFT with the engine)

    method, weights, (background, contrast), passes, extra = METHODS[label]
    weights = WEIGHTS_IN_USE.get(weights, weights)
    # every setting in the cache key: a changed setting is recomputed, never read from an older run
    key = f"{method}_bg{background}_c{int(bool(contrast))}_stack{stack_digest}"
    if weights:
        if not os.path.exists(weights):
            return None, None
        key += "_" + digest(weights) + (f"_t{NETWORK_TILE}o{NETWORK_OVERLAP}" if NETWORK_TILE else "_tauto")
        key += f"_p{passes}_{ENGINE_TAG}"
        key += "".join(f"_{k[:5]}{v}" for k, v in sorted(extra.items()))
        if "adaptation_steps" in extra:
            key += "_" + ADAPTATION_TAG
    out = os.path.join(WORK, "velocity", f"{name}_s{stride}_{key}.tif")
    seconds = None
    timing = out + ".json"
    if not os.path.exists(out):
        began = time.time()
        estimate_velocity(stack, method, out, model_path=weights, frame_stride=stride,
                          sequence_length=recipe.SEQUENCE_LENGTH if method == "mf-raft" else None,
                          mask=mask, device="cpu", background=background, contrast=contrast,
                          tile_size=NETWORK_TILE if weights else TILE_SIZE,
                          tile_overlap=NETWORK_OVERLAP if weights else 64, symmetries=passes, **extra)
        seconds = time.time() - began
        with open(timing, "w", encoding="utf-8") as f:
            json.dump({"seconds": seconds}, f)
        log(f"{name} stride {stride} {label}: {seconds:.0f} s")
    elif os.path.exists(timing):
        with open(timing, encoding="utf-8") as f:
            seconds = json.load(f)["seconds"]
    return out, seconds


def along_ratio(pred, ref):
    """Median along-flow speed / reference speed over the faster 70 % of the reference's water cells."""
    import numpy as np

    from riverflow.engine.geotiff import read_velocity_raster

    p, r = read_velocity_raster(pred), read_velocity_raster(ref)
    h, w = min(p.u.shape[0], r.u.shape[0]), min(p.u.shape[1], r.u.shape[1])
    pu, pv, ru, rv = p.u[:h, :w], p.v[:h, :w], r.u[:h, :w], r.v[:h, :w]
    ok = np.isfinite(pu) & np.isfinite(pv) & np.isfinite(ru) & np.isfinite(rv)
    speed = np.hypot(ru[ok], rv[ok])
    fast = speed > np.percentile(speed, 30)
    along = (pu[ok] * ru[ok] + pv[ok] * rv[ok])[fast] / speed[fast] ** 2
    return float(np.median(along))


def compare(pred, ref):
    from riverflow.engine.validation.compare import compare_rasters

    c = compare_rasters(pred, ref)
    f = c.full
    return {"along": along_ratio(pred, ref),"count": f.count, "epe_ms": f.epe_mean, "aae11": f.aae11_mean, "angle": f.angle_mean, "mape": f.mape,
            "rmse": f.rmse, "epe_px": f.epe_px_mean, "fl": f.fl_pct,
            "filtered": {"epe_ms": c.filtered.epe_mean, "aae11": c.filtered.aae11_mean,
                         "angle": c.filtered.angle_mean, "mape": c.filtered.mape, "rmse": c.filtered.rmse}}


def fmt(x, d=3):
    return "n/a" if x is None or (isinstance(x, float) and not math.isfinite(x)) else f"{x:.{d}f}"


def main(argv=None):
    global NETWORK_TILE, NETWORK_OVERLAP
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--seeds", default=",".join(map(str, HELDOUT_SEEDS)))
    p.add_argument("--strides", default="3,5", help="frame strides of the 30 fps presets (small: x0.6)")
    p.add_argument("--presets", default=",".join(recipe.PRESETS))
    p.add_argument("--methods", default=",".join(DEFAULT_METHODS),
                   help="comma separated labels of " + "; ".join(METHODS))
    p.add_argument("--weights", default=None, help="MF-RAFT weights to evaluate instead of the bundled ones")
    p.add_argument("--two-frame-weights", default=None, help="two-frame weights instead of the bundled baseline")
    p.add_argument("--output", default=RESULT, help="the markdown table to write (default %(default)s)")
    p.add_argument("--duration", type=float, default=HELDOUT_DURATION,
                   help="clip length of the 30 fps presets in seconds (the small preset's scaled alike); longer "
                        "clips give the temporal background more of the moving pattern to average out")
    p.add_argument("--network-tile", default=None, metavar="SIZE/OVERLAP",
                   help="the networks' TILE_SIZE and TILE_OVERLAP in stack px (default: the engine's, "
                        "the plugin's for the bundled weights)")
    p.add_argument("--bed-visibility", type=float, default=None, metavar="V",
                   help="every preset's bed visibility replaced by V (0..1; 0: the bed invisible, the same "
                        "surveys otherwise), to measure what the static bed costs each method")
    args = p.parse_args(argv)
    if args.bed_visibility is not None and not 0.0 <= args.bed_visibility <= 1.0:
        p.error(f"--bed-visibility must lie in 0..1, got {args.bed_visibility}")
    DURATION["value"] = args.duration
    BED_VISIBILITY["value"] = args.bed_visibility
    if args.network_tile:
        NETWORK_TILE, NETWORK_OVERLAP = (int(v) for v in args.network_tile.split("/"))
    for bundled, given in ((BUNDLED, args.weights), (RAFT2, args.two_frame_weights)):
        if given:
            if not os.path.isfile(given):
                p.error(f"weights file not found: {given}")
            WEIGHTS_IN_USE[bundled] = os.path.abspath(given)
    recipe.import_package()
    seeds = [int(s) for s in args.seeds.split(",")]
    strides = tuple(int(s) for s in args.strides.split(","))
    labels = [m.strip() for m in args.methods.split(",") if m.strip()]
    assert not set(seeds) & set(recipe.TRAIN_SEEDS + recipe.VAL_SEEDS), "held-out seeds were used in training"
    rows = []
    for preset in args.presets.split(","):
        for seed in seeds:
            name, sdir, stack, fem = prepare(preset, seed)
            with open(os.path.join(sdir, "survey.json"), encoding="utf-8") as f:
                s = json.load(f)
            from riverflow.engine.geotiff import read_grid

            grid = read_grid(stack)
            mask = water_mask(sdir, grid)
            stack_digest = file_digest(stack)
            for stride in strides_for(preset, strides):
                for label in labels:
                    pred, seconds = run_method(label, name, sdir, stack, stack_digest, stride, mask)
                    if pred is None:
                        log(f"{label}: weights missing, skipped")
                        continue
                    rows.append({"preset": preset, "seed": seed, "stride": stride, "method": label,
                                 "resolution": grid.res, "mean_speed": s["flow"]["mean_speed"],
                                 "fps": s["fps"], "seconds": seconds,
                                 "truth": compare(pred, os.path.join(sdir, "true_velocity.tif")),
                                 "fem": compare(pred, fem)})
    # the bundled weights' results.json is never overwritten by a run on other weights
    results = f"results_{digest(args.weights or args.two_frame_weights)}.json" if WEIGHTS_IN_USE else "results.json"
    if args.duration != HELDOUT_DURATION:
        results = results.replace(".json", f"_d{args.duration:g}.json")
    if args.bed_visibility is not None:
        results = results.replace(".json", f"_bed{args.bed_visibility:g}.json")
    with open(os.path.join(WORK, results), "w", encoding="utf-8") as f:
        json.dump(rows, f, indent=1)
    write_markdown(rows, seeds, strides, labels, args.output, sys.argv[1:] if argv is None else argv)
    log(f"wrote {args.output}")


def write_markdown(rows, seeds, strides, labels, output=RESULT, command=()):
    """``command``: the options the benchmark was run with, as typed (its command line)."""
    weights = {}
    for path in (BUNDLED, RAFT2):
        path = WEIGHTS_IN_USE.get(path, path)
        if os.path.exists(path):
            weights[os.path.basename(path)] = digest(path)
    title = "the bundled MF-RAFT weights" if not WEIGHTS_IN_USE else "MF-RAFT weights given on the command line"
    lines = [f"# Held-out evaluation of {title}", "",
             "Command: `/usr/bin/python3 benchmarks/bench_heldout.py"
             + "".join(" " + shlex.quote(a) for a in command) + "` "
             f"(seeds {', '.join(map(str, seeds))}; strides {', '.join(map(str, strides))} at 30 fps, "
             "x0.6 for the 10 fps `small` preset).", "",
             f"Machine: {platform.machine()} {platform.system()}, {os.cpu_count()} CPU cores (shared), no GPU. "
             f"Weights: " + ", ".join(f"`{k}` tensors sha256 {v}..." for k, v in weights.items()) + ".", "",
             "Surveys: `engine.synthetic` presets at their own look (no domain randomisation), seeds never used in "
             f"training (train 101-106, validation 201), {recipe.CLIP['image_width']} x "
             f"{recipe.CLIP['image_height']} px at {HELDOUT_GSD} m/px GSD, {DURATION['value']:g} s at 30 fps "
             f"(`small`: 256 x 160 px, {SMALL_DURATION * DURATION['value'] / HELDOUT_DURATION:g} s at 10 fps)"
             + ("" if BED_VISIBILITY["value"] is None else
                f", every preset's bed visibility set to {BED_VISIBILITY['value']:g} (the same surveys otherwise)")
             + "; georeferenced with "
             "`engine.georeference.run.georeference_video` on the survey's recommended grid; velocity with "
             "`engine.velocity.run.estimate_velocity` (networks on the engine's tiles: the network sees 128 px with 32 px "
             "overlap, at NETWORK_SCALE auto 1.5 for the bundled weights (85 stack px resampled, the flow area-averaged "
             "back) or 1 in the '(scale 1)' rows; the others on one tile; MF-RAFT: 6-frame windows starting one stride apart, each run in one of its 4 mirror "
             "orientations in turn and the orientations averaged over the windows (the default), or one pass; "
             "'(adapted)': after the toolbox's default self-supervised adaptation to the stack (ADAPTATION_STEPS "
             "-1); RAFT, DIS, Farneback, LSPIV: pair windows one stride apart, median over the windows; every "
             "method with the plugin's defaults: "
             "the networks on raw gray frames, as trained, DIS, Farneback and LSPIV after the temporal-median background "
             "subtraction, all with contrast normalisation; the 'raw frames' rows: no subtraction, no normalisation); "
             "metrics from `engine.validation.compare.compare_rasters` over every water cell (boulders "
             "excluded) valid in both rasters: cells outside the camera view are the stack's nodata and "
             "give no velocity.", "",
             "Columns: EPE_phys = mean end-point error in m/s (Eq. 9-10); AAE = Eq. 11 on pixel displacements "
             "per stride (the +1 terms damp it at small displacements); Angle = the plain angle between the "
             "flow directions (deg); MAPE = mean absolute percentage error of the speed; RMSE of the speed "
             "(m/s); EPE/mean = EPE_phys divided by the survey's mean surface speed (the aim is < 10 %); "
             "along-flow speed ratio = median over the faster 70 % of the cells of the method's velocity "
             "projected on the reference direction, divided by the reference speed. Time: CPU wall time of the "
             "velocity step (adaptation included).", ""]
    # several seeds: a Seed column tells their rows apart
    several = len(seeds) > 1
    seed_head, seed_rule = ("Seed | ", "---|") if several else ("", "")

    def seed_cell(r):
        return f"{r['seed']} | " if several else ""

    for ref, title in (("truth", "against the TRUE field (true_velocity.tif)"),
                       ("fem", "against the FEM reference (mesh.slf rasterised on the stack grid)")):
        lines += [f"## All water cells, {title}", "",
                  f"| Preset | {seed_head}Stride | Method | EPE_phys (m/s) | EPE/mean (%) | along-flow speed ratio | "
                  "AAE Eq. 11 (deg) | Angle (deg) | MAPE (%) | RMSE (m/s) | EPE (px) | FL (%) | Cells | Time (s) |",
                  f"|---|{seed_rule}---|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for r in rows:
            m = r[ref]
            lines.append(f"| {r['preset']} | {seed_cell(r)}{r['stride']} | {r['method']} | {fmt(m['epe_ms'])} | "
                         f"{fmt(100 * m['epe_ms'] / r['mean_speed'], 1)} | {fmt(m.get('along'), 3)} | "
                         f"{fmt(m['aae11'], 2)} | "
                         f"{fmt(m['angle'], 2)} | {fmt(m['mape'], 1)} | {fmt(m['rmse'])} | {fmt(m['epe_px'], 2)} | "
                         f"{fmt(m['fl'], 1)} | {m['count']} | {fmt(r['seconds'], 0)} |")
        lines.append("")
    lines += ["## Slowest 15 % of reference speeds removed, against the TRUE field", "",
              f"| Preset | {seed_head}Stride | Method | EPE_phys (m/s) | AAE Eq. 11 (deg) | Angle (deg) | MAPE (%) | "
              "RMSE (m/s) |",
              f"|---|{seed_rule}---|---|---|---|---|---|---|"]
    for r in rows:
        m = r["truth"]["filtered"]
        lines.append(f"| {r['preset']} | {seed_cell(r)}{r['stride']} | {r['method']} | {fmt(m['epe_ms'])} | "
                     f"{fmt(m['aae11'], 2)} |"
                     f" {fmt(m['angle'], 2)} | {fmt(m['mape'], 1)} | {fmt(m['rmse'])} |")
    lines.append("")
    lines += aims(rows)
    lines += summary(rows, labels)
    os.makedirs(os.path.dirname(os.path.abspath(output)), exist_ok=True)
    write_keeping_reading(output, lines)  # a reading written by hand below the tables stays


def summary(rows, labels):
    """Per method, over every preset, seed and stride run: the along-flow ratio's spread and mean error
    against the TRUE field, and the mean EPE_phys."""
    import numpy as np

    out = ["## Summary over the cases, against the TRUE field", "",
           "| Method | cases | mean \\|along - 1\\| | along within 0.97-1.03 | lowest / highest along | "
           "mean EPE_phys (m/s) | mean EPE/mean speed (%) |", "|---|---|---|---|---|---|---|"]
    for label in labels:
        mine = [r for r in rows if r["method"] == label and r["truth"].get("along") is not None]
        if not mine:
            continue
        along = np.array([r["truth"]["along"] for r in mine])
        epe = [r["truth"]["epe_ms"] for r in mine]
        rel = [100 * r["truth"]["epe_ms"] / r["mean_speed"] for r in mine]
        out.append(f"| {label} | {len(mine)} | {np.mean(np.abs(along - 1)):.3f} | "
                   f"{int(np.sum((along >= 0.97) & (along <= 1.03)))} | {along.min():.3f} / {along.max():.3f} | "
                   f"{np.mean(epe):.4f} | {np.mean(rel):.1f} |")
    return out + [""]


def aims(rows):
    """The aims of issue 16, per preset, seed and stride, against the TRUE field: of the adapted MF-RAFT
    rows, or of the plain MF-RAFT rows (the toolbox's default for the bundled weights, whose auto
    adaptation declines at their NETWORK_SCALE) where no adapted rows were run."""
    judged = "MF-RAFT (adapted)" if any(r["method"] == "MF-RAFT (adapted)" for r in rows) else "MF-RAFT"
    out = ["## Aims (issue 16), per preset and stride, against the TRUE field", "",
           f"| Preset | Seed | Stride | {judged} along-flow ratio | within 0.97-1.03 | EPE below DIS | below "
           "Farneback | below both | below unadapted MF-RAFT | time / unadapted |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    keys = sorted({(r["preset"], r["seed"], r["stride"]) for r in rows}, key=lambda k: (rows and k))
    yes = {True: "yes", False: "**no**", None: "n/a"}
    both = cases = inside = 0
    for preset, seed, stride in keys:
        by = {r["method"]: r for r in rows if (r["preset"], r["seed"], r["stride"]) == (preset, seed, stride)}
        mf = by.get(judged)
        if mf is None:
            continue
        t = mf["truth"]

        def better(label):
            return None if label not in by else t["epe_ms"] < by[label]["truth"]["epe_ms"]

        ratio = t.get("along")
        within = None if ratio is None else 0.97 <= ratio <= 1.03
        two = None if better("DIS") is None or better("Farneback") is None else better("DIS") and better("Farneback")
        cases += 1
        both += bool(two)
        inside += bool(within)
        plain = by.get("MF-RAFT") if judged != "MF-RAFT" else None
        slower = (fmt(mf["seconds"] / plain["seconds"], 2) if plain and mf.get("seconds") and plain.get("seconds")
                  else "n/a")
        out.append(f"| {preset} | {seed} | {stride} | {fmt(ratio, 3)} | {yes[within]} | {yes[better('DIS')]} | "
                   f"{yes[better('Farneback')]} | {yes[two]} | {yes[better('MF-RAFT') if plain else None]} | "
                   f"{slower} |")
    out += ["", f"{judged}: along-flow ratio within 0.97-1.03 in {inside} of {cases} cases (aim: all); EPE below "
            f"both DIS and Farneback in {both} of {cases} cases (aim: 8 of 10).", ""]
    return out


if __name__ == "__main__":
    main()
