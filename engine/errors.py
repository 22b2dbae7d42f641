"""Errors the engine raises for the user to read.

Every message names the problem and the fix. The Processing layer turns
:class:`RiverFlowError` into ``QgsProcessingException`` unchanged, so write
them for a hydrologist, not for a programmer.
"""


class RiverFlowError(ValueError):
    """A problem with the user's input or environment, with the fix in the text."""


class MissingDependencyError(RiverFlowError):
    """A Python package the step needs is not installed."""


class Cancelled(Exception):
    """The user cancelled; whatever was half-written has been removed."""
