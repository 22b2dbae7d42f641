"""The synthetic "FEM model": a triangular mesh over the water and its node velocities.

Nodes follow cross-sections of the reach, clustered towards the banks (where
a hydraulic model resolves the shear), with concentric rings round every
boulder; ``scipy.spatial.Delaunay`` triangulates them and triangles whose
centroid is on land or inside an emergent boulder are dropped (emergent
boulders become holes in the mesh, as in the paper's Fig. 2).

Node velocities are the true field plus a smooth *model error*, like a
calibrated SWE-FE model that still deviates from reality (paper sec. 3.4):
a magnitude bias of a few percent and a rotation of a few degrees, both
varying smoothly in space. ``fem_error=False`` gives the exact field.
"""

import dataclasses
import math

import numpy as np


@dataclasses.dataclass
class FemMesh:
    nodes: np.ndarray        # (N, 2) map coordinates
    triangles: np.ndarray    # (M, 3) 0-based, counter-clockwise
    bed: np.ndarray          # (N,) bed elevation, m
    depth: np.ndarray        # (N,) water depth, m
    u_true: np.ndarray
    v_true: np.ndarray
    u: np.ndarray            # model velocities (truth + model error)
    v: np.ndarray
    bias: np.ndarray         # relative magnitude error at the nodes
    rotation: np.ndarray     # deg, anticlockwise


def _cross_section_etas(width, spacing):
    n = max(5, int(math.ceil(width / spacing)) + 1)
    s = np.linspace(-1.0, 1.0, n)
    # half linear, half cosine spacing: about 4x denser at the banks than mid-channel
    return 0.5 * s + 0.5 * np.sin(0.5 * math.pi * s)


def _smooth_field(rng, X, Y, wavelength, origin):
    """A smooth random field within [-1, 1] (mean of three plane waves)."""
    out = np.zeros_like(X)
    for _ in range(3):
        ang = rng.uniform(0, 2 * math.pi)
        k = 2 * math.pi / (wavelength * rng.uniform(0.7, 1.4))
        out += np.sin(k * ((X - origin[0]) * math.cos(ang) + (Y - origin[1]) * math.sin(ang))
                      + rng.uniform(0, 2 * math.pi))
    return out / 3.0


def build_fem_mesh(reach, flow, params, rng):
    from scipy.spatial import Delaunay

    p = params
    h = p.mesh_spacing
    xs = np.arange(-reach.half_length, reach.half_length + 1e-9, h)
    pts = []
    for i, x in enumerate(xs):
        w = float(reach.width(x))
        etas = _cross_section_etas(w, h)
        if i % 2:  # stagger interior nodes of every other section: better-shaped triangles
            mid = 0.5 * (etas[1:] + etas[:-1])
            etas = np.concatenate([etas[:1], mid[1:-1], etas[-1:]]) if len(mid) > 2 else etas
        y = reach.centreline(x) + etas * 0.5 * w
        X, Y = reach.to_map(np.full_like(y, x), y)
        pts.append(np.column_stack([X, Y]))
        # near the banks, where the shear is, also half-way between sections
        xm = x + 0.5 * h
        wm = float(reach.width(xm))
        em = _cross_section_etas(wm, h)
        em = em[np.abs(em) > 0.6]
        ym = reach.centreline(xm) + em * 0.5 * wm
        X, Y = reach.to_map(np.full_like(ym, xm), ym)
        pts.append(np.column_stack([X, Y]))
    pts = np.vstack(pts)
    # refine round boulders: rings from the rock outwards, spacing growing to h
    keep = np.ones(len(pts), dtype=bool)
    rings = []
    for b in reach.boulders:
        r = b.radius
        step = max(h / 6.0, 2 * math.pi * r / 64)
        radii, steps = [r], [step]
        while radii[-1] < r + 2.5 * h:
            radii.append(radii[-1] + step)
            steps.append(step)
            step = min(h, step * 1.35)
        for k, (rad, ds) in enumerate(zip(radii, steps)):
            n = max(8, int(math.ceil(2 * math.pi * rad / ds)))
            t = np.linspace(0, 2 * math.pi, n, endpoint=False) + (k % 2) * math.pi / n
            rings.append(np.column_stack([b.x + rad * np.cos(t), b.y + rad * np.sin(t)]))
        if not b.emergent:
            rings.append(np.array([[b.x, b.y]]))
        keep &= np.hypot(pts[:, 0] - b.x, pts[:, 1] - b.y) > radii[-1] + 0.4 * h
    pts = np.vstack([pts[keep]] + rings)
    inside_channel = reach.in_channel(pts[:, 0], pts[:, 1]) | _on_bank(reach, pts)
    pts = pts[inside_channel]
    # triangulate in coordinates relative to the reach origin (conditioning)
    rel = pts - reach.origin
    tri = Delaunay(rel)
    simplices = tri.simplices
    cen = pts[simplices].mean(axis=1)
    wet = reach.in_channel(cen[:, 0], cen[:, 1]) & ~reach.in_emergent_boulder(cen[:, 0], cen[:, 1])
    a = rel[simplices]
    area = 0.5 * ((a[:, 1, 0] - a[:, 0, 0]) * (a[:, 2, 1] - a[:, 0, 1]) -
                  (a[:, 2, 0] - a[:, 0, 0]) * (a[:, 1, 1] - a[:, 0, 1]))
    simplices = simplices[wet & (np.abs(area) > 1e-6 * h * h)]
    area = area[wet & (np.abs(area) > 1e-6 * h * h)]
    simplices = np.where((area < 0)[:, None], simplices[:, [0, 2, 1]], simplices)
    used = np.unique(simplices)
    remap = -np.ones(len(pts), dtype=np.int64)
    remap[used] = np.arange(len(used))
    nodes = pts[used]
    triangles = remap[simplices]
    u_true, v_true = flow.velocity(nodes[:, 0], nodes[:, 1])
    depth = reach.depth(nodes[:, 0], nodes[:, 1])
    bed = p.water_level - depth
    if p.fem_error:
        wl = max(3.0 * p.width, 10.0)
        bias = p.fem_bias * (0.6 + 0.4 * _smooth_field(rng, nodes[:, 0], nodes[:, 1], wl, reach.origin))
        rotation = p.fem_rotation * _smooth_field(rng, nodes[:, 0], nodes[:, 1], 0.8 * wl, reach.origin)
    else:
        bias = np.zeros(len(nodes))
        rotation = np.zeros(len(nodes))
    th = np.radians(rotation)
    u = (1 + bias) * (np.cos(th) * u_true - np.sin(th) * v_true)
    v = (1 + bias) * (np.sin(th) * u_true + np.cos(th) * v_true)
    return FemMesh(nodes, triangles.astype(np.int64), bed, depth, u_true, v_true, u, v, bias, rotation)


def _on_bank(reach, pts):
    eta, _ = reach.eta(pts[:, 0], pts[:, 1])
    return np.abs(np.abs(eta) - 1.0) < 1e-9
