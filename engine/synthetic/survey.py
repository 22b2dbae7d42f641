"""Create a complete synthetic survey folder (the files a real campaign gives, plus the truth).

``create_survey(output_dir, preset, seed, progress, **overrides)`` writes, in
``output_dir`` (all or nothing: the folder appears only when complete):

=====================  ==============================================================
video.mp4              the UAV video (mp4v)
gcps.points            GCPs, QGIS Georeferencer format (sourceY = minus the row)
gcps.csv               GCPs: id,x,y,z,col,row
camera.json            camera_matrix, dist_coeffs (k1,k2,p1,p2,k3), image size
camera_track.csv       per-frame camera rotation (jitter) relative to frame 0
mesh.2dm + mesh.prj    FEM mesh (SMS 2DM, z = bed elevation) ...
mesh_velocity.dat      ... and its node velocity (ASCII DAT vector dataset)
mesh.slf               the same mesh and velocity as one Selafin file
comsol_export.txt      the node velocities as a COMSOL-like ``x y u v`` export
field_points.gpkg/csv  current-meter points: speed, direction (+ the truth)
true_velocity.tif      exact surface velocity on the recommended grid
areas.gpkg             polygons: water, banks, boulders
survey.json            every parameter, camera pose, grid, flow statistics
README.md              what is where
=====================  ==============================================================

Deterministic: the same preset, seed and overrides give the same files.
"""

import dataclasses
import json
import math
import os

import numpy as np

from ..atomic import atomic_directory
from ..errors import RiverFlowError
from ..progress import Progress
from .camera import Camera
from .fem_model import build_fem_mesh
from .field_campaign import place_gcps, sample_field_points
from .flow_field import SurfaceFlow
from .gauging import ALPHA_TRUE, gauging_section, write_gauging_files
from .presets import resolve_parameters
from .reach import CRS_EPSG, Reach
from .render import SurveyRenderer

NICE_RESOLUTIONS = (0.002, 0.005, 0.01, 0.012, 0.015, 0.02, 0.025, 0.03, 0.04, 0.05, 0.06, 0.08,
                    0.1, 0.15, 0.2, 0.25, 0.5, 1.0)


@dataclasses.dataclass
class SurveyFiles:
    """Paths of everything :func:`create_survey` wrote."""

    folder: str
    video: str
    gcps_points: str
    gcps_csv: str
    camera: str
    camera_track: str
    mesh_2dm: str
    mesh_dat: str
    mesh_selafin: str
    comsol_export: str
    field_points: str
    field_points_csv: str
    true_velocity: str
    areas: str
    survey_json: str
    readme: str
    sections: str
    bathymetry: str

    @classmethod
    def in_folder(cls, folder):
        j = lambda name: os.path.join(folder, name)  # noqa: E731
        return cls(folder, j("video.mp4"), j("gcps.points"), j("gcps.csv"), j("camera.json"),
                   j("camera_track.csv"), j("mesh.2dm"), j("mesh_velocity.dat"), j("mesh.slf"),
                   j("comsol_export.txt"), j("field_points.gpkg"), j("field_points.csv"),
                   j("true_velocity.tif"), j("areas.gpkg"), j("survey.json"), j("README.md"),
                   j("sections.gpkg"), j("bathymetry.gpkg"))


@dataclasses.dataclass
class SyntheticWorld:
    """Everything of a survey in memory (what the files describe), for tests and tools."""

    params: object
    seed: int
    reach: Reach
    flow: SurfaceFlow
    camera: Camera
    renderer: SurveyRenderer
    gcps: object
    crs_wkt: str
    visible_half_length: float


def crs_wkt():
    """WKT of the survey CRS; "" where GDAL is missing (the training stream needs no CRS)."""
    try:
        from osgeo import osr
    except ImportError:
        return ""

    srs = osr.SpatialReference()
    srs.ImportFromEPSG(CRS_EPSG)
    return srs.ExportToWkt()


