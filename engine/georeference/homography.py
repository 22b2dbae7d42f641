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


# ----------------------------------------------------------------------
# A homography given as a file (HOMOGRAPHY): pixel -> map
# ----------------------------------------------------------------------

#: keys under which a JSON object may hold the matrix (RIVeR writes a bare list of three lists)
MATRIX_KEYS = ("transformation_matrix", "homography", "matrix", "H")


def read_homography(path):
    """3x3 matrix of a HOMOGRAPHY file: JSON list of three lists, pixel (col, row, 1) -> map (x, y, 1)."""
    import json
    import os

    name = os.path.basename(path)
    form = ("a JSON list of three lists, e.g. [[a, b, c], [d, e, f], [g, h, 1]], mapping pixel (col, row) "
            "to map (x, y) (RIVeR's transformation.json)")
    try:
        with open(path, encoding="utf-8-sig") as f:
            data = json.load(f)
    except FileNotFoundError:
        raise RiverFlowError(f"HOMOGRAPHY file not found: {path}. Check the path.") from None
    except (ValueError, UnicodeDecodeError) as err:
        raise RiverFlowError(f"HOMOGRAPHY file {name} is not valid JSON ({err}). Write it as {form}.") from None
    if isinstance(data, dict):
        key = next((k for k in MATRIX_KEYS if k in data), None)
        if key is None:
            raise RiverFlowError(f"HOMOGRAPHY file {name} holds an object without a matrix "
                                 f"({', '.join(MATRIX_KEYS)}). Write it as {form}.")
        data = data[key]
    try:
        G = np.asarray(data, dtype=np.float64)
    except (TypeError, ValueError):
        raise RiverFlowError(f"HOMOGRAPHY file {name} must hold numbers only. Write it as {form}.") from None
    if G.size == 9:
        G = G.reshape(3, 3)
    if G.shape != (3, 3):
        raise RiverFlowError(f"HOMOGRAPHY file {name} holds a matrix of shape {G.shape}, not 3x3. Write it as {form}.")
    if not np.all(np.isfinite(G)):
        raise RiverFlowError(f"HOMOGRAPHY file {name} holds non-finite numbers (NaN, Infinity). Write it as {form}.")
    return G


def homography_from_matrix(G, camera, width, height, plane_z=None, source="HOMOGRAPHY"):
    """:class:`ViewGeometry` of a given pixel -> map homography ``G``.

    ``G`` maps the pixels of the frames (undistorted ones when a ``camera``
    with distortion is given) to map coordinates on the water plane.
    Refused: a singular matrix, one that sends the image centre to infinity,
    and a mirror. A camera images a plane without mirroring it, so on a
    north-up map (rows down, y up) the Jacobian of (col, row) -> (x, y) has a
    NEGATIVE determinant; for a projective map that determinant is
    det(G) / w^3 with w the third homogeneous coordinate, so with w > 0 at
    the image centre a positive det(G) means a mirrored image.
    """
    G = np.asarray(G, dtype=np.float64).reshape(3, 3)
    centre = np.array([(width - 1) / 2.0, (height - 1) / 2.0, 1.0])
    w = G[2] @ centre
    if not np.abs(G).max() > 0 or abs(w) <= 1e-12 * np.abs(G[2]).sum() * max(width, height):
        raise RiverFlowError(f"The {source} matrix sends the image centre to infinity (the horizon): it is not a "
                             "view of the water plane. Check that it maps pixels to map coordinates, not the reverse.")
    # Jacobian of (col, row) -> (x, y) at the image centre: (A - x g^T) / w; det J = det(G) / w^3,
    # independent of the scale and sign of G and of the map origin (large projected coordinates)
    m0 = G[:2] @ centre / w
    J = (G[:2, :2] - np.outer(m0, G[2, :2])) / w
    det = float(np.linalg.det(J))
    if not np.isfinite(det) or abs(det) <= 1e-9 * float(np.sum(J**2)):
        raise RiverFlowError(
            f"The {source} matrix is singular (determinant ~0): it maps the image onto a line or a point. "
            "Recompute it from at least four points spread over the image, or give GCPS instead.")
    if det > 0:
        raise RiverFlowError(
            f"The {source} matrix mirrors the image (the determinant of its pixel -> map part is positive after "
            "normalisation, so east and west, or north and south, are swapped). Usually the matrix was made "
            "for pixel rows counted upwards (as QGIS's sourceY = minus the row) or with x and y swapped: "
            "recompute it for pixel (col, row) with rows counted downwards and map (x, y) with y to the north.")
    if w < 0:
        G = -G
    q = G @ centre
    origin = np.array([q[0] / q[2], q[1] / q[2], 0.0])
    shift = np.array([[1.0, 0.0, origin[0]], [0.0, 1.0, origin[1]], [0.0, 0.0, 1.0]])
    H = np.linalg.inv(G) @ shift  # (x - x0, y - y0, 1) -> pixel
    H = H / H[2, 2] if H[2, 2] != 0 else H
    if H[2, 2] < 0:
        H = -H
    P = np.column_stack([H[:, 0], H[:, 1], np.zeros(3), H[:, 2]])
    z = float(plane_z) if plane_z is not None else 0.0
    return ViewGeometry(P, camera, origin, z, "homography", width, height)


def image_footprint(geometry, samples=16):
    """Map (x, y) of the frame's border (n, 2), the parts that lie in front of the camera."""
    W, H = geometry.width, geometry.height
    t = np.linspace(0.0, 1.0, samples)
    border = np.concatenate([
        np.column_stack([t * (W - 1), np.zeros_like(t)]), np.column_stack([np.full_like(t, W - 1), t * (H - 1)]),
        np.column_stack([(1 - t) * (W - 1), np.full_like(t, H - 1)]),
        np.column_stack([np.zeros_like(t), (1 - t) * (H - 1)])])
    und = geometry.camera.undistort_pixels(border) if geometry.camera is not None else border
    Hm = geometry.plane_homography
    q = np.linalg.solve(Hm, np.column_stack([und, np.ones(len(und))]).T).T
    # q = (x, y, 1) / w with w > 0 for plane points in front of the camera
    ok = q[:, 2] > 1e-12 * np.abs(q[:, :2]).max(initial=1.0)
    xy = q[ok, :2] / q[ok, 2:3] + geometry.origin[:2]
    return xy, bool(np.all(ok))
