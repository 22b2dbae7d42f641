"""Mesh file writers round-trip through QGIS / MDAL; readers return what was written."""

import numpy as np
import pytest

from riverflow.engine import mesh_formats as mf
from riverflow.engine.errors import RiverFlowError

from reference_flow_fixtures import X0, linear_velocity, reach_mesh, utm34_wkt


def _mesh_arrays(layer):
    from qgis.core import QgsMesh

    mesh = QgsMesh()
    layer.dataProvider().populateMesh(mesh)
    xy = np.array([[mesh.vertex(i).x(), mesh.vertex(i).y()] for i in range(mesh.vertexCount())])
    faces = [list(mesh.face(i)) for i in range(mesh.faceCount())]
    return xy, faces


def _vector_values(provider, group, step, n):
    from qgis.core import QgsMeshDatasetIndex

    block = provider.datasetValues(QgsMeshDatasetIndex(group, step), 0, n)
    return np.asarray(block.values()).reshape(n, 2)


def _groups(provider):
    return [(provider.datasetGroupMetadata(i).name(), provider.datasetGroupMetadata(i).isVector())
            for i in range(provider.datasetGroupCount())]


@pytest.mark.parametrize("quads", [False, True])
def test_2dm_and_dat_open_in_qgis_with_the_written_values(qgis_app, tmp_path, quads):
    from qgis.core import QgsMeshLayer

    nodes, faces = reach_mesh(quads=quads)
    u, v = linear_velocity(nodes[:, 0], nodes[:, 1])
    mesh_path = mf.write_2dm(str(tmp_path / "reach.2dm"), nodes, faces, crs_wkt=utm34_wkt())
    dat = mf.write_dat_vector(str(tmp_path / "reach_velocity.dat"), "velocity", [0.0, 7200.0],
                              np.stack([np.column_stack([u, v]) * 0.5, np.column_stack([u, v])]),
                              n_faces=len(faces))
    assert (tmp_path / "reach.prj").read_text() == utm34_wkt()
    layer = QgsMeshLayer(mesh_path, "reach", "mdal")
    assert layer.isValid()
    xy, qfaces = _mesh_arrays(layer)
    np.testing.assert_array_equal(xy, nodes)  # 17 digits: bit-exact
    assert qfaces == faces.tolist()
    provider = layer.dataProvider()
    assert provider.addDataset(dat)
    assert ("velocity", True) in _groups(provider)
    group = [n for n, _ in _groups(provider)].index("velocity")
    assert provider.datasetCount(group) == 2
    from qgis.core import QgsMeshDatasetIndex

    assert provider.datasetMetadata(QgsMeshDatasetIndex(group, 1)).time() == pytest.approx(2.0)  # hours
    np.testing.assert_array_equal(_vector_values(provider, group, 1, len(nodes)), np.column_stack([u, v]))
    r_nodes, r_faces = mf.read_2dm(mesh_path)
    np.testing.assert_array_equal(r_nodes[:, :2], nodes)
    assert np.array_equal(r_faces[:, :faces.shape[1]], faces)


@pytest.mark.parametrize("double_precision", [False, True])
def test_selafin_opens_in_qgis_as_a_velocity_vector_group(qgis_app, tmp_path, double_precision):
    from qgis.core import QgsMeshDatasetIndex, QgsMeshLayer

    nodes, faces = reach_mesh()
    u, v = linear_velocity(nodes[:, 0], nodes[:, 1])
    depth = 1.0 + 0.01 * (nodes[:, 0] - X0)
    path = mf.write_selafin(str(tmp_path / "reach.slf"), nodes, faces,
                            {"VELOCITY U": np.stack([u * 0.1, u]), "VELOCITY V": np.stack([v * 0.1, v]),
                             "WATER DEPTH": np.stack([depth, depth])}, [0.0, 3600.0], title="reach test",
                            double_precision=double_precision)
    layer = QgsMeshLayer(path, "slf", "mdal")
    assert layer.isValid()
    provider = layer.dataProvider()
    assert _groups(provider) == [("velocity", True), ("water depth", False)]
    assert provider.datasetCount(0) == 2
    assert provider.datasetMetadata(QgsMeshDatasetIndex(0, 1)).time() == pytest.approx(1.0)
    xy, qfaces = _mesh_arrays(layer)
    # The integer origin in IPARAM keeps UTM coordinates to float32 precision of the offsets.
    assert np.max(np.abs(xy - nodes)) < (1e-9 if double_precision else 1e-5)
    assert qfaces == faces.tolist()
    tol = 1e-12 if double_precision else 1e-7
    np.testing.assert_allclose(_vector_values(provider, 0, 1, len(nodes)), np.column_stack([u, v]), atol=tol)
    back = mf.read_selafin(path)
    assert back.title == "reach test"
    np.testing.assert_allclose(back.variables["VELOCITY U"][1], u, atol=tol)
    np.testing.assert_array_equal(back.triangles, faces)
    np.testing.assert_array_equal(back.times, [0.0, 3600.0])


def test_comsol_spreadsheet_round_trip(tmp_path):
    nodes, _ = reach_mesh()
    u, v = linear_velocity(nodes[:, 0], nodes[:, 1])
    path = mf.write_comsol_text(str(tmp_path / "c.txt"), nodes, u, v,
                                header_lines=["Model: reach.mph", "Version: COMSOL 6.2", "Nodes: %d" % len(u)])
    export = mf.read_comsol_text(path)
    assert export.columns == ["u", "v"] and export.triangles is None
    np.testing.assert_array_equal(export.xy, nodes)
    np.testing.assert_array_equal(export.column("U"), u)
    assert export.header[0] == "% Model: reach.mph"


def test_comsol_sectionwise_keeps_its_triangles(tmp_path):
    nodes, faces = reach_mesh()
    u, v = linear_velocity(nodes[:, 0], nodes[:, 1])
    lines = ["% Model:              reach.mph", "% Version:            COMSOL 6.2",
             "% Description:        Velocity field, u (m/s), v (m/s)", "% Coordinates"]
    lines += [f"{x:.6f} {y:.6f}" for x, y in nodes]
    lines += ["% Elements (triangles)"] + [f"{a + 1} {b + 1} {c + 1}" for a, b, c in faces]
    lines += ["% Data (u (m/s), v (m/s))"] + [f"{a:.12g} {b:.12g}" for a, b in zip(u, v)]
    path = tmp_path / "sections.txt"
    path.write_text("\n".join(lines) + "\n")
    export = mf.read_comsol_text(str(path))
    np.testing.assert_array_equal(export.triangles, faces)
    np.testing.assert_allclose(export.xy, nodes, atol=1e-6)
    np.testing.assert_allclose(export.values, np.column_stack([u, v]), atol=1e-11)


def test_comsol_text_with_words_in_rows_names_the_line(tmp_path):
    path = tmp_path / "bad.txt"
    path.write_text("% x y u v\n0 0 1 2\n1 0 one 2\n")
    with pytest.raises(RiverFlowError, match="cannot read the line '1 0 one 2'"):
        mf.read_comsol_text(str(path))


def test_failed_write_leaves_nothing(tmp_path):
    nodes, faces = reach_mesh()
    with pytest.raises(ValueError):
        mf.write_selafin(str(tmp_path / "x.slf"), nodes, faces, {"VELOCITY U": np.zeros((2, 3))}, [0.0, 1.0])
    with pytest.raises(ValueError):
        mf.write_dat_vector(str(tmp_path / "x.dat"), "velocity", [0.0], np.zeros((2, 5, 2)))
    assert list(tmp_path.iterdir()) == []
