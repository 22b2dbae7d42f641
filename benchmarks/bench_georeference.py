"""Georeferencing throughput and memory: 1920x1080 video -> 0.01 m/px ortho of 20 x 15 m.

    /usr/bin/python3 benchmarks/bench_georeference.py [--frames 100,1000] [--keep]

Writes benchmarks/results/georeference.md. Compares, on the same synthetic
scene (known camera, lens distortion, 10 GCPs, EPSG:3346):

* riverflow:georeferencevideo's engine end to end (decode, optional
  stabilisation, one fixed-point remap, ZSTD GeoTIFF), each run in its own
  process so that peak memory (max RSS) is that of the run alone;
* the per-frame geometry alone: our precomputed remap vs. cv2.undistort +
  cv2.warpPerspective recomputed per frame (no precomputed maps);
* gdalwarp with the same GCPs (2nd-order polynomial: GDAL has no lens
  model or homography), per frame, process start included.
"""

import argparse
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.append(os.path.join(REPO, "scripts"))  # package_link: this checkout as the package riverflow
RESULTS = os.path.join(HERE, "results", "georeference.md")


def _package_root():
    """``riverflow`` importable: this checkout, or the baseline commit a child run was given."""
    from package_link import package_root

    root = os.environ.get("RIVERFLOW_BENCH_ROOT") or package_root()
    for p in (root, os.path.join(REPO, "tests")):
        if p not in sys.path:
            sys.path.insert(0, p)


_package_root()


def make_scene():
    from georeference_scenes import nadir_scene

    # f = 1400 px at 19.6 m: 0.014 m/px in the video, the ortho at 0.01 m/px is ~20 x 15 m
    return nadir_scene(width=1920, height=1080, f=1400.0, altitude=19.6, yaw_deg=5.0, seed=3, tex_res=0.007)


def make_inputs(folder, frames):
    """Video of ``frames`` frames (25 distinct jittered frames, cycled), GCPs, camera; returns paths and extent."""
    import numpy as np

    from riverflow.engine.video import write_video

    scene = make_scene()
    rng = np.random.default_rng(1)
    jitter = rng.normal(0, 1.5, (25, 2))
    jitter[0] = 0
    distinct = [scene.render(k / 25, tuple(jitter[k])) for k in range(25)]
    video = write_video(os.path.join(folder, "uav.avi"), (distinct[k % 25] for k in range(frames)), 25)
    gcps = scene.write_gcps(folder, "points")
    camera = scene.camera.to_json(os.path.join(folder, "camera.json"))
    cx, cy = scene.back_project(np.array([[959.5, 539.5]]), scene.plane_z)[0, :2]
    extent = (cx - 10.0, cy - 7.5, cx + 10.0, cy + 7.5)
    cv_png = os.path.join(folder, "frame0.png")
    import cv2

    cv2.imwrite(cv_png, distinct[0])
    with open(os.path.join(folder, "water.json"), "w") as f:
        json.dump(scene.water_polygon(0.2).tolist(), f)
    return {"video": video, "gcps": gcps, "camera": camera, "extent": extent, "png": cv_png,
            "water": os.path.join(folder, "water.json")}


def run_case(args):
    """Child process: one georeference_video run; prints JSON with timings and max RSS."""
    import numpy as np

    from riverflow.engine.georeference import georeference_video
    from riverflow.engine.progress import Progress

    inp = json.loads(args.case)
    water = [np.array(json.load(open(inp["water"])))] if inp["stabilize"] else None
    marks = {}

    def cb(pct, msg):
        if pct >= 5.0 and "loop" not in marks:
            marks["loop"] = time.perf_counter()

    t0 = time.perf_counter()
    r = georeference_video(inp["video"], inp["gcps"], inp["out"], camera_path=inp["camera"],
                           extent=tuple(inp["extent"]) if inp["extent"] else None,
                           resolution=inp.get("resolution", 0.01), crs_wkt=inp.get("crs_wkt"),
                           end_frame=inp["frames"] - 1, stabilize=inp["stabilize"], water_polygons=water,
                           grayscale=inp["gray"], compress=inp.get("compress", True), progress=Progress(cb))
    t1 = time.perf_counter()
    size = os.path.getsize(inp["out"])
    print(json.dumps({"frames": r.frames, "total_s": t1 - t0, "loop_s": t1 - marks.get("loop", t0),
                      "maxrss_mb": _peak_rss_mb(),
                      "grid": [r.grid.width, r.grid.height], "mb_per_frame": size / r.frames / 1e6,
                      "unregistered": len(r.unregistered), "rmse_px": r.rmse_px}))


