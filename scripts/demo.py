#!/usr/bin/env python3
"""RiverFlow demo: the whole chain on a synthetic survey, through qgis_process.

1. ``riverflow:syntheticsurvey`` writes a survey with exact ground truth
   (video, GCPs, camera calibration, FEM mesh, field points, cross-section
   and bathymetry);
2. the model ``riverflow:survey_to_validated_velocity`` georeferences the
   video, estimates the surface velocity with the bundled MF-RAFT weights,
   rasterises the FEM velocity on the same grid, validates both against
   the field points (HTML report) and integrates the discharge through the
   survey's cross-section (the model's optional discharge step);
3. the same frame stack goes through a second velocity method (LSPIV beside
   MF-RAFT, MF-RAFT beside LSPIV), with its field validation and discharge, and
   both velocity rasters are compared with the survey's exact truth over every
   water cell (``riverflow:comparerasters``): what the README asks users to do
   on their own river, done here where the truth is known;
4. a QGIS project (``riverflow_demo.qgz``) is written with every layer styled,
   and the headline numbers of both methods are printed side by side.

    bash scripts/run-demo.sh [--output demo_output] [--preset moderate] [--seed 2026] [--compare none]
"""

import argparse
import json
import os
import subprocess
import sys
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
QGIS_PROCESS = os.path.join(REPO, "scripts", "qgis-process.sh")
STYLES = os.path.join(REPO, "resources", "styles")

PRESETS = ["small", "calm", "moderate", "fast", "low_texture"]  # the PRESET enum of syntheticsurvey
#: A survey that renders, georeferences and runs MF-RAFT on two CPU cores in a few minutes.
DEMO_SURVEY = {"DURATION": 2.0, "OPTIONS": "image_width=1280; image_height=720; gsd=0.0225"}
#: Ground resolution of the demo's frame stack (m/px): close to the bundled weights' training
#: resolutions, and small enough a grid for MF-RAFT on two CPU cores in a few minutes.
DEMO_RESOLUTION = 0.03
#: Frame stride chosen so that the mean surface motion is about this many pixels per stride.
TARGET_PX_PER_STRIDE = 4.0
#: The METHOD enum of estimatevelocity and of the workflow models, in order.
METHODS = ["MF-RAFT", "RAFT (2 frames)", "LSPIV", "Farneback", "DIS"]


