"""The shipped models run end to end through qgis_process, and the batch script over surveys.

Data: the ``small`` synthetic survey (256x160 px, 12 frames), whose truth is known.
LSPIV is used here because it needs no network and is the quickest; the
MF-RAFT path of the same model is exercised by the demo and the velocity tests.
"""

import csv
import json
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

from conftest import REPO

pytestmark = pytest.mark.qgis_process

LSPIV = 2  # index in the METHOD enum


@pytest.fixture(scope="module")
def small_survey(tmp_path_factory):
    from riverflow.engine.synthetic.survey import create_survey

    folder = tmp_path_factory.mktemp("survey") / "small_a"
    create_survey(str(folder), preset="small", seed=3)
    return str(folder)


def survey_inputs(folder):
    meta = json.load(open(os.path.join(folder, "survey.json")))
    xmin, ymin, xmax, ymax = meta["recommended_extent"]
    return meta, {
        "video": os.path.join(folder, "video.mp4"), "gcps": os.path.join(folder, "gcps.csv"),
        "camera": os.path.join(folder, "camera.json"), "water_level": meta["water_level"],
        "resolution": meta["recommended_resolution"],
        "extent": f"{xmin},{xmax},{ymin},{ymax} [{meta['crs']}]",
        "method": LSPIV, "frame_stride": 2,
        "water_mask": os.path.join(folder, "areas.gpkg") + "|layername=water",
    }


def median_speed(path):
    from riverflow.engine.geotiff import read_velocity_raster

    r = read_velocity_raster(path)
    return float(np.nanmedian(r.speed)), r


def test_survey_to_validated_velocity_writes_every_output(qgis_process, small_survey, tmp_path):
    meta, params = survey_inputs(small_survey)
    outputs = {
        "georeference:Frame stack": tmp_path / "frames.tif",
        "georeference:GCP residuals": tmp_path / "gcps.gpkg",
        "georeference:Ortho footprint": tmp_path / "footprint.gpkg",
        "velocity:Velocity raster": tmp_path / "velocity.tif",
        "velocity:Velocity arrows": tmp_path / "arrows.gpkg",
        "fem:FEM velocity raster": tmp_path / "fem.tif",
        "validate:Field points with errors": tmp_path / "field.gpkg",
        "validate:Validation report": tmp_path / "report.html",
        "validate:Validation table": tmp_path / "table.csv",
        "discharge:Discharge profile": tmp_path / "profile.gpkg",
        "discharge:Discharge table": tmp_path / "discharge.csv",
        "discharge:Discharge report": tmp_path / "discharge.html",
    }
    params.update({
        "mesh": os.path.join(small_survey, "mesh.slf"),
        "field_points": os.path.join(small_survey, "field_points.gpkg") + "|layername=field_points",
        "speed_field": "speed", "direction_field": "direction",
        "sections": os.path.join(small_survey, "sections.gpkg") + "|layername=sections",
        "bathymetry": os.path.join(small_survey, "bathymetry.gpkg") + "|layername=bathymetry",
        "elevation_field": "elevation"})
    params.update({k: str(v) for k, v in outputs.items()})
    result = qgis_process("riverflow:survey_to_validated_velocity", params)
    for key, path in outputs.items():
        assert os.path.exists(path), key
        assert result["results"][key] in (str(path), path.as_posix()) or os.path.exists(result["results"][key])
    # The FEM raster is the truth plus a few percent of model error on the same grid.
    truth_median, truth = median_speed(os.path.join(small_survey, "true_velocity.tif"))
    fem_median, fem = median_speed(str(tmp_path / "fem.tif"))
    assert fem_median == pytest.approx(truth_median, rel=0.08)
    vel_median, vel = median_speed(str(tmp_path / "velocity.tif"))
    assert vel.grid == fem.grid  # one grid for prediction and reference: the frame stack's
    assert vel_median == pytest.approx(truth_median, rel=0.35)  # LSPIV on 256x160 px video
    rows = list(csv.DictReader(open(tmp_path / "table.csv")))
    assert rows, "validation table is empty"
    html = open(tmp_path / "report.html", encoding="utf-8").read()
    assert "EPE_phys" in html and "data:image/png;base64," in html
    # The optional discharge step ran (sections given): LSPIV surface speeds read low on
    # this tiny clip, so the bound is loose; the exact-truth check is in test_synthetic_gauging.
    q = float(next(csv.DictReader(open(tmp_path / "discharge.csv")))["discharge"])
    assert q == pytest.approx(meta["true_discharge"], rel=0.25)


