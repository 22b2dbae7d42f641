#!/usr/bin/env python3
"""This checkout, importable as the package ``riverflow``: the one place that makes the link.

The repository root is the plugin folder, and QGIS installs it as ``riverflow``; a checkout's
folder can have any name. Tests, benchmarks and scripts therefore import the checkout through a
folder that holds a link named ``riverflow`` to it. That folder is also a valid
``QGIS_PLUGINPATH`` (it holds the plugin and nothing else), which the shell scripts and the
``qgis_process`` tests use.

The folder is named after the checkout's real path: two checkouts on one machine (a worktree, a
second clone) never import each other's code, and a link left pointing elsewhere is put right.

    from package_link import import_checkout; import_checkout()    # Python, from scripts/
    root="$(/usr/bin/python3 scripts/package_link.py)"             # shell: prints the folder

Tests and benchmarks, which live beside ``scripts/``, put it on ``sys.path`` to import this module.

:func:`baseline_root` is the same for an earlier commit (``git archive`` into a folder of its own),
for benchmarks that time old and new code in one run.
"""

import hashlib
import os
import subprocess
import sys
import tempfile

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def package_root(repo=REPO):
    """A folder whose ``riverflow`` links to ``repo`` (created or corrected); put it first on sys.path."""
    real = os.path.realpath(repo)
    tag = hashlib.sha1(real.encode()).hexdigest()[:10]
    root = os.path.join(tempfile.gettempdir(), f"riverflow-pkgroot-{os.getuid()}-{tag}")
    os.makedirs(root, exist_ok=True)
    link = os.path.join(root, "riverflow")
    if os.path.islink(link) and os.path.realpath(link) != real:
        os.remove(link)
    if not os.path.lexists(link):
        try:
            os.symlink(real, link)
        except FileExistsError:  # another process of this checkout made it meanwhile: same target
            pass
    return root


def import_checkout(repo=REPO):
    """Put :func:`package_root` first on ``sys.path`` (once); returns the folder.

    Refuses to go on if ``riverflow`` is already imported from somewhere else: measuring or
    building from another checkout's code is the mistake this module exists to prevent.
    """
    root = package_root(repo)
    if root not in sys.path:
        sys.path.insert(0, root)
    loaded = sys.modules.get("riverflow")
    if loaded is not None and getattr(loaded, "__file__", None):
        where = os.path.realpath(os.path.dirname(loaded.__file__))
        if where != os.path.realpath(repo):
            raise RuntimeError(f"'riverflow' is already imported from {where}, not from {repo}")
    return root


def baseline_root(rev, repo=REPO):
    """A folder whose ``riverflow`` is commit ``rev`` of ``repo`` (extracted once per commit).

    Returns ``(root, label)``, ``label`` being the short commit id.
    """
    full = subprocess.run(["git", "-C", repo, "rev-parse", "--verify", f"{rev}^{{commit}}"], check=True,
                          capture_output=True, text=True).stdout.strip()
    root = os.path.join(tempfile.gettempdir(), f"riverflow-pkgroot-{os.getuid()}-at-{full[:12]}")
    package = os.path.join(root, "riverflow")
    if not os.path.isfile(os.path.join(package, "metadata.txt")):
        os.makedirs(package, exist_ok=True)
        archive = subprocess.run(["git", "-C", repo, "archive", full], check=True, capture_output=True).stdout
        subprocess.run(["tar", "-x", "-C", package], input=archive, check=True)
    return root, full[:7]


if __name__ == "__main__":
    print(package_root())
