"""riverflow:syntheticsurvey: a complete synthetic river survey with exact ground truth.

Thin skin over :func:`..engine.synthetic.create_survey` (the command line
``python3 -m riverflow.engine.synthetic`` runs the same engine).
"""

from qgis.core import (
    QgsProcessingOutputFile,
    QgsProcessingOutputNumber,
    QgsProcessingOutputString,
    QgsProcessingParameterBoolean,
    QgsProcessingParameterEnum,
    QgsProcessingParameterFolderDestination,
    QgsProcessingParameterNumber,
    QgsProcessingParameterString,
)

from .base import RiverFlowAlgorithm

PRESET_NAMES = ["small", "calm", "moderate", "fast", "low_texture"]


class SyntheticSurveyAlgorithm(RiverFlowAlgorithm):
    group_key = "survey"
    extra_requirements = ("scipy",)

    def name(self):
        return "syntheticsurvey"

    def displayName(self):
        return "Create synthetic river survey"

    def shortHelpString(self):
        return """<p>Writes a complete, physically consistent river survey whose true surface velocity is known
everywhere: the files a field campaign gives (UAV video, GCPs, camera calibration, FEM mesh with simulated
velocities, current-meter points) plus the exact truth. Use it to try the toolbox, to test, and to make
MF-RAFT training data.</p>
<p>The flow is steady and divergence-free (from a stream function): zero at the banks, fastest over the
thalweg, still inside emergent boulders with slow wakes behind them, slowed over submerged boulders. The video
is rendered exactly through the camera model (lens distortion, oblique views) with floating tracers and
ripples advected through the field, and realistic nuisances (bed seen through clear water, illumination
change, cloud shadows, glints, noise, camera jitter, compression).</p>
<h3>Parameters</h3>
<p><b>PRESET</b>: <i>small</i> (256x160 px, 1.2 s at 10 fps, renders in seconds: for tests),
<i>calm</i> (0.1-0.3 m/s, low texture, nadir), <i>moderate</i> (about 0.5 m/s, boulders, 12 deg oblique),
<i>fast</i> (0.7-1.5 m/s, ripples, glints, 25 deg oblique), <i>low_texture</i> (very few tracers).
Full-HD presets are 1920x1080 at 30 fps.</p>
<p><b>SEED</b> (integer): the random seed; the same preset, seed and options give the same survey.</p>
<p><b>DURATION</b> (s, 0 = the preset's, 5 s for the full-HD presets) and <b>FPS</b> (frames per second,
0 = the preset's).</p>
<p><b>FEM_ERROR</b>: add a smooth model error to the mesh velocities (a few percent magnitude bias, a few
degrees of rotation, varying in space), as a real calibrated hydraulic model has. Off: the mesh carries the
exact field.</p>
<p><b>RANDOMISE</b>: draw the look of the survey from the seed (texture style and density, tracer size
and contrast, ripples, bed visibility, light, glints, noise, blur, compression, colours, ground resolution
0.8-1.45 x the preset's, tilt 0-25 deg), not the river: for training data that teaches motion, not one look.
OPTIONS still apply on top.</p>
<p><b>OPTIONS</b> (text, optional): further options as <i>name=value</i> separated by semicolons, e.g.
<i>texture_style=foam; noise_sigma=4; blur_sigma=1; gsd=0.02; tilt=20</i> (domain randomisation for
training). Every option and its unit is listed in survey.json of any survey.</p>
<p><b>OUTPUT_DIR</b>: a new or empty folder, or the folder of an earlier survey holding nothing but the survey's own files (it is replaced); a folder holding any other file is refused, so nothing of yours is deleted. It receives
video.mp4, gcps.points (QGIS Georeferencer), gcps.csv (id,x,y,z,col,row), camera.json, camera_track.csv,
mesh.2dm + mesh_velocity.dat, mesh.slf (Selafin), comsol_export.txt, field_points.gpkg/.csv (speed m/s,
direction = azimuth clockwise from north, towards), true_velocity.tif (u east, v north, speed, m/s),
areas.gpkg (water, banks, boulders), sections.gpkg + bathymetry.gpkg (a gauging cross-section and its bed survey, true discharge in survey.json), survey.json and README.md. CRS EPSG:3346; elevations in metres,
water level in survey.json. The folder appears only when everything is written.</p>"""

    def initAlgorithm(self, config=None):
        self.addParameter(QgsProcessingParameterEnum("PRESET", "Preset", PRESET_NAMES,
                                                     defaultValue=PRESET_NAMES.index("moderate")))
        self.addParameter(QgsProcessingParameterNumber("SEED", "Random seed", QgsProcessingParameterNumber.Integer,
                                                       0, minValue=0))
        self.addParameter(QgsProcessingParameterNumber(
            "DURATION", "Video duration (s, 0 = preset)", QgsProcessingParameterNumber.Double, 0.0,
            minValue=0.0, maxValue=3600.0))
        self.addParameter(QgsProcessingParameterNumber(
            "FPS", "Frames per second (0 = preset)", QgsProcessingParameterNumber.Double, 0.0,
            minValue=0.0, maxValue=240.0))
        self.addParameter(QgsProcessingParameterBoolean("FEM_ERROR", "Add model error to the FEM velocities",
                                                        defaultValue=True))
        self.addParameter(QgsProcessingParameterBoolean(
            "RANDOMISE", "Random appearance from the seed (domain randomisation)", defaultValue=False))
        self.addParameter(QgsProcessingParameterString("OPTIONS", "Further options (name=value; ...)",
                                                       defaultValue="", optional=True))
        self.addParameter(QgsProcessingParameterFolderDestination("OUTPUT_DIR", "Survey folder"))
        self.addOutput(QgsProcessingOutputFile("VIDEO", "Video"))
        self.addOutput(QgsProcessingOutputFile("GCPS", "GCP file (CSV with elevations: full camera pose)"))
        self.addOutput(QgsProcessingOutputFile("GCPS_POINTS", "GCP file (QGIS Georeferencer .points)"))
        self.addOutput(QgsProcessingOutputFile("CAMERA", "Camera calibration (JSON)"))
        self.addOutput(QgsProcessingOutputFile("MESH", "FEM mesh (Selafin)"))
        self.addOutput(QgsProcessingOutputFile("TRUE_VELOCITY", "True velocity raster"))
        self.addOutput(QgsProcessingOutputFile("FIELD_POINTS", "Field points (GeoPackage)"))
        self.addOutput(QgsProcessingOutputNumber("WATER_LEVEL", "Water level (m)"))
        self.addOutput(QgsProcessingOutputFile("SECTIONS", "Gauging cross-section (GeoPackage)"))
        self.addOutput(QgsProcessingOutputFile("BATHYMETRY", "Bed elevation points (GeoPackage)"))
        self.addOutput(QgsProcessingOutputNumber("TRUE_DISCHARGE", "True discharge (m3/s, velocity index 0.85)"))
        self.addOutput(QgsProcessingOutputNumber("RESOLUTION", "Recommended resolution (m/px)"))
        self.addOutput(QgsProcessingOutputString("EXTENT", "Recommended extent (xmin,xmax,ymin,ymax [EPSG:3346])"))

    def run_step(self, parameters, context, feedback):
        import json

        from ..engine.errors import RiverFlowError
        from ..engine.synthetic import create_survey

        preset = PRESET_NAMES[self.parameterAsEnum(parameters, "PRESET", context)]
        seed = self.parameterAsInt(parameters, "SEED", context)
        folder = self.parameterAsString(parameters, "OUTPUT_DIR", context)
        from ..engine.synthetic import randomised_appearance

        randomise = self.parameterAsBool(parameters, "RANDOMISE", context)
        overrides = randomised_appearance(seed, preset) if randomise else {}
        overrides.update(parse_options(self.parameterAsString(parameters, "OPTIONS", context) or ""))
        duration = self.parameterAsDouble(parameters, "DURATION", context)
        fps = self.parameterAsDouble(parameters, "FPS", context)
        if duration > 0:
            overrides["duration"] = duration
        if fps > 0:
            overrides["fps"] = fps
        overrides["fem_error"] = self.parameterAsBool(parameters, "FEM_ERROR", context)
        if not folder:
            raise RiverFlowError("Give OUTPUT_DIR, the folder to write the survey into.")
        files = create_survey(folder, preset, seed, progress=self.progress(feedback), **overrides)
        with open(files.survey_json, encoding="utf-8") as f:
            survey = json.load(f)
        xmin, ymin, xmax, ymax = survey["recommended_extent"]
        feedback.pushInfo(f"Survey written to {files.folder}: {survey['frame_count']} frames, "
                          f"mean surface speed {survey['flow']['mean_speed']:.3f} m/s.")
        return {"OUTPUT_DIR": files.folder, "VIDEO": files.video, "GCPS": files.gcps_csv,
                "GCPS_POINTS": files.gcps_points, "SECTIONS": files.sections, "BATHYMETRY": files.bathymetry,
                "TRUE_DISCHARGE": survey["true_discharge"],
                "CAMERA": files.camera, "MESH": files.mesh_selafin, "TRUE_VELOCITY": files.true_velocity,
                "FIELD_POINTS": files.field_points, "WATER_LEVEL": survey["water_level"],
                "RESOLUTION": survey["recommended_resolution"],
                "EXTENT": f"{xmin},{xmax},{ymin},{ymax} [EPSG:3346]"}


def parse_options(text):
    """``"a=1; b=foam; c=0.1,0.2"`` -> ``{"a": 1.0, "b": "foam", "c": (0.1, 0.2)}``."""
    from ..engine.errors import RiverFlowError

    out = {}
    for item in text.replace("\n", ";").split(";"):
        item = item.strip()
        if not item:
            continue
        if "=" not in item:
            raise RiverFlowError(f"OPTIONS entry '{item}' is not name=value; separate entries with ';'.")
        name, value = (s.strip() for s in item.split("=", 1))
        parts = [v.strip() for v in value.split(",")]
        try:
            nums = [float(v) for v in parts]
            out[name] = tuple(nums) if len(nums) > 1 else nums[0]
        except ValueError:
            if value.lower() in ("true", "false", "yes", "no"):
                out[name] = value.lower() in ("true", "yes")
            else:
                out[name] = value
    return out
