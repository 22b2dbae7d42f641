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
