"""Speed, memory and accuracy of every riverflow:estimatevelocity method, with peers.

    /usr/bin/python3 benchmarks/bench_velocity.py [--peers-python /tmp/vel-peers/bin/python] [--baseline REV]

One synthetic frame stack with exact truth (a texture advected by a smooth
channel profile, ``tests/velocity_fixtures.py``) is processed by each method
in its own process (so that its peak memory is its own), on this machine's
CPU. Peers, run on the same frames when ``--peers-python`` names a Python
that has them (a throwaway venv; they are never project dependencies):
OpenPIV (``openpiv.pyprocess.extended_search_area_piv``), FF-PIV (``ffpiv.piv``)
and pyorc's LSPIV (``pyorc.velocimetry.ffpiv.get_ffpiv`` with ensemble
correlation, the core of ``Frames.get_piv``). All are scored on the same
points: the centres of 32 px interrogation windows every 16 px, 32 px away
from the edges. Writes benchmarks/results/velocity.md.
"""

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import textwrap
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.append(os.path.join(REPO, "scripts"))  # package_link: this checkout as the package riverflow
SHAPE = (384, 512)
FRAMES = 61
STRIDE = 2
FPS = 25.0
RES = 0.01
PEAK, BASE, ANGLE = 2.0, 0.3, 20.0  # px per stack frame; x STRIDE = up to 4 px per stride


def _pkgroot():
    from package_link import package_root

    return package_root()


OURS = textwrap.dedent("""
    import json, resource, sys, time
    sys.path[:0] = [{root!r}, {tests!r}]
    from riverflow.engine.velocity.run import estimate_velocity
    import riverflow.models.flow_methods  # noqa: F401 (registers MF-RAFT and RAFT with the engine)
    from riverflow.engine.geotiff import read_velocity_raster
    import numpy as np, cv2, scipy.ndimage
    base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    t = time.perf_counter()
    r = estimate_velocity({stack!r}, {method!r}, {out!r}, frame_stride={stride}, model_path={model!r},
                          symmetries={passes!r}, sequence_length={sequence_length!r})
    sec = time.perf_counter() - t
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    vel = read_velocity_raster({out!r})
    np.save({npy!r}, np.stack([vel.u, vel.v]))
    print(json.dumps(dict(seconds=sec, peak_mib=peak / 1024, increment_mib=(peak - base) / 1024, windows=r.windows)))
""")

CORE = textwrap.dedent("""
    import json, resource, sys, time, warnings
    sys.path[:0] = [{root!r}]
    import numpy as np
    from riverflow.engine.velocity import lspiv
    try:  # the engine's median over windows (since 2026-12-22); NumPy's before
        from riverflow.engine.velocity.windows import nanmedian_over_windows as median_over_pairs
    except ImportError:
        median_over_pairs = lambda a: np.nanmedian(a, axis=0)  # noqa: E731
    # imports are not timed, as for the peers (OpenCV: the summed-area tables)
    import cv2, scipy.fft, scipy.ndimage  # noqa: F401
    frames = np.load({frames!r}).astype(np.float32)
    pairs = [(k, k + {stride}) for k in range(0, len(frames) - {stride}, {stride})]
    base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    t = time.perf_counter()
    if {ensemble!r}:
        # every pair in one call: the correlation planes summed over the pairs, one peak search
        dx, dy = lspiv.correlate_window(frames[[a for a, _ in pairs] + [pairs[-1][1]]])
    else:
        fields = np.stack([lspiv.correlate_window(frames[[a, b]]) for a, b in pairs])
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            dx, dy = median_over_pairs(fields[:, 0]), median_over_pairs(fields[:, 1])
    sec = time.perf_counter() - t
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    np.save({npy!r}, np.stack([dx, dy]))
    print(json.dumps(dict(seconds=sec, peak_mib=peak / 1024, increment_mib=(peak - base) / 1024, windows=len(pairs))))
""")

