"""A gauging cross-section of the synthetic reach: the line, its bathymetry, the true discharge.

The discharge step (``riverflow:discharge``) needs what a field crew brings
back: a cross-section line across the river and bed elevations along it. The
section is placed across the reach axis where the view is clear of boulders
(their wakes make a poor gauging site, as in the field), and the bed is the
reach's own depth model, so the true discharge is known exactly.

Truth convention: the depth-averaged velocity is ``ALPHA_TRUE`` times the
surface velocity (a 1/6 power-law profile gives 0.857; the discharge step's
default alpha is 0.85). ``true_discharge = sum(alpha * v_n * depth * dw)``
integrated on a 1 cm station spacing.
"""

import dataclasses

import numpy as np

#: surface -> depth-averaged velocity of the synthetic truth
ALPHA_TRUE = 0.85
#: the section reaches this far onto each bank (m)
BANK_OVERHANG = 0.8


@dataclasses.dataclass
class GaugingSection:
    line: np.ndarray          # (2, 2) map coordinates of the two ends
    stations_xy: np.ndarray   # (n, 2) bed survey points
    bed_elevation: np.ndarray  # (n,)
    true_discharge: float     # m3/s, with ALPHA_TRUE
    true_area: float          # m2
    true_width: float         # m
    local_x: float            # m along the reach axis from the reach origin


def gauging_section(world, bed_spacing=0.2):
    """The section in view that lies farthest from every boulder, with its exact discharge."""
    reach, flow, p = world.reach, world.flow, world.params
    half = 0.6 * world.visible_half_length
    candidates = np.linspace(-half, half, 41)
    if reach.boulders:
        bx = np.array([reach.to_local(b.x, b.y)[0] for b in reach.boulders])
        reach_of = np.array([b.radius * (1.0 + p.wake_stretch) for b in reach.boulders])
        clearance = np.min(np.abs(candidates[:, None] - bx[None, :]) - reach_of[None, :], axis=1)
        xs = float(candidates[int(np.argmax(clearance))])
    else:
        xs = 0.0
    half_width = 0.5 * float(reach.width(xs)) + BANK_OVERHANG
    yc = float(reach.centreline(xs))
    ends = np.array(reach.to_map(np.array([xs, xs]), np.array([yc - half_width, yc + half_width]))).T

    # bed survey points (what a crew measures), on land at bank-top elevation
    n_bed = int(np.ceil(2 * half_width / bed_spacing)) + 1
    ly = np.linspace(yc - half_width, yc + half_width, n_bed)
    bx_, by_ = reach.to_map(np.full(n_bed, xs), ly)
    depth = reach.depth(bx_, by_)
    wet = reach.in_water(bx_, by_)
    bed = np.where(wet, p.water_level - depth, p.water_level + p.bank_height)

    # exact discharge on a fine station spacing; the normal is the reach axis (the line is across it)
    fine = np.linspace(yc - half_width, yc + half_width, int(2 * half_width / 0.01) + 1)
    fx, fy = reach.to_map(np.full(fine.size, xs), fine)
    u, v = flow.velocity(fx, fy)
    d = np.where(reach.in_water(fx, fy), reach.depth(fx, fy), 0.0)
    v_normal = u * reach.axis[0] + v * reach.axis[1]
    dw = float(fine[1] - fine[0])
    q = float(np.sum(ALPHA_TRUE * v_normal * d) * dw)
    return GaugingSection(ends, np.column_stack([bx_, by_]), bed, q, float(np.sum(d) * dw),
                          float(np.count_nonzero(d > 0) * dw), xs)


def write_gauging_files(sections_path, bathymetry_path, section, crs_wkt):
    """sections.gpkg (layer ``sections``) and bathymetry.gpkg (layer ``bathymetry``, field ``elevation``)."""
    from osgeo import ogr, osr

    ogr.UseExceptions()
    srs = osr.SpatialReference()
    srs.ImportFromWkt(crs_wkt)
    ds = ogr.GetDriverByName("GPKG").CreateDataSource(sections_path)
    layer = ds.CreateLayer("sections", srs, ogr.wkbLineString)
    layer.CreateField(ogr.FieldDefn("section_id", ogr.OFTString))
    layer.CreateField(ogr.FieldDefn("true_discharge", ogr.OFTReal))
    feat = ogr.Feature(layer.GetLayerDefn())
    line = ogr.Geometry(ogr.wkbLineString)
    for x, y in section.line:
        line.AddPoint_2D(float(x), float(y))
    feat.SetGeometry(line)
    feat.SetField("section_id", "S1")
    feat.SetField("true_discharge", section.true_discharge)
    layer.CreateFeature(feat)
    ds = None
    ds = ogr.GetDriverByName("GPKG").CreateDataSource(bathymetry_path)
    layer = ds.CreateLayer("bathymetry", srs, ogr.wkbPoint)
    layer.CreateField(ogr.FieldDefn("elevation", ogr.OFTReal))
    for (x, y), z in zip(section.stations_xy, section.bed_elevation):
        feat = ogr.Feature(layer.GetLayerDefn())
        pt = ogr.Geometry(ogr.wkbPoint)
        pt.AddPoint_2D(float(x), float(y))
        feat.SetGeometry(pt)
        feat.SetField("elevation", float(z))
        layer.CreateFeature(feat)
    ds = None
