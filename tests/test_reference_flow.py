"""Engine: linear rasterisation of FEM / point velocities (no QGIS)."""

import os

import numpy as np
import pytest

from riverflow.engine.errors import Cancelled, RiverFlowError
from riverflow.engine.geotiff import Grid, read_velocity_raster
from riverflow.engine.progress import Progress
from riverflow.engine.reference_flow import (
    components_from_speed_direction,
    delaunay_triangles,
    interpolate_on_grid,
    read_point_table,
    write_mesh_velocity_raster,
    write_points_velocity_raster,
)

from reference_flow_fixtures import X0, Y0, inside_reach, linear_velocity, reach_grid, reach_mesh, utm34_wkt


def _values(nodes):
    u, v = linear_velocity(nodes[:, 0], nodes[:, 1])
    return np.column_stack([u, v])


@pytest.mark.parametrize("quads", [False, True])
def test_linear_field_reproduced_inside_and_nodata_outside(quads):
    nodes, faces = reach_mesh(quads=quads)
    grid = reach_grid()
    out = interpolate_on_grid(grid, nodes, faces, _values(nodes))
    x, y = grid.cell_centres()
    u, v = linear_velocity(x, y)
    inside = inside_reach(x, y)
    assert inside.sum() == 160 * 80 - 32 * 16 and (~inside).sum() > 2000
    assert np.all(np.isfinite(out[0][inside])) and np.all(np.isfinite(out[1][inside]))
    assert np.all(np.isnan(out[0][~inside])) and np.all(np.isnan(out[1][~inside]))
    # Float32 output: 1e-6 m/s is 15x the rounding of a 0.9 m/s value.
    assert np.max(np.abs(out[0][inside] - u[inside])) < 1e-6
    assert np.max(np.abs(out[1][inside] - v[inside])) < 1e-6


def test_cell_centres_on_mesh_boundary_and_shared_edges_are_filled():
    # Grid aligned with the 2 m lattice: centres exactly on mesh edges and nodes.
    nodes, faces = reach_mesh()
    grid = Grid.from_extent(X0 - 0.5, Y0 - 0.5, X0 + 40.5, Y0 + 20.5, 0.5)
    out = interpolate_on_grid(grid, nodes, faces, _values(nodes))
    x, y = grid.cell_centres()
    inside = inside_reach(x, y)
    assert np.all(np.isfinite(out[0][inside]))
    assert np.all(np.isnan(out[0][~inside]))
    u, _ = linear_velocity(x, y)
    assert np.max(np.abs(out[0][inside] - u[inside])) < 1e-6


