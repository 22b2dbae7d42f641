"""riverflow:meshtoraster and riverflow:pointstoraster in real QGIS."""

import numpy as np
import pytest

from riverflow.engine import mesh_formats as mf
from riverflow.engine.geotiff import Grid, read_velocity_raster, write_velocity_raster

from reference_flow_fixtures import (
    EPSG, X0, Y0, inside_reach, linear_velocity, reach_grid, reach_mesh, utm34_wkt, write_ugrid,
)


@pytest.fixture
def reach_files(tmp_path):
    """The reach as 2DM + DAT, Selafin, UGRID NetCDF, COMSOL spreadsheet and sectionwise exports, and a
    reference raster."""
    nodes, faces = reach_mesh()
    u, v = linear_velocity(nodes[:, 0], nodes[:, 1])
    files = {
        "2dm": mf.write_2dm(str(tmp_path / "reach.2dm"), nodes, faces, crs_wkt=utm34_wkt()),
        "dat": mf.write_dat_vector(str(tmp_path / "reach_vel.dat"), "water velocity", [0.0, 600.0],
                                   np.stack([np.column_stack([u, v]) * 3.0, np.column_stack([u, v])]),
                                   n_faces=len(faces)),
        "slf": mf.write_selafin(str(tmp_path / "reach.slf"), nodes, faces,
                                {"VELOCITY U": u, "VELOCITY V": v, "WATER DEPTH": np.ones(len(u))}, [0.0]),
        "ugrid": write_ugrid(str(tmp_path / "reach.nc"), nodes, faces, u, v),
        # a COMSOL export holds the nodes of the mesh, not the lattice points inside the island
        "comsol": mf.write_comsol_text(str(tmp_path / "comsol.txt"), nodes[np.unique(faces)],
                                       u[np.unique(faces)], v[np.unique(faces)], ["Model: reach.mph"]),
    }
    lines = ["% Model: reach.mph", "% Coordinates"] + [f"{float(x)!r} {float(y)!r}" for x, y in nodes]
    lines += ["% Elements (triangles)"] + [f"{a + 1} {b + 1} {c + 1}" for a, b, c in faces]
    lines += ["% Data (u (m/s), v (m/s))"] + [f"{float(a)!r} {float(b)!r}" for a, b in zip(u, v)]
    (tmp_path / "sections.txt").write_text("\n".join(lines) + "\n")
    files["sections"] = str(tmp_path / "sections.txt")
    grid = reach_grid(crs_wkt=utm34_wkt())
    files["reference"] = write_velocity_raster(str(tmp_path / "stack.tif"), grid, np.zeros(grid.shape),
                                               np.zeros(grid.shape))
    files["grid"] = grid
    files["tmp"] = tmp_path
    return files


def _truth(grid):
    x, y = grid.cell_centres()
    u, v = linear_velocity(x, y)
    return inside_reach(x, y), u, v


def test_2dm_dat_selafin_ugrid_and_comsol_give_the_same_exact_raster(run_alg, reach_files):
    f, tmp = reach_files, reach_files["tmp"]
    outputs = {
        "2dm": run_alg("riverflow:meshtoraster", {"INPUT": f["2dm"], "DATASET_FILE": f["dat"],
                                                  "REFERENCE": f["reference"], "OUTPUT": str(tmp / "a.tif")}),
        "slf": run_alg("riverflow:meshtoraster", {"INPUT": f["slf"], "REFERENCE": f["reference"],
                                                  "OUTPUT": str(tmp / "b.tif")}),
        "ugrid": run_alg("riverflow:meshtoraster", {"INPUT": f["ugrid"], "REFERENCE": f["reference"],
                                                    "OUTPUT": str(tmp / "e.tif")}),
        "sections": run_alg("riverflow:pointstoraster", {"INPUT": f["sections"], "REFERENCE": f["reference"],
                                                         "OUTPUT": str(tmp / "c.tif")}),
        "comsol": run_alg("riverflow:pointstoraster", {"INPUT": f["comsol"], "REFERENCE": f["reference"],
                                                       "MAX_EDGE": 3.0, "OUTPUT": str(tmp / "d.tif")}),
    }
    assert outputs["2dm"]["DATASET_GROUP"] == "water velocity" and outputs["2dm"]["TIME_HOURS"] == pytest.approx(1 / 6)
    assert outputs["slf"]["DATASET_GROUP"] == "velocity"
    assert outputs["ugrid"]["DATASET_GROUP"] == "sea_watervelocity"  # MDAL's name for the x/y pair
    inside, u, v = _truth(f["grid"])
    for key in ("2dm", "slf", "ugrid", "sections"):
        vr = read_velocity_raster(outputs[key]["OUTPUT"])
        assert vr.grid == f["grid"], key
        np.testing.assert_array_equal(vr.valid, inside, err_msg=key)
        assert np.max(np.abs(vr.u[inside] - u[inside])) < 1e-6, key
        assert np.max(np.abs(vr.v[inside] - v[inside])) < 1e-6, key
        assert outputs[key]["VALID_CELLS"] == inside.sum() == 12288
    # Delaunay of the bare points with MAX_EDGE 3 m: same values, the island's 4 corner triangles extra
    vr = read_velocity_raster(outputs["comsol"]["OUTPUT"])
    assert np.all(vr.valid[inside]) and (vr.valid & ~inside).sum() == 128
    assert np.nanmax(np.abs(vr.u - u)) < 1e-6