def _peak_rss_mb():
    """Peak resident memory of this process (VmHWM; ru_maxrss would carry the parent's peak across exec)."""
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def georeference_in_subprocess(inp, frames, stabilize, gray, out, root=None, compress=True):
    case = dict(inp, frames=frames, stabilize=stabilize, gray=gray, out=out, compress=compress)
    env = dict(os.environ)
    env.pop("RIVERFLOW_BENCH_ROOT", None)
    if root:
        env["RIVERFLOW_BENCH_ROOT"] = root
    proc = subprocess.run([sys.executable, __file__, "--case", json.dumps(case)], capture_output=True, text=True,
                          env=env)
    if proc.returncode:
        raise RuntimeError(proc.stderr)
    return json.loads(proc.stdout.strip().splitlines()[-1])


def geometry_only(inp, repeats=20):
    """Seconds per frame of the geometric transform alone, ours vs per-frame OpenCV without maps."""
    import cv2
    import numpy as np

    from riverflow.engine.geotiff import Grid
    from riverflow.engine.georeference.camera import Camera
    from riverflow.engine.georeference.gcps import read_gcps
    from riverflow.engine.georeference.homography import fit_homography
    from riverflow.engine.georeference.orthorectify import build_ortho_map

    frame = cv2.imread(inp["png"])
    cam = Camera.from_json(inp["camera"])
    gcps = read_gcps(inp["gcps"])
    geometry = fit_homography(gcps, cam, frame.shape[1], frame.shape[0])
    grid = Grid.from_extent(*inp["extent"], 0.01)
    t = time.perf_counter()
    ortho = build_ortho_map(geometry, grid)
    build_s = time.perf_counter() - t
    out = {"map_build_s": build_s}

    def per_frame(fn):
        fn()
        t = time.perf_counter()
        for _ in range(repeats):
            fn()
        return (time.perf_counter() - t) / repeats

    out["remap"] = per_frame(lambda: ortho.rectify(frame))
    jitter = np.array([[1, 0.0005, 1.3], [-0.0004, 1, -0.8], [0, 0, 1]])
    out["remap_registered"] = per_frame(lambda: ortho.rectify(frame, jitter))
    # Per frame without precomputed maps: undistort the frame, then warp it with the
    # ortho homography (grid pixel -> undistorted pixel), both recomputed each time.
    A = np.array([[grid.res, 0, grid.x0 + 0.5 * grid.res - geometry.origin[0]],
                  [0, -grid.res, grid.y0 - 0.5 * grid.res - geometry.origin[1]], [0, 0, 1]])
    Hg = geometry.plane_homography @ A
    size = (grid.width, grid.height)
    out["undistort_warpPerspective"] = per_frame(lambda: cv2.warpPerspective(
        cv2.undistort(frame, cam.matrix, cam.opencv_dist), Hg, size, flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP))
    out["warpPerspective_only"] = per_frame(lambda: cv2.warpPerspective(
        frame, Hg, size, flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP))
    return out


def gdalwarp_per_frame(inp, folder, repeats=3):
    """gdal_translate (attach the GCPs) + gdalwarp -order 2 to the same grid; seconds per frame."""
    from riverflow.engine.georeference.gcps import read_gcps

    gcps = read_gcps(inp["gcps"])
    xmin, ymin, xmax, ymax = inp["extent"]
    # GDAL pixel/line are corner-based: the centre of the top-left pixel is (0.5, 0.5)
    gcp_args = []
    for (x, y, _), (c, r) in zip(gcps.world, gcps.pixels):
        gcp_args += ["-gcp", repr(c + 0.5), repr(r + 0.5), repr(x), repr(y)]
    vrt = os.path.join(folder, "gcps.vrt")
    out = os.path.join(folder, "gdalwarp.tif")
    t = time.perf_counter()
    for _ in range(repeats):
        subprocess.run(["gdal_translate", "-q", "-of", "VRT", "-a_srs", "EPSG:3346", *gcp_args, inp["png"], vrt],
                       check=True)
        subprocess.run(["gdalwarp", "-q", "-overwrite", "-order", "2", "-r", "bilinear", "-tr", "0.01", "0.01",
                        "-te", repr(xmin), repr(ymin), repr(xmax), repr(ymax), "-co", "TILED=YES",
                        "-co", "COMPRESS=ZSTD", "-co", "ZSTD_LEVEL=1", vrt, out], check=True)
    return (time.perf_counter() - t) / repeats, out


