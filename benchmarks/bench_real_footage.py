"""Every velocity method on real UAV footage that has no ground truth (issue 6: "compare on their own river").

    OMP_NUM_THREADS=2 /usr/bin/python3 benchmarks/bench_real_footage.py [--video PATH] [--gsd 0.025]

The clip ``../shared/data/real/navizence/navizence_uav_30m.mp4`` (the Navizence,
an Alpine river with white water, filmed nadir from about 30 m: 1920 x 1080 px,
25 fps, 4 s; not part of the repository) comes without GCPs and without
measured velocities. It is georeferenced as a nadir image at an assumed ground
sampling distance (``--gsd``, default 0.025 m/px: a 48 m wide frame, a 77 deg
horizontal field of view at 30 m) through four pseudo-GCPs at the frame
corners, in a local metric frame with north = image up, then resampled to
``--resolution`` (0.05 m/px). Speeds therefore scale with the assumed GSD (a
10 % GSD error is a 10 % speed error) and directions are relative to the
image. Two things do not depend on that assumption, and they are what this
benchmark reports:

* agreement between the methods: the median length of the difference of their
  velocity vectors over the water (drawn by hand on the first frame);
* the static ground: the speed each method reads over the gravel bar and the
  rocky bank, where the truth is zero (camera motion left after the
  stabilisation, false matches on texture that does not move).

Writes ``benchmarks/results/real_footage.md`` and ``real_footage.jpg`` (the
speed map of every method on one colour scale; the clip's own pixels stay out
of the repository); generated data under ``benchmarks/_work/real/``
(git-ignored): the stack is reused while it exists (delete the folder after
changing the georeferencing), the velocity outputs while the stack's content
is the same.
"""

import argparse
import json
import math
import os
import platform
import re
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
VIDEO = os.path.join(os.path.dirname(REPO), "shared", "data", "real", "navizence", "navizence_uav_30m.mp4")
WORK = os.path.join(REPO, "benchmarks", "_work", "real")
RESULT = os.path.join(REPO, "benchmarks", "results", "real_footage.md")
FIGURE = os.path.join(REPO, "benchmarks", "results", "real_footage.jpg")
#: CH1903+ / LV95: a metric CRS of the region; the coordinates are nominal (the clip has no GCPs)
CRS = "EPSG:2056"
ORIGIN = (2614000.0, 1110000.0)
#: frame stride (stack frames): about 2 px per frame at 2.5 m/s and 0.05 m/px, so 4 px per stride
STRIDE = 2
#: networks: one window every WINDOW_STEP stack frames (9 windows of 6 frames over the 100 frames)
WINDOW_STEP = 10

# Hand-drawn on the first frame, source pixel coordinates (column, row) of the 1920 x 1080 video.
#: the main channel, from the rocky left bank to the gravel bar (the side channel below the bar left out)
WATER = [(0, 330), (200, 300), (400, 240), (600, 140), (800, 60), (1000, 40), (1919, 20), (1919, 450),
         (1700, 470), (1480, 510), (1300, 590), (1120, 680), (960, 740), (840, 780), (600, 790), (300, 780),
         (0, 760)]
