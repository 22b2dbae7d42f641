"""Benchmark: FEM mesh -> velocity raster, RiverFlow vs scipy and vs QGIS.

    /usr/bin/python3 benchmarks/bench_reference_flow.py [--scale 0.5] [--qgis-grid 1000]

Methods, each in its own subprocess so that peak RSS is its own:

* ``riverflow``: :func:`engine.reference_flow.interpolate_on_grid` on the
  mesh's own triangles, blocks of rows streamed (what meshtoraster does),
* ``scipy LinearNDInterpolator``: Delaunay of the nodes + evaluation of all
  cell centres in blocks of rows of the same size (build time listed apart),
* ``native:exportmeshongrid + rasterize``: QGIS's gridded points at the cell
  centres, then ``gdal.Rasterize`` of the u attribute (one component only;
  run on a smaller grid, ``--qgis-grid``, because it makes one feature a cell).

Mesh: a jittered square lattice of N nodes split into triangles, velocity a
smooth rotating field; grid 4k x 4k cells over the mesh (times ``--scale``).
Writes benchmarks/results/reference_flow.md.
"""

import argparse
import json
import os
import platform
import resource
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.append(os.path.join(REPO, "scripts"))  # package_link: this checkout as the package riverflow


def _package():
    """``riverflow`` importable: this checkout, or the baseline commit a ``riverflow-before`` worker was given."""
    from package_link import package_root

    sys.path.insert(0, os.environ.get("RIVERFLOW_BENCH_ROOT") or package_root())


def lattice_mesh(n_nodes, seed=0):
    """(nodes, triangles, u, v) of a jittered lattice over a 1000 m x 1000 m square."""
    side = int(round(np.sqrt(n_nodes)))
    step = 1000.0 / (side - 1)
    rng = np.random.default_rng(seed)
    gx, gy = np.meshgrid(np.arange(side) * step, np.arange(side) * step)
    jitter = rng.uniform(-0.3, 0.3, (2,) + gx.shape) * step
    jitter[:, [0, -1], :] = 0
    jitter[:, :, [0, -1]] = 0
    x = (gx + jitter[0]).ravel() + 500000.0
    y = (gy + jitter[1]).ravel() + 6100000.0
    r, c = np.meshgrid(np.arange(side - 1), np.arange(side - 1), indexing="ij")
    a = (r * side + c).ravel()
    tris = np.concatenate([np.stack([a, a + 1, a + side + 1], 1), np.stack([a, a + side + 1, a + side], 1)])
    u = 0.5 + 0.3 * np.sin((y - 6100000.0) / 150.0)
    v = 0.2 * np.cos((x - 500000.0) / 200.0)
    return np.column_stack([x, y]), tris, u, v