def qgis_process(alg_id, params, step):
    """Run one algorithm or model headless; returns its results dict (raises with its message)."""
    args = ["bash", QGIS_PROCESS, "--json", "run", alg_id, "--"] + [f"{k}={v}" for k, v in params.items()]
    t0 = time.time()
    print(f"[{step}] {alg_id} ...", flush=True)
    proc = subprocess.run(args, capture_output=True, text=True)
    out = proc.stdout
    if proc.returncode != 0 or "{" not in out:
        sys.stderr.write(proc.stdout[-4000:] + "\n" + proc.stderr[-4000:] + "\n")
        raise SystemExit(f"[{step}] {alg_id} failed (exit {proc.returncode}); see the messages above.")
    print(f"[{step}] done in {time.time() - t0:.0f} s", flush=True)
    return json.loads(out[out.find("{"):])["results"]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--output", default=os.path.join(REPO, "demo_output"))
    parser.add_argument("--preset", default="moderate", choices=PRESETS)
    parser.add_argument("--seed", type=int, default=2026)
    parser.add_argument("--method", default="MF-RAFT", choices=METHODS)
    parser.add_argument("--compare", default="auto", choices=["auto", "none"] + METHODS,
                        help="second method run on the same frame stack (auto: LSPIV, or MF-RAFT when "
                             "--method is LSPIV; none: skip)")
    args = parser.parse_args(argv)
    compare = comparison_method(args.method, args.compare)
    out = os.path.abspath(args.output)
    survey = os.path.join(out, "survey")
    results = os.path.join(out, "results")
    os.makedirs(results, exist_ok=True)

    # 1. Synthetic survey
    params = dict(DEMO_SURVEY, PRESET=PRESETS.index(args.preset), SEED=args.seed, OUTPUT_DIR=survey)
    steps = 3 if compare is None else 4
    qgis_process("riverflow:syntheticsurvey", params, f"1/{steps} survey")
    meta = json.load(open(os.path.join(survey, "survey.json")))

    # 2. Survey to validated velocity (model)
    xmin, ymin, xmax, ymax = meta["recommended_extent"]
    files = {
        "frames": os.path.join(results, "frame_stack.tif"),
        "gcps": os.path.join(results, "gcp_residuals.gpkg"),
        "footprint": os.path.join(results, "footprint.gpkg"),
        "velocity": os.path.join(results, "velocity.tif"),
        "arrows": os.path.join(results, "velocity_arrows.gpkg"),
        "fem": os.path.join(results, "fem_velocity.tif"),
        "field": os.path.join(results, "field_points_errors.gpkg"),
        "report": os.path.join(results, "validation_report.html"),
        "table": os.path.join(results, "validation_table.csv"),
        "profile": os.path.join(results, "discharge_profile.gpkg"),
        "discharge_table": os.path.join(results, "discharge.csv"),
        "discharge_report": os.path.join(results, "discharge_report.html"),
    }
    model_params = {
        "video": os.path.join(survey, "video.mp4"),
        "gcps": os.path.join(survey, "gcps.csv"),  # with z: full camera pose on the water plane
        "camera": os.path.join(survey, "camera.json"),
        "water_level": meta["water_level"],
        "resolution": resolution(meta),
        "extent": f"{xmin},{xmax},{ymin},{ymax} [{meta['crs']}]",
        "end_frame": -1,
        "method": METHODS.index(args.method),
        "frame_stride": frame_stride(meta),
        "water_mask": os.path.join(survey, "areas.gpkg") + "|layername=water",
        "mesh": os.path.join(survey, "mesh.slf"),
        "field_points": os.path.join(survey, "field_points.gpkg") + "|layername=field_points",
        "speed_field": "speed", "direction_field": "direction",
        "georeference:Frame stack": files["frames"],
        "georeference:GCP residuals": files["gcps"],
        "georeference:Ortho footprint": files["footprint"],
        "velocity:Velocity raster": files["velocity"],
        "velocity:Velocity arrows": files["arrows"],
        "fem:FEM velocity raster": files["fem"],
        "validate:Field points with errors": files["field"],
        "validate:Validation report": files["report"],
        "validate:Validation table": files["table"],
        "sections": os.path.join(survey, "sections.gpkg") + "|layername=sections",
        "bathymetry": os.path.join(survey, "bathymetry.gpkg") + "|layername=bathymetry",
        "elevation_field": "elevation",
        "discharge:Discharge profile": files["profile"],
        "discharge:Discharge table": files["discharge_table"],
        "discharge:Discharge report": files["discharge_report"],
    }
    qgis_process("riverflow:survey_to_validated_velocity", model_params, f"2/{steps} model")
    columns = [method_summary(args.method, files, survey, f"2/{steps} truth")]

    # 3. The same stack through a second method, judged the same ways
    if compare is not None:
        other = second_method_run(compare, model_params, files, survey, results, f"3/{steps} {compare}")
        columns.append(method_summary(compare, other, survey, f"3/{steps} truth"))

    # 4. QGIS project with every layer styled
    project = os.path.join(out, "riverflow_demo.qgz")
    write_project(project, survey, files, meta, args.method, columns[1:])
    print(f"[{steps}/{steps}] project written")

    print_summary(columns, meta, files, project)
    return 0


def comparison_method(method, choice):
    """The second method of the demo: None to skip; 'auto' is LSPIV, or MF-RAFT beside LSPIV."""
    if choice == "none":
        return None
    if choice == "auto":
        return "LSPIV" if method != "LSPIV" else "MF-RAFT"
    if choice == method:
        raise SystemExit(f"--compare {choice} is the --method itself; name another method or 'none'.")
    return choice


def slug(method):
    return method.lower().replace(" ", "_").replace("(", "").replace(")", "").replace("-", "")


