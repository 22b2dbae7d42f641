"""riverflow:extractframe — one video frame as an image for QGIS's Georeferencer (engine.georeference.frame)."""

from qgis.core import (
    QgsProcessingOutputNumber,
    QgsProcessingParameterFile,
    QgsProcessingParameterFileDestination,
    QgsProcessingParameterNumber,
)

from .base import RiverFlowAlgorithm

HELP = """<p>Writes one frame of a UAV video or image sequence as a PNG or TIFF image, to measure ground control points on it in QGIS's Georeferencer (Layer &gt; Georeferencer) for riverflow:georeferencevideo. The frame is read with the same reader as the georeferencing, so FRAME k here is frame k of its START_FRAME / END_FRAME.</p>
<p><b>Workflow</b>: extract FRAME = the START_FRAME you will give georeferencevideo (it registers every later frame to that one); open the image in the Georeferencer (it has no georeference: the Georeferencer works in its pixels); click each GCP and type its map coordinates; save the points (File &gt; Save GCP Points as...). The <i>.points</i> file (mapX, mapY, sourceX, sourceY; sourceY is minus the row) goes straight into georeferencevideo's GCPS, with or without georeferencevideo's CAMERA: it reads GCP pixels as raw-video pixels and removes the lens distortion itself.</p>
<h3>Parameters</h3>
<ul>
<li><b>INPUT</b>: video file (mp4/mov/avi/mkv...), a folder of numbered images, or the first file of a numbered sequence (frame_0001.png ...), as for georeferencevideo.</li>
<li><b>FRAME</b>: 0-based index of the frame in the source (0 = the first). A frame beyond the last one is refused with the source's frame count.</li>
<li><b>CAMERA</b> (optional): camera calibration JSON as for georeferencevideo (<i>camera_matrix</i> [[fx,0,cx],[0,fy,cy],[0,0,1]] in pixels, <i>dist_coeffs</i> k1,k2,p1,p2[,k3] in OpenCV order; a calibration for another image size is refused). With it the frame is undistorted with exactly the georeferencing's lens model: the output is the ideal pinhole image with the same camera_matrix and size, in which a raw pixel appears where the OpenCV undistortion puts it (the pixels georeferencevideo's homography and camera pose work in). Straight edges (banks, walls, markings) become straight, which helps to judge the view and the calibration; black marks output pixels outside the raw frame or beyond the zone where the distortion polynomial is trusted. <b>Note</b>: georeferencevideo reads GCPS pixels as raw-frame pixels and undistorts them itself with its CAMERA, so points picked on an undistorted frame would have the distortion removed twice. Measure the GCPs on the frame extracted without CAMERA; use the undistorted frame to check the lens model and the view.</li>
<li><b>OUTPUT</b>: the image, PNG (.png) or TIFF (.tif, .tiff), 8-bit colour, the size of the video frame; written only once the frame was read.</li>
</ul>
<p>Results: WIDTH, HEIGHT (pixels of the image), FRAMES (frames in the source, as its container announces them).</p>"""


class ExtractFrameAlgorithm(RiverFlowAlgorithm):
    group_key = "georeference"

    def name(self):
        return "extractframe"

    def displayName(self):
        return "Extract a video frame"

    def shortHelpString(self):
        return HELP

    def initAlgorithm(self, config=None):
        self.addParameter(QgsProcessingParameterFile(
            "INPUT", "Video or image sequence", behavior=QgsProcessingParameterFile.File,
            fileFilter="Videos and images (*.mp4 *.MP4 *.mov *.MOV *.avi *.mkv *.m4v *.png *.jpg *.jpeg *.tif *.tiff);;All files (*)"))
        self.addParameter(QgsProcessingParameterNumber(
            "FRAME", "Frame (0-based index in the source)", QgsProcessingParameterNumber.Integer, 0, minValue=0))
        self.addParameter(QgsProcessingParameterFile(
            "CAMERA", "Camera calibration (JSON): undistort the frame", behavior=QgsProcessingParameterFile.File,
            fileFilter="Camera JSON (*.json);;All files (*)", optional=True))
        self.addParameter(QgsProcessingParameterFileDestination(
            "OUTPUT", "Frame image (PNG or TIFF)", "PNG images (*.png);;TIFF images (*.tif *.tiff)"))
        for name, desc in (("WIDTH", "Image width (px)"), ("HEIGHT", "Image height (px)"),
                           ("FRAMES", "Frames in the source")):
            self.addOutput(QgsProcessingOutputNumber(name, desc))

    def run_step(self, parameters, context, feedback):
        from ..engine.georeference.frame import extract_frame

        camera_path = self.parameterAsFile(parameters, "CAMERA", context) or None
        result = extract_frame(
            self.parameterAsFile(parameters, "INPUT", context), self.parameterAsInt(parameters, "FRAME", context),
            self.parameterAsFileOutput(parameters, "OUTPUT", context), camera_path=camera_path,
            progress=self.progress(feedback))
        feedback.pushInfo(f"Frame {result.index} of {result.source} ({result.frame_count} frames), "
                          f"{result.width} x {result.height} px" + (", undistorted" if result.undistorted else "")
                          + f": {result.path}")
        if result.undistorted:
            feedback.pushWarning(
                "The image is undistorted: pixels picked on it are not the raw-video pixels georeferencevideo "
                "reads from GCPS. Measure the GCPs on the frame extracted without CAMERA; use this one to check "
                f"the lens model ({100 * result.valid_fraction:.1f} % of the image shows the frame).")
        return {"OUTPUT": result.path, "WIDTH": result.width, "HEIGHT": result.height,
                "FRAMES": result.frame_count}
