"""Classical dense optical flow (OpenCV): Farneback and DIS.

Each frame pair of a window (frames ``k`` and ``k+1``, one stride apart) gives
a field; the window's field is their mean, as MF-RAFT's is one field per
window (paper Eq. 2).
"""

import numpy as np

#: Farneback polynomial expansion: pyramid scale, levels, window, iterations, poly_n, poly_sigma.
#: Large windows (21 px) and 5 levels suit river surfaces: smooth fields, displacements up to ~20 px.
FARNEBACK = dict(pyr_scale=0.5, levels=5, winsize=21, iterations=5, poly_n=7, poly_sigma=1.5, flags=0)


def _pairs(frames):
    frames = np.clip(np.asarray(frames, dtype=np.float32), 0, 255).round().astype(np.uint8)
    return [(frames[k], frames[k + 1]) for k in range(len(frames) - 1)]


def farneback_window(frames, params=None):
    """Mean Farneback flow (2, h, w) over the pairs of a window of frames (N, h, w), px per step."""
    import cv2

    p = dict(FARNEBACK, **(params or {}))
    acc = None
    pairs = _pairs(frames)
    for prev, nxt in pairs:
        flow = cv2.calcOpticalFlowFarneback(prev, nxt, None, p["pyr_scale"], p["levels"], p["winsize"],
                                            p["iterations"], p["poly_n"], p["poly_sigma"], p["flags"])
        acc = flow if acc is None else acc + flow
    return np.moveaxis(acc / len(pairs), -1, 0).astype(np.float32)


def dis_window(frames, preset="medium"):
    """Mean DIS flow (Kroeger et al. 2016), OpenCV preset MEDIUM by default."""
    import cv2

    presets = {"ultrafast": cv2.DISOPTICAL_FLOW_PRESET_ULTRAFAST, "fast": cv2.DISOPTICAL_FLOW_PRESET_FAST,
               "medium": cv2.DISOPTICAL_FLOW_PRESET_MEDIUM}
    dis = cv2.DISOpticalFlow_create(presets[preset])
    acc = None
    pairs = _pairs(frames)
    for prev, nxt in pairs:
        flow = dis.calc(prev, nxt, None)
        acc = flow if acc is None else acc + flow
    return np.moveaxis(acc / len(pairs), -1, 0).astype(np.float32)