def _rngs(seed):
    # one independent stream per component: changing the video length does not move the boulders
    seqs = np.random.SeedSequence(int(seed)).spawn(5)
    return [np.random.default_rng(s) for s in seqs]


def build_world(preset="moderate", seed=0, progress=None, with_renderer=True, **overrides):
    """Reach, flow, camera, GCPs and (``with_renderer``) the renderer of a survey; writes nothing."""
    progress = progress or Progress()
    p = resolve_parameters(preset, **overrides)
    rng_geom, rng_flow, rng_gcp, rng_render, _ = _rngs(seed)
    reach = Reach(p, rng_geom)
    f = 0.5 * p.image_width / math.tan(math.radians(p.horizontal_fov) / 2)
    altitude = p.gsd * f * math.cos(math.radians(p.tilt))
    tx, ty = reach.to_map(0.0, reach.centreline(0.0))
    target = (float(tx), float(ty), p.water_level)
    camera = Camera.looking_at(target, reach.left, altitude, p.tilt, p.horizontal_fov,
                               p.image_width, p.image_height, p.dist_coeffs)
    # the reach must reach beyond the picture on both sides (truth, mesh and upstream inflow)
    footprint = p.image_width * p.gsd * (1.0 + math.sin(math.radians(p.tilt)))
    visible_half_length = 0.5 * p.image_width * p.gsd
    reach.half_length = max(reach.half_length, 0.5 * footprint * 1.3 + 3.0 + p.mean_speed * 4.0)
    flow = SurfaceFlow(reach)
    flow.place_boulders(rng_flow, visible_half_length, progress.info)
    progress.update(0.1, "GCP markers")
    gcps = place_gcps(reach, camera, p, visible_half_length)
    renderer = None
    if with_renderer:
        renderer = SurveyRenderer(reach, flow, camera, p, rng_render, progress.sub(0.1, 1.0))
        renderer.set_gcps(gcps.xyz[:, :2], gcps.marker_size)
    return SyntheticWorld(p, int(seed), reach, flow, camera, renderer, gcps, crs_wkt(), visible_half_length)


def recommended_grid(world):
    """Ground resolution about the GSD (rounded to a usual value) and the extent in view."""
    from ..geotiff import Grid

    p, cam = world.params, world.camera
    res = p.truth_resolution or next((r for r in NICE_RESOLUTIONS if r >= 0.95 * p.gsd), NICE_RESOLUTIONS[-1])
    w, h = cam.width, cam.height
    m = 0.03
    cols = np.concatenate([np.linspace(m, 1 - m, 50) * (w - 1), np.full(50, (1 - m) * (w - 1)),
                           np.linspace(1 - m, m, 50) * (w - 1), np.full(50, m * (w - 1))])
    rows = np.concatenate([np.full(50, m * (h - 1)), np.linspace(m, 1 - m, 50) * (h - 1),
                           np.full(50, (1 - m) * (h - 1)), np.linspace(1 - m, m, 50) * (h - 1)])
    X, Y = cam.rays_to_plane(cam.normalised_rays(cols, rows), p.water_level)
    # snapped to whole cells and rounded, so the extent prints as the user would type it
    xmin = round(math.floor(np.min(X) / res) * res, 6)
    ymin = round(math.floor(np.min(Y) / res) * res, 6)
    xmax = round(math.ceil(np.max(X) / res) * res, 6)
    ymax = round(math.ceil(np.max(Y) / res) * res, 6)
    return Grid.from_extent(xmin, ymin, xmax, ymax, res, world.crs_wkt), np.column_stack([X, Y])


