"""Quality gate of a georeference: GCP residuals and the ortho grid (issue 18).

* GCP RMSE above :data:`WARN_RMSE_PX` is a warning in the log; above
  ``MAX_RMSE_PX`` (default 10 px) the run is refused, naming the GCPs with
  the largest residuals.
* Residuals are zero by construction only when the GCPs give exactly as many
  equations (two per GCP) as the model has unknowns: 4 GCPs for the plane
  homography (8 unknowns). The camera pose with a calibrated lens (6
  unknowns) and the DLT (11) already have spare equations at their minimum
  of 6 GCPs; the log says how many.
* A grid under :data:`MIN_GRID_CELLS` cells a side, or one that covers under
  :data:`MIN_IMAGE_SHARE` of the image, is refused: it is almost always map
  coordinates in the wrong unit (longitude/latitude under a projected CRS) or
  an EXTENT that misses the view.
"""

import os

import numpy as np

from ..errors import RiverFlowError
from .crs import looks_like_degrees
from .projection import rmse

WARN_RMSE_PX = 2.0
DEFAULT_MAX_RMSE_PX = 10.0
MIN_GRID_CELLS = 64
MIN_IMAGE_SHARE = 0.01
#: unknowns of each model (two equations per GCP)
UNKNOWNS = {"homography": 8, "pose": 6, "dlt": 11}


def worst_gcps(gcps, res_px, res_m, count=3):
    """The ``count`` GCPs with the largest image residuals (ids: the CSV's id, a .points file's row number)."""
    order = np.argsort(-np.asarray(res_px))[:count]
    return ", ".join(f"GCP {gcps.ids[i]} ({res_px[i]:.2f} px, {res_m[i]:.3f} m)" for i in order)


def check_gcp_fit(gcps, res_px, res_m, method, max_rmse_px=DEFAULT_MAX_RMSE_PX, progress=None):
    """Log the residuals, warn above 2 px, refuse above ``max_rmse_px``; returns the log lines."""
    lines = []
    if gcps is None or len(gcps) == 0:
        lines.append("No GCPs: the georeference cannot be checked (RMSE_PX and RMSE_M are NaN).")
        _log(progress, lines)
        return lines
    e_px, e_m = rmse(res_px), rmse(res_m)
    lines.append("GCP residuals: " + ", ".join(f"{gid} {p:.2f} px / {m:.3f} m"
                                               for gid, p, m in zip(gcps.ids, res_px, res_m)))
    equations, unknowns = 2 * len(gcps), UNKNOWNS.get(method)
    if unknowns is not None:
        if equations == unknowns:
            lines.append(f"With the minimum number of GCPs ({len(gcps)} for the {method}) the residuals are zero "
                         "by construction and say nothing about accuracy; add GCPs to check the georeferencing.")
        elif equations - unknowns < 4:
            lines.append(f"{len(gcps)} GCPs give {equations} equations for the {unknowns} unknowns of the "
                         f"{method}: only {equations - unknowns} spare, so the residuals understate the error; "
                         "add GCPs for a real check.")
    if max_rmse_px is not None and e_px > max_rmse_px:
        _log(progress, lines)  # every residual in the log before the refusal
        raise RiverFlowError(
            f"The GCP RMSE is {e_px:.2f} px ({e_m:.3f} m), above MAX_RMSE_PX {max_rmse_px:g} px: this georeference "
            f"would put the velocities in the wrong place. Largest residuals{_of(gcps)}: "
            f"{worst_gcps(gcps, res_px, res_m)}. Check those GCPs (swapped x/y or col/row, a mistyped coordinate, "
            "a marker clicked on the wrong point), give CAMERA if the lens distorts, or WATER_LEVEL with GCP z for "
            "an oblique view; raise MAX_RMSE_PX only if you accept this error.")
    if e_px > WARN_RMSE_PX:
        lines.append(f"Warning: the GCP RMSE {e_px:.2f} px is above {WARN_RMSE_PX:g} px; largest residuals "
                     f"{worst_gcps(gcps, res_px, res_m)}. Check those GCPs before trusting the velocities.")
    _log(progress, lines)
    return lines


def check_grid_size(grid, gcps=None, crs_name=""):
    """Refuse a grid under MIN_GRID_CELLS cells a side (e.g. degrees read as metres)."""
    if min(grid.width, grid.height) >= MIN_GRID_CELLS:
        return
    x0, y0, x1, y1 = grid.extent
    msg = (f"The ortho grid is only {grid.width} x {grid.height} cells ({x1 - x0:.4g} x {y1 - y0:.4g} map units at "
           f"{grid.res:g} m/px); at least {MIN_GRID_CELLS} x {MIN_GRID_CELLS} are needed for velocities. ")
    if gcps is not None and len(gcps) and looks_like_degrees(gcps.world[:, :2]):
        xy = gcps.world[0, :2]
        msg += (f"The GCP coordinates{_of(gcps)} (e.g. x {xy[0]:.6f}, y {xy[1]:.6f}) look like longitude/latitude in "
                f"degrees, not metres of the projected CRS {crs_name or ''}: reproject the GCPs to that CRS "
                "(e.g. with QGIS's Reproject layer, or in the Georeferencer) and try again.")
    else:
        msg += "Use a finer RESOLUTION or a larger EXTENT / AOI (the river reach you measure)."
    raise RiverFlowError(msg)


def check_image_share(ortho, width, height):
    """Refuse an ortho grid that covers under MIN_IMAGE_SHARE of the image; returns the share."""
    import cv2

    pts = ortho.xy[ortho.valid]
    if len(pts) > 200_000:
        pts = pts[:: len(pts) // 200_000 + 1]
    share = 0.0
    if len(pts) >= 3:
        hull = cv2.convexHull(np.ascontiguousarray(pts, dtype=np.float32))
        share = float(cv2.contourArea(hull)) / float(width * height)
    if share < MIN_IMAGE_SHARE:
        raise RiverFlowError(
            f"The ortho grid covers only {100 * share:.2f}% of the {width}x{height} px image (at least "
            f"{100 * MIN_IMAGE_SHARE:g}% needed): the EXTENT / AOI misses the camera's view, or the map "
            "coordinates are in another unit or CRS than the GCPs'. Check EXTENT, AOI and the CRS.")
    return share


def _of(gcps):
    return f" in {os.path.basename(gcps.source)}" if getattr(gcps, "source", "") else ""


def _log(progress, lines):
    if progress is not None:
        for line in lines:
            progress.info(line)
