"""Every setting of the georeferencing stage, defined once.

``riverflow:georeferencevideo`` builds one :class:`GeoreferenceOptions` from
its parameters, the engine's keyword entry point
(``georeference_video(video, gcps, output, resolution=..., ...)``) builds one
from its keywords, and ``engine.georeference.run`` reads nothing else. The
inputs that name the view (video, GCP file, output) stay arguments of their
own. The values are checked where they are used (the video reader checks
the frame range, the grid its size), with messages that name the parameter.
"""

import dataclasses
from typing import Optional, Sequence

from ..geotiff import DEFAULT_SIZE_LIMIT
from .quality import DEFAULT_MAX_RMSE_PX


@dataclasses.dataclass(frozen=True)
class GeoreferenceOptions:
    """The settings of one georeferencing run (toolbox names in the comments)."""

    #: CAMERA: intrinsics + lens model (JSON), or a pyorc camera configuration
    camera_path: Optional[str] = None
    #: WATER_LEVEL: elevation z_0 of the water surface (m, in the GCPs' vertical datum)
    water_level: Optional[float] = None
    #: CRS of the GCPs (WKT), when the GCP file does not say
    crs_wkt: Optional[str] = None
    #: RESOLUTION (m/px); None: the pyorc configuration's, else DEFAULT_RESOLUTION
    resolution: Optional[float] = None
    #: EXTENT (xmin, ymin, xmax, ymax) in the output CRS; None: the AOI's bounding box, else the GCPs'
    extent: Optional[Sequence[float]] = None
    #: START_FRAME, END_FRAME (-1: the last), FRAME_STEP
    start_frame: int = 0
    end_frame: int = -1
    frame_step: int = 1
    #: STABILIZE: register every frame to the first on the ground outside the water
    stabilize: bool = True
    #: GRAYSCALE: one band per frame instead of three
    grayscale: bool = False
    #: FPS of the recording (overrides the container's; required for image sequences)
    fps: Optional[float] = None
    #: WATER_POLYGONS as rings (n, 2) of map coordinates, left out of the stabilisation features
    water_polygons: Optional[list] = None
    #: MAX_SIZE_GB in bytes
    size_limit: float = DEFAULT_SIZE_LIMIT
    #: HOMOGRAPHY: a pixel -> map matrix file, instead of GCPs
    homography_path: Optional[str] = None
    #: AOI as WKT polygons: the stack covers their bounding box, cells outside are nodata
    aoi_polygons: Optional[list] = None
    #: MAX_RMSE_PX: refuse a GCP fit worse than this (None: no limit)
    max_rmse_px: Optional[float] = DEFAULT_MAX_RMSE_PX
    #: GDAL's compression threads (None: the cores beyond two, geotiff.FrameStackWriter)
    threads: Optional[int] = None
    #: COMPRESS_STACK: ZSTD-compressed tiles (smaller files); False: uncompressed, faster to write
    compress: bool = True