def test_u_and_v_match_native_exportmeshongrid(run_alg, reach_files):
    """Our u / v equal QGIS's own interpolation of the same components at the export points.

    QGIS 3.22's exportmeshongrid writes, for a *vector* group, the value of
    vertex number <group position> at every point (it reads
    ``datasetValues.value(i)`` instead of the interpolated value), so the
    components are also stored as scalar groups, which it interpolates
    correctly, and those are the reference here.
    """
    import processing
    from qgis.core import QgsVectorLayer

    nodes, faces = reach_mesh()
    u, v = linear_velocity(nodes[:, 0], nodes[:, 1])
    path = mf.write_selafin(str(reach_files["tmp"] / "components.slf"), nodes, faces,
                            {"VELOCITY U": u, "VELOCITY V": v, "EAST COMPONENT": u, "NORTH COMPONENT": v}, [0.0],
                            double_precision=True)
    spacing = 1.0
    pts = processing.run("native:exportmeshongrid", {
        "INPUT": path, "DATASET_GROUPS": [1, 2], "DATASET_TIME": {"type": "static"},
        "EXTENT": f"{X0 + 0.5},{X0 + 39.5},{Y0 + 0.5},{Y0 + 19.5} [{EPSG}]", "GRID_SPACING": spacing,
        "CRS_OUTPUT": EPSG, "VECTOR_OPTION": 0, "OUTPUT": "memory:"})["OUTPUT"]
    layer = pts if isinstance(pts, QgsVectorLayer) else QgsVectorLayer(pts)
    samples = np.array([(ft.geometry().asPoint().x(), ft.geometry().asPoint().y(), ft[0], ft[1])
                        for ft in layer.getFeatures()], dtype=float)
    samples = samples[np.isfinite(samples[:, 2])]
    assert len(samples) == 40 * 20 - 8 * 4  # the 1 m lattice of points, less those on the island
    # a grid with a cell centre on every export point
    out = run_alg("riverflow:meshtoraster", {"INPUT": path, "RESOLUTION": spacing,
                                             "EXTENT": f"{X0},{X0 + 40},{Y0},{Y0 + 20} [{EPSG}]",
                                             "CRS": EPSG, "OUTPUT": str(reach_files["tmp"] / "grid.tif")})
    vr = read_velocity_raster(out["OUTPUT"])
    col, row = vr.grid.map_to_pixel(samples[:, 0], samples[:, 1])
    got_u, got_v = vr.u[np.floor(row).astype(int), np.floor(col).astype(int)], vr.v[
        np.floor(row).astype(int), np.floor(col).astype(int)]
    assert np.all(np.isfinite(got_u))
    assert np.max(np.abs(got_u - samples[:, 2])) < 1e-6
    assert np.max(np.abs(got_v - samples[:, 3])) < 1e-6


