#!/usr/bin/env python3
"""Known-answer motion: how each method reads a texture that moves by an exact displacement.

    python3 benchmarks/bench_exact_motion.py [--weights candidate.safetensors] [--iterations 24,40]
                                             [--scales 0.5,1,2] [--output results/exact_motion.md]
    python3 benchmarks/bench_exact_motion.py --realisations 5   # results/exact_motion_realisations.md

Scenes, none drawn by the exact-motion training generator (``models/exact_motion.py``) so that weights
fine-tuned on it are judged on textures they never saw:

* ``spectral``: Gaussian-spectrum noise (correlation length 4 px),
* ``spots``: 300 Gaussian spots of 2 px radius on a 192 px square (sparse tracers),
* ``navizence``: a water crop of the real clip in ``../shared/data/real/navizence`` (real surface
  texture; the clip's own motion plays no part: one frame is moved by the exact displacement),
* ``spectral + bed``: the spectral surface over a static bed texture at visibility 0.3 (the truth
  is the surface's motion; the bed does not move).

Every scene moves uniformly by 0.5, 1.5, 3 and 6 px per stride at 17 degrees from the image x axis
over the networks' sequence length (6 frames); frames are produced by cubic resampling of a larger
image (no wrap-around). The methods run as the plugin runs them on one 128 px tile (the networks'
tile): contrast normalisation, the networks on raw frames with 4 orientation passes averaged, DIS and
Farneback with the static layer removed exactly (the ideal temporal background; on a pure
translation a median over these few frames would keep part of the texture and bias them). Reported: the median speed over the tile divided by the
true displacement, and the same over the tile's outer 16 px ring against its inner 64 px (the cause
of tile seams: a network that reads differently near a tile's edge).

A second table reads the same motion (spectral and navizence textures, 1.5 / 3 / 6 px) on windows of
64, 96, 128 and 192 px for every network: a network's reading of a translation must not depend on
the size of the window it is given. (The bundled weights, trained on 64 px crops, read about 1.0 at
64 px and 1.12-1.20 at the 128 px the engine runs them at: the cause of their speed bias.)

With ``--realisations N`` it writes only the first table, over N draws of the synthetic textures
(the spread that one draw leaves in a cell; the Navizence crop is one fixed texture).

With ``--scales``, a third table reads the Navizence texture resampled by each factor (as a camera at
another height would see the same river), on one tile: a network's reading must not depend on the
texture's scale in pixels either. ``--iterations`` adds the bundled weights at other update-step counts.
"""

import argparse
import math
import os
import shlex
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.append(os.path.join(REPO, "scripts"))  # package_link: this checkout as the package riverflow
RESULT = os.path.join(HERE, "results", "exact_motion.md")
REALISATIONS_RESULT = os.path.join(HERE, "results", "exact_motion_realisations.md")
CLIP = os.path.join(os.path.dirname(REPO), "shared", "data", "real", "navizence", "navizence_uav_30m.mp4")
DISPLACEMENTS = (0.5, 1.5, 3.0, 6.0)
ANGLE = math.radians(17.0)
TILE = 128
RING = 16
#: window sizes of the size table (px) and the scenes / displacements read there
WINDOWS = (64, 96, 128, 192)
WINDOW_SCENES = ("spectral", "navizence")
WINDOW_DISPLACEMENTS = (1.5, 3.0, 6.0)
#: the scale table (--scales): the Navizence crop resampled by each factor, then moved by these
SCALE_DISPLACEMENTS = (1.5, 3.0, 6.0)


def spectral(rng, size, length=4.0):
    f = rng.standard_normal((size, size)) + 1j * rng.standard_normal((size, size))
    k = np.hypot(np.fft.fftfreq(size)[:, None], np.fft.fftfreq(size)[None])
    img = np.fft.ifft2(f * np.exp(-(k * length) ** 2) * (k > 0)).real
    return (img - img.mean()) / img.std()


def spots(rng, size, count=None, radius=2.0):
    count = count or int(300 * (size / 192.0) ** 2)
    img = np.zeros((size, size))
    yy, xx = np.mgrid[:size, :size]
    for _ in range(count):
        cy, cx = rng.uniform(0, size, 2)
        img += np.exp(-((xx - cx) ** 2 + (yy - cy) ** 2) / (2 * radius * radius))
    return (img - img.mean()) / img.std()


def navizence(size):
    import cv2

    cap = cv2.VideoCapture(CLIP)
    ok, frame = cap.read()
    cap.release()
    if not ok:
        return None
    gray = cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY).astype(np.float64)
    h, w = gray.shape
    # the river fills the middle of this clip's frames; the crop avoids banks and the frame border
    r0, c0 = h // 2 - size // 2, w // 2 - size // 2
    img = gray[r0:r0 + size, c0:c0 + size]
    return (img - img.mean()) / img.std()


