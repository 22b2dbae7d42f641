"""Plane homography from >= 4 GCPs (near-nadir views, or GCPs on the water plane).

The homography maps map coordinates on the plane to *undistorted* pixels:
the measured GCP pixels are first undistorted with the camera model, so
lens distortion and perspective are handled separately and exactly.
"""

import numpy as np

from ..errors import RiverFlowError
from .gcps import check_gcp_geometry
from .projection import ViewGeometry

MIN_GCPS = 4


def fit_homography(gcps, camera, width, height, plane_z=None):
    """Least-squares homography (reprojection error refined) -> :class:`ViewGeometry`.

    ``plane_z`` only labels the plane (the water level when given); a
    homography itself carries no elevation.
    """
    import cv2

    check_gcp_geometry(gcps, MIN_GCPS, "plane homography")
    origin = np.array([gcps.world[:, 0].mean(), gcps.world[:, 1].mean(), 0.0])
    src = gcps.world[:, :2] - origin[:2]
    dst = camera.undistort_pixels(gcps.pixels) if camera is not None else gcps.pixels
    # method 0: all points, least squares (normalised DLT + Levenberg-Marquardt
    # on the reprojection error); GCPs are surveyed, outliers are the user's to fix.
    H, _ = cv2.findHomography(src.astype(np.float64), dst.astype(np.float64), 0)
    if H is None or not np.all(np.isfinite(H)) or abs(np.linalg.det(H)) < 1e-12 * np.abs(H).max() ** 3:
        raise RiverFlowError(
            "No homography fits these GCPs (degenerate geometry). Check that map and pixel coordinates "
            "belong to the same points, and that no three GCPs of four are on one line.")
    w = H[2, 0] * src[:, 0] + H[2, 1] * src[:, 1] + H[2, 2]
    if np.median(w) < 0:
        H = -H
    if np.any(H[2, 0] * src[:, 0] + H[2, 1] * src[:, 1] + H[2, 2] <= 0):
        raise RiverFlowError(
            "The GCPs fold over in the fitted homography (some lie beyond the horizon). A GCP's map or "
            "pixel coordinates are wrong: check the file for swapped x/y or col/row.")
    P = np.column_stack([H[:, 0], H[:, 1], np.zeros(3), H[:, 2]])
    z = float(plane_z) if plane_z is not None else (
        float(np.nanmean(gcps.world[:, 2])) if np.any(np.isfinite(gcps.world[:, 2])) else 0.0)
    return ViewGeometry(P, camera, origin, z, "homography", width, height)
