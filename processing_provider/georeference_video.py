"""riverflow:georeferencevideo: UAV video -> orthorectified frame stack (paper sec. 2.1, 2.4)."""

from qgis.core import (
    QgsCoordinateReferenceSystem,
    QgsCoordinateTransform,
    QgsFeature,
    QgsFeatureSink,
    QgsField,
    QgsFields,
    QgsGeometry,
    QgsPointXY,
    QgsProcessing,
    QgsProcessingException,
    QgsProcessingOutputNumber,
    QgsProcessingParameterBoolean,
    QgsProcessingParameterCrs,
    QgsProcessingParameterDefinition,
    QgsProcessingParameterExtent,
    QgsProcessingParameterFeatureSink,
    QgsProcessingParameterFeatureSource,
    QgsProcessingParameterFile,
    QgsProcessingParameterNumber,
    QgsProcessingParameterRasterDestination,
    QgsWkbTypes,
)

from .base import RiverFlowAlgorithm, apply_style_on_load
from .field_types import DOUBLE, INT, STRING
from .point_sinks import point_fields, write_points

HELP = """<p>Turns a UAV video (mp4/mov/avi/mkv) or an image sequence into an orthorectified <b>frame stack</b>: a north-up GeoTIFF at one constant ground resolution, one band per frame (gray) or three (RGB), so that each pixel is a fixed ground location and optical-flow pixels convert to metres per second (paper sec. 2.1, Eq. 3).</p>
<p>Lens distortion and perspective are removed in one resampling per frame: a map from every ortho cell to the distorted video pixel is computed once.</p>
<h3>Parameters</h3>
<ul>
<li><b>INPUT</b>: video file; or an image sequence: a folder of numbered images, the first file of a numbered sequence (frame_0001.png, or 0000000000.jpg, 0000000002.jpg, ...: any zero padding, any step in the numbering; the sequence runs from that file on), or a list of image files separated by ';' (or ','). Frames are sorted by their numbers; gaps in the numbering are reported in the log; all images need one size (a file of another size is named and refused); a single image is refused (one frame gives no velocity).</li>
<li><b>FPS</b>: frame rate of the original video or camera (frames per second). It always overrides the rate the video file states; it is required for image sequences and for videos that state no usable rate (find it with <i>ffprobe -v error -select_streams v:0 -show_entries stream=r_frame_rate video.mp4</i> or in the camera's settings). Never assumed. An image sequence numbered in steps of n holds every n-th frame, so its frames are n/FPS seconds apart: numbering 0, 2, 4, ... at FPS 25 gives 12.5 frames/s. The stack's rate is FPS / numbering step / FRAME_STEP (metadata RIVERFLOW_FPS, result FPS).</li>
<li><b>GCPS</b>: ground control points. A QGIS Georeferencer <i>.points</i> file (mapX, mapY, sourceX, sourceY; sourceY is minus the row) or a CSV with header <i>x,y,z,col,row</i> (<i>id</i> optional; col/row in pixels, 0,0 = centre of the top-left pixel; x, y, z in metres). A first line <i>#CRS: EPSG:28992</i> (an EPSG code, another authority id, or WKT) gives their CRS. Measure the GCP pixels on the first frame of the stack (START_FRAME): stabilisation registers every later frame to it. Not needed with HOMOGRAPHY or a pyorc CAMERA configuration.</li>
<li><b>CAMERA</b> (optional): JSON with <i>camera_matrix</i> [[fx,0,cx],[0,fy,cy],[0,0,1]] (pixels) and <i>dist_coeffs</i> [k1,k2,p1,p2,k3] (OpenCV order). Without it the lens is taken as ideal (no distortion). Also a <b>pyorc camera configuration</b> (JSON with camera_matrix, dist_coeffs, gcps {src: pixel [col,row] list, dst: map [x,y] or [x,y,z] list, z_0: water level at the GCP survey, h_ref: the same level on the local gauge}, crs (EPSG number or WKT), resolution, bbox (WKT polygon)): then the GCPs, the CRS, the area of interest (bbox) and the water level (z_0) come from it unless GCPS, CRS, AOI/EXTENT or WATER_LEVEL are given; its resolution is used when RESOLUTION is not set (scripts, qgis_process). It needs camera_matrix and at least 4 x,y GCPs (on the water surface) or 6 x,y,z GCPs.</li>
<li><b>HOMOGRAPHY</b> (optional): instead of GCPS, for nadir or planar views: a 3x3 matrix mapping pixel (col, row; 0,0 = centre of the top-left pixel) to map (x, y) on the water surface, as a JSON list of three lists (RIVeR's transformation.json form). With a CAMERA file it maps undistorted pixels. Without CRS its x, y are taken as metres of a local engineering CRS (the log says so). Singular matrices and mirrored views are refused. Default extent: the image's footprint.</li>
<li><b>AOI</b> (optional): polygons of the area of interest: the stack covers their bounding box (unless EXTENT is set) and cells outside them are nodata (0).</li>
<li><b>WATER_LEVEL</b> (optional, m, same vertical datum as the GCP z): with z values for all GCPs this selects the full 3D camera pose from at least 6 GCPs (PnP with CAMERA, a direct linear transform without) and every ortho cell is projected from the water plane z = WATER_LEVEL: use it for oblique views. Empty: a plane homography from at least 4 GCPs (near-nadir views, or GCPs on the water surface).</li>
<li><b>CRS</b> (optional): CRS of the GCP coordinates and of the output, a projected CRS in metres. Default: the GCP file's (or the pyorc configuration's).</li>
<li><b>RESOLUTION</b>: ground resolution of the stack, m/px (default 0.01).</li>
<li><b>EXTENT</b> (optional): area of the stack. Default: the AOI's bounding box, else the bounding box of the GCPs (of the image's footprint for HOMOGRAPHY).</li>
<li><b>START_FRAME</b>, <b>END_FRAME</b> (-1 = last, inclusive), <b>FRAME_STEP</b>: which source frames (0-based indices) go into the stack; the stack's frame rate is the source's divided by FRAME_STEP.</li>
<li><b>STABILIZE</b>: remove camera jitter by registering each frame to the first one on features that do not move (banks). A frame that cannot be registered is named in the log and in the stack metadata; above 20% of such frames the run stops.</li>
<li><b>WATER_MASK</b> (optional): polygons of the water surface; no stabilisation features are taken inside (recommended when the river fills much of the view).</li>
<li><b>GRAYSCALE</b>: one gray band per frame instead of three (RGB).</li>
<li><b>MAX_RMSE_PX</b> (default 10; 0 = no limit): quality gate. The GCP residuals are reported per GCP (log, OUTPUT_GCPS); an RMSE above 2 px is a warning; above MAX_RMSE_PX the run is refused, naming the GCPs with the largest residuals. A grid under 64 x 64 cells (e.g. longitude/latitude numbers under a projected CRS) or covering under 1% of the image is refused too. With exactly the minimum number of GCPs of the model (4 for the homography) the residuals are zero by construction and the log says so.</li>
<li><b>MAX_SIZE_GB</b>: refuse stacks larger than this (GiB, uncompressed), besides refusing stacks larger than the free disk.</li>
<li><b>COMPRESS_STACK</b> (default on): store the stack's tiles ZSTD-compressed (lossless). Off: uncompressed, and tiles the camera never sees are not stored at all. Compression is most of the CPU time of an RGB frame: on 2 CPU cores, 1000 frames of a 1080p RGB video to a 2000 x 1500 px stack ran at 22 frames/s compressed and 31 uncompressed; a real river clip at 19 and 38 frames/s, its uncompressed stack 1.4 times larger (6.6 against 4.8 MB a frame; benchmarks/results/georeference.md). The pixels are the same either way; turn it off for long clips on a fast, large disk.</li>
</ul>
<h3>Outputs</h3>
<ul>
<li><b>OUTPUT</b>: the frame stack (metadata RIVERFLOW_FPS, RIVERFLOW_FRAMES, RIVERFLOW_CHANNELS, RIVERFLOW_SOURCE, RIVERFLOW_SOURCE_FPS = FPS of the recording, RIVERFLOW_NUMBERING_STEP for sequences; band descriptions "frame k t=seconds", time since the first frame of the source).</li>
<li><b>OUTPUT_GCPS</b>: the GCPs with residual_px (image, pixels) and residual_m (ground, metres).</li>
<li><b>OUTPUT_FOOTPRINT</b>: polygon of the ortho area the camera sees.</li>
<li>Results RMSE_PX, RMSE_M (GCP root mean square residuals; NaN without GCPs), FRAMES, FPS (of the stack).</li>
</ul>"""