def second_method_run(method, model_params, files, survey, results, step):
    """Velocity, field validation and discharge of ``method`` on the model's frame stack, with the
    model's own settings (stride, mask, field points, sections); returns its output files."""
    tag = slug(method)
    other = {"velocity": os.path.join(results, f"velocity_{tag}.tif"),
             "arrows": os.path.join(results, f"velocity_arrows_{tag}.gpkg"),
             "field": os.path.join(results, f"field_points_errors_{tag}.gpkg"),
             "report": os.path.join(results, f"validation_report_{tag}.html"),
             "table": os.path.join(results, f"validation_table_{tag}.csv"),
             "profile": os.path.join(results, f"discharge_profile_{tag}.gpkg"),
             "discharge_table": os.path.join(results, f"discharge_{tag}.csv"),
             "discharge_report": os.path.join(results, f"discharge_report_{tag}.html")}
    qgis_process("riverflow:estimatevelocity", {
        "FRAMES": files["frames"], "METHOD": METHODS.index(method), "FRAME_STRIDE": model_params["frame_stride"],
        "MASK": model_params["water_mask"], "OUTPUT": other["velocity"], "OUTPUT_VECTORS": other["arrows"]}, step)
    qgis_process("riverflow:validatefield", {
        "MEASUREMENTS": model_params["field_points"], "SPEED_FIELD": model_params["speed_field"],
        "DIRECTION_FIELD": model_params["direction_field"], "PREDICTION": other["velocity"], "REFERENCE": files["fem"], "OUTPUT": other["field"],
        "OUTPUT_REPORT": other["report"], "OUTPUT_TABLE": other["table"]}, step)
    if os.path.exists(files["discharge_table"]):  # the model gauged: gauge the second method the same way
        qgis_process("riverflow:discharge", {
            "VELOCITY": other["velocity"], "SECTIONS": model_params["sections"],
            "BATHYMETRY": model_params["bathymetry"], "ELEVATION_FIELD": model_params["elevation_field"],
            "WATER_LEVEL": model_params["water_level"], "OUTPUT_PROFILE": other["profile"],
            "OUTPUT_TABLE": other["discharge_table"], "OUTPUT_REPORT": other["discharge_report"]}, step)
    return other


def method_summary(method, files, survey, step):
    """One column of the summary: field-point metrics, discharge, and the raster against the exact truth."""
    truth = os.path.join(survey, "true_velocity.tif")
    versus_truth = {}
    if os.path.exists(truth):
        versus_truth = qgis_process("riverflow:comparerasters", {
            "PREDICTION": files["velocity"], "REFERENCE": truth,
            "OUTPUT_TABLE": os.path.splitext(files["velocity"])[0] + "_vs_truth.csv"}, step)
    return {"method": method, "files": files, "field": headline(files["table"]) if os.path.exists(files["table"])
            else {}, "discharge": discharge_row(files["discharge_table"]), "truth": versus_truth}


def discharge_row(table_csv):
    """The first section of the model's discharge table (None when no section was given)."""
    import csv

    if not os.path.exists(table_csv):
        return None
    row = next(csv.DictReader(open(table_csv)), None)
    if not row:
        return None
    values = {k: float(row[k]) for k in ("discharge", "discharge_low", "discharge_high")}
    values["alpha_only"] = "alpha only" in row.get("interval", "")
    return values


def resolution(meta):
    return max(meta["recommended_resolution"], DEMO_RESOLUTION)


def frame_stride(meta):
    """Stack frames between compared frames so the mean motion is ~TARGET_PX_PER_STRIDE px."""
    px_per_frame = meta["flow"]["mean_speed"] / meta["fps"] / resolution(meta)
    return max(1, int(round(TARGET_PX_PER_STRIDE / max(px_per_frame, 1e-6))))


def headline(table_csv):
    """The 'Prediction vs measured, all points' row of the validation table."""
    import csv

    for row in csv.DictReader(open(table_csv)):
        if row["comparison"].lower().startswith("prediction vs measured") and row["subset"] == "all points":
            return row
    return {}


