"""UAV video georeferencing: camera model, GCPs, homography / PnP pose, ortho maps, stabilisation.

Entry point: :func:`georeference_video` (see ``run.py``).
"""

from .run import GeoreferenceResult, georeference_video  # noqa: F401
