"""Velocity vectors between coordinate reference systems: one rotation, speed kept.

Grid north differs between CRSs (meridian convergence, rotated local grids, geographic axes in
degrees), so a vector measured along one CRS's east / north is rebuilt along the other's axes
from the directions of the first CRS's local east and north at its own point. numpy only, so
that the provider can import it when the plugin loads.
"""

import numpy as np


def vectors_along_axes(u, v, east, north):
    """Velocity components along a source CRS's east / north -> along another CRS's x / y axes.

    ``east`` and ``north`` (n, 2): the source's local east and north directions at each point, as
    seen in the other CRS (any length; they are normalised here). The speed is kept exactly: it
    is a physical m/s, not a map length, so a non-conformal projection that does not keep east and
    north at right angles turns the vector without stretching it. Used by meshtoraster,
    pointstoraster and validatefield.
    """
    u = np.asarray(u, dtype=np.float64)
    v = np.asarray(v, dtype=np.float64)
    east = np.asarray(east, dtype=np.float64)
    north = np.asarray(north, dtype=np.float64)
    east = east / np.linalg.norm(east, axis=-1, keepdims=True)
    north = north / np.linalg.norm(north, axis=-1, keepdims=True)
    rx = u * east[..., 0] + v * north[..., 0]
    ry = u * east[..., 1] + v * north[..., 1]
    turned = np.hypot(rx, ry)
    with np.errstate(invalid="ignore", divide="ignore"):
        scale = np.where(turned > 0, np.hypot(u, v) / np.where(turned > 0, turned, 1.0), 0.0)
    return rx * scale, ry * scale
