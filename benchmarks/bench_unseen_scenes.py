"""Velocity on synthetic scenes of kinds the plugin's own generator does not make (exact truth).

One command (QGIS not needed)::

    OMP_NUM_THREADS=2 /usr/bin/python3 benchmarks/bench_unseen_scenes.py [--kinds foam,boils] [--speeds 0.8,2]

Every other accuracy table of the plugin is drawn from ``engine.synthetic``, the generator the
networks were trained on, so it cannot tell a method that measures motion from one that learned
the generator's look. The scenes here are rendered by this file alone, with its own surface
textures (foam streaks, low-contrast boils, dense seeding, coarse floating debris), its own
static distractors (a sky-reflection gradient, a glare patch, noise, gravel banks), a texture
that decorrelates in time, and a flow that the renderer advects EXACTLY: a parallel shear flow
``u(n)`` across a straight channel at an angle to the image axes, so a surface point at
cross-channel position ``n`` travels ``u(n) t`` along the channel, evaluated per sub-sample
(3 x 3 per pixel, box-averaged as a camera integrates) from a finely sampled texture with cubic
splines. The truth raster is that ``u(n)``.

The stack (nadir, north-up, known GSD; no georeferencing, which has its own benchmark) goes through
``engine.velocity.run.estimate_velocity`` with the toolbox's defaults (FRAME_STRIDE auto, background
auto, adaptation auto, 4 orientation passes, every window; the consensus check off, as it changes no
speed) and the water polygon as MASK; scored
over the water cells against the truth: EPE_phys (m/s) and the along-flow speed ratio (median over
the faster 70 % of the cells, the held-out table's definition). Writes
``benchmarks/results/unseen_scenes.md``; stacks and outputs under ``benchmarks/_work/unseen/``, the
outputs keyed by scene, row label and (networks) the weights' digest: delete them after changing the
engine.
"""

import argparse
import math
import os
import platform
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, HERE)
from bench_velocity import _pkgroot  # noqa: E402  (a folder whose ``riverflow`` links to this plugin)
from markdown_results import write_keeping_reading  # noqa: E402

sys.path.insert(0, _pkgroot())

WORK = os.path.join(REPO, "benchmarks", "_work", "unseen")
RESULT = os.path.join(REPO, "benchmarks", "results", "unseen_scenes.md")
KINDS = ("foam", "boils", "seeding", "debris")
SPEEDS = (0.8, 2.0, 3.5)
#: label -> (engine method, extra options); everything else the toolbox's defaults
METHODS = {
    "MF-RAFT": ("mf-raft", {}),
    # NETWORK_SCALE 1.5 whatever the texture: the bundled weights' auto until the grain rule of 2026-12-22
    "MF-RAFT (scale 1.5)": ("mf-raft", {"network_scale": 1.5}),
    # NETWORK_SCALE 1 given: auto then adapts the weights where the pattern travels 16 px or more (every
    # scene here), as before NETWORK_SCALE existed; and the same without adaptation
    "MF-RAFT (scale 1)": ("mf-raft", {"network_scale": 1.0}),
    "MF-RAFT (scale 1 unadapted)": ("mf-raft", {"network_scale": 1.0, "adaptation_steps": 0}),
    # the default scale with 60 adaptation steps forced (auto declines for the bundled weights); not in the
    # default --methods
    "MF-RAFT (adapted 60 steps)": ("mf-raft", {"adaptation_steps": 60}),
    "DIS": ("dis", {}),
    "Farneback": ("farneback", {}),
    "LSPIV": ("lspiv", {}),
}
#: sub-samples per pixel side (the camera's box integration) and texture samples per pixel
SUPERSAMPLE = 3
TEXTURE_DENSITY = 2


def log(msg):
    print(time.strftime("%H:%M:%S", time.gmtime()), msg, flush=True)


# --------------------------------------------------------------------------
# Scene
# --------------------------------------------------------------------------