def create_survey(output_dir, preset="moderate", seed=0, progress=None, **overrides):
    """Write a synthetic survey into ``output_dir``; returns :class:`SurveyFiles`.

    ``overrides``: any :class:`~.presets.SurveyParameters` field (e.g.
    ``duration=2``, ``fps=25``, ``texture_style="foam"``, ``noise_sigma=4``,
    ``blur_sigma=1``, ``gsd=0.02``, ``fem_error=False``).

    ``output_dir`` must be new, empty, or an earlier survey holding nothing
    but its own files: the folder is replaced as a whole, so one holding
    anything else is refused (:func:`_check_survey_folder`), never emptied.
    """
    progress = progress or Progress()
    output_dir = os.path.abspath(output_dir)
    if os.path.isfile(output_dir):
        raise RiverFlowError(f"{output_dir} is a file; give a folder for the survey.")
    _check_survey_folder(output_dir)
    progress.update(0.0, "building the reach")
    world = build_world(preset, seed, progress.sub(0.0, 0.12), **overrides)
    p = world.params
    with atomic_directory(output_dir) as tmp:
        files = SurveyFiles.in_folder(tmp)
        grid, footprint = recommended_grid(world)
        progress.update(0.12, "true velocity raster")
        truth_stats = _write_truth(files.true_velocity, world, grid, progress.sub(0.12, 0.14))
        progress.update(0.14, "FEM mesh")
        mesh = build_fem_mesh(world.reach, world.flow, p, _rngs(seed)[4])
        _write_mesh(files, mesh, world)
        progress.update(0.15, "field campaign")
        field = sample_field_points(world.reach, world.flow, world.camera, p, _rngs(seed)[2])
        _write_field_points(files, field, world.crs_wkt)
        _write_gcps(files, world)
        _write_areas(files.areas, world)
        section = gauging_section(world)
        write_gauging_files(files.sections, files.bathymetry, section, world.crs_wkt)
        with open(files.camera, "w", encoding="utf-8") as out:
            json.dump(world.camera.to_json(), out, indent=2)
        progress.update(0.16, "rendering the video")
        track = _write_video(files.video, world, progress.sub(0.16, 0.99))
        _write_camera_track(files.camera_track, track)
        survey = _survey_description(world, grid, footprint, mesh, field, truth_stats, track)
        survey["true_discharge"] = section.true_discharge
        survey["written_by"] = WRITTEN_BY
        survey["files"] = survey_file_names()
        survey["gauging_section"] = {
            "line": section.line.tolist(), "true_discharge_m3s": section.true_discharge,
            "true_area_m2": section.true_area, "true_width_m": section.true_width,
            "alpha_true": ALPHA_TRUE, "bed_points": int(len(section.bed_elevation)),
            "note": "true_discharge = sum(alpha_true * normal surface velocity * depth * dw); "
                    "sections.gpkg (layer sections), bathymetry.gpkg (layer bathymetry, field elevation)"}
        with open(files.survey_json, "w", encoding="utf-8") as out:
            json.dump(survey, out, indent=2)
        _write_readme(files.readme, survey)
        _check_survey_folder(output_dir)  # again: files put there while the survey was rendering
    progress.update(1.0, "survey written")
    return SurveyFiles.in_folder(output_dir)


#: files of a survey folder beyond the SurveyFiles fields (the 2DM's CRS)
_EXTRA_NAMES = ("mesh.prj",)
#: side-cars that QGIS, GDAL or SQLite add beside a survey's own files when they are opened
_SIDE_CARS = (".aux.xml", "-wal", "-shm", "-journal")
#: ``written_by`` of survey.json: how a folder this engine wrote is told from a user's own
WRITTEN_BY = "riverflow:syntheticsurvey"


def survey_file_names():
    """Names of the files a survey folder holds (what :func:`create_survey` writes)."""
    files = SurveyFiles.in_folder("")
    return sorted([getattr(files, f.name) for f in dataclasses.fields(files) if f.name != "folder"]
                  + list(_EXTRA_NAMES))