def test_discharge_step_is_skipped_without_sections(qgis_process, small_survey, tmp_path):
    meta, params = survey_inputs(small_survey)
    params.update({
        "mesh": os.path.join(small_survey, "mesh.slf"),
        "field_points": os.path.join(small_survey, "field_points.gpkg") + "|layername=field_points",
        "speed_field": "speed", "direction_field": "direction",
        "discharge:Discharge table": str(tmp_path / "discharge.csv"),
        "velocity:Velocity raster": str(tmp_path / "velocity.tif")})
    result = qgis_process("riverflow:survey_to_validated_velocity", params)
    assert os.path.exists(tmp_path / "velocity.tif")
    assert not os.path.exists(tmp_path / "discharge.csv")
    assert "Condition sections given failed" in " ".join(result["log"]["info"])


def test_a_refused_discharge_keeps_the_stack_velocity_and_validation(qgis_process, small_survey, tmp_path):
    """A water mask with a hole where the section crosses mid-river: the velocity there is missing, the
    discharge would fill it, and max_filled_fraction 0 (a model input now) refuses the section. Said once, as a
    warning, and the model finishes: the frame stack, the velocity and the validation written before it are
    there, and the discharge table says why there is no discharge. The speed, direction and elevation fields
    are left to their documented defaults (speed, direction, elevation)."""
    from osgeo import ogr

    meta, params = survey_inputs(small_survey)
    # (keep every OGR data source and feature referenced while its layers and geometries are used)
    areas = ogr.Open(os.path.join(small_survey, "areas.gpkg"))
    water = areas.GetLayerByName("water")
    sections_ds = ogr.Open(os.path.join(small_survey, "sections.gpkg"))
    section = sections_ds.GetLayerByName("sections").GetNextFeature()
    line = section.GetGeometryRef().Clone()
    water_feature = water.GetNextFeature()
    holed = water_feature.GetGeometryRef().Difference(line.Centroid().Buffer(0.8))
    driver = ogr.GetDriverByName("GPKG")
    ds = driver.CreateDataSource(str(tmp_path / "holed.gpkg"))
    layer = ds.CreateLayer("water", water.GetSpatialRef(), ogr.wkbMultiPolygon)
    feature = ogr.Feature(layer.GetLayerDefn())
    feature.SetGeometry(ogr.ForceToMultiPolygon(holed))
    layer.CreateFeature(feature)
    ds = feature = None
    params["water_mask"] = str(tmp_path / "holed.gpkg") + "|layername=water"
    outputs = {"georeference:Frame stack": tmp_path / "frames.tif", "velocity:Velocity raster": tmp_path / "v.tif",
               "validate:Validation report": tmp_path / "report.html",
               "validate:Validation table": tmp_path / "table.csv", "discharge:Discharge table": tmp_path / "q.csv"}
    params.update({
        "mesh": os.path.join(small_survey, "mesh.slf"),
        "field_points": os.path.join(small_survey, "field_points.gpkg") + "|layername=field_points",
        "sections": os.path.join(small_survey, "sections.gpkg") + "|layername=sections",
        "bathymetry": os.path.join(small_survey, "bathymetry.gpkg") + "|layername=bathymetry",
        "max_filled_fraction": 0.0})
    params.update({k: str(v) for k, v in outputs.items()})
    result = qgis_process("riverflow:survey_to_validated_velocity", params)
    for key, path in outputs.items():
        assert os.path.exists(path), key
    assert list(csv.DictReader(open(tmp_path / "table.csv")))  # the validation ran, with speed/direction
    (row,) = list(csv.DictReader(open(tmp_path / "q.csv")))
    assert row["discharge"] == "" and "raise MAX_FILLED_FRACTION" in row["refused"]
    lines = [line for part in result["log"].values() for line in (part if isinstance(part, list) else [part])]
    assert sum("would be filled rather than measured" in line for line in lines) == 1