PEERS = textwrap.dedent("""
    import json, resource, sys, time, warnings
    warnings.simplefilter("ignore")
    import os; os.environ["TQDM_DISABLE"] = "1"
    import numpy as np
    frames = np.load({frames!r}).astype(np.float32)
    pairs = [(k, k + {stride}) for k in range(0, len(frames) - {stride}, {stride})]
    name = {name!r}
    if name == "OpenPIV":
        from openpiv import pyprocess
    elif name == "FF-PIV":
        import ffpiv
    else:
        import xarray as xr
        from ffpiv import window
        from pyorc.velocimetry import ffpiv as pyorc_ffpiv
    base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    t = time.perf_counter()
    if name == "OpenPIV":
        # 32 px windows in a 64 px search area, 50 % overlap (as ours: search margin 16)
        us, vs = [], []
        for a, b in pairs:
            u, v, s2n = pyprocess.extended_search_area_piv(frames[a], frames[b], window_size=32, overlap=48,
                                                           search_area_size=64, sig2noise_method="peak2peak")
            us.append(np.where(s2n > 1.2, u, np.nan)); vs.append(np.where(s2n > 1.2, v, np.nan))
        x, y = pyprocess.get_coordinates(frames.shape[1:], 64, 48)
        # openpiv 0.26 extended_search_area_piv: u right, v down, rows from the top (flipping happens later
        # in its pipeline, in transform_coordinates, which we do not call)
        dx, dy = np.nanmedian(us, axis=0), np.nanmedian(vs, axis=0)
        cx, cy = x[0], y[:, 0]
    elif name == "FF-PIV":
        us, vs = [], []
        for a, b in pairs:
            u, v = ffpiv.piv(frames[a], frames[b], window_size=(32, 32), overlap=(16, 16), engine="numba")
            us.append(u); vs.append(v)
        dx, dy = np.nanmedian(us, axis=0), np.nanmedian(vs, axis=0)
        from ffpiv import window
        cx, cy = window.get_rect_coordinates(frames.shape[1:], (32, 32), (16, 16))
    else:
        sub = frames[[p[0] for p in pairs] + [pairs[-1][1]]]
        da = xr.DataArray(sub, dims=("time", "y", "x"),
                          coords=dict(time=np.arange(len(sub)) * {dt}))
        cx, cy = window.get_rect_coordinates(sub.shape[1:], (32, 32), (16, 16), (32, 32))
        dts = xr.DataArray(np.full(len(sub), {dt}), dims=("time",))
        ds = pyorc_ffpiv.get_ffpiv(da, cy, cx, dts, (32, 32), (16, 16), (32, 32), 1.0, 1.0,
                                   engine="numba", ensemble_corr=True)
        dx = ds["v_x"].values * {dt}; dy = ds["v_y"].values * {dt}
        dx = dx.reshape(len(cy), len(cx)); dy = dy.reshape(len(cy), len(cx))
    sec = time.perf_counter() - t
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    print("shapes", np.shape(dx), len(cx), len(cy), np.nanmedian(dx), np.nanmedian(dy), file=sys.stderr)
    np.savez({out!r}, dx=dx, dy=dy, cx=np.asarray(cx, float), cy=np.asarray(cy, float))
    print(json.dumps(dict(seconds=sec, peak_mib=peak / 1024, increment_mib=(peak - base) / 1024, windows=len(pairs))))
""")