def _check_survey_folder(folder):
    """Refuse a folder that holds anything the survey does not write itself.

    The survey replaces its folder as a whole (all or nothing), so it may do
    that only to an empty folder or to an earlier survey: survey.json written
    by this engine and nothing but the survey's own files (and their side-cars).
    """
    if os.path.isfile(folder):
        raise RiverFlowError(f"{folder} is a file; give a folder for the survey.")
    if not os.path.isdir(folder) or not os.listdir(folder):
        return
    own = set(survey_file_names())
    entries = sorted(os.listdir(folder))
    foreign = [name for name in entries
               if name not in own and not any(name.endswith(c) and name[:-len(c)] in own for c in _SIDE_CARS)
               or os.path.isdir(os.path.join(folder, name))]
    earlier = _earlier_survey(os.path.join(folder, "survey.json"))
    if foreign or not earlier:
        shown = ", ".join(foreign[:5] or entries[:5]) + (" ..." if len(foreign or entries) > 5 else "")
        why = (f"it holds {shown}, which the survey does not write" if foreign else
               f"it holds {shown} but no survey.json of an earlier survey")
        raise RiverFlowError(
            f"{folder} is not empty: {why}. The survey replaces the whole folder, so those files would be lost. "
            "Choose a new or empty folder (or move your files out of this one).")


def _earlier_survey(path):
    """True when ``path`` is the survey.json of a survey this engine wrote."""
    try:
        with open(path, encoding="utf-8") as f:
            meta = json.load(f)
    except (OSError, ValueError):
        return False
    if not isinstance(meta, dict):
        return False
    # surveys written before ``written_by`` existed: the keys every survey.json has
    return meta.get("written_by") == WRITTEN_BY or {"preset", "seed", "frame_count", "parameters"} <= set(meta)


