"""Synthetic UAV views with exact truth, for the georeferencing tests and benchmark.

A pinhole camera with OpenCV lens distortion looks at a textured plane (the
water surface and its banks at elevation ``plane_z``) in a projected CRS
with realistic coordinates (LKS94 / EPSG:3346 magnitudes). Each image pixel
is inverse-mapped: undistorted, cast as a ray, intersected with the plane,
and the ground texture is sampled there. The texture inside a river band
drifts with a known surface velocity. GCP markers are drawn where the GCPs
project. The true ortho image of any grid is the same texture sampled at
the cell centres.
"""

import dataclasses
import math

import numpy as np

from riverflow.engine.geotiff import Grid
from riverflow.engine.georeference.camera import Camera
from riverflow.engine.georeference.gcps import GcpSet, write_gcps_csv, write_points

X0, Y0 = 583_000.0, 6_100_000.0


def epsg_wkt(code):
    from osgeo import osr

    srs = osr.SpatialReference()
    srs.ImportFromEPSG(code)
    return srs.ExportToWkt()


def look_rotation(yaw_deg, tilt_deg):
    """World -> camera rotation: image x to the right, y down, z the viewing direction.

    ``yaw_deg``: direction of the image's right edge, counter-clockwise from east;
    ``tilt_deg``: off-nadir angle, tilting towards the image top.
    """
    psi, tau = math.radians(yaw_deg), math.radians(tilt_deg)
    right = np.array([math.cos(psi), math.sin(psi), 0.0])
    ahead = np.array([-math.sin(psi), math.cos(psi), 0.0])
    forward = math.cos(tau) * np.array([0.0, 0.0, -1.0]) + math.sin(tau) * ahead
    down = np.cross(forward, right)
    return np.vstack([right, down, forward])


def smooth_noise(shape, sigma, seed):
    import cv2

    rng = np.random.default_rng(seed)
    noise = rng.standard_normal(shape).astype(np.float32)
    tex = cv2.GaussianBlur(noise, (0, 0), sigma)
    tex = (tex - tex.mean()) / (tex.std() + 1e-9)
    return np.clip(128 + 45 * tex, 0, 255).astype(np.float32)


@dataclasses.dataclass
class Scene:
    camera: Camera
    R: np.ndarray
    C: np.ndarray
    plane_z: float
    width: int
    height: int
    texture_grid: Grid
    bank_texture: np.ndarray
    water_texture: np.ndarray
    #: river band y range (map coordinates), flowing east at ``flow_u`` m/s
    river_y: tuple
    flow_u: float
    gcps: GcpSet = None
    fps: float = 25.0

    def __post_init__(self):
        self._ground = None

    @property
    def t(self):
        return -self.R @ self.C

    def project(self, world):
        """Distorted pixels (n, 2) of world points (n, 3)."""
        import cv2

        rvec, _ = cv2.Rodrigues(self.R)
        pts, _ = cv2.projectPoints(np.asarray(world, np.float64).reshape(-1, 1, 3), rvec, self.t,
                                   self.camera.matrix, self.camera.opencv_dist)
        return pts.reshape(-1, 2)

    def back_project(self, pixels, z):
        """World (n, 3) on elevation(s) ``z`` seen at distorted ``pixels``."""
        xn = self.camera.normalize(pixels)
        d = np.column_stack([xn, np.ones(len(xn))]) @ self.R
        z = np.broadcast_to(np.asarray(z, dtype=np.float64), (len(xn),))
        s = (z - self.C[2]) / d[:, 2]
        return self.C + s[:, None] * d

    def ground(self):
        """World (x, y) on the plane of every image pixel (cached)."""
        if self._ground is None:
            cols, rows = np.meshgrid(np.arange(self.width, dtype=np.float64), np.arange(self.height, dtype=np.float64))
            w = self.back_project(np.column_stack([cols.ravel(), rows.ravel()]), self.plane_z)
            self._ground = (w[:, 0].reshape(self.height, self.width), w[:, 1].reshape(self.height, self.width))
        return self._ground

    def sample(self, X, Y, t=0.0):
        """Ground brightness at map points (X, Y) at time ``t`` s (water drifts with the flow)."""
        import cv2

        g = self.texture_grid
        in_river = (Y >= self.river_y[0]) & (Y <= self.river_y[1])

        def at(tex, x):
            mx = ((x - g.x0) / g.res - 0.5).astype(np.float32)
            my = ((g.y0 - Y) / g.res - 0.5).astype(np.float32)
            return cv2.remap(tex, mx, my, cv2.INTER_CUBIC, borderMode=cv2.BORDER_REFLECT)

        return np.where(in_river, at(self.water_texture, X - self.flow_u * t), at(self.bank_texture, X))

    def render(self, t=0.0, jitter=(0.0, 0.0), markers=True):
        """BGR uint8 frame at time ``t``; ``jitter`` (dx, dy) px shifts the whole image (camera shake)."""
        import cv2

        X, Y = self.ground()
        gray = self.sample(X, Y, t)
        if markers and self.gcps is not None:
            for c, r in self.gcps.pixels:
                cv2.circle(gray, (int(round(c)), int(round(r))), 4, 255.0, -1, cv2.LINE_AA)
                cv2.circle(gray, (int(round(c)), int(round(r))), 1, 0.0, -1, cv2.LINE_AA)
        if jitter[0] or jitter[1]:
            M = np.float32([[1, 0, jitter[0]], [0, 1, jitter[1]]])
            gray = cv2.warpAffine(gray, M, (self.width, self.height), flags=cv2.INTER_CUBIC,
                                  borderMode=cv2.BORDER_REFLECT)
        bgr = np.stack([255 - gray, 0.7 * gray + 40, gray], axis=-1)
        return np.clip(np.round(bgr), 0, 255).astype(np.uint8)

    def true_ortho(self, grid, t=0.0):
        """Band 1 (red = the texture) of the exact ortho image of ``grid`` at time ``t``."""
        X, Y = grid.cell_centres()
        return self.sample(X, Y, t)

    def water_polygon(self, margin=0.0):
        g = self.texture_grid
        xmin, ymin, xmax, ymax = g.extent
        y0, y1 = self.river_y
        return np.array([[xmin, y0 - margin], [xmax, y0 - margin], [xmax, y1 + margin], [xmin, y1 + margin]])

    def write_gcps(self, folder, kind="csv"):
        import os

        path = os.path.join(folder, "gcps.csv" if kind == "csv" else "gcps.points")
        return write_gcps_csv(path, self.gcps) if kind == "csv" else write_points(path, self.gcps)

    def write_frames(self, folder, n, jitter=None):
        """PNG sequence frame_0000.png ... (lossless); ``jitter``: (n, 2) px per frame."""
        import os

        import cv2

        os.makedirs(folder, exist_ok=True)
        for k in range(n):
            j = (0.0, 0.0) if jitter is None else tuple(jitter[k])
            cv2.imwrite(os.path.join(folder, f"frame_{k:04d}.png"), self.render(k / self.fps, j))
        return os.path.join(folder, "frame_0000.png")