class Scene:
    """One straight channel; ``theta`` the downstream direction in degrees counter-clockwise from east."""

    def __init__(self, kind, umax, seed, width=448, height=320, gsd=0.04, fps=30.0, seconds=1.4,
                 theta=None, channel_fraction=0.62):
        self.kind, self.umax, self.seed = kind, float(umax), int(seed)
        self.width, self.height, self.gsd, self.fps = width, height, gsd, fps
        self.frames = int(round(seconds * fps))
        rng = np.random.default_rng(seed)
        self.theta = float(rng.uniform(-40, 40) if theta is None else theta)
        #: px from the centre line to either bank
        self.half_width = 0.5 * channel_fraction * height
        self.rng = rng

    # image (col x, row y) <-> channel (s along, n across), both in px, centred on the frame
    def to_channel(self, x, y):
        c, s = math.cos(math.radians(self.theta)), math.sin(math.radians(self.theta))
        dx, dy = x - 0.5 * self.width, -(y - 0.5 * self.height)  # dy: up = north
        return dx * c + dy * s, -dx * s + dy * c

    def profile(self, n):
        """Surface speed (px per second) across the channel: 0 at the banks, umax in the middle."""
        r = np.clip(np.abs(n) / self.half_width, 0.0, 1.0)
        return (self.umax / self.gsd) * np.sqrt(np.clip(1.0 - r ** 4, 0.0, None))

    def truth(self):
        """(u east, v north, water) on the pixel grid, m/s."""
        y, x = np.mgrid[0:self.height, 0:self.width] + 0.5
        _, n = self.to_channel(x, y)
        speed = self.profile(n) * self.gsd
        c, s = math.cos(math.radians(self.theta)), math.sin(math.radians(self.theta))
        water = np.abs(n) < self.half_width
        return np.where(water, speed * c, np.nan), np.where(water, speed * s, np.nan), water


def _blobs(rng, shape, count, sigma_s, sigma_n, amplitude):
    """Sum of Gaussian blobs (elongated along the first axis: s) on a canvas of ``shape`` (n rows, s cols)."""
    canvas = np.zeros(shape, np.float32)
    rows, cols = shape
    for _ in range(count):
        ss = rng.uniform(*sigma_s) * TEXTURE_DENSITY
        sn = rng.uniform(*sigma_n) * TEXTURE_DENSITY
        r0, c0 = rng.uniform(0, rows), rng.uniform(0, cols)
        hr, hc = int(3 * sn) + 1, int(3 * ss) + 1
        r_lo, r_hi = max(0, int(r0) - hr), min(rows, int(r0) + hr + 1)
        c_lo, c_hi = max(0, int(c0) - hc), min(cols, int(c0) + hc + 1)
        if r_lo >= r_hi or c_lo >= c_hi:
            continue
        rr = np.arange(r_lo, r_hi)[:, None] - r0
        cc = np.arange(c_lo, c_hi)[None, :] - c0
        canvas[r_lo:r_hi, c_lo:c_hi] += rng.uniform(*amplitude) * np.exp(
            -0.5 * ((rr / sn) ** 2 + (cc / ss) ** 2)).astype(np.float32)
    return canvas


def _band_noise(rng, shape, wavelength, density=TEXTURE_DENSITY):
    """Gaussian noise band-passed around ``wavelength`` image px on a canvas of ``density`` samples per image
    px, unit variance."""
    white = rng.standard_normal(shape)
    fy = np.fft.fftfreq(shape[0])[:, None] * density  # cycles per image px
    fx = np.fft.rfftfreq(shape[1])[None, :] * density
    f = np.hypot(fy, fx)
    f0 = 1.0 / wavelength
    gain = np.exp(-0.5 * (np.log(np.maximum(f, 1e-9) / f0) / 0.5) ** 2)
    out = np.fft.irfft2(np.fft.rfft2(white) * gain, s=shape)
    return (out / (out.std() + 1e-12)).astype(np.float32)


