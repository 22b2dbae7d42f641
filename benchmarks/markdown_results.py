"""Result tables that keep their hand-written reading: a benchmark rewrites its generated tables, and the
reading of them that someone wrote by hand under the READING heading stays below them."""

import os

#: the heading of the hand-written reading of the results, kept when the tables are rewritten
READING = "## Reading"


def write_keeping_reading(path, lines):
    """Write the generated ``lines`` to ``path``, followed by the hand-written reading of the results
    (from the READING heading on) that the file held before, if any."""
    reading = ""
    if os.path.exists(path):
        with open(path, encoding="utf-8") as f:
            old = f.read()
        if READING in old:
            reading = "\n" + old[old.index(READING):]
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n" + reading)
