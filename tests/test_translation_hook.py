"""What a user reads passes through Qt's translation hook (issue 20): a translator in the ``RiverFlow``
context changes the step's name, group, parameter and output descriptions and the plugin's menu, and
leaves the parameter names (the INTERFACE.md contract) alone."""

import pytest

GERMAN = {"Frame stack": "Bildstapel", "Estimate surface velocity": "Oberflächengeschwindigkeit schätzen",
          "4 Velocity": "4 Geschwindigkeit", "Check dependencies…": "Abhängigkeiten prüfen…"}


@pytest.fixture
def german(qgis_app):
    from qgis.PyQt.QtCore import QCoreApplication, QTranslator

    class Dictionary(QTranslator):
        def translate(self, context, text, disambiguation=None, n=-1):
            return GERMAN.get(text) if context == "RiverFlow" else None  # None: no translation

        def isEmpty(self):  # noqa: N802 (Qt API)
            return False

    translator = Dictionary()
    QCoreApplication.installTranslator(translator)
    yield translator
    QCoreApplication.removeTranslator(translator)


def test_a_translator_in_the_riverflow_context_translates_the_dialog_not_the_contract(german):
    from riverflow.processing_provider.estimate_velocity import EstimateVelocityAlgorithm

    alg = EstimateVelocityAlgorithm()
    alg.initAlgorithm({})
    assert alg.displayName() == "Oberflächengeschwindigkeit schätzen"
    assert alg.group() == "4 Geschwindigkeit"
    frames = alg.parameterDefinition("FRAMES")
    assert frames is not None and frames.description() == "Bildstapel"
    # untranslated text stays as written
    assert alg.parameterDefinition("METHOD").description() == "Method"
    assert alg.name() == "estimatevelocity"


def test_without_a_translator_every_text_is_as_written(qgis_app):
    from riverflow.processing_provider.estimate_velocity import EstimateVelocityAlgorithm

    alg = EstimateVelocityAlgorithm()
    alg.initAlgorithm({})
    assert alg.displayName() == "Estimate surface velocity"
    assert alg.parameterDefinition("FRAMES").description() == "Frame stack"


def test_the_plugin_menu_goes_through_the_same_hook(german):
    from riverflow.plugin.riverflow_plugin import tr

    assert tr("Check dependencies…") == "Abhängigkeiten prüfen…"
    assert tr("About RiverFlow…") == "About RiverFlow…"