def surface_texture(kind, rng, shape):
    """One realisation of a water surface texture of ``kind`` in [0, 1]-ish units (channel coords)."""
    area = shape[0] * shape[1] / TEXTURE_DENSITY ** 2  # image px
    base = 0.35 + 0.04 * _band_noise(rng, shape, 60.0)
    if kind == "foam":
        # streaks of foam drawn out along the current, 3-10 px long, 1-3 px wide
        return base + _blobs(rng, shape, int(area / 90), (1.5, 5.0), (0.5, 1.4), (0.25, 0.6))
    if kind == "boils":
        # low-contrast upwelling boils and ripples, 10-30 px across, no discrete tracers
        return base + 0.06 * _band_noise(rng, shape, 18.0) + 0.02 * _band_noise(rng, shape, 6.0)
    if kind == "seeding":
        # dense artificial seeding (LSPIV tracers): round dots 1.5-3 px across, high contrast
        return base + _blobs(rng, shape, int(area / 30), (0.6, 1.1), (0.6, 1.1), (0.4, 0.8))
    if kind == "debris":
        # sparse coarse floating debris and foam rafts, 8-20 px across, seen from a low flight
        return base + _blobs(rng, shape, int(area / 700), (3.0, 7.0), (2.5, 6.0), (0.2, 0.5)) \
            + 0.015 * _band_noise(rng, shape, 4.0)
    raise ValueError(kind)


def render(scene, path):
    """Write the scene's frame stack (uint8, nodata 0) to ``path``."""
    from scipy import ndimage

    from riverflow.engine.geotiff import FrameStackWriter, Grid
    from osgeo import osr

    rng = scene.rng
    diag = math.hypot(scene.width, scene.height)
    travel = scene.profile(0.0) * scene.frames / scene.fps
    s_min, s_max = -0.5 * diag - travel - 8, 0.5 * diag + 8
    n_min, n_max = -0.5 * diag - 8, 0.5 * diag + 8
    shape = (int((n_max - n_min) * TEXTURE_DENSITY), int((s_max - s_min) * TEXTURE_DENSITY))
    # two independent realisations cross-faded in time: the pattern changes as real surfaces do, while every
    # point of both still travels exactly u(n) t
    textures = [ndimage.spline_filter(surface_texture(scene.kind, rng, shape), order=3) for _ in range(2)]
    k = SUPERSAMPLE
    sub = (np.arange(k) + 0.5) / k
    yy, xx = np.mgrid[0:scene.height, 0:scene.width].astype(np.float64)
    ys = (yy[..., None, None] + sub[:, None]).reshape(scene.height, scene.width, -1)
    xs = (xx[..., None, None] + sub[None, :]).reshape(scene.height, scene.width, -1)
    s, n = scene.to_channel(xs, ys)
    speed = scene.profile(n)
    water = np.abs(n) < scene.half_width
    # static distractors: gravel banks, a sky-reflection gradient, a fixed glare patch
    gravel = 0.45 + 0.12 * _band_noise(rng, (scene.height, scene.width), 3.0, density=1) \
        + 0.06 * _band_noise(rng, (scene.height, scene.width), 12.0, density=1)
    gy, gx = np.mgrid[0:scene.height, 0:scene.width] / float(max(scene.width, scene.height))
    sky = 0.10 * (gx * 0.8 + gy * 0.4)
    cx, cy = rng.uniform(0.3, 0.7) * scene.width, rng.uniform(0.3, 0.7) * scene.height
    glare = 0.35 * np.exp(-0.5 * (((np.arange(scene.width)[None, :] - cx) / 25.0) ** 2
                                  + ((np.arange(scene.height)[:, None] - cy) / 15.0) ** 2))
    water_px = water.mean(axis=2) > 0.5
    srs = osr.SpatialReference()
    srs.ImportFromEPSG(32632)
    grid = Grid(x0=500000.0, y0=5100000.0 + scene.height * scene.gsd, res=scene.gsd, width=scene.width,
                height=scene.height, crs_wkt=srs.ExportToWkt())
    period = 6.0  # s, of the cross-fade
    with FrameStackWriter(path, grid, scene.frames, scene.fps, nodata=0) as writer:
        for f in range(scene.frames):
            t = f / scene.fps
            coords = np.stack([(n - n_min) * TEXTURE_DENSITY, (s - speed * t - s_min) * TEXTURE_DENSITY])
            phase = 2 * math.pi * t / period
            value = 0.0
            for weight, tex in zip((math.cos(phase), math.sin(phase)), textures):
                if abs(weight) > 1e-6:
                    value = value + weight * ndimage.map_coordinates(tex, coords.reshape(2, -1), order=3,
                                                                     prefilter=False).reshape(s.shape)
            # the cross-fade keeps the variance: cos^2 + sin^2 = 1 around the base level
            surface = (value - 0.35 * (math.cos(phase) + math.sin(phase) - 1.0))
            pixel = np.where(water, surface, gravel[..., None]).mean(axis=2)
            pixel = pixel + np.where(water_px, sky + glare, 0.0)
            noisy = 255.0 * pixel + rng.normal(0.0, 1.5, pixel.shape)
            writer.write(np.clip(np.round(noisy), 1, 255).astype(np.uint8))
    return water_px