def _camera(width, height, f, distortion=True):
    K = np.array([[f, 0, (width - 1) / 2 + 3.2], [0, f * 1.001, (height - 1) / 2 - 2.1], [0, 0, 1]])
    dist = [-0.12, 0.035, 0.0008, -0.0006, -0.004] if distortion else []
    return Camera(K, dist, width, height)


def _texture_grid(scene_xy, pad, res):
    xmin, ymin = scene_xy.min(axis=0) - pad
    xmax, ymax = scene_xy.max(axis=0) + pad
    return Grid.from_extent(xmin, ymin, xmax, ymax, res)


def _gcps_at(scene, pixels, z, noise_px, seed, crs_wkt):
    world = scene.back_project(np.asarray(pixels, float), z)
    measured = scene.project(world)
    rng = np.random.default_rng(seed)
    measured = measured + rng.normal(0, noise_px, measured.shape) if noise_px else measured
    return GcpSet([f"G{i + 1}" for i in range(len(world))], world, measured, crs_wkt)


def _gcp_pixels(width, height, inset=0.08, n_side=3):
    """GCPs spread around the frame edge (banks) and two near the centre line."""
    xs = np.linspace(inset * width, (1 - inset) * width, n_side)
    ys = (inset * height, (1 - inset) * height)
    pts = [(x, y) for y in ys for x in xs]
    pts += [(inset * width, height / 2), ((1 - inset) * width, height / 2 + 7)]
    return np.array(pts)


def _river_band(scene_centre_y, half_width):
    return (scene_centre_y - half_width, scene_centre_y + half_width)


def nadir_scene(width=640, height=480, f=600.0, altitude=6.0, yaw_deg=20.0, plane_z=100.0, noise_px=0.15,
                seed=1, flow_u=0.5, tex_res=0.004):
    """Near-nadir view, ~0.01 m/px, GCPs on the plane (homography case)."""
    camera = _camera(width, height, f)
    C = np.array([X0 + 3.0, Y0 + 2.0, plane_z + altitude])
    R = look_rotation(yaw_deg, 0.0)
    scene = Scene(camera, R, C, plane_z, width, height, None, None, None, (0, 0), flow_u)
    corners = scene.back_project(np.array([[0, 0], [width - 1, 0], [0, height - 1], [width - 1, height - 1]]),
                                 plane_z)[:, :2]
    _finish(scene, corners, seed, tex_res=tex_res)
    scene.gcps = _gcps_at(scene, _gcp_pixels(width, height), plane_z, noise_px, seed, epsg_wkt(3346))
    return scene