def test_mesh_in_another_crs_is_transformed_and_vectors_rotated(run_alg, reach_files):
    """The reach in UTM 34N, rasterised on a UTM 35N grid: grid north turns by the convergence.

    At 21 E / 55 N the meridian convergence between zone 34 (central meridian
    21 E) and zone 35 (27 E) is about -4.9 deg: a velocity due north in 34N
    points about 4.9 deg west of grid north in 35N. The speed is unchanged.
    """
    from qgis.core import QgsCoordinateReferenceSystem, QgsCoordinateTransform, QgsPointXY, QgsProject

    f = reach_files
    out = run_alg("riverflow:meshtoraster", {"INPUT": f["slf"], "CRS": "EPSG:32635", "RESOLUTION": 0.5,
                                             "OUTPUT": str(f["tmp"] / "z35.tif")})
    vr = read_velocity_raster(out["OUTPUT"])
    assert "35N" in vr.grid.crs_wkt
    src = QgsCoordinateReferenceSystem("EPSG:32634")
    dst = QgsCoordinateReferenceSystem("EPSG:32635")
    back = QgsCoordinateTransform(dst, src, QgsProject.instance())
    # a cell centre in the middle of the reach, away from the island, and where it lies in 34N
    ct = QgsCoordinateTransform(src, dst, QgsProject.instance())
    p = ct.transform(QgsPointXY(X0 + 5.1, Y0 + 14.9))
    col, row = (int(c) for c in vr.grid.map_to_pixel(p.x(), p.y()))
    cx, cy = vr.grid.pixel_to_map(col + 0.5, row + 0.5)
    q34 = back.transform(QgsPointXY(float(cx), float(cy)))
    got_u, got_v = vr.u[row, col], vr.v[row, col]
    u, v = linear_velocity(q34.x(), q34.y())
    # speed is physical (m/s): unchanged to float32 and the curvature of the transform over one triangle
    assert np.hypot(got_u, got_v) == pytest.approx(np.hypot(u, v), abs=1e-5)
    # grid north of 34N seen in 35N: the turn of a 10 m northward step
    a = ct.transform(q34)
    b = ct.transform(QgsPointXY(q34.x(), q34.y() + 10.0))
    turn = np.degrees(np.arctan2(b.x() - a.x(), b.y() - a.y()))
    assert 4 < abs(turn) < 6
    az_src = np.degrees(np.arctan2(u, v))
    az_got = np.degrees(np.arctan2(got_u, got_v))
    assert az_got - az_src == pytest.approx(turn, abs=0.01)


def test_mask_blanks_cells_outside(run_alg, reach_files):
    from qgis.core import QgsFeature, QgsGeometry, QgsVectorLayer

    f = reach_files
    mask = QgsVectorLayer(f"Polygon?crs={EPSG}", "mask", "memory")
    feat = QgsFeature()
    feat.setGeometry(QgsGeometry.fromWkt(
        f"POLYGON(({X0 - 5} {Y0 - 5},{X0 + 20} {Y0 - 5},{X0 + 20} {Y0 + 25},{X0 - 5} {Y0 + 25},{X0 - 5} {Y0 - 5}))"))
    mask.dataProvider().addFeatures([feat])
    out = run_alg("riverflow:meshtoraster", {"INPUT": f["slf"], "REFERENCE": f["reference"], "MASK": mask,
                                             "OUTPUT": str(f["tmp"] / "m.tif")})
    vr = read_velocity_raster(out["OUTPUT"])
    inside, u, _ = _truth(f["grid"])
    x, _ = f["grid"].cell_centres()
    expected = inside & (x < X0 + 20)
    np.testing.assert_array_equal(vr.valid, expected)
    assert out["VALID_CELLS"] == 80 * 80 - 16 * 16


def test_point_layer_with_speed_and_azimuth(run_alg, reach_files):
    from qgis.core import QgsFeature, QgsField, QgsGeometry, QgsPointXY, QgsVectorLayer

    from riverflow.processing_provider.field_types import DOUBLE

    nodes, _ = reach_mesh()
    u, v = linear_velocity(nodes[:, 0], nodes[:, 1])
    layer = QgsVectorLayer(f"Point?crs={EPSG}", "pts", "memory")
    layer.dataProvider().addAttributes([QgsField("spd", DOUBLE), QgsField("az", DOUBLE)])
    layer.updateFields()
    feats = []
    for (x, y), a, b in zip(nodes, u, v):
        feat = QgsFeature(layer.fields())
        feat.setGeometry(QgsGeometry.fromPointXY(QgsPointXY(x, y)))
        feat.setAttributes([float(np.hypot(a, b)), float(np.degrees(np.arctan2(a, b)) % 360)])
        feats.append(feat)
    layer.dataProvider().addFeatures(feats)
    out = run_alg("riverflow:pointstoraster", {"INPUT": layer, "SPEED_FIELD": "spd", "DIRECTION_FIELD": "az",
                                               "REFERENCE": reach_files["reference"],
                                               "OUTPUT": str(reach_files["tmp"] / "pts.tif")})
    vr = read_velocity_raster(out["OUTPUT"])
    _, tu, tv = _truth(reach_files["grid"])
    x, y = reach_files["grid"].cell_centres()
    rect = (x > X0) & (x < X0 + 40) & (y > Y0) & (y < Y0 + 20)
    assert np.all(vr.valid[rect]) and not vr.valid[~rect].any()
    assert np.max(np.abs(vr.u[rect] - tu[rect])) < 1e-6 and np.max(np.abs(vr.v[rect] - tv[rect])) < 1e-6
    assert out["POINTS"] == len(nodes)