# --------------------------------------------------------------------------
# Benchmark
# --------------------------------------------------------------------------

def scene_stack(kind, i, umax, seed=7):
    """The ``i``-th speed ``umax`` (m/s) scene of ``kind`` for the run ``seed``, and its stack under WORK,
    rendered when it is not there yet (written aside, then moved into place)."""
    scene = Scene(kind, umax, seed=seed * 100 + KINDS.index(kind) * 10 + i)
    stack = os.path.join(WORK, f"{kind}_{umax:g}_{scene.seed}.tif")
    if not os.path.exists(stack):
        os.makedirs(WORK, exist_ok=True)
        render(scene, stack + ".tmp.tif")
        os.replace(stack + ".tmp.tif", stack)
    return scene, stack


def score(path, scene):
    from riverflow.engine.geotiff import read_velocity_raster

    r = read_velocity_raster(path)
    tu, tv, water = scene.truth()
    ok = water & np.isfinite(r.u) & np.isfinite(r.v)
    speed = np.hypot(tu[ok], tv[ok])
    epe = np.hypot(r.u[ok] - tu[ok], r.v[ok] - tv[ok])
    fast = speed > np.percentile(speed, 30)
    along = (r.u[ok] * tu[ok] + r.v[ok] * tv[ok])[fast] / speed[fast] ** 2
    return {"epe": float(epe.mean()), "rel": float(epe.mean() / speed.mean()), "along": float(np.median(along)),
            "mean": float(speed.mean()), "stride": int(float(r.metadata.get("RIVERFLOW_FRAME_STRIDE", "nan"))),
            "consensus": r.metadata.get("RIVERFLOW_CONSENSUS_RATIO", ""),
            "scale": r.metadata.get("RIVERFLOW_NETWORK_SCALE", ""),
            "adapted": int(float(r.metadata.get("RIVERFLOW_ADAPTATION_STEPS", 0) or 0)) > 0}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--kinds", default=",".join(KINDS))
    p.add_argument("--speeds", default=",".join(str(v) for v in SPEEDS), help="centre-line speeds, m/s")
    p.add_argument("--methods", default=",".join(m for m in METHODS if "60 steps" not in m))
    p.add_argument("--seed", type=int, default=7)
    p.add_argument("--output", default=RESULT)
    args = p.parse_args(argv)
    import riverflow.models.flow_methods  # noqa: F401 (registers the networks)
    from riverflow.engine.velocity.run import estimate_velocity

    os.makedirs(WORK, exist_ok=True)
    from bench_heldout import weights_tag

    rows = []
    for kind in args.kinds.split(","):
        for i, umax in enumerate(float(v) for v in args.speeds.split(",")):
            began = time.time()
            scene, stack = scene_stack(kind, i, umax, args.seed)
            water = scene.truth()[2]
            log(f"{kind} {umax:g} m/s ({scene.umax / scene.gsd / scene.fps:.2f} px/frame, theta "
                f"{scene.theta:.0f} deg): stack {time.time() - began:.0f} s")
            for label in args.methods.split(","):
                name, extra = METHODS[label]
                out = os.path.join(WORK, f"{kind}_{umax:g}_{scene.seed}_{label.replace(' ', '_')}"
                                         f"{weights_tag(name)}.tif")
                if not os.path.exists(out):
                    began = time.time()
                    settings = dict(mask=water, frame_stride=0, background="auto", adaptation_steps=-1,
                                    symmetries=4 if name in ("mf-raft", "raft") else None, device="cpu")
                    settings.update(extra)
                    estimate_velocity(stack, name, out, **settings)
                    with open(out + ".seconds", "w") as f:
                        f.write(f"{time.time() - began:.1f}")
                m = score(out, scene)
                with open(out + ".seconds") as f:
                    seconds = float(f.read())
                m.update(kind=kind, umax=umax, label=label, seconds=seconds, px=scene.umax / scene.gsd / scene.fps)
                rows.append(m)
                log(f"  {label}: along {m['along']:.3f}, EPE {m['epe']:.3f} m/s ({100 * m['rel']:.1f} %), stride "
                    f"{m['stride']}, {m['seconds']:.0f} s")
    write(rows, args)