def compression(riverflow_stack, folder, repeats=5):
    """Seconds and MB per RGB ortho frame for GeoTIFF compression settings (the frame-stack writer's choice first)."""
    from osgeo import gdal

    from riverflow.engine.geotiff import FrameStack, creation_options

    frame = FrameStack(riverflow_stack).read_frame(0)
    h, w, _ = frame.shape
    base = ["TILED=YES", "BLOCKXSIZE=256", "BLOCKYSIZE=256", "INTERLEAVE=BAND", "NUM_THREADS=ALL_CPUS"]
    settings = [("ZSTD level 1, no predictor (FrameStackWriter's compression; 256 px tiles here)",
                 base + ["COMPRESS=ZSTD", "ZSTD_LEVEL=1"]),
                ("ZSTD level 1 + PREDICTOR=2", base + ["COMPRESS=ZSTD", "ZSTD_LEVEL=1", "PREDICTOR=2"]),
                ("ZSTD default level (9) + PREDICTOR=2 (geotiff.creation_options)",
                 creation_options() + ["INTERLEAVE=BAND"]),
                ("uncompressed", base + ["COMPRESS=NONE"])]
    rows = []
    path = os.path.join(folder, "compress.tif")
    for name, opts in settings:
        t = time.perf_counter()
        ds = gdal.GetDriverByName("GTiff").Create(path, w, h, 3 * repeats, gdal.GDT_Byte, options=opts)
        for k in range(repeats):
            for c in range(3):
                band = ds.GetRasterBand(3 * k + c + 1)
                band.WriteArray(frame[..., c])
                band.FlushCache()
        ds = None
        rows.append((name, (time.perf_counter() - t) / repeats, os.path.getsize(path) / repeats / 1e6))
        os.remove(path)
    return rows