#: ground that does not move: (label, column range, row range)
STATIC = [("gravel bar", (1300, 1800), (580, 740)), ("rocky left bank", (0, 700), (880, 1060))]
#: the networks' tile (px the network sees) and its overlap at the plugin's defaults: in stack px that is
#: this / NETWORK_SCALE (85 px tiles, 21 px overlap, a 64 px step at the bundled weights' 1.5)
NETWORK_TILE = 128
#: "fast water": cells where the mean of DIS and Farneback exceeds this (m/s), for the ratios to them
FAST = 1.5
#: label -> (engine method, extra keyword arguments)
METHODS = {
    # the toolbox's defaults for the networks: every window one stride apart, orientations in turn,
    # self-supervised adaptation to this clip (ADAPTATION_STEPS -1)
    "MF-RAFT (adapted, every window)": ("mf-raft", {"adaptation_steps": -1}),
    "MF-RAFT (every window)": ("mf-raft", {}),
    "MF-RAFT": ("mf-raft", {"window_step": WINDOW_STEP}),
    "MF-RAFT (1 pass)": ("mf-raft", {"window_step": WINDOW_STEP, "symmetries": 1}),
    # the network on the stack's own pixels (NETWORK_SCALE 1), the default before 2026-12-22
    "MF-RAFT (every window, scale 1)": ("mf-raft", {"network_scale": 1.0}),
    "MF-RAFT (scale 1)": ("mf-raft", {"window_step": WINDOW_STEP, "network_scale": 1.0}),
    "RAFT 2-frame (1 pass)": ("raft", {"window_step": WINDOW_STEP, "symmetries": 1}),
    "LSPIV": ("lspiv", {}),
    "Farneback": ("farneback", {}),
    "DIS": ("dis", {}),
}


