"""Render the survey video: every image pixel is inverse-mapped to the world.

The world is two horizontal planes: the water surface at ``water_level`` and
the bank tops ``bank_height`` higher (the GCP markers lie on them). A pixel
ray first meets the bank plane; if that point is on land the pixel shows the
bank there, else the ray goes on to the water plane (open water, an emergent
rock, or the vertical earth face of the bank). All textures live on one
*texture grid*, a ground raster aligned with the image, finer than the GSD;
``cv2.remap`` samples it at the exact world point of every pixel.

Moving texture = particles advected through :class:`~.flow_field.SurfaceFlow`
with RK4: tracers (varied size, bright foam or dark debris, fading in and
out), low-contrast ripples (band-pass blobs on a coarser grid), specular
glints (short-lived, not moving with the water). Particles are splatted with
bilinear weights and blurred with a Gaussian, which keeps each blob's
centroid exactly at its sub-cell position, so the tracers move with the
field to within interpolation error.

Nuisances: bed texture through shallow clear water (static), slow global
illumination change and drifting cloud shadows, vignetting, sensor noise,
camera jitter (small rotations about the optical centre, frame 0 exact),
optional blur and JPEG compression, and mp4v compression by the writer.
"""

import dataclasses
import math

import numpy as np

STYLE_BLOBS, STYLE_FOAM = 0, 1
SIZE_BINS = 3


@dataclasses.dataclass
class TextureGrid:
    """A ground raster whose columns run along ``e1`` and rows along ``e2`` from ``origin``."""

    origin: np.ndarray   # map coordinates of the outer corner of cell (0, 0)
    e1: np.ndarray
    e2: np.ndarray
    res: float
    width: int
    height: int

    def to_grid(self, X, Y):
        """Fractional (col, row) with cell centres at integers (cv2.remap convention)."""
        dx = np.asarray(X) - self.origin[0]
        dy = np.asarray(Y) - self.origin[1]
        return ((dx * self.e1[0] + dy * self.e1[1]) / self.res - 0.5,
                (dx * self.e2[0] + dy * self.e2[1]) / self.res - 0.5)

    def cell_centres(self, step=1):
        c = (np.arange(0, self.width, step) + 0.5 * step) * self.res
        r = (np.arange(0, self.height, step) + 0.5 * step) * self.res
        cc, rr = np.meshgrid(c, r)
        return (self.origin[0] + cc * self.e1[0] + rr * self.e2[0],
                self.origin[1] + cc * self.e1[1] + rr * self.e2[1])


def fractal_noise(rng, shape, scales, weights=None):
    """Smooth random texture: a sum of bicubically enlarged white noises, unit variance."""
    import cv2

    h, w = shape
    out = np.zeros(shape, dtype=np.float32)
    weights = weights or [1.0] * len(scales)
    for scale, weight in zip(scales, weights):
        sh, sw = max(2, int(h / scale) + 2), max(2, int(w / scale) + 2)
        small = rng.standard_normal((sh, sw)).astype(np.float32)
        out += weight * cv2.resize(small, (w, h), interpolation=cv2.INTER_CUBIC)
    out -= out.mean()
    return out / (out.std() + 1e-9)


class Particles:
    """A population of surface particles: position, life span, size and signed contrast."""

    def __init__(self):
        self.X = np.zeros(0)
        self.Y = np.zeros(0)
        self.birth = np.zeros(0)
        self.death = np.zeros(0)
        self.amp = np.zeros(0)
        self.size_bin = np.zeros(0, dtype=int)
        self.style = np.zeros(0, dtype=int)
        self.speed_factor = np.ones(0)

    def add(self, **arrays):
        for key, value in arrays.items():
            setattr(self, key, np.concatenate([getattr(self, key), value]))

    def keep(self, mask):
        for key in ("X", "Y", "birth", "death", "amp", "size_bin", "style", "speed_factor"):
            setattr(self, key, getattr(self, key)[mask])

    def __len__(self):
        return len(self.X)

    def fade(self, t, ramp):
        """Opacity: ramps in after birth and out before death (tracers appear and vanish)."""
        a = np.clip((t - self.birth) / ramp, 0.0, 1.0)
        b = np.clip((self.death - t) / ramp, 0.0, 1.0)
        return np.minimum(a, b)


