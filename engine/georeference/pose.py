"""Camera pose from >= 6 GCPs with elevations (oblique views), for the plane z = WATER_LEVEL.

With a camera file the pose is solved by PnP (OpenCV ``solvePnP``, then
Levenberg-Marquardt refinement) with the calibrated intrinsics and lens
distortion. Without one, an ideal lens is assumed and the full 3x4
projection matrix is estimated by the normalised direct linear transform
(DLT), which needs GCPs that are not all at one elevation. Every ortho cell
on the water plane is then projected into the image (pyorc does the same).
"""

import numpy as np

from ..errors import RiverFlowError
from .gcps import check_gcp_geometry
from .projection import ViewGeometry

MIN_GCPS = 6


def fit_pose(gcps, camera, width, height, water_level):
    """Camera pose (PnP) or DLT projection from GCPs with z -> :class:`ViewGeometry`."""
    check_gcp_geometry(gcps, MIN_GCPS, "camera pose (PnP, used with WATER_LEVEL and GCP elevations)")
    if not gcps.has_z:
        raise RiverFlowError("The camera pose needs an elevation z for every GCP; the GCP file has none or "
                             "some are empty. Add z, or leave WATER_LEVEL empty to use a plane homography.")
    origin = np.array([gcps.world[:, 0].mean(), gcps.world[:, 1].mean(), float(water_level)])
    obj = gcps.world - origin
    if camera is not None:
        geometry = _pnp(obj, gcps, camera, origin, water_level, width, height)
    else:
        geometry = _dlt(obj, gcps, origin, water_level, width, height)
    _check_camera_above_water(geometry, water_level)
    return geometry


def _pnp(obj, gcps, camera, origin, water_level, width, height):
    import cv2

    img = gcps.pixels.astype(np.float64).reshape(-1, 1, 2)
    objp = obj.astype(np.float64).reshape(-1, 1, 3)
    best = None
    for flag in (cv2.SOLVEPNP_ITERATIVE, cv2.SOLVEPNP_SQPNP if hasattr(cv2, "SOLVEPNP_SQPNP") else None,
                 cv2.SOLVEPNP_EPNP):
        if flag is None:
            continue
        try:
            ok, rvec, tvec = cv2.solvePnP(objp, img, camera.matrix, camera.opencv_dist, flags=flag)
        except cv2.error:
            continue
        if not ok:
            continue
        rvec, tvec = cv2.solvePnPRefineLM(objp, img, camera.matrix, camera.opencv_dist, rvec, tvec)
        proj, _ = cv2.projectPoints(objp, rvec, tvec, camera.matrix, camera.opencv_dist)
        err = float(np.sqrt(np.mean(np.sum((proj.reshape(-1, 2) - gcps.pixels) ** 2, axis=1))))
        R, _ = cv2.Rodrigues(rvec)
        in_front = np.all((objp.reshape(-1, 3) @ R.T + tvec.ravel())[:, 2] > 0)
        if in_front and (best is None or err < best[0]):
            best = (err, R, tvec.ravel())
    if best is None:
        raise RiverFlowError(
            "No camera pose fits these GCPs (PnP failed). Check that the GCP elevations z are in the same "
            "vertical datum and units as x, y, and that the camera file belongs to this video.")
    _, R, t = best
    P = camera.matrix @ np.column_stack([R, t])
    return ViewGeometry(P, camera, origin, float(water_level), "pose", width, height)


def _dlt(obj, gcps, origin, water_level, width, height):
    centred = obj - obj.mean(axis=0)
    s = np.linalg.svd(centred, compute_uv=False)
    if s[2] / s[0] < 1e-3:
        raise RiverFlowError(
            "Without a CAMERA file the pose is found by a direct linear transform, which needs GCPs at "
            "different elevations; these lie on one plane. Give the camera calibration (CAMERA), or, if "
            "the GCPs are on the water surface, leave WATER_LEVEL empty to use a plane homography.")
    # Hartley normalisation: centre and scale both point sets before the SVD.
    mw = obj.mean(axis=0)
    sw = np.sqrt(3) / np.mean(np.linalg.norm(obj - mw, axis=1))
    Tw = np.diag([sw, sw, sw, 1.0])
    Tw[:3, 3] = -sw * mw
    mi = gcps.pixels.mean(axis=0)
    si = np.sqrt(2) / np.mean(np.linalg.norm(gcps.pixels - mi, axis=1))
    Ti = np.array([[si, 0, -si * mi[0]], [0, si, -si * mi[1]], [0, 0, 1]])
    Xw = (Tw @ np.column_stack([obj, np.ones(len(obj))]).T).T
    xi = (Ti @ np.column_stack([gcps.pixels, np.ones(len(obj))]).T).T
    rows = []
    for X, (u, v, _) in zip(Xw, xi):
        rows.append(np.concatenate([X, np.zeros(4), -u * X]))
        rows.append(np.concatenate([np.zeros(4), X, -v * X]))
    _, _, vt = np.linalg.svd(np.asarray(rows))
    Pn = vt[-1].reshape(3, 4)
    P = np.linalg.inv(Ti) @ Pn @ Tw
    P = _refine_reprojection(P, obj, gcps.pixels)
    w = (P @ np.column_stack([obj, np.ones(len(obj))]).T)[2]
    if np.median(w) < 0:
        P = -P
    P /= np.linalg.norm(P[2, :3])
    return ViewGeometry(P, None, origin, float(water_level), "dlt", width, height)


def _refine_reprojection(P, obj, pixels):
    """Levenberg-Marquardt on the reprojection error (the DLT minimises an algebraic error)."""
    try:
        from scipy.optimize import least_squares
    except ImportError:  # the linear DLT alone is still a valid solution
        return P
    Xh = np.column_stack([obj, np.ones(len(obj))])
    scale = np.linalg.norm(P)

    def residual(p):
        q = Xh @ p.reshape(3, 4).T
        return ((q[:, :2] / q[:, 2:3]) - pixels).ravel()

    sol = least_squares(residual, (P / scale).ravel(), method="lm")
    return sol.x.reshape(3, 4) if sol.success else P


def _check_camera_above_water(geometry, water_level):
    M = geometry.P[:, :3]
    C = -np.linalg.solve(M, geometry.P[:, 3]) + geometry.origin
    if C[2] <= water_level:
        raise RiverFlowError(
            f"The solved camera position is at elevation {C[2]:.2f}, not above the water level "
            f"{water_level:.2f}. Check WATER_LEVEL and the GCP z values (same vertical datum and units).")