def test_blocks_and_batches_do_not_change_the_result():
    nodes, faces = reach_mesh()
    grid = reach_grid()
    one = interpolate_on_grid(grid, nodes, faces, _values(nodes))
    blocks = []
    tiny = interpolate_on_grid(grid, nodes, faces, _values(nodes), block_cells=1000,
                               block_sink=lambda r0, b: blocks.append((r0, b.copy())))
    assert tiny is None and len(blocks) == int(np.ceil(grid.height / (1000 // grid.width)))
    stacked = np.concatenate([b for _, b in blocks], axis=1)
    np.testing.assert_array_equal(np.isnan(stacked), np.isnan(one))
    assert np.nanmax(np.abs(stacked - one)) == 0.0


def test_blocks_scanned_in_parallel_give_the_same_raster_as_one_thread():
    """Issue 22: row blocks scanned by several threads are handed on in order, each the block scanned alone."""
    nodes, faces = reach_mesh(quads=True)
    grid = reach_grid()
    one = interpolate_on_grid(grid, nodes, faces, _values(nodes), block_cells=1000, threads=1)
    starts = []
    four = interpolate_on_grid(grid, nodes, faces, _values(nodes), block_cells=1000, threads=4,
                               block_sink=lambda r0, b: starts.append((r0, b.copy())))
    assert four is None and [r0 for r0, _ in starts] == sorted(r0 for r0, _ in starts)
    assert np.concatenate([b for _, b in starts], axis=1).tobytes() == one.tobytes()
    x, y = grid.cell_centres()
    u, _ = linear_velocity(x, y)
    inside = inside_reach(x, y)
    assert np.max(np.abs(one[0][inside] - u[inside])) < 1e-6


def test_face_centred_values_are_constant_per_face():
    nodes, faces = reach_mesh(quads=True)
    face_u = np.arange(len(faces), dtype=float) * 0.01
    grid = reach_grid()
    out = interpolate_on_grid(grid, nodes, faces, np.column_stack([face_u, -face_u]), location="faces")
    x, y = grid.cell_centres()
    # centre of cell -> its quad on the 20 x 10 lattice -> face index (island quads have none)
    col = np.floor((x - X0) / 2.0).astype(int)
    row = np.floor((y - Y0) / 2.0).astype(int)
    inside = inside_reach(x, y)
    face_of_lattice = np.full(200, -1)
    k = 0
    for r in range(10):
        for c in range(20):
            if not (16 < 2 * c + 1 < 24 and 8 < 2 * r + 1 < 12):
                face_of_lattice[r * 20 + c] = k
                k += 1
    expected = face_u[face_of_lattice[row[inside] * 20 + col[inside]]]
    np.testing.assert_allclose(out[0][inside], expected, atol=1e-6)
    np.testing.assert_allclose(out[1][inside], -expected, atol=1e-6)


def test_nan_node_values_blank_only_their_faces():
    nodes, faces = reach_mesh()
    values = _values(nodes)
    dry = 0  # node at the south-west corner
    values[dry] = np.nan
    grid = reach_grid()
    out = interpolate_on_grid(grid, nodes, faces, values)
    x, y = grid.cell_centres()
    near = (x - X0 < 2) & (y - Y0 < 2) & inside_reach(x, y)
    assert np.all(np.isnan(out[0][near]))
    far = inside_reach(x, y) & ~((x - X0 < 2.01) & (y - Y0 < 2.01))
    assert np.all(np.isfinite(out[0][far]))


def test_degenerate_faces_are_dropped_and_all_degenerate_is_refused():
    nodes, faces = reach_mesh()
    # a zero-area sliver (three collinear nodes) and a repeated-node face
    bad = np.array([[0, 1, 2], [5, 5, 6]])
    info = []
    grid = reach_grid()
    out = interpolate_on_grid(grid, nodes, np.vstack([faces, bad]), _values(nodes),
                              progress=Progress(info=info.append))
    assert any("2 degenerate" in m for m in info)
    x, y = grid.cell_centres()
    u, _ = linear_velocity(x, y)
    inside = inside_reach(x, y)
    assert np.max(np.abs(out[0][inside] - u[inside])) < 1e-6
    with pytest.raises(RiverFlowError, match="every face is degenerate"):
        interpolate_on_grid(grid, nodes, bad, _values(nodes))


def test_grid_that_misses_the_mesh_is_refused_with_both_extents():
    nodes, faces = reach_mesh()
    far = Grid.from_extent(X0 + 1000, Y0, X0 + 1100, Y0 + 100, 1.0)
    with pytest.raises(RiverFlowError, match=r"does not overlap the output grid \(501000"):
        interpolate_on_grid(far, nodes, faces, _values(nodes))


def test_cancel_stops_and_leaves_no_file(tmp_path):
    nodes, faces = reach_mesh()
    grid = reach_grid(crs_wkt=utm34_wkt())
    calls = []

    def cancelled():
        calls.append(1)
        return len(calls) > 3

    dest = tmp_path / "v.tif"
    with pytest.raises(Cancelled):
        write_mesh_velocity_raster(str(dest), grid, nodes, faces, *_values(nodes).T,
                                   progress=Progress(lambda p, m: None, cancelled), block_cells=2000,
                                   in_memory_cells=0)
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize("in_memory_cells", [10**9, 0], ids=["write_velocity_raster", "streamed"])
def test_velocity_raster_file_with_mask(tmp_path, in_memory_cells):
    nodes, faces = reach_mesh()
    grid = reach_grid(crs_wkt=utm34_wkt())
    # mask: the western half of the reach only
    mask = [f"POLYGON(({X0 - 5} {Y0 - 5},{X0 + 20} {Y0 - 5},{X0 + 20} {Y0 + 25},{X0 - 5} {Y0 + 25},{X0 - 5} {Y0 - 5}))"]
    dest = str(tmp_path / "v.tif")
    stats = write_mesh_velocity_raster(dest, grid, nodes, faces, *_values(nodes).T, mask_polygons=mask,
                                       block_cells=3000, in_memory_cells=in_memory_cells)
    vr = read_velocity_raster(dest)
    assert vr.grid == grid
    x, y = grid.cell_centres()
    expected = inside_reach(x, y) & (x < X0 + 20)
    np.testing.assert_array_equal(vr.valid, expected)
    assert stats["valid_cells"] == expected.sum() == 80 * 80 - 16 * 16
    u, v = linear_velocity(x, y)
    assert np.max(np.abs(vr.u[expected] - u[expected])) < 1e-6
    assert np.max(np.abs(vr.speed[expected] - np.hypot(u, v)[expected])) < 1e-6
    assert vr.metadata["RIVERFLOW_UNITS"] == "m/s"


def test_geographic_grid_is_refused(tmp_path):
    from osgeo import osr

    srs = osr.SpatialReference()
    srs.ImportFromEPSG(4326)
    nodes, faces = reach_mesh()
    grid = reach_grid(crs_wkt=srs.ExportToWkt())
    with pytest.raises(RiverFlowError, match="geographic CRS 'WGS 84'.*projected"):
        write_mesh_velocity_raster(str(tmp_path / "g.tif"), grid, nodes, faces, *_values(nodes).T)


def test_speed_and_azimuth_to_components():
    # 1.2 m/s towards azimuth 30 deg (north-north-east): u = 0.6, v = 1.0392
    u, v = components_from_speed_direction([1.2, 2.0], [30.0, 270.0])
    np.testing.assert_allclose(u, [0.6, -2.0], atol=1e-12)
    np.testing.assert_allclose(v, [1.2 * np.cos(np.radians(30)), 0.0], atol=1e-12)


def test_delaunay_points_with_max_edge_keep_the_island_empty(tmp_path):
    nodes, _ = reach_mesh()
    # nodes inside the island region do not exist in the reach lattice: remove them
    dx, dy = nodes[:, 0] - X0, nodes[:, 1] - Y0
    keep = ~((dx > 16) & (dx < 24) & (dy > 8) & (dy < 12))
    pts = nodes[keep]
    u, v = linear_velocity(pts[:, 0], pts[:, 1])
    grid = reach_grid(crs_wkt=utm34_wkt())
    dest = str(tmp_path / "p.tif")
    # Lattice diagonals are 2.83 m; triangles across the 8 m x 4 m island are longer than 3 m.
    # Only the island's four corner half-cells (2 m2 each, 32 cells) stay triangulated.
    write_points_velocity_raster(dest, grid, pts, u, v, max_edge=3.0)
    vr = read_velocity_raster(dest)
    x, y = grid.cell_centres()
    inside = inside_reach(x, y)
    assert np.all(vr.valid[inside])
    extra = vr.valid & ~inside
    assert extra.sum() == 4 * 32
    dx, dy = x[extra] - X0, y[extra] - Y0
    assert np.all((np.minimum(dx - 16, 24 - dx) + np.minimum(dy - 8, 12 - dy)) < 2)
    eu, ev = linear_velocity(x, y)
    assert np.nanmax(np.abs(vr.u - eu)) < 1e-6 and np.nanmax(np.abs(vr.v - ev)) < 1e-6
    # without MAX_EDGE the island is bridged (the convex hull is filled)
    write_points_velocity_raster(dest, grid, pts, u, v)
    assert read_velocity_raster(dest).valid.sum() == inside.sum() + 32 * 16
    with pytest.raises(RiverFlowError, match="MAX_EDGE = 0.5 m removes every triangle"):
        delaunay_triangles(pts, max_edge=0.5)


def test_collinear_points_are_refused():
    with pytest.raises(RiverFlowError, match="on one line"):
        delaunay_triangles(np.column_stack([np.arange(5.0), 2 * np.arange(5.0)]))


def test_csv_columns_not_found_lists_the_columns(tmp_path):
    path = tmp_path / "pts.csv"
    path.write_text("id,easting,northing,vel_e,vel_n\n1,0,0,1,2\n2,1,0,1,2\n3,0,1,1,2\n")
    table = read_point_table(str(path))
    np.testing.assert_array_equal(table.xy[:, 0], [0, 1, 0])
    with pytest.raises(RiverFlowError, match="Columns found: id, easting, northing, vel_e, vel_n"):
        table.find(None, ("u", "vx"), "U_FIELD")
    np.testing.assert_array_equal(table.find("VEL_E", (), "U_FIELD"), [1, 1, 1])
    bad = tmp_path / "bad.csv"
    bad.write_text("a,b,c\n1,2,3\n")
    with pytest.raises(RiverFlowError, match="x coordinate.*Columns found: a, b, c"):
        read_point_table(str(bad))


def test_non_convex_quad_is_split_along_its_inner_diagonal():
    # A dart: node 1 is reflex, so the 0-2 diagonal runs outside the quad.
    nodes = np.array([[0.0, 0.0], [2.0, 1.0], [4.0, 0.0], [2.0, 4.0]])
    values = np.column_stack([nodes[:, 0] * 0.1, nodes[:, 1] * 0.1])
    grid = Grid.from_extent(-0.5, -0.5, 4.5, 4.5, 0.05)
    out = interpolate_on_grid(grid, nodes, np.array([[0, 1, 2, 3]]), values)
    x, y = grid.cell_centres()
    # inside the dart: above the lower edges 0-1 / 1-2 (peaking at node 1) and below 2-3 / 3-0
    inside = (y > np.where(x < 2, x / 2, (4 - x) / 2)) & (y < 4 - 2 * abs(x - 2)) & (x > 0) & (x < 4)
    edge = np.minimum.reduce([np.abs(y - x / 2), np.abs(y - (4 - x) / 2), np.abs(y - (4 - 2 * abs(x - 2)))]) < 0.02
    assert np.all(np.isfinite(out[0][inside & ~edge]))
    assert np.all(np.isnan(out[0][~inside & ~edge]))
    assert np.nanmax(np.abs(out[0] - 0.1 * x)) < 1e-6


def test_vectors_between_crs_axes_turn_with_grid_north_and_keep_the_speed():
    import math

    from riverflow.engine.vector_rotation import vectors_along_axes

    # a grid rotated 30 deg anticlockwise: the source's east and north as seen on it
    a = math.radians(30.0)
    east, north = [[math.cos(a), math.sin(a)]], [[-math.sin(a), math.cos(a)]]
    u, v = vectors_along_axes([2.0], [0.0], east, north)
    assert (u[0], v[0]) == pytest.approx((2 * math.cos(a), 2 * math.sin(a)))
    u, v = vectors_along_axes([0.0], [1.5], [[3.0, 0.0]], [[0.0, 0.2]])  # lengths do not matter
    assert (u[0], v[0]) == pytest.approx((0.0, 1.5))
    # axes not at right angles (a non-conformal projection): the direction follows, the speed stays
    u, v = vectors_along_axes([1.0, 0.0], [1.0, 0.0], [[1.0, 0.0]] * 2, [[0.2, 1.0]] * 2)
    assert math.hypot(u[0], v[0]) == pytest.approx(math.sqrt(2.0))
    assert (u[1], v[1]) == (0.0, 0.0)
