"""Reference velocity fields: FEM meshes and velocity points -> velocity rasters.

* :mod:`.rasterize`: exact linear (barycentric) interpolation per face, in
  blocks of rows, nodata outside the mesh.
* :mod:`.points`: Delaunay triangulation of scattered samples, speed/azimuth
  to (u, v).
* :mod:`.velocity_output`: the velocity raster file, masks, CRS checks.
"""

from .points import PointTable, components_from_speed_direction, delaunay_triangles, read_point_table
from .rasterize import interpolate_on_grid, triangulate_faces
from .velocity_output import PolygonMask, check_projected, write_mesh_velocity_raster, write_points_velocity_raster

__all__ = [
    "components_from_speed_direction",
    "delaunay_triangles",
    "interpolate_on_grid",
    "triangulate_faces",
    "PolygonMask",
    "check_projected",
    "write_mesh_velocity_raster",
    "write_points_velocity_raster",
    "PointTable",
    "read_point_table",
]