def tile_and_overlap(label):
    """The networks' tile and overlap (stack px) for the row ``label``, as the engine sets them
    (``NetworkFlow.tile_size`` and ``tile_overlap_for``): a network row's own NETWORK_SCALE, the default
    (the bundled weights' scale) for the other rows."""
    from riverflow.models.flow_methods import SHIPPED_NETWORK_SCALE

    scale = METHODS.get(label, (None, {}))[1].get("network_scale", SHIPPED_NETWORK_SCALE)
    tile = int(round(NETWORK_TILE / scale))
    return tile, max(16, tile // 4)


def tile_step(label):
    """The networks' tile step (stack px) for the row ``label``."""
    tile, overlap = tile_and_overlap(label)
    return tile - overlap


def log(msg):
    print(time.strftime("%H:%M:%S", time.gmtime()), msg, flush=True)


def to_map(col, row, gsd):
    """Source pixel corner coordinates -> the nominal map frame (north = image up)."""
    return ORIGIN[0] + col * gsd, ORIGIN[1] - row * gsd


def write_pseudo_gcps(path, width, height, gsd, crs_wkt):
    """The four frame corners as GCPs of a QGIS .points file."""
    from riverflow.engine.georeference.gcps import POINTS_PIXEL_OFFSET, GcpSet, write_points

    corners = [(0, 0), (width, 0), (width, height), (0, height)]
    world = np.array([(*to_map(c, r, gsd), np.nan) for c, r in corners])
    # GcpSet pixels follow OpenCV (pixel centres at whole numbers): the corner (0, 0) is (-0.5, -0.5)
    pixels = np.array(corners, dtype=float) - POINTS_PIXEL_OFFSET
    write_points(path, GcpSet([f"corner {i + 1}" for i in range(4)], world, pixels, crs_wkt))


def polygon_wkt(points):
    ring = list(points) + [points[0]]
    return "POLYGON((" + ",".join(f"{x!r} {y!r}" for x, y in ring) + "))"


def box_points(cols, rows):
    (c0, c1), (r0, r1) = cols, rows
    return [(c0, r0), (c1, r0), (c1, r1), (c0, r1)]


def prepare(video, gsd, resolution):
    import cv2
    from osgeo import osr

    from riverflow.engine.georeference.run import georeference_video

    os.makedirs(WORK, exist_ok=True)
    cap = cv2.VideoCapture(video)
    width, height = int(cap.get(cv2.CAP_PROP_FRAME_WIDTH)), int(cap.get(cv2.CAP_PROP_FRAME_HEIGHT))
    cap.release()
    srs = osr.SpatialReference()
    srs.SetFromUserInput(CRS)
    crs_wkt = srs.ExportToWkt()
    key = f"gsd{gsd:g}_res{resolution:g}"
    points = os.path.join(WORK, f"pseudo_gcps_{key}.points")
    stack = os.path.join(WORK, f"stack_{key}.tif")
    water_map = [to_map(c, r, gsd) for c, r in WATER]
    if not os.path.exists(stack):
        write_pseudo_gcps(points, width, height, gsd, crs_wkt)
        began = time.time()
        georeference_video(video, points, stack, crs_wkt=crs_wkt, resolution=resolution, stabilize=True,
                           grayscale=True, water_polygons=[np.asarray(water_map)])
        log(f"georeferenced {os.path.basename(video)} ({time.time() - began:.0f} s)")
    from bench_heldout import file_digest

    # the velocity outputs are keyed by the stack's content: a stack georeferenced anew is never paired
    # with older outputs
    return stack, f"{key}_{file_digest(stack)}", water_map, (width, height)


def run_method(label, stack, key):
    from riverflow.engine.velocity.run import estimate_velocity
    import riverflow.models.flow_methods  # noqa: F401 (registers MF-RAFT and RAFT with the engine)

    method, kw = METHODS[label]
    tag = label.lower().replace(" ", "_").replace("(", "").replace(")", "")
    from bench_heldout import weights_tag

    tag += weights_tag(method)  # a network's output is keyed by its weights too
    out = os.path.join(WORK, f"velocity_{key}_{tag}.tif")
    timing = out + ".json"
    if not os.path.exists(out):
        began = time.time()
        estimate_velocity(stack, method, out, frame_stride=STRIDE, device="cpu", **kw)
        with open(timing, "w", encoding="utf-8") as f:
            json.dump({"seconds": time.time() - began}, f)
        log(f"{label}: {time.time() - began:.0f} s")
    with open(timing, encoding="utf-8") as f:
        return out, json.load(f)["seconds"]


class PeerField:
    """A peer's velocity on the stack grid (m/s, u east, v north), like the engine's velocity raster."""

    def __init__(self, u, v):
        self.u, self.v = u, v
        self.speed = np.hypot(u, v)


def run_peers(python, stack, key, grid):
    """OpenPIV, pyorc and RIVeR on the stack's pairs at STRIDE (real_footage_peers.py, in their own venv).

    Their vectors, on their grids of window centres, are interpolated bilinearly onto the stack's cells
    (cells outside the outermost centres: nodata), so that every statistic below is taken as for the
    plugin's methods. Returns label -> (field, seconds).
    """
    import subprocess

    import cv2
    from osgeo import gdal

    out_dir = os.path.join(WORK, f"peers_{key}")
    script = os.path.join(HERE, "real_footage_peers.py")
    names = ("OpenPIV", "pyorc", "RIVeR")
    if not all(os.path.exists(os.path.join(out_dir, f"{n}.npz")) for n in names):
        os.makedirs(out_dir, exist_ok=True)
        frames_path = os.path.join(out_dir, "frames.npy")
        ds = gdal.Open(stack)
        np.save(frames_path, ds.ReadAsArray())
        ds = None
        began = time.time()
        # an argument list, never a shell string: the paths are the user's
        subprocess.run([python, script, frames_path, str(STRIDE), out_dir], check=True)
        os.remove(frames_path)
        log(f"peers: {time.time() - began:.0f} s")
    dt = STRIDE / 25.0
    res = grid.res
    out = {}
    for name in names:
        path = os.path.join(out_dir, f"{name}.npz")
        if not os.path.exists(path):
            continue
        d = np.load(path)
        cx, cy = d["cx"], d["cy"]
        # fractional index of every cell centre in the peer's grid (its centres are evenly spaced)
        cols = (np.arange(grid.width, dtype=np.float32) - cx[0]) / (cx[1] - cx[0])
        rows = (np.arange(grid.height, dtype=np.float32) - cy[0]) / (cy[1] - cy[0])
        map_x, map_y = np.meshgrid(cols, rows)

        def on_cells(a):
            return cv2.remap(a.astype(np.float32), map_x, map_y, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT,
                             borderValue=float("nan"))

        dx, dy = on_cells(d["dx"]), on_cells(d["dy"])
        out[f"{name} (peer)"] = (PeerField(dx * res / dt, -dy * res / dt), float(d["seconds"]))
    return out


def mean_direction_deg(u, v):
    """Direction of the mean unit vector, degrees clockwise from image up (= nominal north), towards."""
    s = np.hypot(u, v)
    ok = s > 0
    mu, mv = np.mean(u[ok] / s[ok]), np.mean(v[ok] / s[ok])
    return math.degrees(math.atan2(mu, mv)) % 360.0


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--video", default=VIDEO)
    p.add_argument("--gsd", type=float, default=0.025, help="assumed ground sampling distance of the video, m/px")
    p.add_argument("--resolution", type=float, default=0.05, help="frame-stack resolution, m/px")
    p.add_argument("--methods", default=",".join(METHODS))
    p.add_argument("--peers-python", default=None, metavar="PYTHON",
                   help="the Python of a throwaway venv with OpenPIV, pyorc and RIVeR (benchmarks/README.md): "
                        "their LSPIV on the same stack and pairs, side by side (real_footage_peers.py)")
    args = p.parse_args(argv)
    if not os.path.isfile(args.video):
        sys.exit(f"{args.video} not found: this benchmark needs the real clip of ../shared/data/real/ "
                 "(give another nadir clip with --video)")
    from bench_velocity import _pkgroot  # the benchmarks' shared package link (this folder is on sys.path)

    sys.path.insert(0, _pkgroot())
    from riverflow.engine.geotiff import read_grid, read_velocity_raster
    from riverflow.engine.velocity.water_mask import rasterize_polygons

    stack, key, water_map, size = prepare(args.video, args.gsd, args.resolution)
    grid = read_grid(stack)
    water = rasterize_polygons(grid, [polygon_wkt(water_map)])
    static = [(name, rasterize_polygons(grid, [polygon_wkt([to_map(c, r, args.gsd) for c, r in
                                                            box_points(cols, rows)])]))
              for name, cols, rows in STATIC]
    # commas inside a label's parentheses ("MF-RAFT (adapted, every window)") do not separate labels
    labels = [m.strip() for m in re.split(r",(?![^()]*\))", args.methods) if m.strip()]
    fields, rows = {}, []
    peers = run_peers(args.peers_python, stack, key, grid) if args.peers_python else {}
    for label in labels + list(peers):
        if label in peers:
            vel, seconds = peers[label]
        else:
            out, seconds = run_method(label, stack, key)
            vel = read_velocity_raster(out)
        fields[label] = vel
        ok = water & np.isfinite(vel.u)
        sp = vel.speed[ok]
        row = {"method": label, "seconds": seconds, "cells": int(ok.sum()), "coverage": ok.sum() / water.sum(),
               "median": float(np.median(sp)), "p10": float(np.percentile(sp, 10)),
               "p90": float(np.percentile(sp, 90)), "direction": mean_direction_deg(vel.u[ok], vel.v[ok])}
        for name, m in static:
            good = m & np.isfinite(vel.u)
            row[name] = float(np.median(vel.speed[good])) if good.any() else float("nan")
        rows.append(row)
    classical = [lab for lab in ("DIS", "Farneback") if lab in fields]
    if classical:
        # speed relative to the classical pair, overall and by the column phase in the network tile step:
        # a network that reads low near tile edges shows a dip at the phases of the tile overlaps
        ref = np.mean([fields[lab].speed for lab in classical], axis=0)
        fast = water & (ref > FAST)
        for row in rows:
            step = tile_step(row["method"])
            phase = np.arange(grid.width) % step
            ratio = fields[row["method"]].speed / ref
            by_phase = [np.nanmedian(ratio[:, phase == k][fast[:, phase == k]]) for k in range(0, step, 8)]
            row["ratio"] = float(np.nanmedian(ratio[fast]))
            row["phase_range"] = (float(np.nanmin(by_phase)), float(np.nanmax(by_phase)))
    labels = labels + list(peers)
    pairs = {}
    for a in labels:
        for b in labels:
            ok = water & np.isfinite(fields[a].u) & np.isfinite(fields[b].u)
            d = np.hypot(fields[a].u - fields[b].u, fields[a].v - fields[b].v)[ok]
            pairs[a, b] = float(np.median(d)) if d.size else float("nan")
    write_markdown(args, rows, pairs, labels, grid, size)
    write_figure(fields, labels, water, grid)
    log(f"wrote {RESULT} and {FIGURE}")


def write_markdown(args, rows, pairs, labels, grid, size):
    lines = ["# Real footage: every method on the Navizence clip (no ground truth)", "",
             f"Command: `OMP_NUM_THREADS={os.environ.get('OMP_NUM_THREADS', '')} /usr/bin/python3 "
             f"benchmarks/bench_real_footage.py --gsd {args.gsd:g} --resolution {args.resolution:g}"
             f" --methods {','.join(m for m in labels if not m.endswith('(peer)'))}"
             + (" --peers-python VENV/bin/python" if any(m.endswith("(peer)") for m in labels) else "") + "`  ",
             f"Machine: {platform.machine()} {platform.system()}, {os.cpu_count()} CPU cores (shared), no GPU.", "",
             f"Clip: `{os.path.relpath(args.video, REPO)}`, {size[0]} x {size[1]} px, 100 frames at 25 fps, nadir "
             f"from about 30 m, no GCPs. Georeferenced through four pseudo-GCPs at the frame corners at an "
             f"**assumed** GSD of {args.gsd:g} m/px (north = image up, nominal coordinates), stabilised against "
             f"frame 0 on the ground outside the hand-drawn water polygon, resampled to {args.resolution:g} m/px "
             f"({grid.width} x {grid.height} cells). Every speed below scales with the assumed GSD. "
             f"Velocity with `estimate_velocity` at the plugin's defaults, FRAME_STRIDE {STRIDE} "
             f"(dT = {STRIDE / 25:.2f} s); the networks on one window every {WINDOW_STEP} frames (9 windows of "
             "6 frames for MF-RAFT, 10 pairs for RAFT), the classical methods on every pair (50 windows).", "",
             *((["Peers (rows '(peer)', `benchmarks/real_footage_peers.py` in a throwaway venv: OpenPIV 0.26, "
                 "pyorc 0.9 with its `Frames.normalize`, RIVeR 3.7's multipass FFT correlation with its CLAHE "
                 "filter): the same stack and the same 50 pairs, each tool's own typical settings at 32 px "
                 "windows (RIVeR: 64 then 32 px), their vectors on 16 px window centres interpolated "
                 "bilinearly onto the cells; OpenPIV drops vectors below a peak-to-peak ratio of 1.2, hence "
                 "its coverage.", ""]) if any(m.endswith("(peer)") for m in labels) else []),
             "## Speeds over the water, and over ground that does not move", "",
             "Direction: of the mean unit vector, degrees clockwise from image up, towards. Static: median "
             "speed read where the truth is 0.", "",
             "| Method | median speed (m/s) | p10-p90 (m/s) | direction (deg) | water covered | "
             + " | ".join(f"static: {n} (m/s)" for n, _, _ in STATIC) + " | time (s) |",
             "|---|---|---|---|---|" + "---|" * len(STATIC) + "---|"]
    for r in rows:
        lines.append(f"| {r['method']} | {r['median']:.2f} | {r['p10']:.2f}-{r['p90']:.2f} | {r['direction']:.0f} | "
                     f"{100 * r['coverage']:.0f} % | " + " | ".join(f"{r[n]:.3f}" for n, _, _ in STATIC)
                     + f" | {r['seconds']:.0f} |")
    if "ratio" in rows[0]:
        lines += ["", "## Speed relative to the classical methods, and tile seams", "",
                  f"Over the fast water (mean of DIS and Farneback above {FAST:g} m/s): the median ratio of each "
                  "method's speed to that mean, and the lowest and highest of the medians taken by the column's "
                  f"phase in the networks' tile step ({tile_step('DIS')} px at the default NETWORK_SCALE, phases "
                  f"0-{tile_and_overlap('DIS')[1]}: the tile overlaps; {tile_step('MF-RAFT (scale 1)')} px, phases "
                  f"0-{tile_and_overlap('MF-RAFT (scale 1)')[1]}, for the '(scale 1)' rows). A "
                  "spread there that the classical methods do not show is a tile seam.", "",
                  "| Method | speed / mean(DIS, Farneback) | by tile phase: lowest-highest |", "|---|---|---|"]
        for r in rows:
            lines.append(f"| {r['method']} | {r['ratio']:.3f} | {r['phase_range'][0]:.2f}-{r['phase_range'][1]:.2f} |")
    lines += ["", "## Agreement between methods", "",
              "Median length of the difference of the velocity vectors over the water cells both cover (m/s).", "",
              "| | " + " | ".join(labels) + " |", "|---|" + "---|" * len(labels)]
    for a in labels:
        lines.append(f"| {a} | " + " | ".join("" if a == b else f"{pairs[a, b]:.2f}" for b in labels) + " |")
    lines += ["", "![first frame and speed maps](real_footage.jpg)", "",
              "Figure: the speed of every method on one colour scale (blue 0 to red at the 98th percentile of "
              "the MF-RAFT speeds), with arrows; white line: the hand-drawn water polygon. The flow runs right "
              "to left; the gravel bar is the blue island at the lower right.", ""]
    with open(RESULT, "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")


def write_figure(fields, labels, water, grid):
    """Speed maps on one colour scale, with arrows and the water polygon's outline.

    The clip's own pixels are left out of the figure: the footage is not ours to publish.
    """
    import cv2

    scale = 480.0 / grid.width  # every panel 480 px wide
    size = (480, int(round(grid.height * scale)))
    top = np.nanpercentile(fields[labels[0]].speed[water], 98)
    outline = cv2.resize(water.astype(np.uint8), size, interpolation=cv2.INTER_NEAREST)
    contours, _ = cv2.findContours(outline, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    panels = []
    for label in labels:
        v = fields[label]
        sp = np.where(np.isfinite(v.speed), v.speed, 0.0)
        img = cv2.applyColorMap(np.clip(sp / top * 255, 0, 255).astype(np.uint8), cv2.COLORMAP_JET)
        img[~np.isfinite(v.speed)] = 0
        img = cv2.resize(img, size, interpolation=cv2.INTER_AREA)
        cv2.drawContours(img, contours, -1, (255, 255, 255), 1)
        step = 24  # arrows every 24 figure px, length 12 px at the top of the scale
        for y in range(step // 2, size[1], step):
            for x in range(step // 2, size[0], step):
                r, c = int(y / scale), int(x / scale)
                u, vv = v.u[r, c], v.v[r, c]
                if np.isfinite(u) and water[r, c]:
                    end = (int(x + 12 * u / top), int(y - 12 * vv / top))
                    cv2.arrowedLine(img, (x, y), end, (255, 255, 255), 1, tipLength=0.3)
        panels.append(label_panel(img, label))
    while len(panels) % 2:
        panels.append(np.zeros_like(panels[0]))
    grid_img = np.vstack([np.hstack(panels[i:i + 2]) for i in range(0, len(panels), 2)])
    cv2.putText(grid_img, f"colour: 0 (blue) to {top:.1f} m/s (red); white line: water polygon",
                (8, grid_img.shape[0] - 8), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (255, 255, 255), 1, cv2.LINE_AA)
    cv2.imwrite(FIGURE, grid_img, [cv2.IMWRITE_JPEG_QUALITY, 85])


def label_panel(img, text):
    import cv2

    img = img.copy()
    cv2.putText(img, text, (8, 20), cv2.FONT_HERSHEY_SIMPLEX, 0.55, (0, 0, 0), 3, cv2.LINE_AA)
    cv2.putText(img, text, (8, 20), cv2.FONT_HERSHEY_SIMPLEX, 0.55, (255, 255, 255), 1, cv2.LINE_AA)
    return img


if __name__ == "__main__":
    main()