def score(dx, dy, cx, cy, truth_dx, truth_dy):
    """EPE (px per stride), EPE (m/s), MAPE (%) and coverage on the common scoring points."""
    h, w = SHAPE
    pr = np.arange(32, h - 32, 16) + 0.5
    pc = np.arange(32, w - 32, 16) + 0.5
    PR, PC = np.meshgrid(pr, pc, indexing="ij")
    if cx is None:  # dense raster
        ex, ey = dx[PR.astype(int), PC.astype(int)], dy[PR.astype(int), PC.astype(int)]
    else:  # nearest vector of a vector grid
        ic = np.abs(np.asarray(cx)[None, :] - PC.ravel()[:, None]).argmin(axis=1)
        ir = np.abs(np.asarray(cy)[None, :] - PR.ravel()[:, None]).argmin(axis=1)
        ex, ey = dx[ir, ic].reshape(PR.shape), dy[ir, ic].reshape(PR.shape)
    tx = truth_dx[PR.astype(int), PC.astype(int)] * STRIDE
    ty = truth_dy[PR.astype(int), PC.astype(int)] * STRIDE
    epe = np.hypot(ex - tx, ey - ty)
    ok = np.isfinite(epe)
    dt = STRIDE / FPS
    tspeed = np.hypot(tx, ty)
    mape = np.nanmean(np.abs(np.hypot(ex, ey) - tspeed) / tspeed) * 100
    return dict(epe_px=float(np.nanmean(epe)), epe_ms=float(np.nanmean(epe) * RES / dt), mape=float(mape),
                coverage=float(ok.mean() * 100))