def rescaled(image, factor, size=300):
    """``image`` resampled by ``factor`` (area averaging down, cubic up), centre ``size`` px, unit variance:
    the same river texture as a camera at another height (or another RESOLUTION) would show it."""
    import cv2

    interp = cv2.INTER_AREA if factor < 1 else cv2.INTER_CUBIC
    img = cv2.resize(image.astype(np.float32), None, fx=factor, fy=factor, interpolation=interp)
    c = (img.shape[0] - size) // 2
    img = img[c:c + size, c:c + size].astype(np.float64)
    return (img - img.mean()) / img.std()


def move(image, d, n, tile=TILE):
    """Frames k = 0..n-1 of ``image`` moved by k d (px) at ANGLE, cropped to ``tile`` px at the centre."""
    import cv2

    dx, dy = d * math.cos(ANGLE), d * math.sin(ANGLE)
    size = image.shape[0]
    c = (size - tile) // 2
    out = []
    for k in range(n):
        m = np.float32([[1, 0, k * dx], [0, 1, k * dy]])
        moved = cv2.warpAffine(image.astype(np.float32), m, (size, size), flags=cv2.INTER_CUBIC,
                               borderMode=cv2.BORDER_REFLECT101)
        out.append(moved[c:c + tile, c:c + tile])
    return np.array(out)


def scenes(seed=0):
    rng = np.random.default_rng(seed)
    margin = int(max(DISPLACEMENTS) * 6) + 16
    size = max(WINDOWS) + 2 * margin
    out = {"spectral": spectral(rng, size), "spots": spots(rng, size)}
    real = navizence(size)
    if real is not None:
        out["navizence"] = real
    out["spectral + bed"] = None  # built per displacement: a static layer is not moved
    return out, size


def to_grey(frames):
    return np.clip(128.0 + 30.0 * frames, 0, 255).astype(np.float32)


def methods(weights, iterations=()):
    from riverflow.engine.velocity import preprocess
    from riverflow.engine.velocity.classical import dis_window, farneback_window
    from riverflow.models.flow_methods import NetworkFlow
    from riverflow.models.inference import default_model_path

    def classical(fn):
        def run(frames, static):
            return fn(preprocess.prepare_window(frames, static, True))
        return run

    def network(path, steps=12):
        # the weights on the window's own pixels (NETWORK_SCALE 1): these tables are about what the weights
        # read by window size and texture scale; the engine's default 1.5 for the bundled weights is the
        # scale table's x1.5 column at a window 2/3 the size
        net = NetworkFlow(path, "cpu", steps, symmetries=4, scale=1.0)
        # weights that learnt from frames with the temporal median removed get the static layer removed,
        # as the engine does for them (and as DIS and Farneback get it here)
        removes_static = net.background_min_travel_px is None

        def run(frames, static):
            return net(preprocess.prepare_window(frames, static if removes_static else None, True))
        return run, net.sequence_length

    table = {"MF-RAFT (bundled)": network(default_model_path())}
    for steps in iterations:  # does the reading still change after the engine's 12 update steps?
        table[f"MF-RAFT (bundled, {steps} iterations)"] = network(default_model_path(), steps)
    for label, path in weights:
        table[label] = network(path)
    table["DIS"] = (classical(dis_window), None)
    table["Farneback"] = (classical(farneback_window), None)
    return table


def ratios(flow, d):
    speed = np.hypot(flow[0], flow[1]) / d
    inner = speed[32:96, 32:96]
    ring = np.ones(speed.shape, bool)
    ring[RING:-RING, RING:-RING] = False
    return float(np.median(speed)), float(np.median(inner)), float(np.median(speed[ring]))


def read_scenes(table, images, size, rng, log=True):
    """[(scene, px per stride, method label, whole-tile ratio, inner, ring)] for every scene and
    DISPLACEMENTS; ``rng`` draws the static bed of ``spectral + bed``."""
    bed = spectral(rng, size)
    rows = []
    for scene, image in images.items():
        for d in DISPLACEMENTS:
            for label, (run, n) in table.items():
                n = n or 6
                static = None
                if scene == "spectral + bed":
                    surface = move(images["spectral"], d, n)
                    c = (size - TILE) // 2
                    layer = 0.3 * bed[c:c + TILE, c:c + TILE]
                    frames = to_grey(0.7 * surface + layer[None])
                    static = to_grey(layer)
                else:
                    frames = to_grey(move(image, d, n))
                whole, inner, ring = ratios(run(frames, static), d)
                rows.append((scene, d, label, whole, inner, ring))
                if log:
                    print(f"{scene:15s} {d:4.1f} px  {label:28s} {whole:.3f} (inner {inner:.3f}, ring {ring:.3f})",
                          flush=True)
    return rows


