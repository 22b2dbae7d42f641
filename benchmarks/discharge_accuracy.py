"""Discharge error and run time against STATION_SPACING on the parabolic known-truth section.

    /usr/bin/python3 benchmarks/discharge_accuracy.py

Parabolic section B = 10 m, D = 1.2 m, surface speed V (d/D)^p (p = 1/2 measured
everywhere; p = 2/3 with the outer 1.8 m on each bank left without velocity and
filled), velocity raster at 0.05 m. Writes benchmarks/results/discharge_accuracy.md.
"""

import os
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.append(os.path.join(REPO, "scripts"))  # package_link: this checkout as the package riverflow


def _import_as_riverflow():
    from package_link import import_checkout

    import_checkout(REPO)
    sys.path.insert(0, os.path.join(REPO, "tests"))


def main():
    _import_as_riverflow()
    import numpy as np

    from discharge_fixtures import (E0, N0, WATER_LEVEL, parabolic_bed_points, parabolic_channel,
                                    parabolic_exact_q)
    from riverflow.engine.discharge.gauging import BedSource, MonteCarlo, SectionInput, gauge_sections
    from riverflow.engine.discharge.sections import DischargeSettings

    tmp = tempfile.mkdtemp()
    cases = [("p = 1/2, all measured", 0.5, None), ("p = 2/3, banks filled", 2.0 / 3.0, (1.8, 8.2))]
    line = [SectionInput("P", np.array([(E0 - 2.0, N0 + 5.0), (E0 + 12.0, N0 + 5.0)]))]
    bed = BedSource(points=parabolic_bed_points(0.05), max_offset=0.1)
    rows = []
    for name, p, strip in cases:
        vel = parabolic_channel(os.path.join(tmp, f"v{p:.2f}.tif"), p, x_measured=strip)
        exact = parabolic_exact_q(p)
        for spacing in (0.1, 0.25, 0.5, 1.0, 2.0):
            t0 = time.perf_counter()
            r = gauge_sections(vel, line, bed, WATER_LEVEL, DischargeSettings(station_spacing=spacing),
                               MonteCarlo(samples=2000))[0]
            dt = time.perf_counter() - t0
            rows.append((name, spacing, len(r.stations), r.discharge, exact, 100 * (r.discharge / exact - 1),
                         100 * r.filled_fraction, dt * 1000))
    out = os.path.join(HERE, "results", "discharge_accuracy.md")
    os.makedirs(os.path.dirname(out), exist_ok=True)
    with open(out, "w") as f:
        f.write("# Discharge accuracy against station spacing (parabolic section, known truth)\n\n")
        f.write("| case | spacing (m) | verticals | Q (m3/s) | exact Q | error (%) | filled share (%) | run (ms) |\n")
        f.write("|---|---|---|---|---|---|---|---|\n")
        for r in rows:
            f.write(f"| {r[0]} | {r[1]:g} | {r[2]} | {r[3]:.4f} | {r[4]:.4f} | {r[5]:+.3f} | {r[6]:.1f} "
                    f"| {r[7]:.0f} |\n")
    print(open(out).read())


if __name__ == "__main__":
    main()
