#!/usr/bin/env python3
"""Build the installable plugin zip: ``dist/riverflow-<version>.zip``.

The zip holds one folder ``riverflow/`` (what QGIS's "Install from ZIP"
expects) with the runtime files only: the plugin, the provider, the engine,
the network and its bundled weights, resources, README, LICENSE and the
toolbox reference (docs/TOOLBOX.md and its HTML rendering, opened by the help buttons). Tests,
benchmarks, scripts, caches and development files stay out.

    /usr/bin/python3 scripts/build_plugin_zip.py [--output PATH]
"""

import argparse
import configparser
import os
import sys
import zipfile

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
INCLUDE = ["__init__.py", "metadata.txt", "README.md", "LICENSE",
           "plugin", "processing_provider", "engine", "models", "resources",
           # the toolbox reference the help buttons open (helpUrl -> docs/toolbox.html#<step>)
           "docs/TOOLBOX.md", "docs/toolbox.html"]
SKIP_DIRS = {"__pycache__", ".pytest_cache", "training_runs"}
SKIP_SUFFIXES = (".pyc", ".pyo", ".partial", ".orig", ".rej", ".swp")


def runtime_files():
    for entry in INCLUDE:
        path = os.path.join(REPO, entry)
        if os.path.isfile(path):
            yield entry
            continue
        for root, dirs, files in os.walk(path):
            dirs[:] = sorted(d for d in dirs if d not in SKIP_DIRS and not d.startswith("."))
            for name in sorted(files):
                if name.startswith(".") or name.endswith(SKIP_SUFFIXES) or ".partial-" in name:
                    continue
                yield os.path.relpath(os.path.join(root, name), REPO)


def build(output=None):
    md = configparser.ConfigParser(interpolation=None)
    md.read(os.path.join(REPO, "metadata.txt"), encoding="utf-8")
    version = md["general"]["version"]
    output = output or os.path.join(REPO, "dist", f"riverflow-{version}.zip")
    os.makedirs(os.path.dirname(os.path.abspath(output)), exist_ok=True)
    tmp = output + ".partial"
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as zf:
        for rel in runtime_files():
            zf.write(os.path.join(REPO, rel), os.path.join("riverflow", rel))
    os.replace(tmp, output)
    return output


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", help="zip path (default dist/riverflow-<version>.zip)")
    args = parser.parse_args()
    path = build(args.output)
    with zipfile.ZipFile(path) as zf:
        n = len(zf.namelist())
    print(f"{path}: {n} files, {os.path.getsize(path) / 1e6:.1f} MB")
    sys.exit(0)
