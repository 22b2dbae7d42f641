"""What a field crew would bring back: GCP markers on the banks and velocity point measurements.

GCPs are chequered markers on the bank tops (elevation ``water_level +
bank_height``) spread along both banks inside the view; their listed pixels
are the true camera's projection of the marker centres (frame 0).

Field points are current-meter readings at the surface: the true speed and
direction plus instrument noise (``field_speed_noise`` m/s and
``field_direction_noise`` deg, 1 sigma), at random places in open water at
least 0.3 m from banks and rocks and inside the camera view.
"""

import dataclasses

import numpy as np

from ..errors import RiverFlowError


@dataclasses.dataclass
class GroundControl:
    ids: list
    xyz: np.ndarray      # (N, 3) map coordinates and elevation
    pixels: np.ndarray   # (N, 2) col, row (OpenCV: pixel centres at integers)
    marker_size: float   # m, side of the chequered square


@dataclasses.dataclass
class FieldPoints:
    xy: np.ndarray
    speed: np.ndarray
    direction: np.ndarray
    u: np.ndarray
    v: np.ndarray
    true_speed: np.ndarray
    true_direction: np.ndarray
    true_u: np.ndarray
    true_v: np.ndarray
    depth: np.ndarray


def azimuth(u, v):
    """Degrees clockwise from north of the direction the water flows towards."""
    return np.degrees(np.arctan2(u, v)) % 360.0


def place_gcps(reach, camera, params, visible_half_length):
    """Markers along both banks inside the picture; smaller markers nearer the shore if space is short."""
    best = None
    for scale in (1.0, 0.75, 0.5):
        gcps = _try_gcps(reach, camera, params, visible_half_length, params.gcp_size * scale)
        if len(gcps.ids) >= min(4, 2 * max(1, params.gcp_per_bank)) and len(gcps.ids) >= 4:
            return gcps
        if best is None or len(gcps.ids) > len(best.ids):
            best = gcps
    raise RiverFlowError(
        f"Only {len(best.ids)} GCP markers fit on the banks inside the picture; georeferencing needs at "
        "least 4. Use a larger gsd (wider view), a narrower river (width), a smaller tilt or a smaller gcp_size.")


def _try_gcps(reach, camera, params, visible_half_length, size):
    p = params
    margin = max(6.0, 0.04 * min(camera.width, camera.height))
    z = p.water_level + p.bank_height
    n = max(1, p.gcp_per_bank)
    fractions = np.linspace(-0.7, 0.7, n) if n > 1 else np.array([0.0])
    xyz, pix = [], []
    half = 0.5 * size * 1.25
    for side in (-1.0, 1.0):
        for i, f in enumerate(fractions):
            x = f * visible_half_length + (0.15 * visible_half_length / n) * (side * (i % 2 - 0.5))
            for offset in (0.9, 0.6, 0.35, 0.15, 0.05):
                y = reach.centreline(x) + side * (0.5 * reach.width(x) + half + offset)
                X, Y = reach.to_map(x, y)
                pt = np.array([[float(X), float(Y), z]])
                # the whole marker must stay on land and in the picture
                corners = pt + np.array([[dx, dy, 0.0] for dx in (-half, half) for dy in (-half, half)])
                if reach.in_channel(corners[:, 0], corners[:, 1]).any() or not camera.in_front(corners).all():
                    continue
                px = camera.project(corners)
                if (px[:, 0] < margin).any() or (px[:, 0] > camera.width - 1 - margin).any() or \
                        (px[:, 1] < margin).any() or (px[:, 1] > camera.height - 1 - margin).any():
                    continue
                xyz.append(pt[0])
                pix.append(camera.project(pt)[0])
                break
    ids = [f"GCP{k + 1:02d}" for k in range(len(xyz))]
    return GroundControl(ids, np.array(xyz).reshape(-1, 3), np.array(pix).reshape(-1, 2), size)


def sample_field_points(reach, flow, camera, params, rng):
    p = params
    if p.field_points <= 0:
        empty = np.zeros(0)
        return FieldPoints(np.zeros((0, 2)), *([empty] * 9))
    # candidate points: in view (water plane), open water, clear of banks and rocks
    cols = rng.uniform(0.08, 0.92, 40 * p.field_points) * (camera.width - 1)
    rows = rng.uniform(0.08, 0.92, 40 * p.field_points) * (camera.height - 1)
    X, Y = camera.rays_to_plane(camera.normalised_rays(cols, rows), p.water_level)
    ok = np.isfinite(X)
    X, Y = X[ok], Y[ok]
    eta, x = reach.eta(X, Y)
    clear = 0.3 / (0.5 * reach.width(x))
    ok = (np.abs(eta) < 1 - clear) & ~reach.in_emergent_boulder(X, Y, margin=0.3)
    X, Y = X[ok][:p.field_points], Y[ok][:p.field_points]
    if len(X) < p.field_points:
        raise RiverFlowError(f"Only {len(X)} of {p.field_points} field points fit in the open water in view; "
                             "ask for fewer field_points.")
    tu, tv = flow.velocity(X, Y)
    ts = np.hypot(tu, tv)
    td = azimuth(tu, tv)
    speed = np.clip(ts + rng.normal(0, p.field_speed_noise, len(X)), 0.0, None)
    direction = (td + rng.normal(0, p.field_direction_noise, len(X))) % 360.0
    rad = np.radians(direction)
    return FieldPoints(np.column_stack([X, Y]), speed, direction, speed * np.sin(rad), speed * np.cos(rad),
                       ts, td, tu, tv, reach.depth(X, Y))
