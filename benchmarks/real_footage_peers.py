"""Peer LSPIV tools on a frame stack, run inside a throwaway venv (called by bench_real_footage.py).

    PEER_PYTHON benchmarks/real_footage_peers.py FRAMES.npy STRIDE OUT_DIR

Never imported by the plugin, and the peers are never project dependencies: this
file runs in the Python of a venv that has them (``pip install openpiv ffpiv
pyopenrivercam pyfftw`` and ``pip install --no-deps river-cli``; see
benchmarks/README.md). ``FRAMES.npy`` holds the georeferenced stack (frames,
rows, columns; rows from the top, north up). Every peer gets the pairs
(k, k + STRIDE) for k = 0, STRIDE, 2 STRIDE, ... and writes ``OUT_DIR/<peer>.npz``
with ``dx``, ``dy`` (px per stride, x right, y down) on the grid of window
centres ``cx`` (columns) and ``cy`` (rows), and the wall time. The settings are
each tool's own typical ones at the window size the plugin's LSPIV uses (32 px):

* OpenPIV 0.26 ``extended_search_area_piv``: 32 px windows in a 64 px search area (overlap 48 of the search area:
  a 16 px step), peak-to-peak signal-to-noise above 1.2, median over the pairs;
* pyorc (``pyorc.velocimetry.ffpiv.get_ffpiv``, the core of ``Frames.get_piv``), after
  ``Frames.normalize`` as in pyorc's examples: 32 px windows, 16 px overlap, ensemble correlation over
  all pairs;
* RIVeR (``river.core.piv_fftmulti``, its PIVlab-derived multipass FFT
  correlation, with its CLAHE pre-filter, clip limit 5, and its own outlier
  filters and smoothing): 64 px first pass, 32 px second pass, 16 px step,
  median over the pairs.

A peer that fails to import is skipped with a line on stderr.
"""

import json
import os
import sys
import time
import warnings

import numpy as np


def openpiv_pairs(frames, pairs):
    from openpiv import pyprocess

    us, vs = [], []
    for a, b in pairs:
        u, v, s2n = pyprocess.extended_search_area_piv(frames[a], frames[b], window_size=32, overlap=48,
                                                       search_area_size=64, sig2noise_method="peak2peak")
        us.append(np.where(s2n > 1.2, u, np.nan))
        vs.append(np.where(s2n > 1.2, v, np.nan))
    x, y = pyprocess.get_coordinates(frames.shape[1:], 64, 48)
    # 0.26: u right and v down in rows from the top until transform_coordinates, which is not called
    return np.nanmedian(us, axis=0), np.nanmedian(vs, axis=0), x[0], y[:, 0]


def pyorc_ensemble(frames, pairs, dt=1.0):
    import pyorc  # noqa: F401 (registers the ``frames`` accessor)
    import xarray as xr
    from ffpiv import window
    from pyorc.velocimetry import ffpiv as pyorc_ffpiv

    # pyorc's own pre-processing of its examples: Frames.normalize (the temporal mean of 15 sampled
    # frames removed, rescaled to 0-255); without it the static bed's zero-displacement peak dominates
    # the ensemble correlation
    everything = xr.DataArray(frames, dims=("time", "y", "x"), coords=dict(time=np.arange(len(frames)) * dt))
    normalised = everything.frames.normalize(samples=15).values.astype(np.float32)
    sub = normalised[[p[0] for p in pairs] + [pairs[-1][1]]]
    da = xr.DataArray(sub, dims=("time", "y", "x"), coords=dict(time=np.arange(len(sub)) * dt))
    cx, cy = window.get_rect_coordinates(sub.shape[1:], (32, 32), (16, 16), (32, 32))
    dts = xr.DataArray(np.full(len(sub), dt), dims=("time",))
    ds = pyorc_ffpiv.get_ffpiv(da, cy, cx, dts, (32, 32), (16, 16), (32, 32), 1.0, 1.0, engine="numba",
                               ensemble_corr=True)
    dx = (ds["v_x"].values * dt).reshape(len(cy), len(cx))
    dy = (ds["v_y"].values * dt).reshape(len(cy), len(cx))
    return dx, dy, np.asarray(cx, float), np.asarray(cy, float)


def river_multipass(frames, pairs):
    import cv2
    from river.core.piv_fftmulti import piv_fftmulti

    clahe = cv2.createCLAHE(clipLimit=5, tileGridSize=(8, 8))
    h, w = frames.shape[1:]
    mask = np.ones((h, w), np.uint8)
    us, vs, xt, yt = [], [], None, None
    for a, b in pairs:
        im1 = clahe.apply(np.clip(frames[a], 0, 255).astype(np.uint8))
        im2 = clahe.apply(np.clip(frames[b], 0, 255).astype(np.uint8))
        xt, yt, u, v, _, _ = piv_fftmulti(im1, im2, mask=mask, bbox=[0, 0, w, h], interrogation_area_1=64,
                                          interrogation_area_2=32, step=16)
        us.append(np.asarray(u, float))
        vs.append(np.asarray(v, float))
    return np.nanmedian(us, axis=0), np.nanmedian(vs, axis=0), np.asarray(xt, float)[0], np.asarray(yt, float)[:, 0]


PEERS = {"OpenPIV": openpiv_pairs, "pyorc": pyorc_ensemble, "RIVeR": river_multipass}


def main(argv):
    frames_path, stride, out_dir = argv[0], int(argv[1]), argv[2]
    warnings.simplefilter("ignore")
    os.environ["TQDM_DISABLE"] = "1"
    frames = np.load(frames_path).astype(np.float32)
    pairs = [(k, k + stride) for k in range(0, len(frames) - stride, stride)]
    for name, fn in PEERS.items():
        try:
            began = time.perf_counter()
            dx, dy, cx, cy = fn(frames, pairs)
        except ImportError as exc:
            print(f"{name}: not installed ({exc}); skipped", file=sys.stderr)
            continue
        seconds = time.perf_counter() - began
        np.savez(os.path.join(out_dir, f"{name}.npz"), dx=dx, dy=dy, cx=cx, cy=cy, seconds=seconds,
                 pairs=len(pairs))
        print(json.dumps({"peer": name, "seconds": seconds, "grid": list(np.shape(dx))}), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