class SurveyRenderer:
    """Renders the frames of one camera.

    ``full_image`` (col0, row0, width, height): ``camera`` is a window of a
    larger picture (its principal point shifted by the window's offset, the
    lens model unchanged), as the training-instance stream renders only the
    pixels around a target point; the vignetting is then the full picture's.
    """

    def __init__(self, reach, flow, camera, params, rng, progress=None, full_image=None):
        from ..progress import Progress

        progress = progress or Progress()
        self.full_image = full_image
        self.reach = reach
        self.flow = flow
        self.camera = camera
        self.p = params
        self.rng = rng
        self.z_water = params.water_level
        self.z_bank = params.water_level + params.bank_height
        progress.update(0.0, "pixel rays")
        cols, rows = np.meshgrid(np.arange(camera.width, dtype=np.float64),
                                 np.arange(camera.height, dtype=np.float64))
        rays = camera.normalised_rays(cols, rows)
        shape = (camera.height, camera.width)
        self._xn = rays[:, 0].reshape(shape).astype(np.float32)
        self._yn = rays[:, 1].reshape(shape).astype(np.float32)
        del rays, cols, rows
        progress.update(0.3, "ground textures")
        self.grid = self._texture_grid()
        self._build_static_textures(progress.sub(0.3, 0.9))
        self._init_particles()
        self._jitter = self._jitter_model()
        self._vignette = self._vignetting()
        progress.update(1.0)

    # ------------------------------------------------------------------ set-up
    def _texture_grid(self):
        cam = self.camera
        w, h = cam.width, cam.height
        border = np.concatenate([
            np.column_stack([np.linspace(0, w - 1, 64), np.zeros(64)]),
            np.column_stack([np.linspace(0, w - 1, 64), np.full(64, h - 1.0)]),
            np.column_stack([np.zeros(64), np.linspace(0, h - 1, 64)]),
            np.column_stack([np.full(64, w - 1.0), np.linspace(0, h - 1, 64)]),
            [[w / 2, h / 2], [w / 2 + 1, h / 2], [w / 2, h / 2 + 1]]])
        rays = cam.normalised_rays(border[:, 0], border[:, 1])
        pts = []
        for z in (self.z_water, self.z_bank):
            X, Y = cam.rays_to_plane(rays, z)
            pts.append(np.column_stack([X, Y]))
        pts = np.vstack(pts)
        if not np.all(np.isfinite(pts)):
            from ..errors import RiverFlowError

            raise RiverFlowError("Part of the image looks above the horizon; reduce tilt or horizontal_fov.")
        # Finest ground sampling: the smaller of the pixel footprints at the image edges.
        e1 = cam.R[0, :2] / np.linalg.norm(cam.R[0, :2])
        e2 = np.array([-e1[1], e1[0]]) * -1.0   # image down on the ground (right-handed with e1)
        if np.dot(e2, cam.R[1, :2]) < 0:
            e2 = -e2
        gsd_centre = float(np.hypot(*(pts[-2] - pts[-3])))
        near = float(np.min(np.hypot(*(np.diff(pts[64:128], axis=0).T)))) * 63 / (w - 1)
        res = 0.85 * min(gsd_centre, near if near > 0 else gsd_centre)
        margin = 1.0 + 8 * res
        a = pts @ e1
        b = pts @ e2
        a0, a1 = a.min() - margin, a.max() + margin
        b0, b1 = b.min() - margin, b.max() + margin
        # cells in multiples of 4 so the ripple grid (4x coarser) aligns exactly
        width = int(math.ceil((a1 - a0) / res / 4)) * 4
        height = int(math.ceil((b1 - b0) / res / 4)) * 4
        limit = 40e6
        if width * height > limit:
            scale = math.sqrt(width * height / limit)
            res *= scale
            width = int(math.ceil((a1 - a0) / res / 4)) * 4
            height = int(math.ceil((b1 - b0) / res / 4)) * 4
        origin = a0 * e1 + b0 * e2
        return TextureGrid(origin, e1, e2, res, width, height)

    def _build_static_textures(self, progress):
        p, g, reach, rng = self.p, self.grid, self.reach, self.rng
        X, Y = g.cell_centres()
        shape = (g.height, g.width)
        cells_per_m = 1.0 / g.res
        channel = reach.in_channel(X, Y)
        rock = reach.in_emergent_boulder(X, Y)
        self.channel_mask = channel.astype(np.float32)
        self.dynamic_mask = (channel & ~rock).astype(np.float32)
        self.land_mask = (~channel).astype(np.float32)
        self._crop = self._dynamic_crop(channel)
        progress.update(0.1)
        # Banks: grass and soil patches, fine detail for feature matching (stabilisation).
        patches = fractal_noise(rng, shape, [4 * cells_per_m, 1.5 * cells_per_m])
        detail = fractal_noise(rng, shape, [0.08 * cells_per_m, 0.03 * cells_per_m])
        grass = np.array([78, 104, 52], np.float32)
        soil = np.array([122, 104, 80], np.float32)
        mix = np.clip(0.5 + 0.35 * patches, 0, 1)[..., None]
        land = grass * mix + soil * (1 - mix)
        land = land * (1 + 0.18 * detail[..., None])
        self.land_rgb = land.astype(np.float32)
        progress.update(0.4)
        self.wall_rgb = np.array([70, 58, 44], np.float32)
        # Water seen from above: deep colour, the bed showing through shallow water.
        depth = reach.depth(X, Y)
        pebbles = fractal_noise(rng, shape, [0.12 * cells_per_m, 0.05 * cells_per_m, 0.6 * cells_per_m],
                                [1.0, 0.6, 0.8])
        bed = np.array([132, 120, 96], np.float32) * (1 + 0.22 * pebbles[..., None])
        for b in reach.boulders:
            if not b.emergent:
                r2 = (X - b.x) ** 2 + (Y - b.y) ** 2
                stone = np.exp(-(r2 / b.radius ** 2) ** 2)[..., None]
                bed = bed * (1 - 0.35 * stone) + np.array([90, 88, 84], np.float32) * 0.35 * stone
        clarity = (p.bed_visibility * np.exp(-depth / 0.35)).astype(np.float32)[..., None]
        water = np.array(p.water_colour, np.float32)
        water_rgb = water * (1 - clarity) + bed * clarity
        progress.update(0.7)
        # Emergent rocks: grey, lit from one side, on the water plane.
        rock_tex = fractal_noise(rng, shape, [0.1 * cells_per_m, 0.04 * cells_per_m])
        for b in reach.boulders:
            if b.emergent:
                dx, dy = X - b.x, Y - b.y
                shade = np.clip(1.0 - 0.35 * (dx + dy) / (b.radius * 1.4), 0.5, 1.3)
                inside = (dx * dx + dy * dy < b.radius ** 2)
                rock_rgb = np.array([128, 124, 118], np.float32) * (shade * (1 + 0.15 * rock_tex))[..., None]
                water_rgb = np.where(inside[..., None], rock_rgb, water_rgb)
        self.water_rgb = water_rgb.astype(np.float32)
        self._draw_gcp_markers()
        self._cloud = fractal_noise(rng, (max(8, shape[0] // 16), max(8, shape[1] // 16)),
                                    [max(2.0, 5 * cells_per_m / 16)])
        del X, Y

    def _dynamic_crop(self, channel):
        """Rows/cols of the texture grid that hold water (plus a blur margin), in multiples of 4."""
        g = self.grid
        pad = int(math.ceil(4 * max(self.p.tracer_size[1], self.p.ripple_size) / g.res)) + 8
        rows = np.flatnonzero(channel.any(axis=1))
        cols = np.flatnonzero(channel.any(axis=0))
        if not len(rows):
            return (0, 0, 4, 4)
        r0 = max(0, (rows[0] - pad) // 4 * 4)
        c0 = max(0, (cols[0] - pad) // 4 * 4)
        r1 = min(g.height, int(math.ceil((rows[-1] + pad) / 4)) * 4)
        c1 = min(g.width, int(math.ceil((cols[-1] + pad) / 4)) * 4)
        return (int(r0), int(c0), int(r1), int(c1))

    def set_gcps(self, gcps_xy, marker_size=None):
        self._gcps = np.asarray(gcps_xy, dtype=np.float64)
        self._gcp_size = marker_size or self.p.gcp_size
        self._draw_gcp_markers()

    def _draw_gcp_markers(self):
        """2x2 chequered squares on the bank plane, supersampled so their centres are sub-pixel exact."""
        gcps = getattr(self, "_gcps", None)
        if gcps is None or not len(gcps):
            return
        g = self.grid
        half = 0.5 * self._gcp_size
        ss = 4
        for gx, gy in gcps:
            c, r = g.to_grid(np.array([gx]), np.array([gy]))
            span = int(math.ceil(half * 1.3 / g.res)) + 2
            c0, r0 = int(c[0]) - span, int(r[0]) - span
            c1, r1 = int(c[0]) + span + 1, int(r[0]) + span + 1
            if c0 < 0 or r0 < 0 or c1 > g.width or r1 > g.height:
                continue
            sub = (np.arange(ss) + 0.5) / ss - 0.5
            cc = np.arange(c0, c1)[None, :, None, None] + sub[None, None, None, :]
            rr = np.arange(r0, r1)[:, None, None, None] + sub[None, None, :, None]
            # offsets from the marker centre along the map axes (markers are laid north-up)
            da = (cc - c[0]) * g.res
            db = (rr - r[0]) * g.res
            ex = da * g.e1[0] + db * g.e2[0]
            ny = da * g.e1[1] + db * g.e2[1]
            inside = (np.abs(ex) < half) & (np.abs(ny) < half)
            frame = (np.abs(ex) < half * 1.25) & (np.abs(ny) < half * 1.25) & ~inside
            chequer = np.where((ex > 0) == (ny > 0), 1.0, 0.0)
            val = np.where(inside, 15 + 225 * chequer, np.where(frame, 235.0, np.nan))
            hit = np.isfinite(val)
            cover = np.mean(hit, axis=(2, 3))
            vsum = np.where(hit, val, 0.0).sum(axis=(2, 3)) / np.maximum(hit.sum(axis=(2, 3)), 1)
            patch = self.land_rgb[r0:r1, c0:c1]
            self.land_rgb[r0:r1, c0:c1] = patch * (1 - cover[..., None]) + (vsum * cover)[..., None]

    def _init_particles(self):
        p = self.p
        g = self.grid
        X, Y = g.cell_centres(step=8)
        water = self.reach.in_water(X, Y)
        self.water_area = float(np.count_nonzero(water)) * (8 * g.res) ** 2
        self._water_pts = np.column_stack([X[water], Y[water]])
        # particles also live in a strip upstream of the view, so the inflow is textured
        self._upstream = self.reach.axis * max(1.0, 1.6 * p.mean_speed * p.tracer_lifetime * 0.25)
        self.tracers = Particles()
        self.ripples = Particles()
        self.glints = Particles()
        self._tracer_target = p.tracer_density * self.water_area
        self._ripple_target = (p.ripple_contrast > 0) * self.water_area / (p.ripple_size ** 2) * 0.6
        lo, hi = p.tracer_size
        edges = np.geomspace(lo, hi, SIZE_BINS + 1) if hi > lo else np.full(SIZE_BINS + 1, lo)
        self.size_sigmas = np.sqrt(edges[:-1] * edges[1:])
        self._spawn(self.tracers, self._tracer_target, 0.0, initial=True)
        self._spawn(self.ripples, self._ripple_target, 0.0, initial=True, ripple=True)

    def _random_water_points(self, n):
        if n <= 0 or not len(self._water_pts):
            return np.zeros((0, 2))
        idx = self.rng.integers(0, len(self._water_pts), n)
        cell = 8 * self.grid.res
        jit = (self.rng.random((n, 2)) - 0.5) * cell
        pts = self._water_pts[idx] + jit
        shift = self.rng.random((n, 1)) < 0.2
        pts = pts - shift * self._upstream[None, :] * self.rng.random((n, 1))
        ok = self.reach.in_water(pts[:, 0], pts[:, 1])
        return pts[ok]

    def _spawn(self, pop, target, t, initial=False, ripple=False, dt=None):
        p, rng = self.p, self.rng
        lifetime = p.tracer_lifetime if not ripple else max(0.5, 0.5 * p.tracer_lifetime)
        if initial:
            n = int(rng.poisson(target))
        else:
            n = int(rng.poisson(max(0.0, target - len(pop)) * 0.5 + target * dt / lifetime))
        pts = self._random_water_points(n)
        n = len(pts)
        if not n:
            return
        life = rng.exponential(lifetime, n) + 0.5
        birth = t - rng.random(n) * life if initial else np.full(n, t)
        if ripple:
            amp = rng.choice([-1.0, 1.0], n) * rng.uniform(0.5, 1.0, n)
            pop.add(X=pts[:, 0], Y=pts[:, 1], birth=birth, death=birth + life, amp=amp,
                    size_bin=np.zeros(n, int), style=np.zeros(n, int), speed_factor=np.ones(n))
            return
        lo, hi = p.tracer_contrast
        sign = np.where(rng.random(n) < p.bright_tracer_fraction, 1.0, -1.0)
        amp = sign * rng.uniform(lo, hi, n)
        if p.texture_style == "speckle":
            size_bin = np.zeros(n, int)
        else:
            size_bin = rng.integers(0, SIZE_BINS, n)
        style = {"blobs": np.zeros(n, int), "foam": np.ones(n, int), "speckle": np.zeros(n, int),
                 "mixed": (rng.random(n) < 0.4).astype(int)}[p.texture_style]
        pop.add(X=pts[:, 0], Y=pts[:, 1], birth=birth, death=birth + life, amp=amp,
                size_bin=size_bin, style=style, speed_factor=np.ones(n))

    def _spawn_glints(self, t, dt):
        p, rng = self.p, self.rng
        n = int(rng.poisson(p.glint_rate * self.water_area * dt))
        pts = self._random_water_points(n)
        n = len(pts)
        if n:
            life = rng.uniform(0.08, 0.4, n)
            self.glints.add(X=pts[:, 0], Y=pts[:, 1], birth=np.full(n, t), death=t + life,
                            amp=rng.uniform(0.5, 1.0, n) * p.glint_intensity,
                            size_bin=np.zeros(n, int), style=np.zeros(n, int),
                            speed_factor=rng.uniform(0.3, 1.6, n))

    def _jitter_model(self):
        p, rng = self.p, self.rng
        amp = p.jitter / self.camera.focal   # px -> rad
        freqs = rng.uniform(0.2, 2.0, (3, 3))
        phases = rng.uniform(0, 2 * math.pi, (3, 3))
        weights = np.array([1.0, 1.0, 0.3])[:, None] * amp / math.sqrt(1.5)

        def rvec(t):
            s = np.sin(2 * math.pi * freqs * t + phases) - np.sin(phases)
            return (weights * s).sum(axis=1) / math.sqrt(3)
        return rvec

    def _vignetting(self):
        w, h = self.camera.width, self.camera.height
        c0, r0, fw, fh = self.full_image or (0, 0, w, h)
        yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
        xx += c0
        yy += r0
        r2 = ((xx - fw / 2) ** 2 + (yy - fh / 2) ** 2) / ((fw / 2) ** 2 + (fh / 2) ** 2)
        return (1.0 - self.p.vignetting * r2).astype(np.float32)

    # ------------------------------------------------------------------ per frame
    def camera_at(self, t):
        if self.p.jitter <= 0:
            return self.camera
        return self.camera.rotated(self._jitter(t))

    def _plane_map(self, cam, z, c_off=0.0, r_off=0.0):
        """Texture-grid (col, row) of every pixel's ray on the plane ``z``.

        For undistorted normalised coordinates ``q = (xn, yn, 1)`` the ray
        ``C + s R^T q`` meets the plane at a homography of ``q``; the grid is
        affine in map coordinates, so one 3x3 matrix maps ``q`` to grid cells.
        """
        g = self.grid
        M = cam.R.T
        dz = z - cam.C[2]
        A = np.vstack([cam.C[0] * M[2] + dz * M[0], cam.C[1] * M[2] + dz * M[1], M[2]])
        G = np.array([[g.e1[0] / g.res, g.e1[1] / g.res,
                       -(g.origin @ g.e1) / g.res - 0.5 - c_off],
                      [g.e2[0] / g.res, g.e2[1] / g.res,
                       -(g.origin @ g.e2) / g.res - 0.5 - r_off],
                      [0.0, 0.0, 1.0]])
        H = (G @ A).astype(np.float64)
        H = (H / np.abs(H).max()).astype(np.float32)
        xn, yn = self._xn, self._yn
        w = H[2, 0] * xn + H[2, 1] * yn + H[2, 2]
        # rays meet the plane in front of the camera only where w has the sign of dz
        valid = (w * np.float32(np.sign(dz))) > 0
        inv = np.where(valid, 1.0 / np.where(w == 0, 1, w), 0).astype(np.float32)
        c = (H[0, 0] * xn + H[0, 1] * yn + H[0, 2]) * inv
        r = (H[1, 0] * xn + H[1, 1] * yn + H[1, 2]) * inv
        c[~valid] = -10.0
        r[~valid] = -10.0
        return c, r

    def _maps(self, cam):
        """Pixel -> texture grid maps: bank plane, water plane, water plane in the dynamic crop."""
        return (self._plane_map(cam, self.z_bank), self._plane_map(cam, self.z_water),
                self._plane_map(cam, self.z_water, self._crop[1], self._crop[0]))

    def _splat(self, X, Y, weights, shape_div=1):
        """Bilinear splat of point weights onto the dynamic crop of the texture grid.

        Bilinear weights keep the first moment: after a Gaussian blur the blob's
        centroid is exactly the particle position. ``shape_div``: a grid that
        many times coarser (ripples).
        """
        r0, c0, r1, c1 = self._crop
        w, h = (c1 - c0) // shape_div, (r1 - r0) // shape_div
        c, r = self.grid.to_grid(X, Y)
        c = (c - c0 + 0.5) / shape_div - 0.5
        r = (r - r0 + 0.5) / shape_div - 0.5
        ci = np.floor(c).astype(np.int64)
        ri = np.floor(r).astype(np.int64)
        fc = c - ci
        fr = r - ri
        cc = np.concatenate([ci, ci + 1, ci, ci + 1])
        rr = np.concatenate([ri, ri, ri + 1, ri + 1])
        wt = np.concatenate([(1 - fc) * (1 - fr), fc * (1 - fr), (1 - fc) * fr, fc * fr]) * np.tile(weights, 4)
        ok = (cc >= 0) & (cc < w) & (rr >= 0) & (rr < h)
        out = np.bincount(rr[ok] * w + cc[ok], weights=wt[ok], minlength=h * w)
        return out.reshape(h, w).astype(np.float32)

    def _surface_layer(self, t):
        """Dynamic intensity on the texture grid (0..1 of full scale, signed)."""
        import cv2

        g, p = self.grid, self.p
        r0, c0, r1, c1 = self._crop
        layer = np.zeros((r1 - r0, c1 - c0), np.float32)
        tr = self.tracers
        if len(tr):
            opacity = tr.fade(t, ramp=0.4)
            for style in (STYLE_BLOBS, STYLE_FOAM):
                for k, sigma_m in enumerate(self.size_sigmas):
                    sel = (tr.size_bin == k) & (tr.style == style) & (opacity > 0)
                    if not np.any(sel):
                        continue
                    s = sigma_m / g.res
                    # impulse * 2 pi s^2 -> a Gaussian of peak amp after the blur
                    wts = tr.amp[sel] * opacity[sel] * 2 * math.pi * s * s
                    if style == STYLE_FOAM:
                        wts = np.sign(wts) * opacity[sel] * 2 * math.pi * s * s
                    acc = self._splat(tr.X[sel], tr.Y[sel], wts)
                    acc = cv2.GaussianBlur(acc, (0, 0), s)
                    if style == STYLE_FOAM:
                        # saturated, flat-topped discs (foam flecks), still centro-symmetric
                        acc = np.tanh(2.5 * acc) * float(np.mean(np.abs(tr.amp[sel])))
                    layer += acc
        rp = self.ripples
        if len(rp) and p.ripple_contrast > 0:
            s = p.ripple_size / (4 * g.res)
            opacity = rp.fade(t, ramp=0.5)
            acc = self._splat(rp.X, rp.Y, rp.amp * opacity, shape_div=4)
            band = cv2.GaussianBlur(acc, (0, 0), 0.5 * s) - cv2.GaussianBlur(acc, (0, 0), s)
            band *= p.ripple_contrast / (float(np.std(band)) + 1e-9)
            layer += cv2.resize(band, (c1 - c0, r1 - r0), interpolation=cv2.INTER_LINEAR)
        gl = self.glints
        if len(gl):
            s = max(0.7, 0.025 / g.res)
            wts = gl.amp * gl.fade(t, ramp=0.05) * 2 * math.pi * s * s
            acc = cv2.GaussianBlur(self._splat(gl.X, gl.Y, wts), (0, 0), s)
            layer += 1.5 * np.tanh(acc)
        return layer * self.dynamic_mask[r0:r1, c0:c1]

    def _step_particles(self, t, dt):
        """Advance every particle population from ``t`` to ``t + dt``."""
        flow, reach = self.flow, self.reach
        for pop in (self.tracers, self.ripples):
            if len(pop):
                pop.X, pop.Y = flow.advect(pop.X, pop.Y, dt)
                alive = (pop.death > t + dt) & reach.in_water(pop.X, pop.Y) & self._in_view(pop.X, pop.Y)
                pop.keep(alive)
        gl = self.glints
        if len(gl):
            u, v = flow.velocity(gl.X, gl.Y)
            gl.X = gl.X + u * gl.speed_factor * dt
            gl.Y = gl.Y + v * gl.speed_factor * dt
            gl.keep((gl.death > t + dt) & reach.in_water(gl.X, gl.Y))
        self._spawn(self.tracers, self._tracer_target, t + dt, dt=dt)
        if self._ripple_target:
            self._spawn(self.ripples, self._ripple_target, t + dt, ripple=True, dt=dt)
        if self.p.glint_rate > 0:
            self._spawn_glints(t + dt, dt)

    def _in_view(self, X, Y):
        g = self.grid
        c, r = g.to_grid(X, Y)
        up = np.hypot(*self._upstream) / g.res
        return (c > -up - 2) & (c < g.width + 2) & (r > -up - 2) & (r < g.height + up + 2)

    def frames(self, progress=None, frame_ids=None):
        """Yield ``(k, t, rgb uint8 (h, w, 3), camera of that frame)`` for every frame.

        ``frame_ids``: only these frames are composed and yielded (the particles
        still move through every frame, and every frame draws its noise seed,
        so a yielded frame is the one a full rendering gives).
        """
        import cv2

        p = self.p
        n = p.frame_count
        wanted = None if frame_ids is None else set(int(k) for k in frame_ids)
        if wanted is not None:
            n = min(n, max(wanted) + 1) if wanted else 0
        dt = 1.0 / p.fps
        static_maps = None if p.jitter > 0 else self._maps(self.camera)
        illum_phase = self.rng.uniform(0, 2 * math.pi)
        illum_period = self.rng.uniform(6.0, 14.0)
        wind = self.rng.normal(size=2)
        wind = wind / (np.linalg.norm(wind) + 1e-9) * 1.5  # m/s, cloud shadows drift with the wind
        noise_rng = np.random.default_rng(self.rng.integers(0, 2**63))
        for k in range(n):
            t = k * dt
            if k:
                self._step_particles(t - dt, dt)
            if wanted is not None and k not in wanted:
                if p.noise_sigma > 0:
                    noise_rng.integers(0, 2**31 - 1)
                continue
            cam = self.camera_at(t)
            (bc, br), (wc, wr), (dc, dr) = static_maps if static_maps else self._maps(cam)
            layer = self._surface_layer(t)
            border = cv2.BORDER_REPLICATE
            land_a = cv2.remap(self.land_mask, bc, br, cv2.INTER_LINEAR, borderMode=border)[..., None]
            land = cv2.remap(self.land_rgb, bc, br, cv2.INTER_LINEAR, borderMode=border)
            chan_a = cv2.remap(self.channel_mask, wc, wr, cv2.INTER_LINEAR, borderMode=border)[..., None]
            water = cv2.remap(self.water_rgb, wc, wr, cv2.INTER_LINEAR, borderMode=border)
            dyn = cv2.remap(layer, dc, dr, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT)
            water += 255.0 * dyn[..., None]
            img = land_a * land + (1 - land_a) * (chan_a * water + (1 - chan_a) * self.wall_rgb)
            # illumination: slow global change and drifting cloud shadows (world-fixed pattern)
            gain = 1.0 + p.illumination_change * math.sin(2 * math.pi * t / illum_period + illum_phase)
            if p.cloud_shadow > 0:
                sc = (wc[::8, ::8] + wind[0] * t / self.grid.res) / 16.0
                sr = (wr[::8, ::8] + wind[1] * t / self.grid.res) / 16.0
                cl = cv2.remap(self._cloud, sc.astype(np.float32), sr.astype(np.float32), cv2.INTER_LINEAR,
                               borderMode=cv2.BORDER_REFLECT)
                shadow = 1.0 - p.cloud_shadow * np.clip(0.5 + 0.5 * cl, 0, 1)
                shadow = cv2.resize(shadow, (cam.width, cam.height), interpolation=cv2.INTER_LINEAR)
                img *= shadow[..., None]
            img *= (gain * self._vignette)[..., None]
            if p.blur_sigma > 0:
                img = cv2.GaussianBlur(img, (0, 0), p.blur_sigma)
            if p.noise_sigma > 0:
                # cv2.randn is ~10x faster than numpy here; reseeding per frame keeps it deterministic
                cv2.setRNGSeed(int(noise_rng.integers(0, 2**31 - 1)))
                noise = np.empty(img.shape, np.float32)
                cv2.randn(noise, 0.0, float(p.noise_sigma))
                img += noise
            frame = np.clip(img + 0.5, 0, 255).astype(np.uint8)
            if p.jpeg_quality > 0:
                ok, buf = cv2.imencode(".jpg", frame, [cv2.IMWRITE_JPEG_QUALITY, int(p.jpeg_quality)])
                frame = cv2.imdecode(buf, cv2.IMREAD_COLOR)
            if progress is not None:
                progress.update((k + 1) / n, f"frame {k + 1}/{n}")
            yield k, t, frame, cam
