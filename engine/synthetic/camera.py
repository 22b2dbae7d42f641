"""The survey camera: pinhole with OpenCV lens distortion, its pose, and exact pixel rays.

Projection is ``cv2.projectPoints`` (the model the georeferencing step
inverts); the renderer goes the other way, from every pixel to the world, with
an undistortion accurate to ~1e-6 px, so the rendered video and the listed
GCP pixels agree with the same camera.

Camera axes (OpenCV): x right, y down, z forward. ``R`` maps world (east,
north, up) to camera; the centre is ``C``: ``x_cam = R (X - C)``.
"""

import dataclasses
import math

import numpy as np


@dataclasses.dataclass
class Camera:
    K: np.ndarray              # 3x3
    dist: np.ndarray           # (5,) k1 k2 p1 p2 k3
    R: np.ndarray              # 3x3 world -> camera
    C: np.ndarray              # (3,) centre, map coordinates and elevation
    width: int
    height: int

    @classmethod
    def looking_at(cls, target, heading, altitude, tilt_deg, hfov_deg, width, height, dist):
        """A camera ``altitude`` m above ``target`` (x, y, z), tilted ``tilt_deg`` off nadir.

        ``heading`` (unit 2-vector) is where the top of the image points; the
        camera sits on the opposite side and looks towards it, so the image
        centre ray hits ``target``.
        """
        f = 0.5 * width / math.tan(math.radians(hfov_deg) / 2)
        K = np.array([[f, 0, (width - 1) / 2.0], [0, f, (height - 1) / 2.0], [0, 0, 1.0]])
        h = np.array([heading[0], heading[1], 0.0])
        h /= np.linalg.norm(h)
        ez = np.array([0.0, 0.0, 1.0])
        t = math.radians(tilt_deg)
        z_cam = -math.cos(t) * ez + math.sin(t) * h
        y_cam = -(math.cos(t) * h + math.sin(t) * ez)
        x_cam = np.cross(y_cam, z_cam)
        R = np.vstack([x_cam, y_cam, z_cam])
        slant = altitude / math.cos(t)
        C = np.asarray(target, dtype=np.float64) - slant * z_cam
        return cls(K, np.asarray(dist, dtype=np.float64), R, C, int(width), int(height))

    @property
    def focal(self):
        return float(self.K[0, 0])

    @property
    def rvec(self):
        import cv2

        return cv2.Rodrigues(self.R)[0].ravel()

    @property
    def tvec(self):
        return -self.R @ self.C

    def rotated(self, rvec_cam):
        """The same camera turned by a small rotation ``rvec_cam`` (in camera axes): jitter."""
        import cv2

        dR = cv2.Rodrigues(np.asarray(rvec_cam, dtype=np.float64).reshape(3, 1))[0]
        return dataclasses.replace(self, R=dR @ self.R)

    def project(self, points):
        """Pixel (col, row) of world points (N, 3); OpenCV convention: pixel centres at integers."""
        import cv2

        pts = np.asarray(points, dtype=np.float64).reshape(-1, 1, 3)
        # Points are expressed relative to C so that the float32 paths inside
        # OpenCV never see 6-digit map coordinates.
        rel = pts - self.C.reshape(1, 1, 3)
        img, _ = cv2.projectPoints(rel, cv2.Rodrigues(self.R)[0], np.zeros(3), self.K, self.dist)
        return img.reshape(-1, 2)

    def in_front(self, points):
        rel = np.asarray(points, dtype=np.float64) - self.C
        return (rel @ self.R.T)[:, 2] > 0

    def normalised_rays(self, cols, rows):
        """Undistorted normalised image coordinates (x/z, y/z) of pixels, by Newton iteration."""
        import cv2

        pts = np.column_stack([np.ravel(cols), np.ravel(rows)]).astype(np.float64).reshape(-1, 1, 2)
        crit = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 40, 1e-12)
        und = cv2.undistortPointsIter(pts, self.K, self.dist, None, None, crit).reshape(-1, 2)
        # Refine with Newton steps on the forward model (undistortPointsIter stops at ~1e-4 px
        # in the corners of strongly distorted lenses).
        target = pts.reshape(-1, 2)
        for _ in range(2):
            pix, jac = self._distort_with_jacobian(und)
            err = target - pix
            det = jac[:, 0, 0] * jac[:, 1, 1] - jac[:, 0, 1] * jac[:, 1, 0]
            dx = (jac[:, 1, 1] * err[:, 0] - jac[:, 0, 1] * err[:, 1]) / det
            dy = (-jac[:, 1, 0] * err[:, 0] + jac[:, 0, 0] * err[:, 1]) / det
            und = und + np.column_stack([dx, dy])
        return und

    def _distort_with_jacobian(self, xy):
        k1, k2, p1, p2, k3 = (list(self.dist) + [0.0] * 5)[:5]
        x, y = xy[:, 0], xy[:, 1]
        r2 = x * x + y * y
        radial = 1 + k1 * r2 + k2 * r2 ** 2 + k3 * r2 ** 3
        drad = k1 + 2 * k2 * r2 + 3 * k3 * r2 ** 2          # d radial / d r2
        xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x)
        yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y
        dxd_dx = radial + x * drad * 2 * x + 2 * p1 * y + p2 * 6 * x
        dxd_dy = x * drad * 2 * y + 2 * p1 * x + p2 * 2 * y
        dyd_dx = y * drad * 2 * x + p1 * 2 * x + 2 * p2 * y
        dyd_dy = radial + y * drad * 2 * y + p1 * 6 * y + 2 * p2 * x
        fx, fy, cx, cy = self.K[0, 0], self.K[1, 1], self.K[0, 2], self.K[1, 2]
        pix = np.column_stack([fx * xd + cx, fy * yd + cy])
        jac = np.empty((len(x), 2, 2))
        jac[:, 0, 0] = fx * dxd_dx
        jac[:, 0, 1] = fx * dxd_dy
        jac[:, 1, 0] = fy * dyd_dx
        jac[:, 1, 1] = fy * dyd_dy
        return pix, jac

    def rays_to_plane(self, normalised, z_plane):
        """World (X, Y) where the pixel rays meet the horizontal plane ``z = z_plane``; NaN if not."""
        d_cam = np.column_stack([normalised, np.ones(len(normalised))])
        d = d_cam @ self.R          # R^T d_cam, row-wise
        with np.errstate(divide="ignore", invalid="ignore"):
            s = (z_plane - self.C[2]) / d[:, 2]
        s = np.where(s > 0, s, np.nan)
        return self.C[0] + s * d[:, 0], self.C[1] + s * d[:, 1]

    def to_json(self):
        return {"camera_matrix": self.K.tolist(), "dist_coeffs": [float(c) for c in self.dist],
                "image_width": self.width, "image_height": self.height}
