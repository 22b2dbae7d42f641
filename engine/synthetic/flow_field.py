"""Steady, divergence-free surface velocity from a stream function.

``u = d psi / d y``, ``v = - d psi / d x`` (map east / north) is
divergence-free for any smooth ``psi``; we build ``psi`` so that

* across the channel ``psi = Q G(eta)`` with ``G' = (1 - eta^4)(1 + c eta) / 1.6``:
  ``psi`` is constant on each bank (no flow through it), the speed vanishes at
  the banks and peaks on the thalweg, about ``1.25 Q / W`` with ``Q / W`` the
  section mean; the skew ``c(x)`` moves the thalweg towards the outer bank of
  each bend without changing the flux;
* an emergent boulder of radius ``a`` centred at ``B`` replaces ``psi`` by
  ``psi_B + (psi - psi_B) g(r)``, ``g = 1 - exp(-((r - a) / L)^2)`` for
  ``r > a`` and 0 inside: ``psi`` is constant inside (zero velocity) and
  ``g' (a) = 0`` (no slip on the rock). ``L`` grows downstream
  (``wake_stretch``), which leaves a slow wake behind the rock;
* a submerged boulder pulls ``psi`` part-way towards ``psi_B``
  (``psi + alpha (psi_B - psi) exp(-(r / L)^2)``): the surface slows by about
  ``alpha`` over the crest and behind it, and speeds up beside it.

Velocities are central differences of the analytic ``psi`` with a 1 mm step
(truncation error ~1e-7 relative), so every consumer (truth raster, mesh
nodes, tracer advection) sees the same field.
"""

import math

import numpy as np

from .reach import Boulder

FD_STEP = 1e-3  # m


def _logistic(t):
    return 0.5 * (1.0 + np.tanh(0.5 * t))