# ---------------------------------------------------------------------- writers
def _write_truth(path, world, grid, progress):
    from ..geotiff import write_velocity_raster

    X, Y = grid.cell_centres()
    u = np.empty(grid.shape)
    v = np.empty(grid.shape)
    rows = max(1, 200000 // max(1, grid.width))
    for r0 in range(0, grid.height, rows):
        sl = slice(r0, r0 + rows)
        u[sl], v[sl] = world.flow.velocity(X[sl], Y[sl])
        progress.update(min(1.0, (r0 + rows) / grid.height))
    water = world.reach.in_water(X, Y)
    u[~water] = np.nan
    v[~water] = np.nan
    speed = np.hypot(u, v)
    write_velocity_raster(path, grid, u, v, metadata={"RIVERFLOW_SOURCE": "synthetic truth",
                                                      "RIVERFLOW_SURVEY_SEED": world.seed})
    return {"mean_speed": float(np.nanmean(speed)), "max_speed": float(np.nanmax(speed)),
            "p15_speed": float(np.nanpercentile(speed, 15)), "p85_speed": float(np.nanpercentile(speed, 85)),
            "water_cells": int(np.count_nonzero(water))}


def _write_mesh(files, mesh, world):
    from ..mesh_formats import write_2dm, write_comsol_text, write_dat_vector, write_selafin

    nodes3 = np.column_stack([mesh.nodes, mesh.bed])
    write_2dm(files.mesh_2dm, nodes3, mesh.triangles, crs_wkt=world.crs_wkt, name="synthetic river reach")
    uv = np.stack([mesh.u, mesh.v], axis=-1)[None]
    write_dat_vector(files.mesh_dat, "velocity", [0.0], uv, n_faces=len(mesh.triangles))
    write_selafin(files.mesh_selafin, mesh.nodes, mesh.triangles,
                  {"VELOCITY U": mesh.u[None], "VELOCITY V": mesh.v[None],
                   "WATER DEPTH": mesh.depth[None], "BOTTOM": mesh.bed[None]},
                  [0.0], title="RiverFlow synthetic reach")
    p = world.params
    write_comsol_text(files.comsol_export, mesh.nodes, mesh.u, mesh.v, header_lines=(
        "Model: RiverFlow synthetic reach (shallow-water surrogate)",
        f"Preset: {p.name}, seed {world.seed}",
        f"Coordinate system: EPSG:{CRS_EPSG}",
        "Description: Surface velocity, x component (m/s); y component (m/s)",
        f"Nodes: {len(mesh.nodes)}"))


def _ogr_layer(ds, name, geom_type, crs, fields):
    from osgeo import ogr, osr

    srs = osr.SpatialReference()
    srs.ImportFromWkt(crs)
    layer = ds.CreateLayer(name, srs, geom_type)
    for fname, ftype in fields:
        layer.CreateField(ogr.FieldDefn(fname, ftype))
    return layer


def _write_field_points(files, field, crs):
    from osgeo import ogr

    ogr.UseExceptions()
    names = ["speed", "direction", "u", "v", "true_speed", "true_direction", "true_u", "true_v", "depth"]
    ds = ogr.GetDriverByName("GPKG").CreateDataSource(files.field_points)
    layer = _ogr_layer(ds, "field_points", ogr.wkbPoint, crs,
                       [("point_id", ogr.OFTInteger)] + [(n, ogr.OFTReal) for n in names])
    rows = []
    for i in range(len(field.xy)):
        feat = ogr.Feature(layer.GetLayerDefn())
        feat.SetField("point_id", i + 1)
        values = [float(getattr(field, n)[i]) for n in names]
        for n, val in zip(names, values):
            feat.SetField(n, val)
        geom = ogr.Geometry(ogr.wkbPoint)
        geom.AddPoint_2D(float(field.xy[i, 0]), float(field.xy[i, 1]))
        feat.SetGeometry(geom)
        layer.CreateFeature(feat)
        rows.append([i + 1, field.xy[i, 0], field.xy[i, 1]] + values)
    ds = None
    with open(files.field_points_csv, "w", encoding="utf-8", newline="\n") as out:
        out.write("point_id,x,y," + ",".join(names) + "\n")
        for r in rows:
            out.write(f"{r[0]},{r[1]:.4f},{r[2]:.4f}," + ",".join(f"{v:.6f}" for v in r[3:]) + "\n")


def _write_gcps(files, world):
    # The georeferencing step's own writers, so both files follow exactly the conventions it reads:
    # .points counts from the top-left pixel corner (QGIS Georeferencer), the CSV from its centre.
    from ..georeference.gcps import GcpSet, write_gcps_csv, write_points

    g = world.gcps
    gcps = GcpSet([str(i) for i in g.ids], np.asarray(g.xyz, dtype=np.float64),
                  np.asarray(g.pixels, dtype=np.float64), world.crs_wkt)
    write_points(files.gcps_points, gcps)
    write_gcps_csv(files.gcps_csv, gcps)


def _write_areas(path, world):
    from osgeo import ogr

    ogr.UseExceptions()
    reach = world.reach
    ds = ogr.GetDriverByName("GPKG").CreateDataSource(path)

    def polygon(rings):
        poly = ogr.Geometry(ogr.wkbPolygon)
        for ring in rings:
            lr = ogr.Geometry(ogr.wkbLinearRing)
            for x, y in ring:
                lr.AddPoint_2D(float(x), float(y))
            lr.CloseRings()
            poly.AddGeometry(lr)
        return poly

    ring, holes = reach.water_polygon()
    water = _ogr_layer(ds, "water", ogr.wkbPolygon, world.crs_wkt, [("name", ogr.OFTString)])
    feat = ogr.Feature(water.GetLayerDefn())
    feat.SetField("name", "water surface")
    feat.SetGeometry(polygon([ring] + holes))
    water.CreateFeature(feat)
    banks = _ogr_layer(ds, "banks", ogr.wkbPolygon, world.crs_wkt, [("side", ogr.OFTString)])
    for side, ring in zip(("right", "left"), reach.bank_polygons()):
        feat = ogr.Feature(banks.GetLayerDefn())
        feat.SetField("side", side)
        feat.SetGeometry(polygon([ring]))
        banks.CreateFeature(feat)
    boulders = _ogr_layer(ds, "boulders", ogr.wkbPolygon, world.crs_wkt,
                          [("emergent", ogr.OFTInteger), ("radius", ogr.OFTReal), ("crest_depth", ogr.OFTReal)])
    for b in reach.boulders:
        feat = ogr.Feature(boulders.GetLayerDefn())
        feat.SetField("emergent", int(b.emergent))
        feat.SetField("radius", b.radius)
        feat.SetField("crest_depth", b.crest_depth)
        feat.SetGeometry(polygon([reach.boulder_ring(b)]))
        boulders.CreateFeature(feat)
    ds = None


def _write_video(path, world, progress):
    import cv2

    from ..atomic import atomic_path

    p = world.params
    track = []
    with atomic_path(path) as tmp:
        writer = cv2.VideoWriter(tmp, cv2.VideoWriter_fourcc(*"mp4v"), float(p.fps),
                                 (p.image_width, p.image_height))
        if not writer.isOpened():
            raise RiverFlowError("OpenCV cannot write an mp4v video here. Install an OpenCV build with "
                                 "FFmpeg (python3-opencv or opencv-python-headless).")
        try:
            for k, t, frame, cam in world.renderer.frames(progress):
                writer.write(cv2.cvtColor(frame, cv2.COLOR_RGB2BGR))
                track.append((k, t, cam.rvec, (cam.R @ world.camera.R.T)))
        finally:
            writer.release()
        cap = cv2.VideoCapture(tmp)
        ok, first = cap.read()
        count = int(cap.get(cv2.CAP_PROP_FRAME_COUNT))
        cap.release()
        if not ok or first is None or first.shape[:2] != (p.image_height, p.image_width):
            raise RiverFlowError("OpenCV wrote a video it cannot read back (mp4v codec missing?). Install an "
                                 "OpenCV build with FFmpeg support.")
        if count and count != p.frame_count:
            progress.info(f"The video reports {count} frames, {p.frame_count} were written.")
    return track


def _write_camera_track(path, track):
    import cv2

    with open(path, "w", encoding="utf-8", newline="\n") as out:
        out.write("frame,time_s,jitter_rx,jitter_ry,jitter_rz,rvec_x,rvec_y,rvec_z\n")
        for k, t, rvec, dR in track:
            jr = cv2.Rodrigues(dR)[0].ravel()
            out.write(f"{k},{t:.6f},{jr[0]:.9e},{jr[1]:.9e},{jr[2]:.9e},{rvec[0]:.12f},{rvec[1]:.12f},"
                      f"{rvec[2]:.12f}\n")


def _survey_description(world, grid, footprint, mesh, field, truth_stats, track):
    p, cam, reach = world.params, world.camera, world.reach
    params = dataclasses.asdict(p)
    jitter = np.array([np.linalg.norm(r[2] - track[0][2]) for r in track]) * cam.focal if track else [0]
    xmin, ymin, xmax, ymax = (round(v, 6) for v in grid.extent)
    return {
        "generator": "RiverFlow synthetic survey",
        "preset": p.name, "seed": world.seed, "parameters": params,
        "crs": f"EPSG:{CRS_EPSG}", "crs_wkt": world.crs_wkt,
        "fps": p.fps, "frame_count": p.frame_count, "duration_s": p.frame_count / p.fps,
        "image_width": p.image_width, "image_height": p.image_height,
        "water_level": p.water_level, "bank_elevation": p.water_level + p.bank_height,
        "pixel_convention": "col,row in gcps.csv are OpenCV image coordinates (the centre of the top-left "
                            "pixel is (0, 0), as in camera.json); gcps.points follows the QGIS Georeferencer "
                            "(the top-left pixel corner is (0, 0): sourceX = col + 0.5, sourceY = -(row + 0.5))",
        "recommended_resolution": grid.res,
        "recommended_extent": [xmin, ymin, xmax, ymax],
        "recommended_grid": {"x0": round(grid.x0, 6), "y0": round(grid.y0, 6), "res": grid.res, "width": grid.width,
                             "height": grid.height},
        "footprint_water_plane": [[float(x), float(y)] for x, y in footprint[::10]],
        "camera": {"centre": cam.C.tolist(), "rotation_world_to_camera": cam.R.tolist(),
                   "rvec": cam.rvec.tolist(), "tvec": cam.tvec.tolist(), "focal_px": cam.focal,
                   "altitude_above_water": float(cam.C[2] - p.water_level), "tilt_deg": p.tilt,
                   "jitter_rms_px": float(np.sqrt(np.mean(np.square(jitter)))),
                   "jitter_max_px": float(np.max(jitter)),
                   "camera_matrix": cam.K.tolist(), "dist_coeffs": cam.dist.tolist()},
        "reach": {"origin": reach.origin.tolist(), "axis_azimuth_deg": p.axis_azimuth,
                  "length_m": 2 * reach.half_length, "mean_width_m": p.width,
                  "boulders": [dataclasses.asdict(b) for b in reach.boulders]},
        "flow": dict(truth_stats, mean_section_speed=p.mean_speed,
                     thalweg_speed=1.25 * p.mean_speed,
                     max_px_per_frame=truth_stats["max_speed"] / p.fps / p.gsd),
        "gcp_marker_size_m": world.gcps.marker_size,
        "gcps": [{"id": i, "x": float(x), "y": float(y), "z": float(z), "col": float(c), "row": float(r)}
                 for i, (x, y, z), (c, r) in zip(world.gcps.ids, world.gcps.xyz, world.gcps.pixels)],
        "fem_mesh": {"nodes": int(len(mesh.nodes)), "triangles": int(len(mesh.triangles)),
                     "model_error": bool(p.fem_error),
                     "bias_mean_pct": float(100 * np.mean(mesh.bias)),
                     "rotation_abs_max_deg": float(np.max(np.abs(mesh.rotation))) if len(mesh.nodes) else 0.0},
        "field_points": {"count": int(len(field.xy)), "speed_noise_ms": p.field_speed_noise,
                         "direction_noise_deg": p.field_direction_noise},
        "files": {k: os.path.basename(v) for k, v in dataclasses.asdict(SurveyFiles.in_folder("")).items()
                  if k != "folder"},
    }


def _write_readme(path, s):
    f = s["flow"]
    text = f"""# Synthetic river survey ({s['preset']}, seed {s['seed']})

Made by RiverFlow's `riverflow:syntheticsurvey`. Every file below is consistent
with one exactly known surface velocity field; `true_velocity.tif` is that truth.

- `video.mp4`: {s['image_width']}x{s['image_height']}, {s['fps']:g} fps, {s['frame_count']} frames
- `gcps.points` (QGIS Georeferencer) and `gcps.csv` (id,x,y,z,col,row): {len(s['gcps'])} markers
  on the banks at z = {s['bank_elevation']:.3f} m; in gcps.csv pixel (0, 0) is the centre of the top-left pixel, in gcps.points its corner (QGIS Georeferencer)
- `camera.json`: intrinsics and OpenCV distortion (k1,k2,p1,p2,k3); `camera_track.csv`: jitter per frame
- water level {s['water_level']:.3f} m; CRS {s['crs']}
- `mesh.2dm` + `mesh_velocity.dat`, `mesh.slf`, `comsol_export.txt`: the FEM model
  ({s['fem_mesh']['nodes']} nodes; model error {'on' if s['fem_mesh']['model_error'] else 'off'})
- `field_points.gpkg` / `.csv`: {s['field_points']['count']} current-meter points (speed, direction
  azimuth clockwise from north; the `true_*` fields are the exact values)
- `true_velocity.tif`: u, v, speed (m/s) at {s['recommended_resolution']} m/px,
  the recommended georeferencing grid
- `areas.gpkg`: layers water, banks, boulders
- `sections.gpkg` (layer sections) and `bathymetry.gpkg` (layer bathymetry, field elevation): a gauging
  cross-section with its bed survey; true discharge {s['true_discharge']:.4f} m3/s with a velocity index of 0.85

Surface speed: mean {f['mean_speed']:.3f} m/s, max {f['max_speed']:.3f} m/s
(up to {f['max_px_per_frame']:.2f} px per frame). All parameters: `survey.json`.
"""
    with open(path, "w", encoding="utf-8") as out:
        out.write(text)
