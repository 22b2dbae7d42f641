"""Velocity rasters as validation inputs: unit checks and the pixel scale.

A raster of pixel displacements mistaken for m/s gives numbers that look
plausible and are wrong by the factor R/dT (often 5-20x), so a raster must
say it is in m/s: RiverFlow writes ``RIVERFLOW_UNITS=m/s``; a raster from
elsewhere passes if its bands are named ``u`` and ``v``.

The ground resolution ``R`` and frame interval ``dT`` that Eq. 10 / 11 need
come from the prediction's metadata (``RIVERFLOW_RESOLUTION``,
``RIVERFLOW_DT``, or ``RIVERFLOW_FRAME_STRIDE`` / ``RIVERFLOW_FPS``) or from
the user.
"""

import math

import numpy as np

from ..errors import RiverFlowError
from ..geotiff import read_velocity_raster
from .metrics import PixelScale

PIXEL_BAND_NAMES = ("dx", "dy", "flow_x", "flow_y", "flow x", "flow y", "du", "dv")
#: a river surface faster than this (m/s) is almost surely not in m/s
IMPLAUSIBLE_SPEED = 15.0


def band_names(path):
    from osgeo import gdal

    gdal.UseExceptions()
    ds = gdal.Open(path)
    return [ds.GetRasterBand(i).GetDescription().strip() for i in range(1, ds.RasterCount + 1)]


def read_checked_velocity(path, role):
    """Read a velocity raster for validation; refuse it when it is not provably in m/s.

    ``role`` names the parameter in messages (``PREDICTION``, ``REFERENCE``).
    Returns ``(raster, notes)``.
    """
    raster = read_velocity_raster(path)  # refuses RIVERFLOW_UNITS other than m/s
    names = band_names(path)
    lower = [n.lower() for n in names]
    units = raster.metadata.get("RIVERFLOW_UNITS", "").strip().lower()
    notes = []
    shown = ", ".join(f"'{n}'" if n else "(unnamed)" for n in names[:4])
    if any(n in PIXEL_BAND_NAMES or "px" in n or "pixel" in n for n in lower):
        raise RiverFlowError(
            f"{role} {path} holds pixel displacements (bands {shown}), not velocities in m/s. "
            "Convert it with Eq. 10 (u = dx*R/dT, v = -dy*R/dT), e.g. by running riverflow:estimatevelocity, "
            "which writes m/s.")
    if not units:
        if "u" in lower and "v" in lower:
            notes.append(f"{role} has no RIVERFLOW_UNITS metadata; its bands 'u' and 'v' are taken as m/s.")
        else:
            raise RiverFlowError(
                f"{role} {path} does not say its units: it has no RIVERFLOW_UNITS metadata and its bands are "
                f"named {shown} instead of 'u', 'v'. It may hold pixel displacements rather than m/s. If it holds "
                f"east/north velocity in m/s, tag it with: gdal_edit.py -mo RIVERFLOW_UNITS=m/s \"{path}\"; if it "
                "holds pixel displacements, convert them with Eq. 10 (riverflow:estimatevelocity writes m/s).")
    speed = raster.speed[raster.valid]
    if speed.size == 0:
        raise RiverFlowError(f"{role} {path} has no valid cell (every cell is nodata). Check the file and its "
                             "nodata value (-9999).")
    p99 = float(np.percentile(speed, 99))
    if p99 > IMPLAUSIBLE_SPEED:
        raise RiverFlowError(
            f"{role} {path}: 1 % of its cells are faster than {p99:.1f} m/s, which no river surface reaches; it is "
            "probably in pixels or another unit. Convert it to m/s (Eq. 10) or fix its RIVERFLOW_UNITS metadata.")
    return raster, notes


def _positive(value):
    try:
        value = float(value)
    except (TypeError, ValueError):
        return None
    return value if value > 0 and math.isfinite(value) else None


def pixel_scale(raster, resolution=None, dt=None):
    """The :class:`PixelScale` for Eq. 10 / 11, or ``None`` when ``R`` or ``dT`` is unknown.

    User values win over metadata; without ``RIVERFLOW_RESOLUTION`` but with a
    known ``dT``, the raster's cell size is taken as ``R``.
    """
    md = raster.metadata if raster is not None else {}
    res_user, dt_user = _positive(resolution), _positive(dt)
    res_md = _positive(md.get("RIVERFLOW_RESOLUTION"))
    dt_md = _positive(md.get("RIVERFLOW_DT"))
    if dt_md is None:
        stride, fps = _positive(md.get("RIVERFLOW_FRAME_STRIDE")), _positive(md.get("RIVERFLOW_FPS"))
        if stride and fps:
            dt_md = stride / fps
    r = res_user or res_md
    t = dt_user or dt_md
    if t is None:
        return None
    sources = []
    if r is None:
        r = raster.grid.res
        sources.append(f"R = {r:g} m/px (the raster's cell size)")
    else:
        sources.append(f"R = {r:g} m/px ({'given' if res_user else 'RIVERFLOW_RESOLUTION'})")
    sources.append(f"dT = {t:g} s ({'given' if dt_user else 'prediction metadata'})")
    return PixelScale(r, t, ", ".join(sources))


def pixel_scale_note(scale):
    """The report's line on where the pixel scale of Eq. 9, 11 and FL came from (or why it is missing)."""
    if scale is None:
        return ("The prediction carries no RIVERFLOW_DT (frame interval), so pixel displacements are unknown: "
                "the angular error shown is the plain angle between directions, not Eq. 11, and FL outliers "
                "are not computed. Give FRAME_INTERVAL (and GROUND_RESOLUTION) to get them.")
    return f"Pixel displacements for Eq. 9, 11 and FL from {scale.source}."
