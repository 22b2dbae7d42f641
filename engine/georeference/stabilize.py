"""Remove camera jitter: register every frame to the first one on features that do not move.

Corners are taken once in the first frame outside the water (a mask of
stable image areas: the banks), tracked into each frame by pyramidal
Lucas-Kanade with a forward-backward check, and a homography (frame-0
pixels -> frame-k pixels) is fitted by RANSAC and refined on its inliers.
Water texture that drifts with the flow fails the forward-backward check or
the consensus. A frame whose registration is not trustworthy is reported
(``None``), never warped silently.
"""

import dataclasses

import numpy as np

from ..errors import RiverFlowError

MIN_FEATURES = 20


@dataclasses.dataclass
class Registration:
    #: 3x3 frame-0 pixels -> frame-k pixels, or None when registration failed
    matrix: object
    inliers: int
    tracked: int
    rms_px: float
    reason: str = ""


class FrameRegistration:
    """Registration of frames to a reference (the first frame of the stack)."""

    # 400 corners in 15 px windows: ~3x cheaper than 800 in 21 px at the same
    # accuracy (~0.05 px on a 1080p frame, benchmarks/results/georeference.md).
    def __init__(self, reference_gray, stable_mask=None, max_features=400, ransac_px=1.0,
                 min_inlier_fraction=0.3, window=15, levels=3):
        import cv2

        self.window = (window, window)
        self.levels = levels
        self.ransac_px = ransac_px
        self.min_inlier_fraction = min_inlier_fraction
        mask = None if stable_mask is None else stable_mask.astype(np.uint8) * 255
        h, w = reference_gray.shape
        min_distance = max(5, int(np.sqrt(h * w / max_features) / 2))
        pts = cv2.goodFeaturesToTrack(reference_gray, max_features, 0.01, min_distance, mask=mask, blockSize=7)
        n = 0 if pts is None else len(pts)
        if n < MIN_FEATURES:
            raise RiverFlowError(
                f"Only {n} trackable features outside the water in the first frame (need {MIN_FEATURES}) "
                "for stabilisation. Make the water mask smaller so that textured banks remain, or set "
                "STABILIZE to false for a steady camera.")
        self.points = cv2.cornerSubPix(reference_gray, pts.astype(np.float32), (5, 5), (-1, -1),
                                       (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 30, 0.01))
        # (OpenCV's Python binding cannot take prebuilt pyramids: LK builds them per call.)
        self._reference = reference_gray
        self._last = np.eye(3)

    @property
    def last_matrix(self):
        """The latest successful registration (identity before the first)."""
        return self._last

    def register(self, gray):
        import cv2

        guess = cv2.perspectiveTransform(self.points, self._last).astype(np.float32)
        criteria = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 40, 0.005)
        p1, st, _ = cv2.calcOpticalFlowPyrLK(self._reference, gray, self.points, guess.copy(),
                                             winSize=self.window, maxLevel=self.levels, criteria=criteria,
                                             flags=cv2.OPTFLOW_USE_INITIAL_FLOW)
        p0b, st_b, _ = cv2.calcOpticalFlowPyrLK(gray, self._reference, p1, self.points.copy(),
                                                winSize=self.window, maxLevel=self.levels, criteria=criteria,
                                                flags=cv2.OPTFLOW_USE_INITIAL_FLOW)
        fb = np.linalg.norm((p0b - self.points).reshape(-1, 2), axis=1)
        good = (st.ravel() == 1) & (st_b.ravel() == 1) & (fb < 0.5)
        n = int(good.sum())
        if n < MIN_FEATURES:
            return Registration(None, 0, n, float("nan"), f"only {n} stable features tracked")
        src = self.points[good].reshape(-1, 2).astype(np.float64)
        dst = p1[good].reshape(-1, 2).astype(np.float64)
        H, inl = cv2.findHomography(src, dst, cv2.RANSAC, self.ransac_px, maxIters=2000, confidence=0.999)
        if H is None:
            return Registration(None, 0, n, float("nan"), "no consistent motion of the stable features")
        inl = inl.ravel().astype(bool)
        k = int(inl.sum())
        if k < MIN_FEATURES or k < self.min_inlier_fraction * n:
            return Registration(None, k, n, float("nan"), f"only {k} of {n} features agree on one motion")
        H, _ = cv2.findHomography(src[inl], dst[inl], 0)
        proj = cv2.perspectiveTransform(src[inl].reshape(-1, 1, 2), H).reshape(-1, 2)
        rms = float(np.sqrt(np.mean(np.sum((proj - dst[inl]) ** 2, axis=1))))
        self._last = H
        return Registration(H, k, n, rms)


def stable_mask_from_polygons(geometry, polygons, margin_px=15):
    """Image mask (True = usable for stabilisation) outside the given water polygons (map coordinates).

    Polygon edges are densified before projection so that lens distortion
    bends them as it bends the image; a margin keeps features off the shore line.
    """
    import cv2

    mask = np.full((geometry.height, geometry.width), 255, dtype=np.uint8)
    for ring in polygons:
        ring = np.asarray(ring, dtype=np.float64)
        if len(ring) < 3:
            continue
        dense = []
        for a, b in zip(ring, np.roll(ring, -1, axis=0)):
            t = np.linspace(0, 1, 50, endpoint=False)[:, None]
            dense.append(a + t * (b - a))
        dense = np.concatenate(dense)
        c, r, ok = geometry.world_to_pixel(dense[:, 0], dense[:, 1])
        if not ok.any():
            continue
        # Beyond the horizon / lens zone: clamp far out so the fill still covers the visible part.
        c = np.clip(np.where(ok, c, np.nan), -1e4, 1e4)
        r = np.clip(np.where(ok, r, np.nan), -1e4, 1e4)
        keep = np.isfinite(c)
        pts = np.round(np.column_stack([c[keep], r[keep]])).astype(np.int32)
        cv2.fillPoly(mask, [pts], 0)
    if margin_px > 0:
        mask = cv2.erode(mask, np.ones((2 * margin_px + 1, 2 * margin_px + 1), np.uint8))
    return mask > 0
