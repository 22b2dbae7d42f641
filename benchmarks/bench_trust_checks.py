"""Do the velocity step's trust checks tell the truth? Judged on surveys with exact truth.

One command (QGIS not needed)::

    OMP_NUM_THREADS=2 /usr/bin/python3 benchmarks/bench_trust_checks.py [--sets heldout,unseen]

A network run (MF-RAFT at the toolbox's defaults, CONSENSUS_CHECK on) reports two checks of its own
answer: the consensus ratio (its along-flow speed over DIS's, ``run.consensus_ratio``) and the
known-answer check (how it reads an exact translation of the stack's own texture,
``translation_check``). Neither knows the truth; here it is known, so each check is scored against
what it claims to measure:

* the consensus ratio against the ratio of the two methods' along-flow speeds measured against the
  truth (MF-RAFT's along-flow ratio over DIS's; DIS as the toolbox runs it at the same stride);
* the known-answer check against MF-RAFT's along-flow ratio on the real flow (its warning says the
  speeds likely carry a scale error of the order it read).

Cases: the held-out synthetic surveys of ``bench_heldout.py`` (5 presets x 2 strides, seed 301) and
the 12 scenes of ``bench_unseen_scenes.py`` (FRAME_STRIDE auto). The along-flow ratio is the
held-out table's: the median over the faster 70 % of the water of the velocity projected on the true
direction over the true speed. Writes ``benchmarks/results/trust_checks.md``; runs are cached under
``benchmarks/_work/trust/``, keyed by the case only: delete that folder after changing the engine or
the weights, or the old runs are scored again.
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
import bench_unseen_scenes as unseen  # noqa: E402  (also puts the plugin on the path as ``riverflow``)
from markdown_results import write_keeping_reading  # noqa: E402
import bench_heldout as heldout  # noqa: E402

WORK = os.path.join(REPO, "benchmarks", "_work", "trust")
RESULT = os.path.join(REPO, "benchmarks", "results", "trust_checks.md")
SETS = ("heldout", "unseen")


def log(msg):
    print(time.strftime("%H:%M:%S", time.gmtime()), msg, flush=True)


def cases(sets):
    """``(set, name, stack, mask, stride or 0, along_of)``: ``along_of(path)`` scores a velocity raster."""
    from riverflow.engine.geotiff import read_grid

    if "heldout" in sets:
        for preset in heldout.recipe.PRESETS:
            name, sdir, stack, _ = heldout.prepare(preset, heldout.HELDOUT_SEEDS[0])
            mask = heldout.water_mask(sdir, read_grid(stack))
            truth = os.path.join(sdir, "true_velocity.tif")
            for stride in heldout.strides_for(preset, (3, 5)):
                yield "held-out", f"{preset} / stride {stride}", stack, mask, stride, \
                    (lambda path, truth=truth: heldout.along_ratio(path, truth))
    if "unseen" in sets:
        for kind in unseen.KINDS:
            for i, umax in enumerate(unseen.SPEEDS):
                scene, stack = unseen.scene_stack(kind, i, umax)
                yield "unseen", f"{kind} {umax:g} m/s", stack, scene.truth()[2], 0, \
                    (lambda path, scene=scene: unseen.score(path, scene)["along"])


def run_case(name, stack, mask, stride):
    """MF-RAFT at the toolbox's defaults with the checks, then DIS at the stride MF-RAFT ran at."""
    from riverflow.engine.geotiff import read_velocity_raster
    from riverflow.engine.velocity.run import estimate_velocity

    key = name.replace(" / ", "_").replace(" ", "_").replace("/", "_")
    network = os.path.join(WORK, f"{key}_mf-raft.tif")
    seconds = None
    if not os.path.exists(network):
        began = time.time()
        estimate_velocity(stack, "mf-raft", network + ".tmp.tif", mask=mask, frame_stride=stride,
                          background="auto", adaptation_steps=-1, symmetries=4, device="cpu", consensus_check=True)
        os.replace(network + ".tmp.tif", network)
        seconds = time.time() - began
    metadata = read_velocity_raster(network).metadata
    stride = int(float(metadata["RIVERFLOW_FRAME_STRIDE"]))
    dis = os.path.join(WORK, f"{key}_dis_s{stride}.tif")
    if not os.path.exists(dis):
        estimate_velocity(stack, "dis", dis + ".tmp.tif", mask=mask, frame_stride=stride, background="median",
                          contrast=True)
        os.replace(dis + ".tmp.tif", dis)
    return network, dis, metadata, stride, seconds


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--sets", default=",".join(SETS))
    p.add_argument("--output", default=RESULT)
    args = p.parse_args(argv)
    import riverflow.models.flow_methods  # noqa: F401 (registers the networks)
    from riverflow.engine.velocity.run import CONSENSUS_RANGE
    from riverflow.engine.velocity.translation_check import WARN_BAND

    os.makedirs(WORK, exist_ok=True)
    rows = []
    for which, name, stack, mask, stride, along_of in cases(args.sets.split(",")):
        network, dis, metadata, stride, seconds = run_case(name, stack, mask, stride)
        row = dict(set=which, name=name, stride=stride, net=along_of(network), dis=along_of(dis),
                   consensus=float(metadata.get("RIVERFLOW_CONSENSUS_RATIO", "nan")),
                   check=float(metadata.get("RIVERFLOW_TRANSLATION_CHECK", "nan")),
                   scale=metadata.get("RIVERFLOW_NETWORK_SCALE", ""))
        row["target"] = row["net"] / row["dis"]
        rows.append(row)
        log(f"{which} {name}: MF-RAFT {row['net']:.3f}, DIS {row['dis']:.3f} of the truth; consensus "
            f"{row['consensus']:.3f} (their true ratio {row['target']:.3f}); known-answer check {row['check']:.3f}"
            + (f"; {seconds:.0f} s" if seconds else ""))
    write(rows, args, CONSENSUS_RANGE, WARN_BAND)