class GeoreferenceVideoAlgorithm(RiverFlowAlgorithm):
    group_key = "georeference"

    def name(self):
        return "georeferencevideo"

    def displayName(self):
        return "Georeference UAV video"

    def shortHelpString(self):
        return HELP

    def initAlgorithm(self, config=None):
        self.addParameter(QgsProcessingParameterFile(
            "INPUT", "Video or image sequence", behavior=QgsProcessingParameterFile.File,
            fileFilter="Videos and images (*.mp4 *.MP4 *.mov *.MOV *.avi *.mkv *.m4v *.png *.jpg *.jpeg *.tif *.tiff);;All files (*)"))
        self.addParameter(QgsProcessingParameterNumber(
            "FPS", "Frame rate of the original video / camera (frames/s; required for image sequences)",
            QgsProcessingParameterNumber.Double, None, optional=True, minValue=0.001))
        self.addParameter(QgsProcessingParameterFile(
            "GCPS", "Ground control points (.points or CSV x,y,z,col,row)", behavior=QgsProcessingParameterFile.File,
            fileFilter="GCP files (*.points *.csv *.txt);;All files (*)", optional=True))
        self.addParameter(QgsProcessingParameterFile(
            "CAMERA", "Camera calibration or pyorc camera configuration (JSON)",
            behavior=QgsProcessingParameterFile.File, fileFilter="Camera JSON (*.json);;All files (*)", optional=True))
        self.addParameter(QgsProcessingParameterFile(
            "HOMOGRAPHY", "Homography pixel -> map (JSON 3x3, instead of GCPS)",
            behavior=QgsProcessingParameterFile.File, fileFilter="JSON (*.json);;All files (*)", optional=True))
        self.addParameter(QgsProcessingParameterFeatureSource(
            "AOI", "Area of interest (crop to it, nodata outside)", [QgsProcessing.TypeVectorPolygon], optional=True))
        self.addParameter(QgsProcessingParameterNumber(
            "WATER_LEVEL", "Water level (m, GCP vertical datum; selects the 3D camera pose)",
            QgsProcessingParameterNumber.Double, optional=True))
        self.addParameter(QgsProcessingParameterCrs("CRS", "CRS of the GCPs and the output (metric, projected)",
                                                    optional=True))
        self.addParameter(QgsProcessingParameterNumber(
            "RESOLUTION", "Ground resolution (m/px)", QgsProcessingParameterNumber.Double, 0.01,
            minValue=0.0005, maxValue=10.0))
        self.addParameter(QgsProcessingParameterExtent("EXTENT", "Ortho extent (default: the GCPs' area)",
                                                       optional=True))
        self.addParameter(QgsProcessingParameterNumber("START_FRAME", "First frame (0-based)",
                                                       QgsProcessingParameterNumber.Integer, 0, minValue=0))
        self.addParameter(QgsProcessingParameterNumber("END_FRAME", "Last frame (-1 = last)",
                                                       QgsProcessingParameterNumber.Integer, -1, minValue=-1))
        self.addParameter(QgsProcessingParameterNumber("FRAME_STEP", "Frame step",
                                                       QgsProcessingParameterNumber.Integer, 1, minValue=1))
        self.addParameter(QgsProcessingParameterBoolean("STABILIZE", "Remove camera jitter (stabilise)", True))
        self.addParameter(QgsProcessingParameterFeatureSource(
            "WATER_MASK", "Water area, excluded from stabilisation features", [QgsProcessing.TypeVectorPolygon],
            optional=True))
        self.addParameter(QgsProcessingParameterBoolean("GRAYSCALE", "Gray frames (one band per frame)", False))
        advanced = [
            QgsProcessingParameterNumber("MAX_RMSE_PX", "Refuse a GCP RMSE above (px)",
                                         QgsProcessingParameterNumber.Double, 10.0, minValue=0.0),
            QgsProcessingParameterNumber("MAX_SIZE_GB", "Largest stack to write (GiB, uncompressed)",
                                         QgsProcessingParameterNumber.Double, 200.0, minValue=0.000001),
            QgsProcessingParameterBoolean("COMPRESS_STACK", "Compress the frame stack (ZSTD; off: faster to write, "
                                          "larger)", True),
        ]
        for p in advanced:
            p.setFlags(p.flags() | QgsProcessingParameterDefinition.FlagAdvanced)
            self.addParameter(p)
        self.addParameter(QgsProcessingParameterRasterDestination("OUTPUT", "Frame stack"))
        self.addParameter(QgsProcessingParameterFeatureSink("OUTPUT_GCPS", "GCP residuals",
                                                            QgsProcessing.TypeVectorPoint, optional=True))
        self.addParameter(QgsProcessingParameterFeatureSink("OUTPUT_FOOTPRINT", "Ortho footprint",
                                                            QgsProcessing.TypeVectorPolygon, optional=True))
        for name, desc in (("RMSE_PX", "GCP RMSE (px)"), ("RMSE_M", "GCP RMSE (m)"),
                           ("FRAMES", "Frames written"), ("FPS", "Frame rate of the stack (frames/s)")):
            self.addOutput(QgsProcessingOutputNumber(name, desc))

    def run_step(self, parameters, context, feedback):
        from ..engine.georeference import georeference_video
        from ..engine.georeference.options import GeoreferenceOptions
        from ..engine.georeference.run import input_crs_text

        input_path = self.parameterAsFile(parameters, "INPUT", context)
        gcps_path = self.parameterAsFile(parameters, "GCPS", context) or None
        camera_path = self.parameterAsFile(parameters, "CAMERA", context) or None
        homography_path = self.parameterAsFile(parameters, "HOMOGRAPHY", context) or None
        water_level = None
        if parameters.get("WATER_LEVEL") not in (None, ""):
            water_level = self.parameterAsDouble(parameters, "WATER_LEVEL", context)
        fps = None
        if parameters.get("FPS") not in (None, ""):
            fps = self.parameterAsDouble(parameters, "FPS", context)
        resolution = None  # unset: a pyorc configuration's, else 0.01
        if parameters.get("RESOLUTION") not in (None, ""):
            resolution = self.parameterAsDouble(parameters, "RESOLUTION", context)
        max_rmse = self.parameterAsDouble(parameters, "MAX_RMSE_PX", context)
        crs = self.parameterAsCrs(parameters, "CRS", context)
        if crs.isValid():
            crs_wkt = crs.toWkt(QgsCoordinateReferenceSystem.WKT_PREFERRED_GDAL)
        else:
            crs_wkt = None
            crs = crs_from_text(input_crs_text(gcps_path, camera_path))
        if crs.isValid() and crs.isGeographic():
            raise QgsProcessingException(
                f"The CRS {crs.authid() or crs.description()} is geographic (degrees). Orthorectification needs a "
                "metric projected CRS (RESOLUTION is in m/px): reproject the GCPs to the local UTM zone or "
                "national grid and set CRS.")
        extent = None
        if parameters.get("EXTENT") not in (None, ""):
            # an invalid CRS (none known yet), never None: sip refuses None here
            rect = self.parameterAsExtent(parameters, "EXTENT", context, crs)
            if not rect.isNull() and rect.width() > 0:
                extent = (rect.xMinimum(), rect.yMinimum(), rect.xMaximum(), rect.yMaximum())
        water = self._polygons(parameters, "WATER_MASK", context, crs)
        aoi = self._polygons(parameters, "AOI", context, crs, as_wkt=True)
        options = GeoreferenceOptions(
            camera_path=camera_path, water_level=water_level, crs_wkt=crs_wkt, resolution=resolution,
            extent=extent, start_frame=self.parameterAsInt(parameters, "START_FRAME", context),
            end_frame=self.parameterAsInt(parameters, "END_FRAME", context),
            frame_step=self.parameterAsInt(parameters, "FRAME_STEP", context),
            stabilize=self.parameterAsBool(parameters, "STABILIZE", context),
            grayscale=self.parameterAsBool(parameters, "GRAYSCALE", context),
            fps=fps, water_polygons=water, homography_path=homography_path, aoi_polygons=aoi,
            max_rmse_px=max_rmse if max_rmse > 0 else None,
            size_limit=self.parameterAsDouble(parameters, "MAX_SIZE_GB", context) * 1024**3,
            compress=self.parameterAsBool(parameters, "COMPRESS_STACK", context))
        result = georeference_video(input_path, gcps_path, self.parameterAsFileOutput(parameters, "OUTPUT", context),
                                    options, progress=self.progress(feedback))

        out_crs = crs_from_text(result.grid.crs_wkt)
        outputs = {"OUTPUT": result.output_path, "RMSE_PX": result.rmse_px, "RMSE_M": result.rmse_m,
                   "FRAMES": result.frames, "FPS": result.fps}
        # Vector sinks are created only now, after the stack is complete.
        fields = point_fields([("id", STRING), ("x", DOUBLE), ("y", DOUBLE), ("z", DOUBLE), ("col", DOUBLE),
                               ("row", DOUBLE), ("residual_px", DOUBLE), ("residual_m", DOUBLE)])
        g = result.gcps
        dest = write_points(self, parameters, "OUTPUT_GCPS", context, fields, out_crs,
                            ((g.world[i, 0], g.world[i, 1],
                              [gid, g.world[i, 0], g.world[i, 1], g.world[i, 2], g.pixels[i, 0], g.pixels[i, 1],
                               result.residual_px[i], result.residual_m[i]]) for i, gid in enumerate(g.ids)))
        if dest is not None:
            outputs["OUTPUT_GCPS"] = dest
            apply_style_on_load(context, dest, "gcp_residuals.qml", "GCP residuals")
        fp_fields = QgsFields()
        for name, kind in (("area_m2", DOUBLE), ("resolution", DOUBLE),
                           ("method", STRING), ("frames", INT)):
            fp_fields.append(QgsField(name, kind))
        sink, dest = self.parameterAsSink(parameters, "OUTPUT_FOOTPRINT", context, fp_fields,
                                          QgsWkbTypes.Polygon, out_crs)
        if sink is not None:
            ring = [QgsPointXY(float(x), float(y)) for x, y in result.footprint]
            if ring:
                geom = QgsGeometry.fromPolygonXY([ring + ring[:1]])
                f = QgsFeature(fp_fields)
                f.setGeometry(geom)
                f.setAttributes([geom.area(), result.grid.res, result.method, result.frames])
                sink.addFeature(f, QgsFeatureSink.FastInsert)
            outputs["OUTPUT_FOOTPRINT"] = dest
            apply_style_on_load(context, dest, "footprint.qml", "Ortho footprint")
        check = (f"GCP RMSE {result.rmse_px:.3f} px, {result.rmse_m:.4f} m" if len(result.gcps)
                 else "no GCPs to check it")
        feedback.pushInfo(f"{result.frames} frames at {result.fps:g} frames/s, {result.grid.width} x "
                          f"{result.grid.height} px at {result.grid.res} m/px; {check} ({result.method})")
        return outputs

    def _polygons(self, parameters, name, context, crs, as_wkt=False):
        """Polygons of a layer parameter in ``crs``: outer rings (n, 2) arrays, or WKT geometries."""
        import numpy as np

        source = self.parameterAsSource(parameters, name, context)
        if source is None:
            return None
        transform = None
        if crs.isValid() and source.sourceCrs().isValid() and source.sourceCrs() != crs:
            transform = QgsCoordinateTransform(source.sourceCrs(), crs, context.transformContext())
        out = []
        for feat in source.getFeatures():
            geom = QgsGeometry(feat.geometry())
            if geom.isEmpty():
                continue
            if transform is not None:
                geom.transform(transform)
            if as_wkt:
                out.append(geom.asWkt())
                continue
            polys = geom.asMultiPolygon() if geom.isMultipart() else [geom.asPolygon()]
            for poly in polys:
                if poly:
                    out.append(np.array([[p.x(), p.y()] for p in poly[0]]))
        return out or None


def crs_from_text(text):
    """QGIS CRS of 'EPSG:28992', another AUTHID, a bare EPSG number or WKT (invalid when empty or unknown)."""
    crs = QgsCoordinateReferenceSystem()
    text = (text or "").strip()
    if not text:
        return crs
    if text.isdigit():
        text = f"EPSG:{text}"
    crs.createFromUserInput(text)
    if not crs.isValid():  # e.g. a WKT that PROJ reads only through GDAL's normalisation
        from ..engine.errors import RiverFlowError
        from ..engine.georeference.crs import crs_to_wkt

        try:
            crs = QgsCoordinateReferenceSystem.fromWkt(crs_to_wkt(text))
        except RiverFlowError:
            crs = QgsCoordinateReferenceSystem()
    return crs