def write_project(path, survey, files, meta, method, others=()):
    os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
    from qgis.core import (QgsApplication, QgsCoordinateReferenceSystem, QgsMeshLayer, QgsProject,
                           QgsRasterLayer, QgsVectorLayer)

    app = QgsApplication([], False)
    app.initQgis()
    map_styles = _plugin_module("map_styles")
    project = QgsProject.instance()
    project.setCrs(QgsCoordinateReferenceSystem(meta["crs"]))
    layers = [
        ("Frame stack (first frame)", "raster", files["frames"], None),
        ("FEM velocity (m/s)", "raster", files["fem"], "velocity_speed.qml"),
        (f"{method} velocity (m/s)", "raster", files["velocity"], "velocity_speed.qml"),
        ("Water, banks, boulders: water", "vector", os.path.join(survey, "areas.gpkg") + "|layername=water", None),
        ("Ortho footprint", "vector", files["footprint"], "footprint.qml"),
        ("Velocity arrows", "vector", files["arrows"], "velocity_arrows.qml"),
        ("GCP residuals", "vector", files["gcps"], "gcp_residuals.qml"),
        ("Field points (error)", "vector", files["field"], "field_points_error.qml"),
        ("Discharge profile stations", "vector", files["profile"], "discharge_profile.qml"),
        ("Cross-sections", "vector", os.path.join(survey, "sections.gpkg") + "|layername=sections", None),
    ]
    # the second method's layers, off in the picture: switch them on to compare
    hidden = {"FEM velocity", "Water, banks"}
    for other in others:
        name = other["method"]
        layers += [(f"{name} velocity (m/s), for comparison", "raster", other["files"]["velocity"],
                    "velocity_speed.qml"),
                   (f"{name} velocity arrows", "vector", other["files"]["arrows"], "velocity_arrows.qml"),
                   (f"{name} field points (error)", "vector", other["files"]["field"], "field_points_error.qml")]
        hidden |= {f"{name} velocity", f"{name} field points"}
    for name, kind, source, qml in layers:
        if not os.path.exists(source.split("|")[0]):
            continue
        layer = QgsRasterLayer(source, name) if kind == "raster" else QgsVectorLayer(source, name, "ogr")
        if not layer.isValid():
            print(f"warning: could not load {source}", file=sys.stderr)
            continue
        if qml:
            layer.loadNamedStyle(os.path.join(STYLES, qml))
            if qml == "velocity_speed.qml":
                map_styles.fit_speed_ramp(layer)  # this river's speeds, not a fixed 0-2 m/s
        elif kind == "vector" and layer.geometryType() == 2:
            layer.renderer().symbol().setOpacity(0.25)
        project.addMapLayer(layer)
        if name.startswith(tuple(hidden)):  # for comparison, off in the picture
            project.layerTreeRoot().findLayer(layer.id()).setItemVisibilityChecked(False)
    mesh = QgsMeshLayer(os.path.join(survey, "mesh.slf"), "FEM mesh", "mdal")
    if mesh.isValid():
        # QGIS 3.22 reads no CRS from a Selafin mesh: the survey's mesh.prj, else the survey's CRS
        mesh.setCrs(map_styles.mesh_crs(os.path.join(survey, "mesh.slf"), QgsCoordinateReferenceSystem(meta["crs"])))
        project.addMapLayer(mesh)
        project.layerTreeRoot().findLayer(mesh.id()).setItemVisibilityChecked(False)
    project.write(path)
    render_overview(project, os.path.splitext(path)[0] + ".png", map_styles, method)
    app.exitQgis()


def _plugin_module(name):
    """A module of this checkout's processing_provider, imported as the plugin package 'riverflow'."""
    import importlib

    from package_link import import_checkout

    import_checkout(REPO)
    return importlib.import_module(f"riverflow.processing_provider.{name}")


