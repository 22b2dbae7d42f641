"""World -> image projection shared by the homography and the camera-pose solutions.

Both solutions end as one 3x4 projection matrix ``P`` from map coordinates
(relative to ``origin``, for numerical conditioning with large projected
coordinates) to *undistorted* pixels, plus the lens model that takes
undistorted pixels to the distorted pixels of the video:

* plane homography: ``P = [h1 h2 0 h3]`` (the elevation is ignored: every
  point is on the mapped plane);
* camera pose: ``P = K [R | t]`` (PnP) or the 3x4 DLT matrix (no camera file).

The water surface is the plane ``z = plane_z``; ortho cells are projected
from it (paper sec. 2.4: each pixel a fixed ground location).
"""

import dataclasses

import numpy as np

from ..errors import RiverFlowError


@dataclasses.dataclass
class ViewGeometry:
    P: np.ndarray
    #: lens model (``Camera``) or ``None`` for an ideal lens
    camera: object
    #: (x0, y0, z0) subtracted from map coordinates before ``P``
    origin: np.ndarray
    #: elevation of the mapped plane (water level); ignored by a homography
    plane_z: float
    #: "homography" or "pose" (PnP with camera file) or "dlt" (pose without camera file)
    method: str
    width: int
    height: int

    def __post_init__(self):
        self.P = np.asarray(self.P, dtype=np.float64)
        self.origin = np.asarray(self.origin, dtype=np.float64)
        self._r2max = (self.camera.max_valid_radius2(self.width, self.height)
                       if self.camera is not None and self.camera.has_distortion else None)

    @property
    def plane_homography(self):
        """3x3 matrix: (x - x0, y - y0, 1) on the water plane -> undistorted pixel (homogeneous)."""
        zc = 0.0 if self.method == "homography" else self.plane_z - self.origin[2]
        return np.column_stack([self.P[:, 0], self.P[:, 1], zc * self.P[:, 2] + self.P[:, 3]])

    def world_to_pixel(self, x, y, z=None):
        """Distorted (col, row) of map points and a validity mask (in front of the camera, trusted lens zone).

        ``z`` defaults to the water plane.
        """
        x = np.asarray(x, dtype=np.float64) - self.origin[0]
        y = np.asarray(y, dtype=np.float64) - self.origin[1]
        if self.method == "homography":
            zc = 0.0
        elif z is None:
            zc = self.plane_z - self.origin[2]
        else:
            zc = np.asarray(z, dtype=np.float64) - self.origin[2]
        P = self.P
        w = P[2, 0] * x + P[2, 1] * y + P[2, 2] * zc + P[2, 3]
        valid = w > 1e-12
        ws = np.where(valid, w, 1.0)
        u = (P[0, 0] * x + P[0, 1] * y + P[0, 2] * zc + P[0, 3]) / ws
        v = (P[1, 0] * x + P[1, 1] * y + P[1, 2] * zc + P[1, 3]) / ws
        if self.camera is None or not self.camera.has_distortion:
            return u, v, valid
        K = self.camera.matrix
        yn = (v - K[1, 2]) / K[1, 1]
        xn = (u - K[0, 2] - K[0, 1] * yn) / K[0, 0]
        valid &= (xn * xn + yn * yn) <= self._r2max
        c, r = self.camera.distort_normalized(xn, yn)
        return c, r, valid

    def pixel_to_world(self, pixels, z=None):
        """Map (x, y) where the viewing rays of distorted ``pixels`` (n, 2) meet the plane of elevation ``z``."""
        pix = np.asarray(pixels, dtype=np.float64).reshape(-1, 2)
        und = self.camera.undistort_pixels(pix) if self.camera is not None else pix
        n = len(und)
        if z is None:
            zs = np.full(n, float(self.plane_z))
        elif np.isscalar(z):
            zs = np.full(n, float(z))
        else:
            zs = np.asarray(z, dtype=np.float64).ravel()
        out = np.empty((n, 2))
        for i in range(n):
            if self.method == "homography":
                H = self.plane_homography
            else:
                zc = zs[i] - self.origin[2]
                H = np.column_stack([self.P[:, 0], self.P[:, 1], zc * self.P[:, 2] + self.P[:, 3]])
            q = np.linalg.solve(H, np.array([und[i, 0], und[i, 1], 1.0]))
            out[i] = q[:2] / q[2] + self.origin[:2]
        return out

    def gcp_residuals(self, gcps):
        """Per-GCP residuals: in the image (px, distorted frame) and on the ground (m).

        The image residual compares the measured pixel with the projection of
        the surveyed point; the ground residual intersects the measured pixel's
        ray with the GCP's own elevation (pose) or the mapped plane (homography).
        """
        z = gcps.world[:, 2] if self.method != "homography" else None
        c, r, ok = self.world_to_pixel(gcps.world[:, 0], gcps.world[:, 1], z)
        if not np.all(ok):
            bad = ", ".join(gcps.ids[i] for i in np.flatnonzero(~ok))
            raise RiverFlowError(f"GCP(s) {bad} project behind the camera with the fitted geometry: their "
                                 "coordinates or pixels are probably swapped or mistyped.")
        res_px = np.hypot(c - gcps.pixels[:, 0], r - gcps.pixels[:, 1])
        if self.method == "homography":
            xy = self.pixel_to_world(gcps.pixels)
        else:
            xy = self.pixel_to_world(gcps.pixels, z=gcps.world[:, 2])
        res_m = np.hypot(xy[:, 0] - gcps.world[:, 0], xy[:, 1] - gcps.world[:, 1])
        return res_px, res_m


def rmse(values):
    values = np.asarray(values, dtype=np.float64)
    return float(np.sqrt(np.mean(values**2))) if values.size else float("nan")
