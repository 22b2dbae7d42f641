"""Synthetic river survey with exact ground truth (riverflow:syntheticsurvey).

``create_survey(output_dir, preset="moderate", seed=0, progress=None, **overrides)``
writes a complete survey folder; see :mod:`.survey` for the files and
:mod:`.presets` for the presets and every option.
"""

from .presets import (PRESETS, SurveyParameters, preset_names, randomised_appearance,  # noqa: F401
                      resolve_parameters)
from .survey import SurveyFiles, build_world, create_survey  # noqa: F401