def render_overview(project, png, map_styles, method):
    """A picture of the project's map (velocity, arrows, points) with its legend and a scale bar."""
    from qgis.core import QgsRectangle

    root = project.layerTreeRoot()
    layers = [lt.layer() for lt in root.findLayers() if lt.isVisible() and lt.layer() is not None]
    velocity = [lyr for lyr in layers if lyr.name().endswith("velocity (m/s)")]
    extent = QgsRectangle(velocity[0].extent()) if velocity else layers[0].extent()
    extent.scale(1.05)
    legend = [lyr for lyr in layers if not lyr.name().startswith("Frame stack")]  # the backdrop needs none
    layout = map_styles.map_layout(project, layers, extent, f"RiverFlow demo: {method} surface velocity", legend)
    if not map_styles.export_png(layout, png):
        print(f"warning: could not write {png}", file=sys.stderr)


def print_summary(columns, meta, files, project):
    """The headline numbers, one column per method."""

    def num(values, key, fmt="{:.3f}"):
        try:
            return fmt.format(float(values[key]))
        except (KeyError, TypeError, ValueError):
            return "n/a"

    def row(label, cells):
        print(f"    {label:<26}" + "".join(f"{c:<22}" for c in cells))

    print()
    print(f"RiverFlow demo: synthetic survey '{meta['preset']}' (seed {meta['seed']}), "
          f"true mean surface speed {meta['flow']['mean_speed']:.3f} m/s")
    print(f"    {'':<26}" + "".join(f"{c['method']:<22}" for c in columns))
    counts = sorted({num(c["field"], "count", "{:.0f}") for c in columns})
    print(f"  Velocity vs {'/'.join(counts)} field points (prediction vs measured):")
    row("EPE_phys (m/s)", [f"{num(c['field'], 'epe_phys_mean_ms')} +/- {num(c['field'], 'epe_phys_std_ms')}"
                           for c in columns])
    row("AAE (deg, Eq. 11)", [num(c["field"], "aae_mean_deg", "{:.1f}") for c in columns])
    row("MAPE (%)", [num(c["field"], "mape_pct", "{:.1f}") for c in columns])
    row("RMSE speed (m/s)", [num(c["field"], "rmse_speed_ms") for c in columns])
    if any(c["truth"] for c in columns):
        print("  Velocity vs the exact truth, every water cell with a velocity:")
        row("cells", [num(c["truth"], "COUNT", "{:.0f}") for c in columns])
        row("EPE_phys (m/s)", [f"{num(c['truth'], 'EPE_MEAN')} +/- {num(c['truth'], 'EPE_STD')}" for c in columns])
        row("MAPE (%)", [num(c["truth"], "MAPE", "{:.1f}") for c in columns])
    if any(c["discharge"] for c in columns):
        true_q = meta.get("true_discharge")
        print("  Discharge (m3/s)" + (f", true {true_q:.3f}:" if true_q else ":"))
        row("Q", [num(c["discharge"], "discharge") for c in columns])
        row("5-95 % interval", [f"[{num(c['discharge'], 'discharge_low')}, {num(c['discharge'], 'discharge_high')}]"
                                for c in columns])
        if true_q:
            row("error", [f"{100 * (c['discharge']['discharge'] / true_q - 1):+.1f} %" if c["discharge"] else "n/a"
                          for c in columns])
        for c in columns:
            if c["discharge"] and c["discharge"]["alpha_only"]:
                print(f"    ({c['method']}: the interval covers the alpha range only, not the velocity error;\n"
                      "     its raster has no speed_std at the section, as from a single time window)")
    print()
    print(f"  QGIS project        {project}")
    print(f"  Map picture         {os.path.splitext(project)[0] + '.png'}")
    print(f"  Validation report   {files['report']}")
    if columns[0]["discharge"]:
        print(f"  Discharge report    {files['discharge_report']}")
    for c in columns[1:]:
        print(f"  {c['method'] + ' outputs':<20}" + ", ".join(os.path.basename(c["files"][k]) for k in
                                                       ("velocity", "report", "discharge_report")
                                                       if os.path.exists(c["files"][k])))
    print(f"  All outputs         {os.path.dirname(files['velocity'])}")


if __name__ == "__main__":
    sys.exit(main())
