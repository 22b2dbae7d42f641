"""The toolbox contract (the shared INTERFACE.md): every algorithm id and every parameter
or output name it lists exists, so outside scripts and models keep working."""

import os
import re

import pytest

from conftest import REPO

CANDIDATES = [os.path.join(os.path.dirname(REPO), "shared", "INTERFACE.md"),
              os.path.join(REPO, "..", "..", "shared", "INTERFACE.md")]
INTERFACE = next((p for p in CANDIDATES if os.path.exists(p)), None)
#: enum values written in backticks in the contract, not parameter names
ENUM_VALUES = {"LSPIV", "DIS"}


def contract_sections():
    text = open(INTERFACE, encoding="utf-8").read()
    for sec in text.split("\n### ")[1:]:
        alg_id = sec.split()[0]
        yield alg_id, set(re.findall(r"`([A-Z][A-Z0-9_]+)`", sec)) - ENUM_VALUES


@pytest.mark.skipif(INTERFACE is None, reason="the shared INTERFACE.md is not beside this checkout")
def test_every_contract_name_exists(riverflow_provider):
    missing = {}
    for alg_id, names in contract_sections():
        alg = riverflow_provider.algorithm(alg_id.split(":", 1)[1])
        assert alg is not None, f"{alg_id} is not in the provider"
        have = {p.name() for p in alg.parameterDefinitions()} | {o.name() for o in alg.outputDefinitions()}
        if names - have:
            missing[alg_id] = sorted(names - have)
    assert not missing, missing


def test_every_algorithm_has_help_and_a_group(riverflow_provider):
    for alg in riverflow_provider.algorithms():
        if alg.id().startswith("riverflow:survey_to"):
            continue  # models: help in their .model3
        assert len(alg.shortHelpString()) > 200, alg.id()
        assert alg.group(), alg.id()


def test_help_is_plain_text_with_a_short_first_paragraph_and_a_url_to_the_shipped_docs(riverflow_provider):
    """Readable in the dialog (one paragraph a line) and in `qgis_process help` (printed as it is): no tags,
    the first paragraph at most ~2 sentences, and helpUrl at the step's section of docs/toolbox.html."""
    import re

    from qgis.PyQt.QtCore import QUrl

    html = open(os.path.join(REPO, "docs", "toolbox.html"), encoding="utf-8").read()
    for alg in riverflow_provider.algorithms():
        text = alg.shortHelpString()
        assert not re.search(r"<\s*/?\s*(b|br|p|li|ul|i|html|body)\b", text, flags=re.I), alg.id()
        first = text.split("\n")[0]
        assert 20 < len(first) <= 400, (alg.id(), first)
        url = QUrl(alg.helpUrl())
        assert url.isLocalFile() and os.path.samefile(url.toLocalFile(), os.path.join(REPO, "docs", "toolbox.html"))
        assert f'id="{url.fragment()}"' in html, alg.id()
