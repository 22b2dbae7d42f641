"""Where a benchmark imports ``riverflow`` from: this checkout, or an earlier commit beside it.

The repository root is the package, under whatever folder name the checkout has, so a benchmark
imports it through a folder holding a link named ``riverflow``. The folder is named after the
checkout's path: two checkouts on one machine (several worktrees) never measure each other's code,
and a link left pointing elsewhere is put right.

``--baseline REV`` in a benchmark runs the code of commit ``REV`` beside this checkout's, in the
same run (old and new timed under the same load): :func:`baseline_root` extracts that commit with
``git archive`` into a temporary folder, as a package named ``riverflow`` too.
"""

import hashlib
import os
import subprocess
import tempfile

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def package_root(repo=REPO):
    """A folder whose ``riverflow`` is ``repo`` (created or corrected), to put first on ``sys.path``."""
    tag = hashlib.sha1(os.path.realpath(repo).encode()).hexdigest()[:10]
    root = os.path.join(tempfile.gettempdir(), f"riverflow-bench-{os.getuid()}-{tag}")
    os.makedirs(root, exist_ok=True)
    link = os.path.join(root, "riverflow")
    if os.path.islink(link) and os.path.realpath(link) != os.path.realpath(repo):
        os.remove(link)
    if not os.path.lexists(link):
        try:
            os.symlink(repo, link)
        except FileExistsError:  # another process of this run made it meanwhile
            pass
    return root


def baseline_root(rev, repo=REPO):
    """A folder whose ``riverflow`` is commit ``rev`` of ``repo`` (extracted once per commit).

    Returns ``(root, label)``, ``label`` being the short commit id.
    """
    full = subprocess.run(["git", "-C", repo, "rev-parse", "--verify", f"{rev}^{{commit}}"], check=True,
                          capture_output=True, text=True).stdout.strip()
    root = os.path.join(tempfile.gettempdir(), f"riverflow-bench-{os.getuid()}-at-{full[:12]}")
    package = os.path.join(root, "riverflow")
    if not os.path.isfile(os.path.join(package, "metadata.txt")):
        os.makedirs(package, exist_ok=True)
        archive = subprocess.run(["git", "-C", repo, "archive", full], check=True, capture_output=True).stdout
        subprocess.run(["tar", "-x", "-C", package], input=archive, check=True)
    return root, full[:7]