def methods_argument(methods):
    """The --methods argument of the command line, where it is not the default's."""
    default = ",".join(m for m in METHODS if "60 steps" not in m)
    return "" if methods == default else f' --methods "{methods}"'


def write(rows, args):
    labels = list(dict.fromkeys(r["label"] for r in rows))
    lines = ["# Velocity on synthetic scenes the plugin's generator does not make (exact truth)", "",
             f"Command: `OMP_NUM_THREADS=2 /usr/bin/python3 benchmarks/bench_unseen_scenes.py --kinds {args.kinds} "
             f"--speeds {args.speeds} --seed {args.seed}{methods_argument(args.methods)}` ({time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}); "
             f"machine: {platform.machine()}, {os.cpu_count()} CPU cores, no GPU.", "",
             "Scenes rendered by the benchmark itself (its docstring): 448 x 320 px at 0.04 m/px, 30 fps, 1.4 s, "
             "a straight channel at a random angle, the surface advected exactly by a shear profile from 0 at the "
             "banks to the centre-line speed; foam streaks, low-contrast boils, dense round seeding, sparse coarse "
             "debris; static gravel banks, sky gradient, glare, noise, a texture that fades from one realisation "
             "to another. Every method at the toolbox's defaults (FRAME_STRIDE auto; CONSENSUS_CHECK off, which "
             "changes no speed) with the water as MASK. "
             "Cells: the water; along-flow ratio over the faster 70 % (1.000 is right).", "",
             "| scene | centre-line speed (m/s) | px per frame | " + " | ".join(labels) + " |",
             "|---|---|---|" + "---|" * len(labels)]
    keyed = {(r["kind"], r["umax"], r["label"]): r for r in rows}
    for kind, umax in dict.fromkeys((r["kind"], r["umax"]) for r in rows):
        px = next(r["px"] for r in rows if r["kind"] == kind and r["umax"] == umax)
        cells = []
        for label in labels:
            r = keyed.get((kind, umax, label))
            if r is None:
                cells.append("")
                continue
            how = f"s{r['stride']}" + (f", x{r['scale']}" if r["scale"] else "") + (", adapted" if r["adapted"] else "")
            cells.append(f"{r['along']:.3f} / {r['epe']:.3f} ({how})")
        lines.append(f"| {kind} | {umax:g} | {px:.2f} | " + " | ".join(cells) + " |")
    lines += ["", "Cells: along-flow speed ratio / EPE_phys (m/s) (the stride auto chose; for the networks the "
              "NETWORK_SCALE they ran at, and whether ADAPTATION_STEPS auto adapted them). 'MF-RAFT': the toolbox's "
              "defaults (NETWORK_SCALE auto: 1.5 for the bundled weights, lower on a coarse texture).", ""]
    lines += ["| method | mean \\|along - 1\\| | worst along | mean EPE / mean speed (%) | mean time (s) |",
              "|---|---|---|---|---|"]
    for label in labels:
        mine = [r for r in rows if r["label"] == label]
        lines.append(f"| {label} | {np.mean([abs(r['along'] - 1) for r in mine]):.3f} | "
                     f"{max((r['along'] for r in mine), key=lambda a: abs(a - 1)):.3f} | "
                     f"{100 * np.mean([r['rel'] for r in mine]):.1f} | {np.mean([r['seconds'] for r in mine]):.0f} |")
    write_keeping_reading(args.output, lines)
    log(f"wrote {args.output}")


if __name__ == "__main__":
    main()