def test_face_centred_quad_dataset_is_constant_per_face(run_alg, reach_files):
    nodes, quads = reach_mesh(quads=True)
    tmp = reach_files["tmp"]
    mesh = mf.write_2dm(str(tmp / "quads.2dm"), nodes, quads, crs_wkt=utm34_wkt())
    face_u = 0.1 + 0.001 * np.arange(len(quads))
    dat = mf.write_dat_vector(str(tmp / "quads_els.dat"), "cell velocity", [0.0],
                              np.column_stack([face_u, -2 * face_u])[None], n_nodes=len(nodes))
    out = run_alg("riverflow:meshtoraster", {"INPUT": mesh, "DATASET_FILE": dat, "REFERENCE": reach_files["reference"],
                                             "OUTPUT": str(tmp / "faces.tif")})
    vr = read_velocity_raster(out["OUTPUT"])
    inside, _, _ = _truth(reach_files["grid"])
    np.testing.assert_array_equal(vr.valid, inside)
    # the cell at 5.1 m east, 14.9 m north lies in lattice quad (row 7, col 2) = 142; the 8 island
    # quads of rows 4 and 5 have no face, so it is face 134
    col, row = (int(c) for c in vr.grid.map_to_pixel(X0 + 5.1, Y0 + 14.9))
    assert vr.u[row, col] == pytest.approx(face_u[134], abs=1e-7)
    assert vr.v[row, col] == pytest.approx(-2 * face_u[134], abs=1e-7)
    assert len(np.unique(vr.u[inside])) == len(quads)


# ---------------------------------------------------------------- bad input

def _fails(run_alg, alg, params, match):
    from qgis.core import QgsProcessingException

    with pytest.raises(QgsProcessingException, match=match):
        run_alg(alg, params)


def test_mesh_without_vector_group_lists_its_groups(run_alg, reach_files):
    nodes, faces = reach_mesh()
    path = mf.write_selafin(str(reach_files["tmp"] / "depth.slf"), nodes, faces,
                            {"WATER DEPTH": np.ones(len(nodes)), "BOTTOM": np.zeros(len(nodes))}, [0.0])
    out = str(reach_files["tmp"] / "never.tif")
    _fails(run_alg, "riverflow:meshtoraster", {"INPUT": path, "RESOLUTION": 1, "OUTPUT": out},
           r"no vector dataset group.*'water depth' \(scalar\), 'bottom' \(scalar\)")
    _fails(run_alg, "riverflow:meshtoraster", {"INPUT": reach_files["2dm"], "RESOLUTION": 1, "OUTPUT": out},
           r"no vector dataset group.*'Bed Elevation' \(scalar\).*DATASET_FILE")
    assert not (reach_files["tmp"] / "never.tif").exists()


def test_unknown_group_name_and_time_index(run_alg, reach_files):
    f = reach_files
    out = str(f["tmp"] / "never.tif")
    _fails(run_alg, "riverflow:meshtoraster", {"INPUT": f["slf"], "DATASET_GROUP": "speed", "RESOLUTION": 1,
                                               "OUTPUT": out},
           r"no dataset group 'speed'\. Groups in this mesh: 'velocity' \(vector\), 'water depth' \(scalar\)")
    _fails(run_alg, "riverflow:meshtoraster", {"INPUT": f["slf"], "DATASET_GROUP": "water depth",
                                               "RESOLUTION": 1, "OUTPUT": out}, "is scalar")
    _fails(run_alg, "riverflow:meshtoraster", {"INPUT": f["slf"], "TIME_INDEX": 3, "RESOLUTION": 1,
                                               "OUTPUT": out}, r"TIME_INDEX 3 is outside the 1 time step")