def test_model_help_lists_every_step_and_output(qgis_process_env):
    proc = subprocess.run(["qgis_process.bin", "help", "riverflow:survey_to_validated_velocity"],
                          env=qgis_process_env, capture_output=True, text=True, timeout=300)
    text = proc.stdout
    for step in ("riverflow:georeferencevideo", "riverflow:estimatevelocity", "riverflow:meshtoraster",
                 "riverflow:validatefield", "riverflow:discharge"):
        assert step in text
    outputs = text.split("Outputs")[-1]
    for name in ("georeference:Frame stack", "velocity:Velocity raster", "validate:Validation report",
                 "discharge:Discharge table"):
        assert name in outputs
    assert "max_filled_fraction" in text
    assert "<b>" not in text and "<li>" not in text and "<br>" not in text


def test_survey_to_velocity_and_training_patches(qgis_process, small_survey, tmp_path):
    meta, params = survey_inputs(small_survey)
    params.update({"georeference:Frame stack": str(tmp_path / "frames.tif"),
                   "velocity:Velocity raster": str(tmp_path / "velocity.tif"),
                   "velocity:Velocity arrows": str(tmp_path / "arrows.gpkg")})
    qgis_process("riverflow:survey_to_velocity", params)
    from riverflow.engine.geotiff import FrameStack

    stack = FrameStack(str(tmp_path / "frames.tif"))
    assert stack.frame_count == meta["frame_count"]
    assert stack.fps == pytest.approx(meta["fps"])
    assert os.path.exists(tmp_path / "arrows.gpkg")

    patches = tmp_path / "patches"
    qgis_process("riverflow:survey_to_training_patches", {
        "frames": str(tmp_path / "frames.tif"), "mesh": os.path.join(small_survey, "mesh.slf"),
        "zone": os.path.join(small_survey, "areas.gpkg") + "|layername=water", "survey_id": "small_a",
        "points": 3, "resolutions": "0.05,0.06", "strides": "1,2", "sequence_length": 4, "patch_size": 48,
        "patches:Training patches": str(patches),
        "patches:Patch target points": str(tmp_path / "targets.gpkg")})
    info = json.load(open(patches / "dataset.json"))
    # Eq. 8: K x |S| x |D| = 3 x 2 x 2
    assert info["count"] == 3 * 2 * 2
    assert info["surveys"] == ["small_a"]


def test_batch_over_three_surveys_one_broken(small_survey, tmp_path, qgis_process_env):
    surveys = tmp_path / "surveys"
    surveys.mkdir()
    shutil.copytree(small_survey, surveys / "reach_1")
    shutil.copytree(small_survey, surveys / "reach_2")
    shutil.copytree(small_survey, surveys / "reach_3_broken")
    os.remove(surveys / "reach_3_broken" / "gcps.points")
    os.remove(surveys / "reach_3_broken" / "gcps.csv")
    out = tmp_path / "out"
    env = dict(qgis_process_env, RIVERFLOW_QGIS_HOME=os.path.dirname(qgis_process_env["QGIS_PLUGINPATH"]))
    proc = subprocess.run([sys.executable, os.path.join(REPO, "scripts", "batch_surveys.py"), str(surveys), str(out),
                           "--method", "LSPIV", "--frame-stride", "2", "--jobs", "2"],
                          capture_output=True, text=True, env=env, timeout=900)
    assert proc.returncode == 1, proc.stdout + proc.stderr  # some failed
    rows = {r["survey"]: r for r in csv.DictReader(open(out / "summary.csv"))}
    assert sorted(rows) == ["reach_1", "reach_2", "reach_3_broken"]
    assert rows["reach_1"]["status"] == rows["reach_2"]["status"] == "ok"
    assert rows["reach_3_broken"]["status"] == "failed"
    assert "no GCP file" in rows["reach_3_broken"]["error"]
    # the velocity step's warnings travel with each survey as quality flags
    assert rows["reach_1"]["quality"] in ("no warning",) or rows["reach_1"]["quality"].endswith("warning(s)")
    assert rows["reach_1"]["frame_stride"] == "2"
    assert rows["reach_1"]["quality_flags"] == rows["reach_2"]["quality_flags"]
    # The two good copies of one survey give the same mean speed.
    assert rows["reach_1"]["mean_speed_ms"] == rows["reach_2"]["mean_speed_ms"] != ""
