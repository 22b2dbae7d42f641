"""pyorc camera configurations as CAMERA: lens, GCPs, CRS, water level and area of interest in one JSON.

pyorc (OpenRiverCam) keeps a camera configuration as JSON::

    {"camera_matrix": [[fx, 0, cx], [0, fy, cy], [0, 0, 1]],
     "dist_coeffs": [[k1], [k2], [p1], [p2], [k3]],        (flat lists are read too)
     "gcps": {"src": [[col, row], ...],                     (pixels of the video)
              "dst": [[x, y], ...] or [[x, y, z], ...],     (map coordinates)
              "z_0": 100.2,      (water level at the GCP survey, in the GCP vertical datum)
              "h_ref": 0.0,      (the same level read on the local gauge)
              "crs": 32735},     (optional: CRS of dst when it differs from the configuration's)
     "crs": 32735 or "<WKT>",
     "resolution": 0.01,
     "bbox": "POLYGON ((x y, ...))",                        (the area of interest)
     "height": 1080, "width": 1920}

Four x, y GCPs on the water surface give a plane homography; six or more
x, y, z GCPs the full camera pose on the plane z = z_0. ``src`` follows the
pixel convention of the engine (OpenCV: 0, 0 = centre of the top-left pixel).
"""

import dataclasses
import json
import os

import numpy as np

from ..errors import RiverFlowError
from .camera import Camera
from .crs import crs_to_wkt
from .gcps import GcpSet

#: fewest GCPs: x, y on the water plane (homography) / x, y, z (camera pose)
MIN_PLANE_GCPS = 4
MIN_POSE_GCPS = 6


@dataclasses.dataclass
class PyorcConfig:
    camera: Camera
    gcps: GcpSet
    crs_wkt: str
    #: water level at the GCP survey (gcps.z_0), GCP vertical datum; None if absent
    z_0: float = None
    h_ref: float = None
    resolution: float = None
    #: area of interest (WKT polygon) or ''
    bbox_wkt: str = ""
    source: str = ""


def _load(path):
    try:
        with open(path, encoding="utf-8-sig") as f:
            return json.load(f)
    except FileNotFoundError:
        raise RiverFlowError(f"Camera file not found: {path}. Check the path.") from None
    except (ValueError, UnicodeDecodeError) as err:
        raise RiverFlowError(f"Camera file {path} is not valid JSON ({err}).") from None


def is_pyorc_config(path):
    """The CAMERA file is a pyorc camera configuration (it carries ``gcps``)."""
    data = _load(path)
    return isinstance(data, dict) and "gcps" in data


def crs_text(path):
    """The configuration's CRS as written ('' when it has none), for callers that need it before the run."""
    data = _load(path)
    if not isinstance(data, dict):
        return ""
    crs = data.get("crs")
    if crs in (None, "") and isinstance(data.get("gcps"), dict):
        crs = data["gcps"].get("crs")
    return "" if crs in (None, "") else str(crs)


def read_pyorc_config(path):
    name = os.path.basename(path)
    data = _load(path)
    if not isinstance(data, dict) or not isinstance(data.get("gcps"), dict):
        raise RiverFlowError(f"{name} is not a pyorc camera configuration (no 'gcps' object with src and dst).")
    if data.get("camera_matrix") is None:
        raise RiverFlowError(
            f"The pyorc camera configuration {name} has no camera_matrix. RiverFlow needs the camera's "
            "intrinsics: calibrate the camera in pyorc (or set camera_matrix [[f,0,cx],[0,f,cy],[0,0,1]] "
            "with f, cx, cy in pixels), or give the GCPs with GCPS and a plain CAMERA file.")
    camera = Camera.from_json(path)
    g = data["gcps"]
    try:
        src = np.asarray(g.get("src", []), dtype=np.float64)
        dst = np.asarray(g.get("dst", []), dtype=np.float64)
    except (TypeError, ValueError):
        raise RiverFlowError(f"pyorc configuration {name}: gcps src and dst must be lists of numbers.") from None
    if src.ndim != 2 or src.shape[1] != 2 or dst.ndim != 2 or dst.shape[1] not in (2, 3) or len(src) != len(dst):
        raise RiverFlowError(
            f"pyorc configuration {name}: gcps src must be a list of [col, row] and dst a list of [x, y] or "
            f"[x, y, z] of the same length; got src {src.shape}, dst {dst.shape}.")
    n, with_z = len(src), dst.shape[1] == 3
    need = MIN_POSE_GCPS if with_z else MIN_PLANE_GCPS
    if n < need:
        raise RiverFlowError(
            f"The pyorc camera configuration {name} has {n} GCP(s); {'x, y, z' if with_z else 'x, y'} GCPs need "
            f"at least {need} ({'camera pose' if with_z else 'plane homography on the water surface'}). Add "
            "GCPs in pyorc, or give them with GCPS.")
    if not (np.all(np.isfinite(src)) and np.all(np.isfinite(dst))):
        raise RiverFlowError(f"pyorc configuration {name}: gcps src / dst hold non-numbers (NaN, null).")
    crs = crs_to_wkt(data.get("crs"), f"the pyorc configuration {name}")
    gcp_crs = crs_to_wkt(g.get("crs"), f"the GCPs of {name}")
    world = np.column_stack([dst[:, :2], dst[:, 2] if with_z else np.full(n, np.nan)])
    if gcp_crs and crs and not _same_crs(gcp_crs, crs):
        world[:, :2] = _transform(world[:, :2], gcp_crs, crs)
    crs = crs or gcp_crs
    gcps = GcpSet([f"P{i + 1}" for i in range(n)], world, src, crs, path)

    def number(key, where=data):
        v = where.get(key)
        if v in (None, ""):
            return None
        try:
            return float(v)
        except (TypeError, ValueError):
            raise RiverFlowError(f"pyorc configuration {name}: {key} is '{v}', not a number.") from None

    z_0 = number("z_0", g)
    if with_z and z_0 is None:
        raise RiverFlowError(
            f"The pyorc camera configuration {name} has x, y, z GCPs but no gcps.z_0 (the water level at the "
            "GCP survey, in their vertical datum). Add z_0, or give WATER_LEVEL.")
    bbox = data.get("bbox") or ""
    if bbox and not isinstance(bbox, str):
        raise RiverFlowError(f"pyorc configuration {name}: bbox must be a WKT polygon string.")
    return PyorcConfig(camera, gcps, crs, z_0, number("h_ref", g), number("resolution"), bbox, path)


def _same_crs(a, b):
    from osgeo import osr

    sa, sb = osr.SpatialReference(), osr.SpatialReference()
    sa.ImportFromWkt(a)
    sb.ImportFromWkt(b)
    return bool(sa.IsSame(sb))


def _transform(xy, src_wkt, dst_wkt):
    from osgeo import osr

    s, d = osr.SpatialReference(), osr.SpatialReference()
    s.ImportFromWkt(src_wkt)
    d.ImportFromWkt(dst_wkt)
    for srs in (s, d):
        srs.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
    ct = osr.CoordinateTransformation(s, d)
    return np.array([ct.TransformPoint(float(x), float(y))[:2] for x, y in xy])