def oblique_scene(width=640, height=480, f=600.0, altitude=6.0, tilt_deg=30.0, yaw_deg=-15.0, plane_z=100.0,
                  noise_px=0.15, seed=2, flow_u=0.5, distortion=True):
    """Oblique view 30 deg off nadir; GCPs on the banks 0.3-1.5 m above the water (PnP case)."""
    camera = _camera(width, height, f, distortion)
    C = np.array([X0 - 1.0, Y0 - 4.0, plane_z + altitude])
    R = look_rotation(yaw_deg, tilt_deg)
    scene = Scene(camera, R, C, plane_z, width, height, None, None, None, (0, 0), flow_u)
    corners = scene.back_project(np.array([[0, 0], [width - 1, 0], [0, height - 1], [width - 1, height - 1]]),
                                 plane_z)[:, :2]
    _finish(scene, corners, seed, sigma=5.0)
    pix = _gcp_pixels(width, height)
    z = plane_z + np.linspace(0.3, 1.5, len(pix))
    scene.gcps = _gcps_at(scene, pix, z, noise_px, seed, epsg_wkt(3346))
    return scene


def _finish(scene, corners, seed, tex_res=0.004, sigma=3.0):
    scene.texture_grid = _texture_grid(corners, 1.0, tex_res)
    shape = scene.texture_grid.shape
    # sigma 3 cells = 0.012 m: texture band-limited near the image resolution (no aliasing in rendering);
    # the oblique view sees the far bank coarser, so its texture is smoother
    scene.bank_texture = smooth_noise(shape, sigma, seed)
    scene.water_texture = smooth_noise(shape, sigma, seed + 100)
    centre = scene.back_project(np.array([[scene.width / 2, scene.height / 2]]), scene.plane_z)[0]
    scene.river_y = _river_band(centre[1], 0.9)


def ortho_grid(scene, res=0.01, shrink=0.25):
    """A grid inside the view (the central part of the frame's ground footprint)."""
    W, H = scene.width, scene.height
    pts = scene.back_project(np.array([[shrink * W, shrink * H], [(1 - shrink) * W, shrink * H],
                                       [shrink * W, (1 - shrink) * H], [(1 - shrink) * W, (1 - shrink) * H]]),
                             scene.plane_z)[:, :2]
    xmin, ymin = pts.min(axis=0)
    xmax, ymax = pts.max(axis=0)
    return Grid.from_extent(xmin, ymin, xmax, ymax, res, epsg_wkt(3346))


def phase_shift(reference, image, valid=None, upsample=100):
    """(dx, dy, peak) of ``image`` against ``reference`` by phase correlation over the valid box.

    Whole-pixel peak of the normalised cross-power spectrum, refined by a
    locally upsampled DFT (Guizar-Sicairos et al. 2008, as scikit-image's
    ``phase_cross_correlation``). OpenCV's ``phaseCorrelate`` centroid is
    biased by a few tenths of a pixel on smooth imagery, too much to check
    a 0.3 px tolerance. ``peak`` is the normalised correlation peak (1 = identical).
    """
    a = np.asarray(reference, np.float64)
    b = np.asarray(image, np.float64)
    if valid is not None:
        rows, cols = np.flatnonzero(valid.any(axis=1)), np.flatnonzero(valid.any(axis=0))
        a = a[rows[0]:rows[-1] + 1, cols[0]:cols[-1] + 1]
        b = b[rows[0]:rows[-1] + 1, cols[0]:cols[-1] + 1]
    win = np.outer(np.hanning(a.shape[0]), np.hanning(a.shape[1]))
    A = np.fft.fft2((a - a.mean()) * win)
    B = np.fft.fft2((b - b.mean()) * win)
    cross = np.conj(A) * B
    # Whitened only up to a quarter of the sampling rate: above it, resampling
    # and texture noise dominate the phase and would bias the sub-pixel peak.
    fy = np.fft.fftfreq(a.shape[0])[:, None]
    fx = np.fft.fftfreq(a.shape[1])[None, :]
    cross = np.where(np.hypot(fx, fy) < 0.25, cross / (np.abs(cross) + 1e-12), 0)
    corr = np.fft.ifft2(cross)
    r0, c0 = np.unravel_index(np.argmax(np.abs(corr)), corr.shape)
    h, w = a.shape
    shift = np.array([r0 if r0 <= h // 2 else r0 - h, c0 if c0 <= w // 2 else c0 - w], dtype=np.float64)
    # upsampled DFT in a 1.5 px neighbourhood of the whole-pixel peak
    size = int(np.ceil(1.5 * upsample))
    offset = size // 2 - shift * upsample
    kr = np.fft.ifftshift(np.arange(h)) - h // 2
    kc = np.fft.ifftshift(np.arange(w)) - w // 2
    rr = np.arange(size) - offset[0]
    cc = np.arange(size) - offset[1]
    er = np.exp(2j * np.pi * np.outer(rr, kr) / (h * upsample))
    ec = np.exp(2j * np.pi * np.outer(kc, cc) / (w * upsample))
    fine = np.abs(er @ cross @ ec)
    fr, fc = np.unravel_index(np.argmax(fine), fine.shape)
    dy, dx = shift + (np.array([fr, fc]) - size // 2) / upsample
    ncc = float(np.corrcoef(a.ravel(), b.ravel())[0, 1])
    return float(dx), float(dy), ncc
