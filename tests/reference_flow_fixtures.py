"""A river-reach FEM mesh with an island and an exactly known linear velocity field.

Nodes on a 2 m lattice over 40 m x 20 m in UTM 34N (EPSG:32634), triangles
with the island [16, 24] x [8, 12] m cut out. The velocity is linear in x and
y, so linear interpolation must reproduce it to rounding inside the mesh, and
the mesh outline (rectangle minus island) is the exact nodata truth.
Grids put cell centres at -0.975 + 0.25 k m: never on a mesh edge.
"""

import numpy as np

X0, Y0 = 500000.0, 6100000.0
EPSG = "EPSG:32634"
LENGTH, WIDTH, STEP = 40.0, 20.0, 2.0
ISLAND = (16.0, 8.0, 24.0, 12.0)


def linear_velocity(x, y):
    """Known field, m/s: u = 0.5 + 0.01 dx - 0.005 dy, v = -0.2 + 0.004 dx + 0.008 dy."""
    dx, dy = np.asarray(x) - X0, np.asarray(y) - Y0
    return 0.5 + 0.01 * dx - 0.005 * dy, -0.2 + 0.004 * dx + 0.008 * dy


def reach_mesh(quads=False):
    """(nodes (N, 2), faces (M, 3) or (M, 4)) of the reach with its island removed."""
    nx, ny = int(LENGTH / STEP) + 1, int(WIDTH / STEP) + 1
    gx, gy = np.meshgrid(np.arange(nx) * STEP, np.arange(ny) * STEP)
    nodes = np.column_stack([gx.ravel() + X0, gy.ravel() + Y0])
    faces = []
    for r in range(ny - 1):
        for c in range(nx - 1):
            cx, cy = (c + 0.5) * STEP, (r + 0.5) * STEP
            if ISLAND[0] < cx < ISLAND[2] and ISLAND[1] < cy < ISLAND[3]:
                continue
            a, b, d, e = r * nx + c, r * nx + c + 1, (r + 1) * nx + c + 1, (r + 1) * nx + c
            if quads:
                faces.append([a, b, d, e])
            else:
                faces += [[a, b, d], [a, d, e]]
    return nodes, np.asarray(faces, dtype=np.int64)


def inside_reach(x, y):
    """Truth: cell centres inside the mesh (rectangle minus island)."""
    dx, dy = np.asarray(x) - X0, np.asarray(y) - Y0
    rect = (dx >= 0) & (dx <= LENGTH) & (dy >= 0) & (dy <= WIDTH)
    island = (dx > ISLAND[0]) & (dx < ISLAND[2]) & (dy > ISLAND[1]) & (dy < ISLAND[3])
    return rect & ~island


def reach_grid(res=0.25, crs_wkt=""):
    """A grid a little larger than the reach, cell centres off every mesh edge."""
    from riverflow.engine.geotiff import Grid

    return Grid.from_extent(X0 - 1.1, Y0 - 1.1, X0 + LENGTH + 1.1, Y0 + WIDTH + 1.1, res, crs_wkt)


def utm34_wkt():
    from osgeo import osr

    srs = osr.SpatialReference()
    srs.ImportFromEPSG(32634)
    return srs.ExportToWkt()


def write_ugrid(path, nodes, faces, u, v, epsg=32634):
    """A UGRID-1.0 NetCDF-4 file (the layout D-Flow FM writes): one 2D mesh topology ``Mesh2``,
    node coordinates, 0-based triangle connectivity, one time step, u and v on the nodes under the
    CF standard names ``sea_water_x/y_velocity`` (MDAL pairs them into one vector group) and the
    CRS as ``projected_coordinate_system:EPSG_code``. Written with GDAL's multidimensional API."""
    from osgeo import gdal

    gdal.UseExceptions()
    ds = gdal.GetDriverByName("netCDF").CreateMultiDimensional(path)
    root = ds.GetRootGroup()
    i32, f64 = gdal.ExtendedDataType.Create(gdal.GDT_Int32), gdal.ExtendedDataType.Create(gdal.GDT_Float64)

    def attrs(obj, **values):
        for name, value in values.items():
            kind = gdal.ExtendedDataType.CreateString() if isinstance(value, str) else \
                (i32 if isinstance(value, int) else f64)
            obj.CreateAttribute(name, [], kind).Write(value)

    attrs(root, Conventions="CF-1.6 UGRID-1.0")
    n_node = root.CreateDimension("nMesh2_node", None, None, len(nodes))
    n_face = root.CreateDimension("nMesh2_face", None, None, len(faces))
    n_max = root.CreateDimension("nMaxMesh2_face_nodes", None, None, faces.shape[1])
    n_time = root.CreateDimension("time", None, None, 1)
    topology = root.CreateMDArray("Mesh2", [], i32)
    attrs(topology, cf_role="mesh_topology", topology_dimension=2, node_coordinates="Mesh2_node_x Mesh2_node_y",
          face_node_connectivity="Mesh2_face_nodes")
    topology.Write(np.array(0, dtype=np.int32))
    crs = root.CreateMDArray("projected_coordinate_system", [], i32)
    attrs(crs, epsg=int(epsg), EPSG_code=f"EPSG:{int(epsg)}")
    crs.Write(np.array(epsg, dtype=np.int32))
    for name, values, standard in (("Mesh2_node_x", nodes[:, 0], "projection_x_coordinate"),
                                   ("Mesh2_node_y", nodes[:, 1], "projection_y_coordinate")):
        array = root.CreateMDArray(name, [n_node], f64)
        attrs(array, standard_name=standard, units="m")
        array.Write(np.ascontiguousarray(values, dtype=np.float64))
    connectivity = root.CreateMDArray("Mesh2_face_nodes", [n_face, n_max], i32)
    attrs(connectivity, cf_role="face_node_connectivity", start_index=0)
    connectivity.Write(np.ascontiguousarray(faces, dtype=np.int32))
    time = root.CreateMDArray("time", [n_time], f64)
    attrs(time, standard_name="time", units="hours since 2000-01-01 00:00:00")
    time.Write(np.array([0.0]))
    for name, values, standard in (("ucx", u, "sea_water_x_velocity"), ("ucy", v, "sea_water_y_velocity")):
        array = root.CreateMDArray(name, [n_time, n_node], f64)
        attrs(array, standard_name=standard, mesh="Mesh2", location="node", units="m s-1")
        array.Write(np.ascontiguousarray(np.asarray(values, dtype=np.float64)[None, :]))
    del ds
    return path
