#!/usr/bin/env python3
"""Run a RiverFlow model over a folder of surveys, in parallel, with one summary table.

Each sub-folder of SURVEYS is one survey and holds (names as the synthetic
survey writes them; other names are found by extension):

    video.mp4 (or any .mp4/.mov/.avi/.mkv)    the UAV video
    gcps.csv (x,y,z,col,row) or gcps.points  ground control points
    camera.json                              optional lens calibration
    survey.json                              optional: water_level, recommended_resolution,
                                             recommended_extent, crs
    areas.gpkg (layer water)                 optional water mask

    /usr/bin/python3 scripts/batch_surveys.py SURVEYS OUTPUT [--jobs 2] [--method LSPIV]

Every survey runs in its own ``qgis_process`` process (up to ``--jobs`` at
once, default the number of cores). A survey that fails is reported in the
table with its error and does not stop the others. The table is written to
OUTPUT/summary.csv and printed. Exit status: 0 when all succeeded, 1 when some
failed, 2 on bad arguments.
"""

import argparse
import concurrent.futures
import csv
import glob
import json
import os
import subprocess
import sys
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
QGIS_PROCESS = os.path.join(REPO, "scripts", "qgis-process.sh")
METHODS = ["MF-RAFT", "RAFT (2 frames)", "LSPIV", "Farneback", "DIS"]
VIDEO_EXT = (".mp4", ".mov", ".avi", ".mkv", ".MP4", ".MOV")


class SurveyError(Exception):
    pass


def find_inputs(folder):
    """The model inputs of one survey folder; SurveyError names what is missing."""
    videos = [p for p in sorted(glob.glob(os.path.join(folder, "*"))) if p.endswith(VIDEO_EXT)]
    if not videos:
        raise SurveyError("no video (.mp4/.mov/.avi/.mkv) in the folder")
    # the CSV first: its z values let georeferencing solve the full camera pose with WATER_LEVEL
    gcps = [os.path.join(folder, n) for n in ("gcps.csv", "gcps.points") if os.path.exists(os.path.join(folder, n))]
    gcps = gcps or sorted(glob.glob(os.path.join(folder, "*.points")))
    if not gcps:
        raise SurveyError("no GCP file (gcps.points / gcps.csv / *.points) in the folder")
    params = {"video": videos[0], "gcps": gcps[0]}
    camera = os.path.join(folder, "camera.json")
    if os.path.exists(camera):
        params["camera"] = camera
    meta_path = os.path.join(folder, "survey.json")
    if os.path.exists(meta_path):
        try:
            meta = json.load(open(meta_path))
        except ValueError as err:
            raise SurveyError(f"survey.json is not valid JSON: {err}") from err
        if meta.get("water_level") is not None:
            params["water_level"] = meta["water_level"]
        if meta.get("recommended_resolution"):
            params["resolution"] = meta["recommended_resolution"]
        ext = meta.get("recommended_extent")
        if ext and meta.get("crs"):
            # QGIS extent string: xmin,xmax,ymin,ymax [CRS]
            params["extent"] = f"{ext[0]},{ext[2]},{ext[1]},{ext[3]} [{meta['crs']}]"
    areas = os.path.join(folder, "areas.gpkg")
    if os.path.exists(areas):
        params["water_mask"] = f"{areas}|layername=water"
    return params


