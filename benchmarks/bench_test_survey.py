"""The velocity test survey over several seeds: is one seed representative?

One command (QGIS not needed)::

    OMP_NUM_THREADS=2 /usr/bin/python3 benchmarks/bench_test_survey.py [--seeds 0,1,2,3] [--strides 1,2]

``tests/test_velocity.py`` compares the methods of ``riverflow:estimatevelocity``
on ONE synthetic survey (``create_survey(preset="small", seed=0)``: 256 x 160 px,
12 frames at 10 fps, 0.05 m/px, 0.41 m/s mean, bed visible through the water).
This benchmark runs exactly that chain (``georeference_video`` with the camera
pose and the water level on the recommended grid; the water polygon the camera
sees as MASK; every method with the plugin's defaults, LSPIV with the test's
16 px windows and 8 px search) for other seeds and strides, and reports the
test's metric, the median EPE_phys over the water cells valid in both rasters
against the exact truth, with the median along-flow speed ratio to the truth.
Writes benchmarks/results/test_survey_seeds.md; surveys and stacks are cached
under benchmarks/_work/test_survey/ (git-ignored).
"""

import argparse
import os
import platform
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, HERE)
from bench_velocity import _pkgroot  # noqa: E402  (a folder whose ``riverflow`` links to this plugin)

sys.path[:0] = [_pkgroot(), os.path.join(REPO, "tests")]  # tests/: the survey fixture the test uses
import numpy as np  # noqa: E402

WORK = os.path.join(REPO, "benchmarks", "_work", "test_survey")
RESULT = os.path.join(REPO, "benchmarks", "results", "test_survey_seeds.md")

#: label -> (engine method, extra keyword arguments); the tests' settings
METHODS = {
    "MF-RAFT": ("mf-raft", {}),
    # the network on the stack's own pixels (NETWORK_SCALE 1), the default before 2026-12-22
    "MF-RAFT (scale 1)": ("mf-raft", {"network_scale": 1.0}),
    "RAFT 2-frame": ("raft", {}),
    "DIS": ("dis", {}),
    "Farneback": ("farneback", {}),
    "LSPIV": ("lspiv", {"piv_window": 16, "piv_search": 8}),
}


def log(msg):
    print(time.strftime("%H:%M:%S", time.gmtime()), msg, flush=True)


def prepare(seed):
    """The test fixture's survey and stack for ``seed`` (cached): (stack, water-seen mask, truth)."""
    from velocity_fixtures import synthetic_survey_stack

    return synthetic_survey_stack(os.path.join(WORK, f"small_{seed}"), seed)


def score(path, truth):
    """The test's metric, median EPE_phys (m/s), and the median along-flow speed / true speed."""
    from velocity_fixtures import errors_against_truth

    epe, along = errors_against_truth(path, truth)
    return float(np.median(epe)), float(np.median(along))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--seeds", default="0,1,2,3")
    p.add_argument("--strides", default="1,2", help="frame strides (stack frames at 10 fps)")
    p.add_argument("--methods", default=",".join(METHODS))
    p.add_argument("--output", default=RESULT)
    a = p.parse_args(argv)
    from riverflow.engine.velocity.run import estimate_velocity
    import riverflow.models.flow_methods  # noqa: F401 (registers MF-RAFT and RAFT with the engine)

    seeds = [int(s) for s in a.seeds.split(",")]
    strides = [int(s) for s in a.strides.split(",")]
    labels = [m.strip() for m in a.methods.split(",")]
    rows = {}  # (seed, stride) -> label -> (epe, along)
    for seed in seeds:
        stack, mask, truth = prepare(seed)
        for stride in strides:
            for label in labels:
                method, kw = METHODS[label]
                tag = label.lower().replace(" ", "_").replace("(", "").replace(")", "")
                out = os.path.join(WORK, f"small_{seed}", f"{tag}_s{stride}.tif")
                t = time.time()
                estimate_velocity(stack, method, out, frame_stride=stride, mask=mask, device="cpu", **kw)
                rows.setdefault((seed, stride), {})[label] = score(out, truth)
                epe, along = rows[(seed, stride)][label]
                log(f"seed {seed} stride {stride} {label}: median EPE_phys {epe:.4f} m/s, "
                    f"along-flow {along:.3f} ({time.time() - t:.0f} s)")
    write_markdown(rows, seeds, strides, labels, a.output)
    log(f"wrote {a.output}")


def write_markdown(rows, seeds, strides, labels, output):
    lines = ["# The velocity test survey over several seeds", "",
             f"Command: `OMP_NUM_THREADS=2 /usr/bin/python3 benchmarks/bench_test_survey.py --seeds "
             f"{','.join(map(str, seeds))} --strides {','.join(map(str, strides))}`", "",
             f"Machine: {platform.machine()}, {os.cpu_count()} cores, {time.strftime('%Y-%m-%d', time.gmtime())}; "
             "the bundled weights.", "",
             "Surveys: `create_survey(preset=\"small\", seed)` as in `tests/test_velocity.py` (seed 0 is the "
             "test's), 12 frames at 10 fps, 0.05 m/px, mean surface speed about 0.41 m/s (0.8 px per frame). "
             "Velocity with the plugin's defaults (networks: raw frames, contrast normalisation, MF-RAFT "
             "averaged over 4 mirror images, seeing the tiles at NETWORK_SCALE auto, 1.5 for the bundled weights; "
             "'(scale 1)': on the stack's own pixels; DIS, Farneback, LSPIV: temporal-median background removed; LSPIV "
             "16 px windows, 8 px search). Cell: median EPE_phys over the water the camera sees (m/s) / median "
             "along-flow speed divided by the true speed.", ""]
    lines += ["| seed | stride | " + " | ".join(labels) + " | best |",
              "|---|---|" + "---|" * len(labels) + "---|"]
    for (seed, stride), got in sorted(rows.items()):
        best = min(labels, key=lambda k: got[k][0])
        lines.append(f"| {seed} | {stride} | " + " | ".join(f"{got[k][0]:.3f} / {got[k][1]:.2f}" for k in labels)
                     + f" | {best} |")
    lines += ["", "Mean over the seeds of the median EPE_phys (m/s), and in how many seeds MF-RAFT is below "
              "each method:", "", "| stride | " + " | ".join(labels) + " |", "|---|" + "---|" * len(labels)]
    for stride in strides:
        cases = [got for (s, st), got in rows.items() if st == stride]
        mean = {k: np.mean([c[k][0] for c in cases]) for k in labels}
        wins = {k: sum(c["MF-RAFT"][0] < c[k][0] for c in cases) for k in labels if "MF-RAFT" in labels}
        lines.append(f"| {stride} | " + " | ".join(
            f"{mean[k]:.3f}" + ("" if k == "MF-RAFT" or k not in wins else f" (MF-RAFT below in {wins[k]}/"
                                                                              f"{len(cases)})")
            for k in labels) + " |")
    os.makedirs(os.path.dirname(output), exist_ok=True)
    with open(output, "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
