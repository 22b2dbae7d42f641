"""metadata.txt and the README's test matrix (scripts/test-matrix.sh) agree on the QGIS versions."""

import configparser
import os
import re

from conftest import REPO


def _metadata():
    parser = configparser.ConfigParser(interpolation=None)
    parser.read(os.path.join(REPO, "metadata.txt"), encoding="utf-8")
    return parser["general"]


def _major_minor(text):
    return tuple(int(part) for part in text.strip().split(".")[:2])


def _readme_matrix():
    """The rows of the README's matrix table: {Debian release: {column: cell}}."""
    with open(os.path.join(REPO, "README.md"), encoding="utf-8") as f:
        lines = f.read().splitlines()
    header = next(i for i, line in enumerate(lines) if line.startswith("| Debian | QGIS | Python |"))
    columns = [c.strip() for c in lines[header].strip("|").split("|")]
    rows = {}
    for line in lines[header + 2:]:
        if not line.startswith("|"):
            break
        cells = [c.strip() for c in line.strip("|").split("|")]
        rows[cells[0].split()[0]] = dict(zip(columns, cells))
    return rows


def test_the_matrix_holds_debian_12_13_and_unstable_with_their_qgis_versions():
    rows = _readme_matrix()
    assert sorted(rows) == ["bookworm", "sid", "trixie"]
    assert {release: _major_minor(row["QGIS"]) for release, row in rows.items()} == {
        "bookworm": (3, 22), "trixie": (3, 40), "sid": (3, 44)}


def test_qgis_minimum_version_is_the_oldest_qgis_of_the_matrix():
    oldest = min(_major_minor(row["QGIS"]) for row in _readme_matrix().values())
    assert _major_minor(_metadata()["qgisMinimumVersion"]) == oldest == (3, 22)


def test_metadata_names_the_qgis_versions_the_matrix_tested():
    tested = re.search(r"Tested on QGIS ([0-9., and]+?)[;.] ", _metadata()["about"])
    assert tested, "metadata.txt 'about' names no 'Tested on QGIS ...'"
    named = {_major_minor(v) for v in re.findall(r"\d+\.\d+", tested.group(1))}
    assert named == {_major_minor(row["QGIS"]) for row in _readme_matrix().values()}