def worker(method, n_nodes, width):
    _package()
    from riverflow.engine.geotiff import Grid

    nodes, tris, u, v = lattice_mesh(n_nodes)
    grid = Grid.from_extent(500000.0, 6100000.0, 501000.0, 6101000.0, 1000.0 / width)
    base_rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    out = {"method": method, "nodes": len(nodes), "cells": grid.width * grid.height,
           "grid": f"{grid.width} x {grid.height}"}
    if method in ("riverflow", "riverflow-before"):
        from riverflow.engine.reference_flow import interpolate_on_grid

        valid = [0]
        c0 = time.process_time()
        t0 = time.perf_counter()
        interpolate_on_grid(grid, nodes, tris, np.column_stack([u, v]),
                            block_sink=lambda r0, b: valid.__setitem__(0, valid[0] + int(np.isfinite(b[0]).sum())))
        out["seconds"] = time.perf_counter() - t0
        out["cpu"] = time.process_time() - c0
        out["build"] = 0.0
    elif method == "scipy":
        from scipy.interpolate import LinearNDInterpolator

        c0 = time.process_time()
        t0 = time.perf_counter()
        interp = LinearNDInterpolator(nodes - nodes.mean(0), np.column_stack([u, v]))
        out["build"] = time.perf_counter() - t0
        shift = nodes.mean(0)
        rows = max(1, 4_000_000 // grid.width)
        xs = grid.x0 + (np.arange(grid.width) + 0.5) * grid.res - shift[0]
        valid = 0
        t0 = time.perf_counter()
        for r0 in range(0, grid.height, rows):
            ys = grid.y0 - (np.arange(r0, min(grid.height, r0 + rows)) + 0.5) * grid.res - shift[1]
            X, Y = np.meshgrid(xs, ys)
            res = interp(X, Y)
            valid += int(np.isfinite(res[..., 0]).sum())
        out["seconds"] = time.perf_counter() - t0 + out["build"]
        out["cpu"] = time.process_time() - c0
    else:  # qgis
        from osgeo import gdal
        from qgis.core import QgsApplication

        sys.path.insert(0, "/usr/share/qgis/python/plugins")
        app = QgsApplication([], False)
        app.initQgis()
        import processing
        from processing.core.Processing import Processing

        Processing.initialize()
        from riverflow.engine import mesh_formats

        tmp = os.path.join(os.environ.get("TMPDIR", "/tmp"), f"bench-rf-{os.getpid()}")
        os.makedirs(tmp, exist_ok=True)
        slf = mesh_formats.write_selafin(os.path.join(tmp, "m.slf"), nodes, tris,
                                         {"U": u, "V": v}, [0.0], double_precision=True)
        c0 = time.process_time()
        t0 = time.perf_counter()
        half = grid.res / 2
        gpkg = os.path.join(tmp, "pts.gpkg")
        processing.run("native:exportmeshongrid", {
            "INPUT": slf, "DATASET_GROUPS": [0], "DATASET_TIME": {"type": "static"},
            "EXTENT": f"{grid.x0 + half},{grid.x0 + grid.width * grid.res - half},"
                      f"{grid.y0 - grid.height * grid.res + half},{grid.y0 - half}",
            "GRID_SPACING": grid.res, "VECTOR_OPTION": 0, "OUTPUT": gpkg})
        tif = os.path.join(tmp, "u.tif")
        ds = gdal.Rasterize(tif, gpkg, format="GTiff", outputType=gdal.GDT_Float32, attribute="U",
                       width=grid.width, height=grid.height, noData=-9999,
                       outputBounds=list(grid.extent))
        out["seconds"] = time.perf_counter() - t0
        out["cpu"] = time.process_time() - c0
        out["build"] = 0.0
        ds.FlushCache()
        valid = int((ds.GetRasterBand(1).ReadAsArray() != -9999).sum())
        ds = None
        out["exit_without_qgis_teardown"] = True  # QGIS 3.22 may crash in exitQgis() after processing
    out["valid"] = valid if not isinstance(valid, list) else valid[0]
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    out["peak_mib"] = peak / 1024.0
    out["extra_mib"] = (peak - base_rss) / 1024.0
    print(json.dumps(out), flush=True)
    if out.pop("exit_without_qgis_teardown", False):
        os._exit(0)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scale", type=float, default=1.0, help="grid side factor (1 = 4000 x 4000 cells)")
    parser.add_argument("--nodes", default="100000,1000000")
    parser.add_argument("--qgis-grid", type=int, default=500, help="grid side for the QGIS method")
    parser.add_argument("--methods", default="riverflow,scipy,qgis")
    parser.add_argument("--worker", nargs=3, metavar=("METHOD", "NODES", "WIDTH"))
    parser.add_argument("--baseline", metavar="REV",
                        help="also time the engine of commit REV (git archive) just before this checkout's")
    args = parser.parse_args()
    if args.worker:
        worker(args.worker[0], int(args.worker[1]), int(args.worker[2]))
        return
    width = int(round(4000 * args.scale))
    load_before = os.getloadavg()[0]
    rows = []
    methods = args.methods.split(",")
    env_before = {}
    if args.baseline:
        from package_link import baseline_root

        before_root, before_label = baseline_root(args.baseline)
        env_before = {"RIVERFLOW_BENCH_ROOT": before_root}
        if "riverflow" in methods:
            methods.insert(methods.index("riverflow"), "riverflow-before")
    for n in (int(s) for s in args.nodes.split(",")):
        for method in methods:
            w = args.qgis_grid if method == "qgis" else width
            env = dict(os.environ, QT_QPA_PLATFORM="offscreen", **(env_before if method == "riverflow-before" else {}))
            env.pop("RIVERFLOW_BENCH_ROOT", None) if method != "riverflow-before" else None
            proc = subprocess.run([sys.executable, __file__, "--worker", method, str(n), str(w)],
                                  capture_output=True, text=True, env=env)
            line = [ln for ln in proc.stdout.splitlines() if ln.startswith("{")]
            if proc.returncode or not line:
                print(proc.stdout, proc.stderr, file=sys.stderr)
                continue
            res = json.loads(line[-1])
            print(res, flush=True)
            rows.append(res)
    names = {"riverflow": "RiverFlow meshtoraster engine", "scipy": "scipy LinearNDInterpolator",
             "qgis": "native:exportmeshongrid + gdal.Rasterize (u only)",
             "riverflow-before": f"RiverFlow meshtoraster engine (before: {before_label})" if args.baseline else ""}
    out = os.path.join(HERE, "results", "reference_flow.md")
    os.makedirs(os.path.dirname(out), exist_ok=True)
    with open(out, "w") as md:
        md.write("# Reference flow: mesh -> velocity raster\n\n")
        md.write(f"Command: `/usr/bin/python3 benchmarks/bench_reference_flow.py --scale {args.scale} "
                 f"--nodes {args.nodes} --qgis-grid {args.qgis_grid}"
                 f"{' --baseline ' + args.baseline if args.baseline else ''}` "
                 f"({time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())})  \n")
        md.write(f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores (shared), "
                 f"Python {platform.python_version()}, numpy {np.__version__}.  \n")
        md.write("Mesh: jittered lattice split into triangles over 1 km x 1 km; both components interpolated "
                 "unless noted. Peak RSS is the whole worker process (mesh arrays included); 'extra' is "
                 "what the method added on top.\n\n")
        md.write(f"Load average {load_before:.1f} before and {os.getloadavg()[0]:.1f} after the run on "
                 f"{os.cpu_count()} cores: rates and the speed-up use process CPU time, which contention still "
                 "inflates (wall time is listed too; the engine scans blocks of rows in one thread per core, "
                 "which lowers its wall time, not its CPU time). The scipy row includes its Delaunay build (LinearNDInterpolator "
                 "cannot use the mesh's own triangles, so it also fills islands and concave banks).\n\n")
        md.write("| method | nodes | grid | M cells per CPU s | CPU s | wall s | of which build (wall) | "
                 "peak RSS MiB | extra MiB | RiverFlow faster by (CPU) | (wall) |\n"
                 "|---|---|---|---|---|---|---|---|---|---|---|\n")
        ours = {(r["nodes"]): r for r in rows if r["method"] == "riverflow"}
        for r in rows:
            rate = r["cells"] / r["cpu"] / 1e6
            ref = ours.get(r["nodes"])
            speedup = (ref["cells"] / ref["cpu"]) / (r["cells"] / r["cpu"]) if ref else float("nan")
            speedup_wall = (ref["cells"] / ref["seconds"]) / (r["cells"] / r["seconds"]) if ref else float("nan")
            md.write(f"| {names[r['method']]} | {r['nodes']:,} | {r['grid']} | {rate:.2f} | {r['cpu']:.2f} | "
                     f"{r['seconds']:.2f} | "
                     f"{r['build']:.2f} | {r['peak_mib']:.0f} | {r['extra_mib']:.0f} | "
                     f"{'-' if r['method'] == 'riverflow' else f'{speedup:.1f}x'} | "
                     f"{'-' if r['method'] == 'riverflow' else f'{speedup_wall:.1f}x'} |\n")
        md.write("\nNotes: the QGIS row interpolates the scalar group `u` only: for a *vector* group, QGIS 3.22's "
                 "exportmeshongrid writes the value of vertex number <group position> at every point "
                 "(`datasetValues.value(i)` in qgsalgorithmexportmesh.cpp), so its vector components cannot be "
                 "used. The QGIS grid is smaller because it makes one point feature per cell.\n")
    print("wrote", out)


if __name__ == "__main__":
    main()
