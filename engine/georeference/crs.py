"""Coordinate reference systems of the georeferencing inputs: EPSG codes, AUTHID strings, WKT.

A GCP file's ``#CRS:`` line, the CRS parameter and a pyorc configuration's
``crs`` may each hold ``EPSG:28992``, another authority's id
(``IGNF:LAMB93``), a bare EPSG number or a WKT string; :func:`crs_to_wkt`
reads them all (GDAL's ``SetFromUserInput``). A homography given without
any CRS maps pixels to metres of a local engineering CRS
(:func:`local_engineering_wkt`).
"""

from ..errors import RiverFlowError

LOCAL_CRS_NAME = "RiverFlow local engineering CRS (metres)"


def _srs(text, what):
    from osgeo import osr

    srs = osr.SpatialReference()
    text = str(text).strip()
    if text.isdigit():
        text = f"EPSG:{text}"
    try:
        if srs.SetFromUserInput(text) != 0:
            raise RuntimeError
    except RuntimeError:
        raise RiverFlowError(
            f"Cannot read the coordinate reference system '{text[:80]}' of {what}. Give it as EPSG:code "
            "(e.g. EPSG:28992), an authority id such as IGNF:LAMB93, or WKT.") from None
    return srs


def crs_to_wkt(text, what="the GCPs"):
    """WKT of ``text`` (EPSG:n, n, AUTHID, WKT); '' for an empty ``text``."""
    if text is None or not str(text).strip():
        return ""
    return _srs(text, what).ExportToWkt()


def local_engineering_wkt():
    """WKT of a local (engineering) CRS in metres, for map coordinates that belong to no projection."""
    from osgeo import osr

    srs = osr.SpatialReference()
    srs.SetLocalCS(LOCAL_CRS_NAME)
    srs.SetLinearUnits("metre", 1.0)
    return srs.ExportToWkt()


def looks_like_degrees(xy):
    """Map coordinates that all fit longitude/latitude ranges and span under 0.1 units."""
    import numpy as np

    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    if not len(xy):
        return False
    inside = np.all(np.abs(xy[:, 0]) <= 180) and np.all(np.abs(xy[:, 1]) <= 90)
    return bool(inside and np.ptp(xy[:, 0]) < 0.1 and np.ptp(xy[:, 1]) < 0.1)
