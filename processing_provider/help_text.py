"""Help text that reads the same in the toolbox dialog and in ``qgis_process help``.

The dialog turns each line of ``shortHelpString`` into a paragraph; ``qgis_process help`` prints the
text as it is, tags included. So the help is plain text: a short first paragraph saying what the step
does, then one line per parameter or output ("- NAME: ..."). The algorithms keep writing their help
with the few tags they always used (<p>, <br>, <b>, <ul>/<li>); :func:`plain_help` turns it into
that plain form. ``helpUrl`` points at the step's section of the shipped reference,
``docs/toolbox.html`` (generated with docs/TOOLBOX.md by scripts/make_toolbox_doc.py).
"""

import html
import os
import re

DOCS_DIR = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "docs")
TOOLBOX_HTML = os.path.join(DOCS_DIR, "toolbox.html")
#: a first paragraph longer than this is cut after its first sentence
FIRST_PARAGRAPH_MAX = 320


def plain_help(text):
    """Plain-text help from the algorithms' light HTML: paragraphs on lines, bullets as '- '."""
    if not text:
        return ""
    t = re.sub(r"(?is)<\s*(html|body|/html|/body)[^>]*>", "", text)
    t = re.sub(r"(?i)<\s*br\s*/?\s*>", "\n", t)
    t = re.sub(r"(?i)<\s*li[^>]*>", "\n- ", t)
    t = re.sub(r"(?i)<\s*/?\s*(p|ul|ol|div|h\d)[^>]*>", "\n", t)
    t = re.sub(r"<[^>]+>", "", t)
    t = html.unescape(t)
    lines = [re.sub(r"[ \t]+", " ", line).strip() for line in t.split("\n")]
    lines = [line for line in lines if line]
    if not lines:
        return ""
    first = lines[0]
    if len(first) > FIRST_PARAGRAPH_MAX:
        cut = re.search(r"[.:;]\s", first[60:])
        if cut:
            end = 60 + cut.end()
            lines[0:1] = [first[:end].strip(), first[end:].strip()]
    return lines[0] + ("\n\n" + "\n".join(lines[1:]) if len(lines) > 1 else "")


def help_url(anchor):
    """A file:// URL of the step's section in the shipped docs/toolbox.html ('' when not shipped)."""
    if not os.path.exists(TOOLBOX_HTML):
        return ""
    from qgis.PyQt.QtCore import QUrl

    url = QUrl.fromLocalFile(TOOLBOX_HTML)
    url.setFragment(anchor)
    return url.toString()


def anchor_for(algorithm_id):
    """The id of an algorithm's section in docs/toolbox.html: 'riverflow:estimatevelocity' -> 'estimatevelocity'."""
    return algorithm_id.split(":")[-1]
