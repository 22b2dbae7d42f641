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
from qgis.PyQt.QtCore import QVariant

from .base import RiverFlowAlgorithm, apply_style_on_load

HELP = """<p>Turns a UAV video (mp4/mov/avi/mkv) or an image sequence into an orthorectified <b>frame stack</b>: a north-up GeoTIFF at one constant ground resolution, one band per frame (gray) or three (RGB), so that each pixel is a fixed ground location and optical-flow pixels convert to metres per second (paper sec. 2.1, Eq. 3).</p>
<p>Lens distortion and perspective are removed in one resampling per frame: a map from every ortho cell to the distorted video pixel is computed once.</p>
<h3>Parameters</h3>
<ul>
<li><b>INPUT</b>: video file, or a folder of numbered images, or the first file of a numbered sequence (frame_0001.png ...).</li>
<li><b>GCPS</b>: ground control points. A QGIS Georeferencer <i>.points</i> file (mapX, mapY, sourceX, sourceY; sourceY is minus the row; its <i>#CRS:</i> line gives the CRS) or a CSV with header <i>x,y,z,col,row</i> (<i>id</i> optional; col/row in pixels, 0,0 = centre of the top-left pixel; x, y, z in metres). Measure the GCP pixels on the first frame of the stack (START_FRAME): stabilisation registers every later frame to it.</li>
<li><b>CAMERA</b> (optional): JSON with <i>camera_matrix</i> [[fx,0,cx],[0,fy,cy],[0,0,1]] (pixels) and <i>dist_coeffs</i> [k1,k2,p1,p2,k3] (OpenCV order). Without it the lens is taken as ideal (no distortion).</li>
<li><b>WATER_LEVEL</b> (optional, m, same vertical datum as the GCP z): with z values for all GCPs this selects the full 3D camera pose from at least 6 GCPs (PnP with CAMERA, a direct linear transform without) and every ortho cell is projected from the water plane z = WATER_LEVEL: use it for oblique views. Empty: a plane homography from at least 4 GCPs (near-nadir views, or GCPs on the water surface).</li>
<li><b>CRS</b> (optional): CRS of the GCP coordinates and of the output, a projected CRS in metres. Default: the GCP file's.</li>
<li><b>RESOLUTION</b>: ground resolution of the stack, m/px (default 0.01).</li>
<li><b>EXTENT</b> (optional): area of the stack. Default: the bounding box of the GCPs.</li>
<li><b>START_FRAME</b>, <b>END_FRAME</b> (-1 = last, inclusive), <b>FRAME_STEP</b>: which source frames (0-based indices) go into the stack; the stack's frame rate is the video's divided by FRAME_STEP.</li>
<li><b>STABILIZE</b>: remove camera jitter by registering each frame to the first one on features that do not move (banks). A frame that cannot be registered is named in the log and in the stack metadata; above 20% of such frames the run stops.</li>
<li><b>WATER_MASK</b> (optional): polygons of the water surface; no stabilisation features are taken inside (recommended when the river fills much of the view).</li>
<li><b>GRAYSCALE</b>: one gray band per frame instead of three (RGB).</li>
<li><b>FPS</b>: frame rate of an image sequence (frames per second), or of a video whose file states none; ignored for videos that state theirs.</li>
<li><b>MAX_SIZE_GB</b>: refuse stacks larger than this (GiB, uncompressed), besides refusing stacks larger than the free disk.</li>
</ul>
<h3>Outputs</h3>
<ul>
<li><b>OUTPUT</b>: the frame stack (metadata RIVERFLOW_FPS, RIVERFLOW_FRAMES, RIVERFLOW_CHANNELS, RIVERFLOW_SOURCE; band descriptions "frame k t=seconds", time since the start of the video).</li>
<li><b>OUTPUT_GCPS</b>: the GCPs with residual_px (image, pixels) and residual_m (ground, metres).</li>
<li><b>OUTPUT_FOOTPRINT</b>: polygon of the ortho area the camera sees.</li>
<li>Results RMSE_PX, RMSE_M (GCP root mean square residuals), FRAMES, FPS (of the stack).</li>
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
        self.addParameter(QgsProcessingParameterFile(
            "GCPS", "Ground control points (.points or CSV x,y,z,col,row)", behavior=QgsProcessingParameterFile.File,
            fileFilter="GCP files (*.points *.csv *.txt);;All files (*)"))
        self.addParameter(QgsProcessingParameterFile(
            "CAMERA", "Camera calibration (JSON)", behavior=QgsProcessingParameterFile.File,
            fileFilter="Camera JSON (*.json);;All files (*)", optional=True))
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
            QgsProcessingParameterNumber("FPS", "Frame rate of an image sequence (frames/s)",
                                         QgsProcessingParameterNumber.Double, 25.0, minValue=0.001),
            QgsProcessingParameterNumber("MAX_SIZE_GB", "Largest stack to write (GiB, uncompressed)",
                                         QgsProcessingParameterNumber.Double, 200.0, minValue=0.000001),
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
        from ..engine.georeference.gcps import read_gcps

        input_path = self.parameterAsFile(parameters, "INPUT", context)
        gcps_path = self.parameterAsFile(parameters, "GCPS", context)
        camera_path = self.parameterAsFile(parameters, "CAMERA", context) or None
        water_level = None
        if parameters.get("WATER_LEVEL") not in (None, ""):
            water_level = self.parameterAsDouble(parameters, "WATER_LEVEL", context)
        crs = self.parameterAsCrs(parameters, "CRS", context)
        if crs.isValid():
            crs_wkt = crs.toWkt(QgsCoordinateReferenceSystem.WKT_PREFERRED_GDAL)
        else:
            crs_wkt = read_gcps(gcps_path).crs_wkt
            crs = QgsCoordinateReferenceSystem.fromWkt(crs_wkt) if crs_wkt else QgsCoordinateReferenceSystem()
        if crs.isValid() and crs.isGeographic():
            raise QgsProcessingException(
                f"The CRS {crs.authid() or crs.description()} is geographic (degrees). Orthorectification needs a "
                "metric projected CRS (RESOLUTION is in m/px): reproject the GCPs to the local UTM zone or "
                "national grid and set CRS.")
        extent = None
        if parameters.get("EXTENT") not in (None, ""):
            rect = self.parameterAsExtent(parameters, "EXTENT", context, crs if crs.isValid() else None)
            if not rect.isNull() and rect.width() > 0:
                extent = (rect.xMinimum(), rect.yMinimum(), rect.xMaximum(), rect.yMaximum())
        water = self._water_polygons(parameters, context, crs)
        result = georeference_video(
            input_path, gcps_path, self.parameterAsFileOutput(parameters, "OUTPUT", context),
            camera_path=camera_path, water_level=water_level, crs_wkt=crs_wkt,
            resolution=self.parameterAsDouble(parameters, "RESOLUTION", context), extent=extent,
            start_frame=self.parameterAsInt(parameters, "START_FRAME", context),
            end_frame=self.parameterAsInt(parameters, "END_FRAME", context),
            frame_step=self.parameterAsInt(parameters, "FRAME_STEP", context),
            stabilize=self.parameterAsBool(parameters, "STABILIZE", context),
            grayscale=self.parameterAsBool(parameters, "GRAYSCALE", context),
            fps=self.parameterAsDouble(parameters, "FPS", context), water_polygons=water,
            size_limit=self.parameterAsDouble(parameters, "MAX_SIZE_GB", context) * 1024**3,
            progress=self.progress(feedback))

        out_crs = QgsCoordinateReferenceSystem.fromWkt(result.grid.crs_wkt)
        outputs = {"OUTPUT": result.output_path, "RMSE_PX": result.rmse_px, "RMSE_M": result.rmse_m,
                   "FRAMES": result.frames, "FPS": result.fps}
        # Vector sinks are created only now, after the stack is complete.
        fields = QgsFields()
        for name, kind in (("id", QVariant.String), ("x", QVariant.Double), ("y", QVariant.Double),
                           ("z", QVariant.Double), ("col", QVariant.Double), ("row", QVariant.Double),
                           ("residual_px", QVariant.Double), ("residual_m", QVariant.Double)):
            fields.append(QgsField(name, kind))
        sink, dest = self.parameterAsSink(parameters, "OUTPUT_GCPS", context, fields, QgsWkbTypes.Point, out_crs)
        if sink is not None:
            g = result.gcps
            for i, gid in enumerate(g.ids):
                f = QgsFeature(fields)
                f.setGeometry(QgsGeometry.fromPointXY(QgsPointXY(float(g.world[i, 0]), float(g.world[i, 1]))))
                z = float(g.world[i, 2])
                f.setAttributes([gid, float(g.world[i, 0]), float(g.world[i, 1]), z if z == z else None,
                                 float(g.pixels[i, 0]), float(g.pixels[i, 1]), float(result.residual_px[i]),
                                 float(result.residual_m[i])])
                sink.addFeature(f, QgsFeatureSink.FastInsert)
            outputs["OUTPUT_GCPS"] = dest
            apply_style_on_load(context, dest, "gcp_residuals.qml", "GCP residuals")
        fp_fields = QgsFields()
        for name, kind in (("area_m2", QVariant.Double), ("resolution", QVariant.Double),
                           ("method", QVariant.String), ("frames", QVariant.Int)):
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
        feedback.pushInfo(f"{result.frames} frames at {result.fps:g} frames/s, {result.grid.width} x "
                          f"{result.grid.height} px at {result.grid.res} m/px; GCP RMSE {result.rmse_px:.3f} px, "
                          f"{result.rmse_m:.4f} m ({result.method})")
        return outputs

    def _water_polygons(self, parameters, context, crs):
        import numpy as np

        source = self.parameterAsSource(parameters, "WATER_MASK", context)
        if source is None:
            return None
        transform = None
        if crs.isValid() and source.sourceCrs().isValid() and source.sourceCrs() != crs:
            transform = QgsCoordinateTransform(source.sourceCrs(), crs, context.transformContext())
        rings = []
        for feat in source.getFeatures():
            geom = QgsGeometry(feat.geometry())
            if geom.isEmpty():
                continue
            if transform is not None:
                geom.transform(transform)
            polys = geom.asMultiPolygon() if geom.isMultipart() else [geom.asPolygon()]
            for poly in polys:
                if poly:
                    rings.append(np.array([[p.x(), p.y()] for p in poly[0]]))
        return rings or None