def _inside(x, band):
    return band[0] <= x <= band[1]


def write(rows, args, consensus_band, check_band):
    lines = ["# Trust checks of a network run against the truth", "",
             f"Command: `OMP_NUM_THREADS=2 /usr/bin/python3 benchmarks/bench_trust_checks.py --sets {args.sets}` "
             f"({time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}); machine: {platform.machine()}, "
             f"{os.cpu_count()} CPU cores, no GPU.", "",
             "MF-RAFT at the toolbox's defaults (CONSENSUS_CHECK on; held-out surveys at the given stride, the unseen "
             "scenes at FRAME_STRIDE auto) and DIS as the toolbox runs it at the same stride. Along-flow ratio: "
             "median over the faster 70 % of the water of the velocity projected on the true direction over the "
             "true speed (1.000 is right). 'True MF-RAFT / DIS': the first over the second, what the consensus "
             "ratio estimates. Known-answer check: MF-RAFT's reading of an exact translation of the stack's own "
             f"texture (DIS reads it within 0.97-1.05); its warning (outside {check_band[0]:g}-{check_band[1]:g}) "
             "says the speeds likely carry a scale error of that order, so it is set beside MF-RAFT's along-flow "
             "ratio.", "",
             "| set | case | stride | MF-RAFT along | DIS along | true MF-RAFT / DIS | CONSENSUS_RATIO | its error "
             "| known-answer check | MF-RAFT along |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['set']} | {r['name']} | {r['stride']} | {r['net']:.3f} | {r['dis']:.3f} | "
                     f"{r['target']:.3f} | {r['consensus']:.3f} | {100 * (r['consensus'] / r['target'] - 1):+.1f} % | "
                     f"{r['check']:.3f} | {r['net']:.3f} |")
    err = [abs(r["consensus"] / r["target"] - 1) for r in rows if math.isfinite(r["consensus"])]
    wrong_consensus = [r for r in rows if _inside(r["consensus"], consensus_band) != _inside(r["target"], consensus_band)]
    checked = [r for r in rows if math.isfinite(r["check"])]
    corr = (float(np.corrcoef([r["check"] for r in checked], [r["net"] for r in checked])[0, 1])
            if len(checked) > 2 else math.nan)

    def alarms(band):
        """(warned where the speeds were inside the band, silent where they were outside it)"""
        wrong = sum(1 for r in checked if not _inside(r["check"], band) and _inside(r["net"], band))
        missed = sum(1 for r in checked if _inside(r["check"], band) and not _inside(r["net"], band))
        return f"{wrong} / {missed}"

    lines += ["", "| check | cases | mean \\|error\\| | worst | wrong warnings / missed, at the warning band | "
              "at 0.95-1.05 |", "|---|---|---|---|---|---|",
              f"| consensus ratio against the true MF-RAFT / DIS | {len(err)} | {100 * np.mean(err):.1f} % | "
              f"{100 * max(err):.1f} % | {len(wrong_consensus)} on the wrong side of {consensus_band[0]:g}-"
              f"{consensus_band[1]:g} | |",
              f"| known-answer check against MF-RAFT's along-flow ratio (correlation {corr:.2f}) | {len(checked)} | "
              f"{100 * np.mean([abs(r['check'] - r['net']) for r in checked]):.1f} % | "
              f"{100 * max(abs(r['check'] - r['net']) for r in checked):.1f} % | {alarms(check_band)} "
              f"({check_band[0]:g}-{check_band[1]:g}) | {alarms((0.95, 1.05))} |"]
    write_keeping_reading(args.output, lines)  # the hand-written reading below the tables survives
    log(f"wrote {args.output}")


if __name__ == "__main__":
    main()