def accuracy(inp, riverflow_stack, gdal_tif):
    """Shift (px) of frame 0 against the true ortho: ours and gdalwarp's."""
    import numpy as np
    from osgeo import gdal

    from georeference_scenes import phase_shift
    from riverflow.engine.geotiff import FrameStack, read_grid

    scene = make_scene()
    out = {}
    stack = FrameStack(riverflow_stack)
    img = stack.read_frame(0)[..., 0].astype(float)
    true = scene.true_ortho(stack.grid)
    dx, dy, ncc = phase_shift(true, img, img > 0)
    out["riverflow"] = (float(np.hypot(dx, dy)), ncc)
    ds = gdal.Open(gdal_tif)
    g = read_grid(gdal_tif)
    img = ds.GetRasterBand(1).ReadAsArray().astype(float)  # red: cv2.imwrite stores the PNG as RGB
    true = scene.true_ortho(g)
    best = phase_shift(true, img, img > 0)
    out["gdalwarp"] = (float(np.hypot(best[0], best[1])), best[2])
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", default="100,1000", help="frame counts of the end-to-end runs")
    ap.add_argument("--keep", action="store_true", help="keep the temporary folder")
    ap.add_argument("--case", help=argparse.SUPPRESS)
    ap.add_argument("--baseline", metavar="REV",
                    help="also run the first frame count (RGB and gray, no stabilisation) with commit REV "
                         "(git archive), each just before this checkout's, and compare the two stacks' bytes")
    args = ap.parse_args()
    if args.case:
        return run_case(args)
    before = None
    if args.baseline:
        from package_link import baseline_root

        before = baseline_root(args.baseline)
    counts = [int(c) for c in args.frames.split(",")]
    folder = tempfile.mkdtemp(prefix="riverflow-bench-geo-")
    try:
        t = time.perf_counter()
        inp = make_inputs(folder, max(counts))
        print(f"inputs ready in {time.perf_counter() - t:.0f} s", file=sys.stderr)
        rows = []
        out_tif = os.path.join(folder, "stack.tif")
        same = {}
        for frames in counts:
            for stabilize in (False, True):
                if stabilize and frames != counts[0]:
                    continue
                if before and frames == counts[0] and not stabilize:
                    before_tif = os.path.join(folder, "stack_before.tif")
                    r = georeference_in_subprocess(inp, frames, False, False, before_tif, before[0])
                    rows.append((frames, False, f"RGB (before: {before[1]})", r))
                r = georeference_in_subprocess(inp, frames, stabilize, False, out_tif)
                if before and frames == counts[0] and not stabilize:
                    same["RGB"] = _same_bytes(before_tif, out_tif)
                    os.remove(before_tif)
                rows.append((frames, stabilize, "RGB", r))
                print(rows[-1], file=sys.stderr)
                if frames == counts[0] and not stabilize:
                    keep = os.path.join(folder, "stack_first.tif")
                    shutil.copy(out_tif, keep)
                if not stabilize:
                    # COMPRESS_STACK off: the same frames, tiles stored raw
                    raw_tif = os.path.join(folder, "stack_raw.tif")
                    r = georeference_in_subprocess(inp, frames, False, False, raw_tif, compress=False)
                    rows.append((frames, False, "RGB, uncompressed", r))
                    print(rows[-1], file=sys.stderr)
                    same[f"uncompressed {frames}"] = _same_bytes(out_tif, raw_tif)
                    os.remove(raw_tif)
                os.remove(out_tif)
        if before:
            before_tif = os.path.join(folder, "stack_before.tif")
            r = georeference_in_subprocess(inp, counts[0], False, True, before_tif, before[0])
            rows.append((counts[0], False, f"gray (before: {before[1]})", r))
        r = georeference_in_subprocess(inp, counts[0], False, True, out_tif)
        rows.append((counts[0], False, "gray", r))
        if before:
            same["gray"] = _same_bytes(before_tif, out_tif)
            os.remove(before_tif)
        os.remove(out_tif)
        real = real_footage_rows(folder)
        if same:
            print("identical stacks:", same, file=sys.stderr)
        geo = geometry_only(inp)
        print(geo, file=sys.stderr)
        gdal_s, gdal_tif = gdalwarp_per_frame(inp, folder)
        acc = accuracy(inp, os.path.join(folder, "stack_first.tif"), gdal_tif)
        comp = compression(os.path.join(folder, "stack_first.tif"), folder)
        write_table(rows, geo, gdal_s, acc, comp, same, args, real)
    finally:
        if not args.keep:
            shutil.rmtree(folder, ignore_errors=True)
        else:
            print(folder, file=sys.stderr)


def real_footage_rows(folder):
    """The Navizence clip (``../shared/data/real/``, real river texture: how well real frames compress)
    georeferenced in RGB at its nominal 0.025 m/px with the real-footage benchmark's pseudo GCPs, ZSTD and
    uncompressed: ``[(label, result)]``, empty without the clip."""
    import bench_real_footage as real
    from osgeo import osr

    if not os.path.exists(real.VIDEO):
        return []
    import cv2

    cap = cv2.VideoCapture(real.VIDEO)
    width, height = int(cap.get(cv2.CAP_PROP_FRAME_WIDTH)), int(cap.get(cv2.CAP_PROP_FRAME_HEIGHT))
    frames = int(cap.get(cv2.CAP_PROP_FRAME_COUNT))
    cap.release()
    srs = osr.SpatialReference()
    srs.SetFromUserInput(real.CRS)
    points = os.path.join(folder, "navizence.points")
    real.write_pseudo_gcps(points, width, height, 0.025, srs.ExportToWkt())
    inp = {"video": real.VIDEO, "gcps": points, "camera": None, "extent": None, "resolution": 0.025,
           "crs_wkt": srs.ExportToWkt(), "water": None}
    rows = []
    out = os.path.join(folder, "navizence.tif")
    for compress in (True, False):
        r = georeference_in_subprocess(inp, frames, False, False, out, compress=compress)
        rows.append(("RGB" if compress else "RGB, uncompressed", r))
        print(rows[-1], file=sys.stderr)
        os.remove(out)
    return rows


