"""Pinhole camera with OpenCV lens distortion, and its JSON file.

JSON (shared with the synthetic survey)::

    {"camera_matrix": [[fx, 0, cx], [0, fy, cy], [0, 0, 1]],
     "dist_coeffs": [k1, k2, p1, p2, k3],
     "image_width": W, "image_height": H}

Pixel convention everywhere in the engine: OpenCV's, the centre of the
top-left pixel is (col, row) = (0, 0) and the image spans -0.5 .. W-0.5.
"""

import dataclasses
import json
import math

import numpy as np

from ..atomic import atomic_path
from ..errors import RiverFlowError


@dataclasses.dataclass
class Camera:
    """Intrinsics ``matrix`` (3x3) and distortion ``dist`` (k1,k2,p1,p2[,k3[,k4,k5,k6]])."""

    matrix: np.ndarray
    dist: np.ndarray
    width: int = 0
    height: int = 0
    #: False when the camera file had no ``dist_coeffs`` (the lens is then taken as ideal, and the log says so)
    dist_given: bool = True

    def __post_init__(self):
        self.matrix = np.asarray(self.matrix, dtype=np.float64).reshape(3, 3)
        d = np.asarray(self.dist, dtype=np.float64).ravel()
        if d.size not in (0, 4, 5, 8):
            raise RiverFlowError(
                f"dist_coeffs has {d.size} values; RiverFlow reads OpenCV's order k1,k2,p1,p2[,k3[,k4,k5,k6]] "
                "(4, 5 or 8 values). Thin-prism and tilt terms are not supported: recalibrate without them.")
        self.dist = np.concatenate([d, np.zeros(8 - d.size)])

    @property
    def has_distortion(self):
        return bool(np.any(self.dist != 0))

    @property
    def opencv_dist(self):
        return self.dist[:5] if not np.any(self.dist[5:]) else self.dist

    # ------------------------------------------------------------------
    def distort_normalized(self, x, y):
        """Normalized undistorted coordinates (x = X/Z, y = Y/Z) -> distorted pixels (OpenCV model)."""
        k1, k2, p1, p2, k3, k4, k5, k6 = self.dist
        r2 = x * x + y * y
        radial = (1 + r2 * (k1 + r2 * (k2 + r2 * k3))) / (1 + r2 * (k4 + r2 * (k5 + r2 * k6)))
        xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x)
        yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y
        K = self.matrix
        return K[0, 0] * xd + K[0, 1] * yd + K[0, 2], K[1, 1] * yd + K[1, 2]

    def max_valid_radius2(self, width, height):
        """Squared normalized radius beyond which the polynomial model is not trusted.

        A distortion polynomial folds back outside the calibrated field, so a
        far-away ground point could land inside the image. We trust the model
        up to a little beyond the image corners (undistorted).
        """
        corners = np.array([[-0.5, -0.5], [width - 0.5, -0.5], [-0.5, height - 0.5],
                            [width - 0.5, height - 0.5]])
        xn = self.normalize(corners)
        return float(np.max(np.sum(xn**2, axis=1))) * 1.1

    def normalize(self, pixels):
        """Distorted pixels (n, 2) -> normalized undistorted coordinates (n, 2)."""
        import cv2

        pts = np.asarray(pixels, dtype=np.float64).reshape(-1, 1, 2)
        if not self.has_distortion:
            K = self.matrix
            x = (pts[:, 0, 0] - K[0, 2] - K[0, 1] * (pts[:, 0, 1] - K[1, 2]) / K[1, 1]) / K[0, 0]
            return np.stack([x, (pts[:, 0, 1] - K[1, 2]) / K[1, 1]], axis=1)
        criteria = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 100, 1e-12)
        if hasattr(cv2, "undistortPointsIter"):
            out = cv2.undistortPointsIter(pts, self.matrix, self.opencv_dist, None, None, criteria)
        else:  # pragma: no cover - OpenCV < 4.1
            out = cv2.undistortPoints(pts, self.matrix, self.opencv_dist)
        return out.reshape(-1, 2)

    def undistort_pixels(self, pixels):
        """Distorted pixels -> pixels of the ideal (undistorted) pinhole image with the same matrix."""
        xn = self.normalize(pixels)
        K = self.matrix
        return np.stack([K[0, 0] * xn[:, 0] + K[0, 1] * xn[:, 1] + K[0, 2], K[1, 1] * xn[:, 1] + K[1, 2]], axis=1)

    def distort_pixels(self, pixels):
        """Ideal (undistorted) pixels -> distorted pixels."""
        p = np.asarray(pixels, dtype=np.float64).reshape(-1, 2)
        K = self.matrix
        y = (p[:, 1] - K[1, 2]) / K[1, 1]
        x = (p[:, 0] - K[0, 2] - K[0, 1] * y) / K[0, 0]
        c, r = self.distort_normalized(x, y)
        return np.stack([c, r], axis=1)

    # ------------------------------------------------------------------
    def to_json(self, path):
        data = {"camera_matrix": self.matrix.tolist(), "dist_coeffs": self.opencv_dist.tolist()}
        if self.width and self.height:
            data.update(image_width=int(self.width), image_height=int(self.height))
        with atomic_path(path) as tmp:
            with open(tmp, "w", encoding="utf-8") as f:
                json.dump(data, f, indent=2)
        return path

    @classmethod
    def from_json(cls, path):
        try:
            with open(path, encoding="utf-8") as f:
                data = json.load(f)
        except FileNotFoundError:
            raise RiverFlowError(f"Camera file not found: {path}.") from None
        except (ValueError, UnicodeDecodeError) as err:
            raise RiverFlowError(
                f"Camera file {path} is not valid JSON ({err}). Expected "
                '{"camera_matrix": [[fx,0,cx],[0,fy,cy],[0,0,1]], "dist_coeffs": [k1,k2,p1,p2,k3]}.') from None
        if not isinstance(data, dict) or "camera_matrix" not in data:
            raise RiverFlowError(f"Camera file {path} lacks 'camera_matrix' (3x3 list [[fx,0,cx],[0,fy,cy],[0,0,1]]).")
        try:
            K = np.asarray(data["camera_matrix"], dtype=np.float64)
            dist = np.asarray(data.get("dist_coeffs", []), dtype=np.float64).ravel()
        except (TypeError, ValueError):
            raise RiverFlowError(f"Camera file {path}: camera_matrix and dist_coeffs must hold numbers.") from None
        if K.shape != (3, 3):
            raise RiverFlowError(f"Camera file {path}: camera_matrix must be 3x3, got shape {K.shape}.")
        if not (K[0, 0] > 0 and K[1, 1] > 0 and math.isclose(K[2, 2], 1.0) and K[2, 0] == 0 and K[2, 1] == 0):
            raise RiverFlowError(f"Camera file {path}: camera_matrix must be [[fx,s,cx],[0,fy,cy],[0,0,1]] with "
                                 f"positive focal lengths in pixels, got {K.tolist()}.")
        if not np.all(np.isfinite(dist)):
            raise RiverFlowError(f"Camera file {path}: dist_coeffs contain non-numbers.")
        # pyorc camera configurations name the frame size width / height
        return cls(K, dist, int(data.get("image_width") or data.get("width") or 0),
                   int(data.get("image_height") or data.get("height") or 0), dist_given="dist_coeffs" in data)

    def check_image_size(self, width, height, source):
        """Refuse a calibration made for another frame size (e.g. 4K calibration, 1080p video)."""
        if self.width and self.height and (self.width, self.height) != (width, height):
            raise RiverFlowError(
                f"The camera file was calibrated for {self.width}x{self.height} px but {source} is "
                f"{width}x{height} px. Use the calibration of this video mode, or scale camera_matrix "
                "by the size ratio.")