def realisations(table, count):
    """The first table again for ``count`` realisations of the synthetic textures (seeds 0..count-1 of
    ``scenes``, the bed's seed 1..count; the Navizence crop is one fixed texture): {seed: rows}."""
    found = {}
    for seed in range(count):
        images, size = scenes(seed)
        found[seed] = read_scenes(table, images, size, np.random.default_rng(seed + 1), log=False)
        print(f"realisation {seed}: done", flush=True)
    return found


def write_realisations(found, labels, output, count):
    """Per scene, displacement and method: the lowest-highest ratio over the realisations, and how far
    one realisation's mean |ratio - 1| lies from another's."""
    rows = [r for seed in sorted(found) for r in found[seed]]
    scenes_ = list(dict.fromkeys(r[0] for r in rows))
    lines = ["# Known-answer motion: how much one texture realisation decides the reading", "",
             f"`python3 benchmarks/bench_exact_motion.py{''.join(' ' + shlex.quote(a) for a in sys.argv[1:])}` "
             f"({time.strftime('%Y-%m-%d')}). The first table of `exact_motion.md` for {count} realisations of "
             "the synthetic textures (`scenes(seed)` for seeds 0-" f"{count - 1}" "; the Navizence crop is one "
             "fixed texture, so its cells do not spread). Cells: lowest-highest speed read / true displacement "
             "over the realisations (one 128 px tile each). 1.000 is right.", "",
             "| scene | px/stride | " + " | ".join(labels) + " |", "|---|---|" + "---|" * len(labels)]
    for scene in scenes_:
        for d in DISPLACEMENTS:
            cells = []
            for label in labels:
                v = [r[3] for r in rows if r[0] == scene and r[1] == d and r[2] == label]
                cells.append(f"{min(v):.3f}-{max(v):.3f}")
            lines.append(f"| {scene} | {d:g} | " + " | ".join(cells) + " |")
    lines += ["", "**Mean |ratio - 1|** over the scenes and displacements, one value per realisation "
              "(lowest-highest):", "", "| method | mean abs error of the ratio |", "|---|---|"]
    for label in labels:
        per_seed = [np.mean([abs(r[3] - 1) for r in found[seed] if r[2] == label]) for seed in sorted(found)]
        lines.append(f"| {label} | {min(per_seed):.3f}-{max(per_seed):.3f} |")
    os.makedirs(os.path.dirname(output), exist_ok=True)
    with open(output, "w", encoding="utf-8") as fh:
        fh.write("\n".join(lines) + "\n")
    print(f"wrote {output}")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--weights", action="append", default=[], metavar="LABEL=PATH",
                   help="more MF-RAFT weights to judge beside the bundled ones (repeatable)")
    p.add_argument("--iterations", default="", metavar="N,N",
                   help="the bundled weights again with these update-iteration counts (the engine uses 12)")
    p.add_argument("--scales", default="", metavar="F,F",
                   help="also read the Navizence texture resampled by these factors (a table by texture scale)")
    p.add_argument("--realisations", type=int, default=0, metavar="N",
                   help="only the first table, over N realisations of the synthetic textures (the spread one "
                        "texture draw leaves); written to results/exact_motion_realisations.md unless --output")
    p.add_argument("--output", default=RESULT)
    args = p.parse_args(argv)
    from package_link import import_checkout

    import_checkout(REPO)

    os.environ.setdefault("OMP_NUM_THREADS", "1")  # NetworkFlow's device selection reads it
    weights = [tuple(w.split("=", 1)) if "=" in w else (f"MF-RAFT ({os.path.basename(w)})", w) for w in args.weights]
    table = methods(weights, [int(n) for n in args.iterations.split(",") if n.strip()])
    if args.realisations:
        write_realisations(realisations(table, args.realisations), list(table),
                           args.output if args.output != RESULT else REALISATIONS_RESULT, args.realisations)
        return
    images, size = scenes()
    began = time.time()
    rows = read_scenes(table, images, size, np.random.default_rng(1))
    sizes = []
    for label, (run, n) in table.items():
        if n is None:
            continue
        for scene in WINDOW_SCENES:
            if scene not in images:
                continue
            for d in WINDOW_DISPLACEMENTS:
                for w in WINDOWS:
                    speed = np.hypot(*run(to_grey(move(images[scene], d, n, w)), None)[:2]) / d
                    sizes.append((label, scene, d, w, float(np.median(speed))))
                    print(f"{label:28s} {scene:10s} {d:3.1f} px  window {w:3d}  {sizes[-1][-1]:.3f}", flush=True)
    by_scale = []
    factors = [float(f) for f in args.scales.split(",") if f.strip()]
    source = navizence(720) if factors else None
    for factor in factors if source is not None else ():
        image = rescaled(source, factor)
        for label, (run, n) in table.items():
            for d in SCALE_DISPLACEMENTS:
                frames = to_grey(move(image, d, n or 6))
                by_scale.append((label, factor, d, ratios(run(frames, None), d)[0]))
                print(f"{label:28s} scale {factor:4.2f} {d:3.1f} px  {by_scale[-1][-1]:.3f}", flush=True)
    write(rows, list(table), args.output, time.time() - began, sizes, by_scale)