def _model(path, work):
    """(weights path, note) for the network rows."""
    if path:
        return path, os.path.basename(path)
    try:
        from riverflow.models.inference import default_model_path

        bundled = default_model_path()
    except Exception as err:  # noqa: BLE001
        return None, f"models.inference unavailable: {err}"
    if bundled and os.path.isfile(bundled):
        return bundled, "bundled weights"
    import torch

    from riverflow.models.mfraft import build_mfraft
    from riverflow.models.weights import save_model

    torch.manual_seed(0)
    path = os.path.join(work, "untrained.safetensors")
    save_model(path, build_mfraft("small"), 10)
    return path, "UNTRAINED 'small' network (bundled weights absent): speed and memory only, accuracy meaningless"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--peers-python", help="Python of a throwaway venv with openpiv, ffpiv, pyopenrivercam")
    ap.add_argument("--methods", default="mf-raft,mf-raft/1,raft/1,lspiv,farneback,dis",
                    help="comma separated; a network as NAME/P runs P orientation-averaging passes (1, 4, 8) "
                         "instead of the default 4")
    ap.add_argument("--model", help="MF-RAFT weights (default: the bundled ones; if absent, an untrained "
                                    "'small' network, which times the network but says nothing of accuracy)")
    ap.add_argument("--output", default=os.path.join(HERE, "results", "velocity.md"))
    ap.add_argument("--baseline", metavar="REV",
                    help="also run the --baseline-methods of commit REV (git archive), each just before this "
                         "checkout's row, and the LSPIV correlation core of both: old and new in one run")
    ap.add_argument("--baseline-methods", default="lspiv")
    args = ap.parse_args()
    root = _pkgroot()
    baseline = None
    if args.baseline:
        from package_link import baseline_root

        baseline = baseline_root(args.baseline)
    tests = os.path.join(REPO, "tests")
    sys.path[:0] = [root, tests]
    from velocity_fixtures import moving_frames, shear_field, write_stack

    load_before = os.getloadavg()[0]
    work = tempfile.mkdtemp(prefix="bench-velocity-")
    dx, dy = shear_field(SHAPE, PEAK, BASE, ANGLE)
    frames = moving_frames(SHAPE, FRAMES, dx, dy)
    stack = os.path.join(work, "stack.tif")
    write_stack(stack, frames, res=RES, fps=FPS)
    np.save(os.path.join(work, "frames.npy"), np.clip(np.round(frames), 0, 255).astype(np.uint8))
    mpx = SHAPE[0] * SHAPE[1] / 1e6
    model, model_note = _model(args.model, work)
    rows = []
    runs = []
    specs = args.methods.split(",")
    for spec in specs:
        if baseline and spec in args.baseline_methods.split(","):
            runs.append((spec, baseline))
        runs.append((spec, None))
    for spec, before in runs:
        method, _, passes = spec.partition("/")
        sequence_length = None
        if method == "lspiv" and passes == "ensemble":
            # one window over the whole stack: its pairs correlated as one ensemble, as pyorc's
            sequence_length, passes = (FRAMES - 1) // STRIDE + 1, ""
            label = f"lspiv ensemble (SEQUENCE_LENGTH {sequence_length})"
        else:
            label = method if method not in ("mf-raft", "raft") else \
                f"{method} ({passes or 4} pass{'es' if (passes or '4') != '1' else ''})"
        if before:
            label += f" (before: {before[1]})"
        tag = f"{method}{passes}{sequence_length or ''}{'-before' if before else ''}"
        out, npy = os.path.join(work, f"{tag}.tif"), os.path.join(work, f"{tag}.npy")
        # RAFT (2 frames) with the bundled weights: the engine's own default, the two-frame baseline
        # (models/raft2_baseline.safetensors), not the MF-RAFT file fed pairwise
        weights = model if method == "mf-raft" or (method == "raft" and model_note != "bundled weights") else None
        code = OURS.format(root=before[0] if before else root, tests=tests, stack=stack, method=method, out=out,
                           npy=npy, stride=STRIDE,
                           model=weights,
                           passes=int(passes) if passes else None, sequence_length=sequence_length)
        proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
        if proc.returncode != 0:
            reason = (proc.stderr.strip().splitlines() or ["failed"])[-1][:120]
            rows.append((f"RiverFlow {label}", None, None, reason))
            continue
        stats = json.loads(proc.stdout.strip().splitlines()[-1])
        uv = np.load(npy)
        dt = STRIDE / FPS
        pdx, pdy = uv[0] * dt / RES, -uv[1] * dt / RES
        rows.append((f"RiverFlow {label}", stats, score(pdx, pdy, None, None, dx, dy),
                     (model_note if method == "mf-raft" else "bundled two-frame baseline"
                      if model_note == "bundled weights" else model_note) if method in ("mf-raft", "raft") else ""))
    cores = [(False, before) for before in ([baseline] if baseline else []) + [None]] if "lspiv" in specs else []
    if "lspiv/ensemble" in specs:
        cores.append((True, None))
    for ensemble, before in cores:
        # the correlation alone, as the peers are timed: in-memory frame pairs, no pre-processing, no files
        npy = os.path.join(work, f"core{'-ensemble' if ensemble else ''}{'-before' if before else ''}.npy")
        code = CORE.format(root=before[0] if before else root, frames=os.path.join(work, "frames.npy"),
                           stride=STRIDE, npy=npy, ensemble=ensemble)
        proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
        name = "RiverFlow lspiv " + ("ensemble core" if ensemble else "core") + \
            (f" (before: {before[1]})" if before else "")
        note = ("lspiv.correlate_window on all the pairs at once (planes summed, one peak search), in memory, "
                "as pyorc's ensemble" if ensemble else
                "lspiv.correlate_window per pair + median over pairs, in memory, as the peers")
        if proc.returncode != 0:
            rows.append((name, None, None, (proc.stderr.strip().splitlines() or ["failed"])[-1][:120]))
            continue
        core = np.load(npy)
        rows.append((name, json.loads(proc.stdout.strip().splitlines()[-1]),
                     score(core[0], core[1], None, None, dx, dy), note))
    if args.peers_python:
        for name in ("OpenPIV", "FF-PIV", "pyorc (ffpiv ensemble)"):
            out = os.path.join(work, f"peer-{len(rows)}.npz")
            code = PEERS.format(frames=os.path.join(work, "frames.npy"), stride=STRIDE, name=name, out=out,
                                dt=STRIDE / FPS)
            proc = subprocess.run([args.peers_python, "-c", code], capture_output=True, text=True)
            if proc.returncode != 0:
                rows.append((name, None, None, (proc.stderr.strip().splitlines() or ["failed"])[-1][:120]))
                continue
            stats = json.loads(proc.stdout.strip().splitlines()[-1])
            print(name, proc.stderr.strip().splitlines()[-1:], file=sys.stderr)
            r = np.load(out)
            rows.append((name, stats, score(r["dx"], r["dy"], r["cx"], r["cy"], dx, dy), ""))

    peers = "not run (no --peers-python)"
    if args.peers_python:
        code = ("import importlib.metadata as m; print(', '.join(f'{p} {m.version(p)}' for p in "
                "('openpiv', 'ffpiv', 'pyopenrivercam')))")
        peers = subprocess.run([args.peers_python, "-c", code], capture_output=True, text=True).stdout.strip() \
            or "versions unknown"
    lines = [
        "# Velocity methods: speed, memory, accuracy (CPU)",
        "",
        f"Command: `OMP_NUM_THREADS=2 /usr/bin/python3 benchmarks/bench_velocity.py"
        f"{' --peers-python ' + args.peers_python if args.peers_python else ''}"
        f"{' --baseline ' + args.baseline if args.baseline else ''}"
        f"{' --methods ' + args.methods if args.methods != ap.get_default('methods') else ''}`  ",
        f"Load average {load_before:.1f} before, {os.getloadavg()[0]:.1f} after the run "
        f"({time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}).  ",
        f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPU cores (shared), no GPU; "
        f"Python {platform.python_version()}.  ",
        f"Stack: {SHAPE[1]} x {SHAPE[0]} px ({mpx:.3f} Mpx), {FRAMES} frames, stride {STRIDE}, {FPS:g} fps, "
        f"{RES} m/px; truth: channel profile {BASE}..{PEAK} px/frame at {ANGLE:g} deg "
        f"({BASE * STRIDE:.1f}..{PEAK * STRIDE:.1f} px per stride, "
        f"{BASE * STRIDE * RES / (STRIDE / FPS):.3f}..{PEAK * STRIDE * RES / (STRIDE / FPS):.3f} m/s).  ",
        "RiverFlow methods run with their defaults (SUBTRACT_BACKGROUND auto: temporal median for the classical "
        "methods, none for the networks; contrast normalisation; auto tiles: 512 px classical, the model's "
        "size for the networks; sequence length 2 for the classical methods; the networks averaged over 4 "
        "mirror images unless the row says 1 pass); peers with 32 px windows, "
        "50 % overlap, per frame pair at the same stride, median over pairs (pyorc: ensemble correlation).  ",
        "Scored on the same points (32 px window centres every 16 px, 32 px from the edges): mean end-point error "
        "in px per stride and in m/s (EPE_phys, Eq. 10), MAPE of the speed, share of points with a value.  ",
        "Mpx/s = stack area / wall time for the whole stack (all windows); peak = peak resident memory of the "
        "process, increment = above the process after its imports. The machine is shared with other jobs: "
        "timings vary by up to about a factor 2 between runs; compare rows of one run.  ",
        f"Peers (pip, throwaway venv `{args.peers_python or '-'}`, not project dependencies): {peers}.",
        "",
        "| method | windows | seconds | Mpx/s | peak MiB | increment MiB | EPE px | EPE_phys m/s | MAPE % | "
        "coverage % | note |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|",
    ]
    for name, stats, sc, note in rows:
        if stats is None:
            lines.append(f"| {name} | | | | | | | | | | not run: {note} |")
            continue
        lines.append(f"| {name} | {stats['windows']} | {stats['seconds']:.2f} | {mpx / stats['seconds']:.3f} | "
                     f"{stats['peak_mib']:.0f} | {stats['increment_mib']:.0f} | {sc['epe_px']:.3f} | "
                     f"{sc['epe_ms']:.4f} | {sc['mape']:.1f} | {sc['coverage']:.0f} | {note} |")
    os.makedirs(os.path.dirname(args.output), exist_ok=True)
    with open(args.output, "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
