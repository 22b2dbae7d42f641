"""River reach geometry: centreline, banks, bed, boulders, in map coordinates.

The reach lives in a local frame: ``x`` downstream along the reach axis,
``y`` to the left (looking downstream). The centreline meanders,
``y_c(x) = A sin(2 pi x / lambda + phi)``, the width varies slowly, and the
normalised cross-channel coordinate ``eta = (y - y_c) / (W / 2)`` runs from
-1 (right bank) to +1 (left bank). In bends the thalweg (fastest, deepest
line) moves towards the outer bank.

Map coordinates: EPSG:3346 (LKS94 / Lithuania TM), the reach axis centred
near x = 500000, y = 6100000.
"""

import dataclasses
import math

import numpy as np

CRS_EPSG = 3346
ORIGIN = (500000.0, 6100000.0)


@dataclasses.dataclass(frozen=True)
class Boulder:
    x: float            # map coordinates of the centre
    y: float
    radius: float       # m
    emergent: bool      # True: pierces the surface (no flow inside); False: on the bed
    strength: float     # submerged: fraction of the surface speed lost over the crest
    crest_depth: float  # m below the water surface (0 for emergent)


class Reach:
    """Geometry of one reach; all methods take and return map coordinates."""

    def __init__(self, params, rng):
        p = params
        self.params = p
        self.origin = np.array(ORIGIN, dtype=np.float64) + rng.uniform(-50, 50, 2).round(2)
        az = math.radians(p.axis_azimuth)
        self.axis = np.array([math.sin(az), math.cos(az)])         # downstream, map (east, north)
        self.left = np.array([-self.axis[1], self.axis[0]])        # 90 deg anticlockwise
        self.phase = float(rng.uniform(0, 2 * math.pi))
        self.width_phase = float(rng.uniform(0, 2 * math.pi))
        self.half_length = p.reach_length / 2.0
        self.boulders = []

    # --- frames -----------------------------------------------------------
    def to_local(self, X, Y):
        dx = np.asarray(X, dtype=np.float64) - self.origin[0]
        dy = np.asarray(Y, dtype=np.float64) - self.origin[1]
        return dx * self.axis[0] + dy * self.axis[1], dx * self.left[0] + dy * self.left[1]

    def to_map(self, x, y):
        x = np.asarray(x, dtype=np.float64)
        y = np.asarray(y, dtype=np.float64)
        return (self.origin[0] + x * self.axis[0] + y * self.left[0],
                self.origin[1] + x * self.axis[1] + y * self.left[1])

    # --- plan form ----------------------------------------------------------
    def centreline(self, x):
        p = self.params
        return p.meander_amplitude * np.sin(2 * math.pi * x / p.meander_wavelength + self.phase)

    def width(self, x):
        p = self.params
        return p.width * (1.0 + p.width_variation *
                          np.sin(2 * math.pi * x / (0.7 * p.meander_wavelength) + self.width_phase))

    def thalweg_offset(self, x):
        """``s`` in [-1, 1]: the thalweg moves to the outer bank at the bend apex."""
        p = self.params
        return p.thalweg_shift * np.sin(2 * math.pi * x / p.meander_wavelength + self.phase)

    def eta(self, X, Y):
        x, y = self.to_local(X, Y)
        return (y - self.centreline(x)) / (0.5 * self.width(x)), x

    def skew(self, x):
        """``c`` of the velocity profile ``(1 - eta^4)(1 + c eta)``: > 0 moves the thalweg left."""
        return np.clip(self.thalweg_offset(x), -0.9, 0.9)

    def section_profile(self, X, Y):
        """Relative surface speed / depth across the channel, 1 on the thalweg, 0 at the banks."""
        eta, x = self.eta(X, Y)
        e = np.clip(eta, -1.0, 1.0)
        c = self.skew(x)
        # maximum of (1 - e^4)(1 + c e) is at 4 e^3 (1 + c e) = c (1 - e^4); one Newton-free
        # estimate e* = cbrt(c / 4) (1 - c^2 / 8) is within 1 % of it for |c| < 0.9
        e_star = np.cbrt(c / 4.0) * (1 - c * c / 8.0)
        peak = (1 - e_star ** 4) * (1 + c * e_star)
        return np.clip((1 - e ** 4) * (1 + c * e) / peak, 0.0, 1.0)

    # --- water, bed ---------------------------------------------------------
    def in_channel(self, X, Y):
        eta, _ = self.eta(X, Y)
        return np.abs(eta) < 1.0

    def in_emergent_boulder(self, X, Y, margin=0.0):
        X = np.asarray(X, dtype=np.float64)
        Y = np.asarray(Y, dtype=np.float64)
        inside = np.zeros(np.broadcast(X, Y).shape, dtype=bool)
        for b in self.boulders:
            if b.emergent:
                inside |= (X - b.x) ** 2 + (Y - b.y) ** 2 < (b.radius + margin) ** 2
        return inside

    def in_water(self, X, Y):
        """Open water surface: inside the banks, outside emergent boulders."""
        return self.in_channel(X, Y) & ~self.in_emergent_boulder(X, Y)

    def depth(self, X, Y):
        """Water depth (m): parabolic-like section deepest on the thalweg, shallower over boulders."""
        p = self.params
        d = p.max_depth * self.section_profile(X, Y) ** 1.5
        d = np.where(self.in_channel(X, Y), d, 0.0)
        for b in self.boulders:
            r2 = (np.asarray(X) - b.x) ** 2 + (np.asarray(Y) - b.y) ** 2
            bump = np.exp(-r2 / (b.radius ** 2))
            target = 0.0 if b.emergent else b.crest_depth
            d = d - np.clip(d - target, 0.0, None) * bump
        return d

    # --- polygons (for areas.gpkg and the mesh boundary) --------------------
    def bank_lines(self, step=0.25):
        """Right and left shorelines, upstream to downstream, as (N, 2) map coordinates."""
        n = max(8, int(math.ceil(2 * self.half_length / step)) + 1)
        x = np.linspace(-self.half_length, self.half_length, n)
        yc = self.centreline(x)
        hw = 0.5 * self.width(x)
        right = np.column_stack(self.to_map(x, yc - hw))
        left = np.column_stack(self.to_map(x, yc + hw))
        return right, left, x

    def water_polygon(self, step=0.25):
        """Exterior ring (closed) and the emergent-boulder holes."""
        right, left, _ = self.bank_lines(step)
        ring = np.vstack([right, left[::-1], right[:1]])
        holes = [self.boulder_ring(b) for b in self.boulders if b.emergent]
        return ring, holes

    def bank_polygons(self, step=0.25):
        """Right and left bank strips (closed rings), ``bank_width`` wide."""
        right, left, x = self.bank_lines(step)
        yc = self.centreline(x)
        hw = 0.5 * self.width(x)
        bw = self.params.bank_width
        outer_r = np.column_stack(self.to_map(x, yc - hw - bw))
        outer_l = np.column_stack(self.to_map(x, yc + hw + bw))
        ring_r = np.vstack([outer_r, right[::-1], outer_r[:1]])
        ring_l = np.vstack([left, outer_l[::-1], left[:1]])
        return ring_r, ring_l

    @staticmethod
    def boulder_ring(b, n=48):
        t = np.linspace(0, 2 * math.pi, n + 1)
        return np.column_stack([b.x + b.radius * np.cos(t), b.y + b.radius * np.sin(t)])

