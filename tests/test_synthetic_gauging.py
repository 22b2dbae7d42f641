"""The synthetic survey's gauging section: its true discharge is what riverflow:discharge measures
on the true velocity raster (an independent check of both)."""

import json
import os

import pytest


@pytest.fixture(scope="module")
def survey(tmp_path_factory):
    from riverflow.engine.synthetic.survey import create_survey

    folder = str(tmp_path_factory.mktemp("gauging") / "survey")
    create_survey(folder, preset="small", seed=3)
    return folder, json.load(open(os.path.join(folder, "survey.json")))


def test_true_discharge_is_recovered_from_the_true_velocity_raster(run_alg, survey):
    folder, meta = survey
    result = run_alg("riverflow:discharge", {
        "VELOCITY": os.path.join(folder, "true_velocity.tif"),
        "SECTIONS": os.path.join(folder, "sections.gpkg") + "|layername=sections",
        "BATHYMETRY": os.path.join(folder, "bathymetry.gpkg") + "|layername=bathymetry",
        "ELEVATION_FIELD": "elevation", "WATER_LEVEL": meta["water_level"],
        "ALPHA": meta["gauging_section"]["alpha_true"], "STATION_SPACING": 0.1,
        "OUTPUT_PROFILE": "TEMPORARY_OUTPUT"})
    true_q = meta["true_discharge"]
    assert true_q > 0.1
    # bed surveyed every 0.2 m and a 0.05 m/px raster: within 2 % of the exact integral
    assert result["DISCHARGE"] == pytest.approx(true_q, rel=0.02)
    assert result["AREA"] == pytest.approx(meta["gauging_section"]["true_area_m2"], rel=0.04)
    assert result["FILLED_FRACTION"] < 0.05
    assert result["DISCHARGE_LOW"] < true_q < result["DISCHARGE_HIGH"] * 1.02