class SurfaceFlow:
    def __init__(self, reach):
        self.reach = reach
        p = reach.params
        self.discharge_per_depth = p.mean_speed * p.width   # "Q" of psi, m2/s
        self._perturbations = []  # (boulder, psi_B, tangent (2,), L0, alpha)

    # --- stream function ----------------------------------------------------
    def base_psi(self, X, Y):
        eta, x = self.reach.eta(X, Y)
        e = np.clip(eta, -1.0, 1.0)
        c = self.reach.skew(x)
        # integral of the profile (1 - e^4)(1 + c e); the c terms are even, so the flux
        # between the banks is Q whatever the skew
        F = e - e ** 5 / 5.0 + c * (e ** 2 / 2.0 - e ** 6 / 6.0)
        F_right = -1.0 + 0.2 + c * (0.5 - 1.0 / 6.0)
        return self.discharge_per_depth * (F - F_right) / 1.6

    def psi(self, X, Y):
        X = np.asarray(X, dtype=np.float64)
        Y = np.asarray(Y, dtype=np.float64)
        psi = self.base_psi(X, Y)
        for b, psi_b, t, length, alpha in self._perturbations:
            psi = self._apply(psi, X, Y, b, psi_b, t, length, alpha)
        return psi

    def _wake(self, X, Y, b, t, length):
        """Distance ``r`` to the boulder centre and the decay length ``L``, stretched downstream
        (along ``t``) by ``wake_stretch`` so the slow zone trails behind the boulder."""
        S = self.reach.params.wake_stretch
        dx = X - b.x
        dy = Y - b.y
        along = dx * t[0] + dy * t[1]
        L = length * (1.0 + (S - 1.0) * _logistic(1.5 * along / b.radius - 2.0))
        return np.sqrt(dx * dx + dy * dy), L

    def _apply(self, psi, X, Y, b, psi_b, t, length, alpha):
        r, L = self._wake(X, Y, b, t, length)
        if b.emergent:
            s = np.clip(r - b.radius, 0.0, None) / L
            g = 1.0 - np.exp(-s * s)
            return psi_b + (psi - psi_b) * g
        bump = np.exp(-(r / L) ** 2)
        return psi + alpha * (psi_b - psi) * bump

    def _influence(self, X, Y, b, t, length):
        """Largest relative weight the perturbation still has at these points."""
        r, L = self._wake(X, Y, b, t, length)
        s = (np.clip(r - b.radius, 0.0, None) if b.emergent else r) / L
        return float(np.max(np.exp(-s * s))) if np.size(s) else 0.0

    # --- velocity -------------------------------------------------------------
    def velocity(self, X, Y):
        """(u, v) in m/s at map points (east, north), zero on land and inside emergent boulders."""
        X = np.asarray(X, dtype=np.float64)
        Y = np.asarray(Y, dtype=np.float64)
        h = FD_STEP
        u = (self.psi(X, Y + h) - self.psi(X, Y - h)) / (2 * h)
        v = -(self.psi(X + h, Y) - self.psi(X - h, Y)) / (2 * h)
        dry = ~self.reach.in_channel(X, Y) | self.reach.in_emergent_boulder(X, Y)
        return np.where(dry, 0.0, u), np.where(dry, 0.0, v)

    def advect(self, X, Y, dt, substeps=1):
        """Positions after ``dt`` seconds, classical RK4 (``substeps`` steps)."""
        X = np.asarray(X, dtype=np.float64)
        Y = np.asarray(Y, dtype=np.float64)
        h = dt / substeps
        for _ in range(substeps):
            k1 = self.velocity(X, Y)
            k2 = self.velocity(X + 0.5 * h * k1[0], Y + 0.5 * h * k1[1])
            k3 = self.velocity(X + 0.5 * h * k2[0], Y + 0.5 * h * k2[1])
            k4 = self.velocity(X + h * k3[0], Y + h * k3[1])
            X = X + h / 6.0 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
            Y = Y + h / 6.0 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        return X, Y

    # --- boulders -------------------------------------------------------------
    def place_boulders(self, rng, visible_half_length, progress_info=None):
        """Random boulders in the visible part of the reach, kept clear of the banks and of each other.

        A boulder's perturbation must have died out (weight < 1e-4) at the
        banks and at every other boulder, or the banks would leak and the
        rocks would not be still; candidates that violate this are redrawn.
        """
        p = self.reach.params
        reach = self.reach
        wanted = [True] * p.emergent_boulders + [False] * p.submerged_boulders
        right, left, _ = reach.bank_lines(step=0.1)
        banks = np.vstack([right, left])
        placed = []
        for emergent in wanted:
            for _ in range(400):
                a = float(rng.uniform(*p.boulder_radius))
                x = float(rng.uniform(-0.8, 0.8) * visible_half_length)
                eta = float(rng.uniform(-0.4, 0.4))
                y = float(reach.centreline(x) + eta * 0.5 * reach.width(x))
                X, Y = reach.to_map(x, y)
                b = Boulder(float(X), float(Y), a, emergent,
                            strength=0.0 if emergent else float(rng.uniform(0.3, 0.6)),
                            crest_depth=0.0 if emergent else float(rng.uniform(0.05, 0.2)))
                length = 1.4 * a if emergent else 1.1 * a
                u, v = self.velocity(np.array([b.x]), np.array([b.y]))
                norm = math.hypot(u[0], v[0]) or 1.0
                t = np.array([u[0] / norm, v[0] / norm])
                if self._influence(banks[:, 0], banks[:, 1], b, t, length) > 1e-4:
                    continue
                ok = True
                for ob, _, ot, olen, _ in placed:
                    ring = reach.boulder_ring(ob)
                    ring_new = reach.boulder_ring(b)
                    # overlapping perturbations stay divergence-free; only a rock must not feel
                    # another boulder, or the water inside it would move
                    if ((ob.emergent and self._influence(ring[:, 0], ring[:, 1], b, t, length) > 1e-4) or
                            (b.emergent and self._influence(ring_new[:, 0], ring_new[:, 1], ob, ot, olen) > 1e-4)
                            or math.hypot(ob.x - b.x, ob.y - b.y) < 3 * (ob.radius + a)):
                        ok = False
                        break
                if not ok:
                    continue
                psi_b = float(self.psi(np.array([b.x]), np.array([b.y]))[0])
                entry = (b, psi_b, t, length, b.strength)
                placed.append(entry)
                self._perturbations.append(entry)
                reach.boulders.append(b)
                break
            else:
                if progress_info:
                    progress_info("Could not fit every boulder in this reach without touching a bank; "
                                  "the survey has fewer boulders than the preset asks for.")
        return reach.boulders

    def local(self, X, Y, tolerance=1e-9):
        """The same field for points near (X, Y) only: boulders whose perturbation weighs less than
        ``tolerance`` at every one of those points are left out (fewer terms to evaluate per step;
        the training stream renders small windows of a reach)."""
        import copy

        near = copy.copy(self)
        near._perturbations = [e for e in self._perturbations
                               if self._influence(np.ravel(X), np.ravel(Y), e[0], e[2], e[3]) >= tolerance]
        return near

    # --- statistics -----------------------------------------------------------
    def divergence(self, X, Y, h):
        """Central-difference divergence of the velocity at step ``h`` (m), 1/s."""
        ue, _ = self.velocity(X + h, Y)
        uw, _ = self.velocity(X - h, Y)
        _, vn = self.velocity(X, Y + h)
        _, vs = self.velocity(X, Y - h)
        return (ue - uw) / (2 * h) + (vn - vs) / (2 * h)