def _range_rows(records, columns, column, value):
    """Table rows, one per label (``record[0]``): the lowest-highest ``record[value]`` of each column."""
    out = []
    for label in dict.fromkeys(r[0] for r in records):
        cells = []
        for c in columns:
            v = [r[value] for r in records if r[0] == label and r[column] == c]
            cells.append(f"{min(v):.3f}-{max(v):.3f}")
        out.append(f"| {label} | " + " | ".join(cells) + " |")
    return out


def write(rows, labels, output, seconds, sizes=(), by_scale=()):
    scenes_ = list(dict.fromkeys(r[0] for r in rows))
    lines = ["# Known-answer motion: speed read / true displacement",
             "",
             f"`python3 benchmarks/bench_exact_motion.py{''.join(' ' + shlex.quote(a) for a in sys.argv[1:])}` "
             f"({time.strftime('%Y-%m-%d')}, {seconds:.0f} s). "
             "Uniform motion at 17 deg, one 128 px tile, the plugin's preprocessing per method (see the "
             "script). 1.000 is right.",
             "",
             "| scene | px/stride | " + " | ".join(labels) + " |",
             "|---|---|" + "---|" * len(labels)]
    for scene in scenes_:
        for d in DISPLACEMENTS:
            cells = {r[2]: r[3] for r in rows if r[0] == scene and r[1] == d}
            lines.append(f"| {scene} | {d:g} | " + " | ".join(f"{cells[l]:.3f}" for l in labels) + " |")
    lines += ["", "**Mean |ratio - 1|** over the scenes and displacements, and the tile-edge ring (outer "
              f"{RING} px) against the tile's inner 64 px (median ratio ring / inner):", "",
              "| method | mean abs error of the ratio | worst ratio | ring / inner |", "|---|---|---|---|"]
    for label in labels:
        mine = [r for r in rows if r[2] == label]
        err = np.mean([abs(r[3] - 1) for r in mine])
        worst = max(mine, key=lambda r: abs(r[3] - 1))[3]
        ring = np.median([r[5] / r[4] for r in mine])
        lines.append(f"| {label} | {err:.3f} | {worst:.3f} | {ring:.3f} |")
    if sizes:
        lines += ["", "**Reading by window size** (networks; median ratio over the window, spectral and "
                  "navizence textures, " + " / ".join(f"{d:g}" for d in WINDOW_DISPLACEMENTS) + " px per "
                  "stride; the engine runs the networks on " f"{TILE} px tiles):", "",
                  "| network | " + " | ".join(f"{w} px" for w in WINDOWS) + " |", "|---|" + "---|" * len(WINDOWS)]
        lines += _range_rows(sizes, WINDOWS, column=3, value=4)
    if by_scale:
        factors = list(dict.fromkeys(r[1] for r in by_scale))
        lines += ["", "**Reading by texture scale** (the Navizence crop resampled by each factor before it is "
                  "moved: <1 finer texture in pixels, as from higher up or at a coarser RESOLUTION; lowest-highest "
                  "ratio over " + " / ".join(f"{d:g}" for d in SCALE_DISPLACEMENTS) + " px per stride):", "",
                  "| method | " + " | ".join(f"x{f:g}" for f in factors) + " |", "|---|" + "---|" * len(factors)]
        lines += _range_rows(by_scale, factors, column=1, value=3)
    os.makedirs(os.path.dirname(output), exist_ok=True)
    with open(output, "w", encoding="utf-8") as fh:
        fh.write("\n".join(lines) + "\n")
    print(f"wrote {output}")


if __name__ == "__main__":
    main()