def test_reference_raster_not_overlapping_the_mesh(run_alg, reach_files):
    far = Grid.from_extent(X0 + 5000, Y0, X0 + 5100, Y0 + 50, 0.5, utm34_wkt())
    ref = write_velocity_raster(str(reach_files["tmp"] / "far.tif"), far, np.zeros(far.shape), np.zeros(far.shape))
    _fails(run_alg, "riverflow:meshtoraster", {"INPUT": reach_files["slf"], "REFERENCE": ref,
                                               "OUTPUT": str(reach_files["tmp"] / "never.tif")},
           "does not overlap the output grid")


def test_point_file_columns_not_found(run_alg, reach_files):
    path = reach_files["tmp"] / "pts.csv"
    path.write_text("x,y,speed_ms,heading\n0,0,1,90\n1,0,1,90\n0,1,1,90\n")
    _fails(run_alg, "riverflow:pointstoraster", {"INPUT": str(path), "CRS": EPSG, "RESOLUTION": 0.1,
                                                 "OUTPUT": str(reach_files["tmp"] / "never.tif")},
           r"U_FIELD\. Columns found: x, y, speed_ms, heading")
    _fails(run_alg, "riverflow:pointstoraster", {"INPUT": str(path), "CRS": EPSG, "RESOLUTION": 0.1,
                                                 "SPEED_FIELD": "speed", "DIRECTION_FIELD": "heading",
                                                 "OUTPUT": str(reach_files["tmp"] / "never.tif")},
           r"cannot find 'speed' for SPEED_FIELD\. Columns found: x, y, speed_ms, heading")


def test_geographic_output_crs_is_refused(run_alg, reach_files):
    _fails(run_alg, "riverflow:meshtoraster", {"INPUT": reach_files["slf"], "CRS": "EPSG:4326",
                                               "RESOLUTION": 0.00001, "OUTPUT": str(reach_files["tmp"] / "g.tif")},
           "geographic CRS 'WGS 84'")


def test_degenerate_triangles_in_comsol_elements_are_dropped(run_alg, reach_files):
    f = reach_files
    text = open(f["sections"]).read().replace("% Elements (triangles)\n", "% Elements (triangles)\n1 2 3\n4 4 5\n")
    path = f["tmp"] / "degenerate.txt"
    path.write_text(text)
    out = run_alg("riverflow:pointstoraster", {"INPUT": str(path), "REFERENCE": f["reference"],
                                               "OUTPUT": str(f["tmp"] / "deg.tif")})
    inside, u, _ = _truth(f["grid"])
    vr = read_velocity_raster(out["OUTPUT"])
    np.testing.assert_array_equal(vr.valid, inside)
    assert np.max(np.abs(vr.u[inside] - u[inside])) < 1e-6


@pytest.mark.qgis_process
def test_meshtoraster_from_qgis_process(qgis_process, reach_files):
    f = reach_files
    result = qgis_process("riverflow:meshtoraster", {"INPUT": f["2dm"], "DATASET_FILE": f["dat"],
                                                     "TIME_INDEX": 0, "REFERENCE": f["reference"],
                                                     "OUTPUT": str(f["tmp"] / "qp.tif")})
    vr = read_velocity_raster(result["results"]["OUTPUT"])
    inside, u, _ = _truth(f["grid"])
    # time step 0 holds 3x the field
    assert np.max(np.abs(vr.u[inside] - 3 * u[inside])) < 3e-6
    assert result["results"]["VALID_CELLS"] == 12288


def test_dataset_file_of_another_mesh_is_refused(run_alg, reach_files):
    tmp = reach_files["tmp"]
    dat = mf.write_dat_vector(str(tmp / "other.dat"), "velocity", [0.0], np.zeros((1, 7, 2)), n_faces=3)
    _fails(run_alg, "riverflow:meshtoraster", {"INPUT": reach_files["2dm"], "DATASET_FILE": dat, "RESOLUTION": 1,
                                               "OUTPUT": str(tmp / "never.tif")},
           "cannot be attached to this mesh: its node or element count does not match")


def test_cancel_leaves_no_output(run_alg, reach_files):
    import os

    from qgis.core import QgsProcessingException, QgsProcessingFeedback

    feedback = QgsProcessingFeedback()
    feedback.cancel()
    dest = reach_files["tmp"] / "cancelled.tif"
    with pytest.raises(QgsProcessingException, match="Cancelled by the user; no output was written"):
        run_alg("riverflow:meshtoraster", {"INPUT": reach_files["slf"], "REFERENCE": reach_files["reference"],
                                           "OUTPUT": str(dest)}, feedback=feedback)
    assert not dest.exists()
    assert not [n for n in os.listdir(reach_files["tmp"]) if n.startswith(".cancelled")]
