"""One precomputed remap from ortho cells to DISTORTED source pixels.

Every cell centre of the north-up ortho grid is put on the water plane,
projected through the fitted geometry and then through the lens model, so
undistortion and rectification happen in a single ``cv2.remap`` (one
interpolation, paper sec. 2.4: each pixel a fixed ground location,
1 px = C m). The map is computed once per video; per frame only the remap
(or, with stabilisation, the composition with that frame's registration)
runs.
"""

import dataclasses

import numpy as np

from ..errors import RiverFlowError

#: map value of cells outside the view: far outside any frame, still inside
#: the int16 range of OpenCV's fixed-point maps
OUTSIDE = -16000.0
#: spacing (cells) of the nodes on which a registration is composed with the map
NODE_STEP = 16


@dataclasses.dataclass
class OrthoMap:
    grid: object
    #: (h, w, 2) float32 source (col, row) of each ortho cell; OUTSIDE where not seen
    xy: np.ndarray
    #: (h, w) bool, the cell is seen in the (unjittered) frame
    valid: np.ndarray
    source_width: int
    source_height: int

    #: (nh, nw, 2) float64 unmasked source pixels at every NODE_STEP-th cell (for registration)
    nodes: np.ndarray = None

    def __post_init__(self):
        import cv2

        self._fixed = cv2.convertMaps(self.xy, None, cv2.CV_16SC2)
        self._invalid_flat = np.flatnonzero(~self.valid.ravel())
        h, w = self.valid.shape
        cols, rows = np.meshgrid(np.arange(w, dtype=np.float32) / NODE_STEP, np.arange(h, dtype=np.float32) / NODE_STEP)
        self._node_maps = cv2.convertMaps(cols, rows, cv2.CV_32FC2)[0]

    @property
    def valid_fraction(self):
        return float(self.valid.mean())

    def rectify(self, frame, registration=None):
        """Ortho image of ``frame``; ``registration``: 3x3 map from frame-0 pixels to this frame's pixels."""
        import cv2

        m1, m2 = self._fixed if registration is None else self.registered_maps(registration)
        # 0 is the stack's nodata (cells the camera does not see): lift black pixels of the
        # picture to 1 so that only cells outside the view read 0.
        frame = np.maximum(frame, 1)
        return cv2.remap(frame, m1, m2, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=0)

    def rectify_planes(self, frame, registration=None):
        """Ortho image of a BGR ``frame`` as three contiguous planes in RGB order (the stack's band order).

        The same pixels as ``rectify(frame)[..., ::-1]``. One remap of the three-channel frame, then
        the split: a remap's cost is mostly reading the map and weighing each output cell, paid once
        for all channels (20 ms against 3 x 17 ms for the planes one by one, 1080p to 2000 x 1500 px;
        benchmarks/results/georeference.md), and the split gives the writer contiguous planes.
        """
        import cv2

        m1, m2 = self._fixed if registration is None else self.registered_maps(registration)
        frame = cv2.max(frame, (1, 1, 1, 0))  # 0 stays the nodata of cells outside the view (see rectify)
        ortho = cv2.remap(frame, m1, m2, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=0)
        return list(reversed(cv2.split(ortho)))

    def registered_maps(self, registration):
        """Fixed-point maps for a frame whose pixels are ``registration`` (3x3) of frame 0's.

        The map is composed, not the image warped twice: the displacement
        ``H(p) - p`` is smooth, so it is evaluated on nodes every NODE_STEP
        cells and interpolated bilinearly (error ~1e-4 px for camera jitter),
        which is ~10x cheaper than transforming every cell.
        """
        import cv2

        nodes = self.nodes
        moved = cv2.perspectiveTransform(nodes.reshape(-1, 1, 2), np.asarray(registration, np.float64))
        delta = (moved.reshape(nodes.shape) - nodes).astype(np.float32)
        if np.abs(delta).max() < 1.0 / 64:  # below the 1/32 px resolution of the fixed-point map
            return self._fixed
        full = cv2.remap(delta, self._node_maps, None, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
        full += self.xy
        full.reshape(-1, 2)[self._invalid_flat] = OUTSIDE
        return cv2.convertMaps(full, None, cv2.CV_16SC2)

    def footprint(self, tolerance_px=1.0):
        """Polygon (n, 2) of map coordinates around the largest seen area of the grid."""
        import cv2

        mask = self.valid.astype(np.uint8)
        contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        if not contours:
            return np.zeros((0, 2))
        c = max(contours, key=cv2.contourArea)
        c = cv2.approxPolyDP(c, tolerance_px, True).reshape(-1, 2).astype(np.float64)
        # contour points are boundary cell indices: use their centres
        x, y = self.grid.pixel_to_map(c[:, 0] + 0.5, c[:, 1] + 0.5)
        return np.column_stack([x, y])


def build_ortho_map(geometry, grid, progress=None, rows_per_block=256, keep=None):
    """The remap of ``grid`` (cells on the water plane) into the distorted frame of ``geometry``.

    ``keep``: optional (h, w) bool, cells to rectify (an area of interest); the others are
    nodata like cells outside the view.
    """
    W, H = geometry.width, geometry.height
    xy = np.empty((grid.height, grid.width, 2), dtype=np.float32)
    valid = np.zeros(grid.shape, dtype=bool)
    xs = grid.x0 + (np.arange(grid.width) + 0.5) * grid.res
    for r0 in range(0, grid.height, rows_per_block):
        r1 = min(grid.height, r0 + rows_per_block)
        ys = grid.y0 - (np.arange(r0, r1) + 0.5) * grid.res
        X, Y = np.meshgrid(xs, ys)
        c, r, ok = geometry.world_to_pixel(X, Y)
        # bilinear interpolation needs both neighbours inside the frame
        ok &= (c >= 0) & (c <= W - 1) & (r >= 0) & (r <= H - 1)
        if keep is not None:
            ok &= keep[r0:r1]
        xy[r0:r1, :, 0] = np.where(ok, c, OUTSIDE)
        xy[r0:r1, :, 1] = np.where(ok, r, OUTSIDE)
        valid[r0:r1] = ok
        if progress is not None:
            progress.update(r1 / grid.height)
    if not valid.any():
        raise RiverFlowError(
            "No cell of the ortho extent is seen by the camera. Check EXTENT and AOI (they must overlap the "
            "GCPs' area), WATER_LEVEL and the CRS of the GCPs.")
    # unmasked projection on the registration nodes (covering the grid's last row / column)
    nc = np.arange(0, (grid.width - 1) // NODE_STEP + 2) * NODE_STEP
    nr = np.arange(0, (grid.height - 1) // NODE_STEP + 2) * NODE_STEP
    NX, NY = np.meshgrid(grid.x0 + (nc + 0.5) * grid.res, grid.y0 - (nr + 0.5) * grid.res)
    c, r, _ = geometry.world_to_pixel(NX, NY)
    nodes = np.clip(np.nan_to_num(np.dstack([c, r])), -1e5, 1e5)
    return OrthoMap(grid, xy, valid, W, H, nodes)