def run_survey(folder, out_root, method, frame_stride, model, timeout):
    name = os.path.basename(os.path.normpath(folder))
    out = os.path.join(out_root, name)
    os.makedirs(out, exist_ok=True)
    t0 = time.time()
    row = {"survey": name, "status": "failed", "seconds": "", "mean_speed_ms": "", "frames": "",
           "gcp_rmse_px": "", "frame_stride": "", "quality": "", "quality_flags": "", "velocity": "", "error": ""}
    try:
        params = find_inputs(folder)
        params.update({"method": METHODS.index(method), "frame_stride": frame_stride,
                       "georeference:Frame stack": os.path.join(out, "frame_stack.tif"),
                       "georeference:GCP residuals": os.path.join(out, "gcp_residuals.gpkg"),
                       "georeference:Ortho footprint": os.path.join(out, "footprint.gpkg"),
                       "velocity:Velocity raster": os.path.join(out, "velocity.tif"),
                       "velocity:Velocity arrows": os.path.join(out, "velocity_arrows.gpkg")})
        # An argument list, never a shell string: survey paths come from the user.
        args = ["bash", QGIS_PROCESS, "--json", "run", model, "--"] + [f"{k}={v}" for k, v in params.items()]
        proc = subprocess.run(args, capture_output=True, text=True, timeout=timeout)
        text = proc.stdout
        if proc.returncode != 0 or "{" not in text:
            lines = [ln for ln in (proc.stderr + "\n" + proc.stdout).splitlines() if ln.strip()]
            msg = next((ln for ln in reversed(lines) if "rror" in ln or "xception" in ln), lines[-1] if lines else "")
            raise SurveyError(msg.strip() or f"qgis_process exited with {proc.returncode}")
        result = json.loads(text[text.find("{"):]).get("results", {})
        row.update(status="ok", velocity=os.path.join(out, "velocity.tif"))
        for key, col in (("georeference:FRAMES", "frames"), ("georeference:RMSE_PX", "gcp_rmse_px")):
            if key in result:
                row[col] = result[key]
        row["mean_speed_ms"] = mean_speed(row["velocity"])
        row.update(quality_flags(row["velocity"]))
    except subprocess.TimeoutExpired:
        row["error"] = f"timed out after {timeout} s"
    except (SurveyError, OSError, ValueError) as err:
        row["error"] = str(err)
    row["seconds"] = f"{time.time() - t0:.1f}"
    return row


def quality_flags(path):
    """The velocity step's verdict on its own result: the stride it used and its warnings (the motion check,
    the consensus check, displacements outside what the method reads), from the raster's metadata."""
    try:
        from osgeo import gdal

        meta = gdal.Open(path).GetMetadata() or {}
    except Exception:  # the run succeeded; its metadata are a convenience
        return {}
    warnings = [w.strip() for w in meta.get("RIVERFLOW_WARNINGS", "").split("\n") if w.strip()]
    return {"frame_stride": meta.get("RIVERFLOW_FRAME_STRIDE", ""),
            "quality": f"{len(warnings)} warning(s)" if warnings else "no warning",
            "quality_flags": " | ".join(warnings)}


def mean_speed(path):
    try:
        from osgeo import gdal

        ds = gdal.Open(path)
        band = ds.GetRasterBand(3)
        stats = band.ComputeStatistics(False)
        return f"{stats[2]:.3f}"
    except Exception:  # statistics are a convenience; the run itself succeeded
        return ""


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    parser.add_argument("surveys", help="folder holding one sub-folder per survey")
    parser.add_argument("output", help="folder for the results (one sub-folder per survey + summary.csv)")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--method", choices=METHODS, default="MF-RAFT")
    parser.add_argument("--frame-stride", type=int, default=0, help="0 (default) = auto, from the motion check")
    parser.add_argument("--model", default="riverflow:survey_to_velocity")
    parser.add_argument("--timeout", type=int, default=3600, help="seconds per survey")
    args = parser.parse_args(argv)
    if not os.path.isdir(args.surveys):
        parser.error(f"{args.surveys} is not a folder")
    folders = sorted(p for p in glob.glob(os.path.join(args.surveys, "*")) if os.path.isdir(p))
    if not folders:
        parser.error(f"{args.surveys} has no survey sub-folders")
    os.makedirs(args.output, exist_ok=True)
    rows = []
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        futures = [pool.submit(run_survey, f, args.output, args.method, args.frame_stride, args.model, args.timeout)
                   for f in folders]
        for fut in concurrent.futures.as_completed(futures):
            row = fut.result()
            rows.append(row)
            print(f"{row['survey']}: {row['status']}" + (f" ({row['error']})" if row["error"] else ""),
                  file=sys.stderr)
    rows.sort(key=lambda r: r["survey"])
    summary = os.path.join(args.output, "summary.csv")
    with open(summary, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    print(f"{'survey':24s} {'status':7s} {'seconds':>8s} {'mean m/s':>9s} {'quality':14s} error")
    for r in rows:
        print(f"{r['survey']:24s} {r['status']:7s} {r['seconds']:>8s} {r['mean_speed_ms']:>9s} {r['quality']:14s} "
              f"{r['error']}")
        if r["quality_flags"]:
            print(f"    {r['quality_flags']}")
    print(f"summary: {summary}")
    return 0 if all(r["status"] == "ok" for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