def _same_bytes(a, b):
    """The two GeoTIFFs hold the same pixels, band descriptions and metadata (all but the source path)."""
    import hashlib

    from osgeo import gdal

    def digest(path):
        ds = gdal.Open(path)
        h = hashlib.sha256()
        for i in range(ds.RasterCount):
            band = ds.GetRasterBand(i + 1)
            h.update(band.ReadAsArray().tobytes())
            h.update(repr((band.GetDescription(), band.GetNoDataValue())).encode())
        h.update(repr(sorted(ds.GetMetadata().items())).encode())
        h.update(repr(ds.GetGeoTransform()).encode() + ds.GetProjection().encode())
        return h.hexdigest()

    return digest(a) == digest(b)


def write_table(rows, geo, gdal_s, acc, comp, same=None, args=None, real=()):
    import platform

    import cv2
    from osgeo import gdal

    w, h = rows[0][3]["grid"]
    load = os.getloadavg()
    lines = [
        "# Georeferencing benchmark",
        "",
        f"Command: `/usr/bin/python3 benchmarks/bench_georeference.py"
        f"{' --baseline ' + args.baseline if args is not None and args.baseline else ''}` "
        f"({time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())})",
        "",
        f"Machine: {os.cpu_count()} CPU cores ({platform.processor() or platform.machine()}), load average "
        f"{load[0]:.1f} at the end (the cores are shared with other jobs: read the numbers as lower bounds); "
        f"OpenCV {cv2.__version__}, GDAL {gdal.__version__}.",
        "",
        f"Input: synthetic 1920x1080 MJPEG video at 25 frames/s (0.014 m/px, lens k1 = -0.12, 10 GCPs, "
        f"EPSG:3346); output: {w} x {h} px ortho at 0.01 m/px (20 x 15 m), tiled ZSTD GeoTIFF.",
        "",
        "## End to end (`georeference_video`: decode, register, remap, compress, write)",
        "",
        "| frames | stabilise | bands | frames/s (frame loop) | total s (incl. set-up) | peak memory (max RSS, MB) | MB per frame on disk |",
        "|---:|:---:|:---:|---:|---:|---:|---:|",
    ]
    for frames, stab, bands, r in rows:
        lines.append(f"| {r['frames']} | {'yes (water mask)' if stab else 'no'} | {bands} | "
                     f"{r['frames'] / r['loop_s']:.1f} | {r['total_s']:.1f} | {r['maxrss_mb']:.0f} | "
                     f"{r['mb_per_frame']:.2f} |")
    if real:
        w_r, h_r = real[0][1]["grid"]
        lines += [
            "",
            f"Real footage: the Navizence clip (`../shared/data/real/`, 1920 x 1080 H.264, {real[0][1]['frames']} "
            f"frames) in RGB to a {w_r} x {h_r} px ortho at 0.025 m/px (the real-footage benchmark's pseudo GCPs, "
            "no stabilisation): what real river texture costs to compress, and saves.",
            "",
            "| frames | bands | frames/s (frame loop) | total s (incl. set-up) | peak memory (max RSS, MB) | MB per frame on disk |",
            "|---:|:---:|---:|---:|---:|---:|",
        ]
        lines += [f"| {r['frames']} | {bands} | {r['frames'] / r['loop_s']:.1f} | {r['total_s']:.1f} | "
                  f"{r['maxrss_mb']:.0f} | {r['mb_per_frame']:.2f} |" for bands, r in real]
    lines += [
        "",
        "## Per-frame geometry alone (one 1920x1080 RGB frame to the 2000 x 1500 grid)",
        "",
        "| method | ms per frame | frames/s |",
        "|:---|---:|---:|",
        f"| riverflow: precomputed fixed-point remap (undistortion + rectification in one) | {1000 * geo['remap']:.1f} | {1 / geo['remap']:.1f} |",
        f"| riverflow: remap composed with a stabilisation homography | {1000 * geo['remap_registered']:.1f} | {1 / geo['remap_registered']:.1f} |",
        f"| cv2.undistort + cv2.warpPerspective per frame (no precomputed maps) | {1000 * geo['undistort_warpPerspective']:.1f} | {1 / geo['undistort_warpPerspective']:.1f} |",
        f"| cv2.warpPerspective alone per frame (ignores the lens) | {1000 * geo['warpPerspective_only']:.1f} | {1 / geo['warpPerspective_only']:.1f} |",
        f"| gdalwarp -order 2 with the same GCPs (gdal_translate + gdalwarp, incl. process start and write) | {1000 * gdal_s:.0f} | {1 / gdal_s:.2f} |",
        "",
        f"Building the ortho map once: {geo['map_build_s']:.2f} s.",
        "",
        "## Accuracy of frame 0 against the true ortho (phase correlation)",
        "",
        "| method | shift (px) | normalised correlation |",
        "|:---|---:|---:|",
        f"| riverflow (homography on undistorted GCPs + lens model) | {acc['riverflow'][0]:.2f} | {acc['riverflow'][1]:.3f} |",
        f"| gdalwarp -order 2 (no lens model) | {acc['gdalwarp'][0]:.2f} | {acc['gdalwarp'][1]:.3f} |",
        "",
        "## Writing one RGB ortho frame (2000 x 1500 x 3 bytes)",
        "",
        "| GeoTIFF compression | ms per frame | MB per frame |",
        "|:---|---:|---:|",
    ]
    lines += [f"| {name} | {1000 * s:.0f} | {mb:.2f} |" for name, s, mb in comp]
    by_count = {frames: r for frames, stab, bands, r in rows if not stab and bands == "RGB"}
    if len(by_count) >= 2:
        (n0, r0), (n1, r1) = sorted(by_count.items())[0], sorted(by_count.items())[-1]
        growth = r1["maxrss_mb"] - r0["maxrss_mb"]
        gray_fps = next(r["frames"] / r["loop_s"] for _, _, bands, r in rows if bands == "gray")
        rgb_fps = r0["frames"] / r0["loop_s"]
        raw_fps = {frames: r["frames"] / r["loop_s"] for frames, _, bands, r in rows if bands == "RGB, uncompressed"}
        lines += [
            "",
            "## Notes",
            "",
            f"- Peak memory {r0['maxrss_mb']:.0f} MB at {n0} frames, {r1['maxrss_mb']:.0f} MB at {n1} "
            f"(+{growth:.0f} MB, {1024 * growth / max(1, n1 - n0):.0f} KiB per frame). Decoding, remapping and the "
            "bounded read/write queues do not grow; GDAL keeps one tile buffer per written band until the file is "
            "closed (measured with plain GDAL: 64 KiB per band at 256 px tiles, 16 KiB at 128 px), so the frame "
            "stack uses 128 px tiles: 3 x 16 KiB = 48 KiB per RGB frame.",
            f"- Aim 30 frames/s (issue 22): gray stacks reach {gray_fps:.1f}, RGB {rgb_fps:.1f} frames/s here. "
            "Decoding, rectification and compression/writing run overlapped in three threads (bounded queues), "
            "GDAL compresses with NUM_THREADS = the cores beyond two (none here: its threads only added "
            "hand-over cost on 2 cores), and an RGB frame is rectified in one three-channel remap, then split "
            "into the stack's band order; the rate is then set by the CPU time of a frame (decode + remap + "
            "ZSTD) over the cores, which other jobs share (see the load average). "
            + (f"Uncompressed (COMPRESS_STACK off): RGB {', '.join(f'{v:.1f}' for v in raw_fps.values())} frames/s "
               f"({', '.join(str(k) for k in raw_fps)} frames); ZSTD level 1 is most of a frame's CPU time (table "
               "'Writing one RGB ortho frame'). " if raw_fps else "")
            + "The precomputed remap itself is "
            "faster than per-frame cv2.undistort + cv2.warpPerspective and does both corrections in one "
            "interpolation.",
            *(["- Identical stacks (pixels, band descriptions, metadata; 'RGB', 'gray': before and after "
               "--baseline; 'uncompressed N': the uncompressed stack of N frames against the ZSTD one): "
               + ", ".join(f"{k} {'yes' if v else 'NO'}" for k, v in same.items()) + "."] if same else []),
            "- gdalwarp has no lens model: a 2nd-order polynomial through the GCPs cannot follow lens distortion "
            "plus perspective: the ortho is shifted by pixels and decorrelated (shift and correlation above).",
        ]
    lines += [""]
    os.makedirs(os.path.dirname(RESULTS), exist_ok=True)
    with open(RESULTS, "w") as f:
        f.write("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
