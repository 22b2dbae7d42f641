"""Pixels per frame stride and metres per second: the paper's Eq. 10 (Eq. 3, 7), written once.

A displacement of ``d`` px between frames ``dT`` seconds apart on a raster of ``R`` m/px is a speed of
``d R / dT`` m/s. Vectors follow INTERFACE.md's signs: image ``dx`` grows right = east (``u``), image
``dy`` grows down, so north-up ``v = -dy R / dT``.

Velocity estimation (px -> m/s), patch extraction (FEM m/s -> px targets) and the validation
metrics (EPE_phys) all convert through here.
"""

import numpy as np


def pixels_to_ms(pixels, resolution, dt):
    """Eq. 10: a length in px per stride (a displacement, an endpoint error, a spread) -> m/s."""
    return np.asarray(pixels, dtype=np.float64) * (float(resolution) / float(dt))


def ms_to_pixels(speed, resolution, dt):
    """The inverse of Eq. 10: m/s -> px per stride."""
    return np.asarray(speed, dtype=np.float64) * (float(dt) / float(resolution))


def pixels_to_velocity(dx, dy, resolution, dt):
    """Image displacement (dx right, dy down; px per stride) -> (u east, v north) in m/s."""
    scale = float(resolution) / float(dt)
    return np.asarray(dx) * scale, -np.asarray(dy) * scale


def velocity_to_pixels(u, v, resolution, dt):
    """(u east, v north) in m/s -> image displacement (dx right, dy down) in px per stride."""
    scale = float(dt) / float(resolution)
    return np.asarray(u) * scale, -np.asarray(v) * scale
