#!/usr/bin/env python3
"""Write the shipped graphical models (resources/models/*.model3) with the QGIS API.

The models are ordinary QGIS models: they open in the modeler, and the
provider lists them as ``riverflow:<file name>``. Building them in code keeps
every child wired to the real parameter names of the algorithms (this script
refuses to write a model whose child parameters do not exist).

    QT_QPA_PLATFORM=offscreen /usr/bin/python3 scripts/build_models.py
"""

import os
import sys

from package_link import import_checkout

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT_DIR = os.path.join(REPO, "resources", "models")
METHODS = ["MF-RAFT", "RAFT (2 frames)", "LSPIV", "Farneback", "DIS"]


def main():
    if os.environ.get("QT_HASH_SEED") != "0":
        # Qt orders XML attributes by a per-process random hash: a fixed seed gives byte-identical
        # files from the same models, so a rebuild shows only what really changed
        os.execve(sys.executable, [sys.executable] + sys.argv, dict(os.environ, QT_HASH_SEED="0"))
    from qgis.core import QgsApplication

    app = QgsApplication([], False)
    app.initQgis()
    sys.path.insert(0, "/usr/share/qgis/python/plugins")
    from processing.core.Processing import Processing

    Processing.initialize()
    import_checkout(REPO)  # the models must be built from this checkout's algorithms, no other
    from riverflow.processing_provider.provider import RiverFlowProvider

    provider = RiverFlowProvider()
    provider.loadAlgorithms = lambda: None  # algorithms only, not the models being rebuilt
    QgsApplication.processingRegistry().addProvider(provider)
    for module_name, class_name in __import__(
            "riverflow.processing_provider.provider", fromlist=["ALGORITHMS"]).ALGORITHMS:
        mod = __import__(f"riverflow.processing_provider.{module_name}", fromlist=[class_name])
        provider.addAlgorithm(getattr(mod, class_name)())

    os.makedirs(OUT_DIR, exist_ok=True)
    for name, build in (("survey_to_velocity", survey_to_velocity),
                        ("survey_to_validated_velocity", survey_to_validated_velocity),
                        ("survey_to_training_patches", survey_to_training_patches)):
        model = build()
        check(model)
        path = os.path.join(OUT_DIR, name + ".model3")
        if not model.toFile(path):
            raise SystemExit(f"could not write {path}")
        print("wrote", path)
    app.exitQgis()


# -- building blocks ---------------------------------------------------------

def _q():
    import qgis.core as q

    return q


def add_input(model, param, x, y):
    q = _q()
    from qgis.PyQt.QtCore import QPointF

    comp = q.QgsProcessingModelParameter(param.name())
    comp.setPosition(QPointF(x, y))
    model.addModelParameter(param, comp)
    return param.name()


def src_param(name):
    return [_q().QgsProcessingModelChildParameterSource.fromModelParameter(name)]


def src_child(child_id, output):
    return [_q().QgsProcessingModelChildParameterSource.fromChildOutput(child_id, output)]


def src_static(value):
    return [_q().QgsProcessingModelChildParameterSource.fromStaticValue(value)]


def add_child(model, alg_id, child_id, description, sources, outputs, x, y, depends=()):
    """``sources``: {PARAM: [sources]}; ``outputs``: {child output name: model output label}."""
    q = _q()
    from qgis.PyQt.QtCore import QPointF

    child = q.QgsProcessingModelChildAlgorithm(alg_id)
    child.setChildId(child_id)
    child.setDescription(description)
    child.setPosition(QPointF(x, y))
    for param, srcs in sources.items():
        child.addParameterSources(param, srcs)
    # As the modeler does: every other input starts at the algorithm's default.
    alg = q.QgsApplication.processingRegistry().algorithmById(alg_id)
    for definition in alg.parameterDefinitions():
        if (definition.name() in sources or definition.isDestination()
                or definition.defaultValue() is None):
            continue
        child.addParameterSources(definition.name(), src_static(definition.defaultValue()))
    model_outputs = {}
    for i, (out_name, label) in enumerate(outputs.items()):
        mo = q.QgsProcessingModelOutput(label)
        mo.setChildOutputName(out_name)
        mo.setChildId(child_id)
        # Headless runs (qgis_process, batches) need not name every output.
        mo.setDefaultValue("TEMPORARY_OUTPUT")
        mo.setPosition(QPointF(x + 200, y + 40 * (i + 1)))
        model_outputs[label] = mo
    child.setModelOutputs(model_outputs)
    if depends:  # (child id, conditional branch name or "")
        child.setDependencies([q.QgsProcessingModelChildDependency(c, b) for c, b in depends])
    model.addChildAlgorithm(child)
    return child_id


def check(model):
    """Every child's parameter names must exist on its algorithm."""
    q = _q()
    registry = q.QgsApplication.processingRegistry()
    for child_id, child in model.childAlgorithms().items():
        alg = registry.algorithmById(child.algorithmId())
        if alg is None:
            raise SystemExit(f"{child_id}: algorithm {child.algorithmId()} not found")
        names = {p.name() for p in alg.parameterDefinitions()}
        for param in child.parameterSources():
            if param not in names:
                raise SystemExit(f"{child_id}: {child.algorithmId()} has no parameter {param}")
        for mo in child.modelOutputs().values():
            if mo.childOutputName() not in names:
                raise SystemExit(f"{child_id}: {child.algorithmId()} has no output {mo.childOutputName()}")
    ok, errors = model.validate() if hasattr(model, "validate") else (True, [])
    if not ok:
        raise SystemExit(f"model {model.name()} does not validate: {errors}")


def survey_inputs(model):
    """Inputs shared by the survey models: video, GCPs, camera, geometry."""
    q = _q()
    P = q.QgsProcessingParameterFile
    add_input(model, P("video", "UAV video (mp4/mov/avi/mkv) or first image of a sequence",
                       behavior=P.File), 50, 50)
    add_input(model, P("gcps", "Ground control points (.points or CSV x,y,z,col,row; optional with a homography or "
                       "a pyorc camera file)", behavior=P.File, optional=True), 50, 110)
    cam = P("camera", "Camera calibration JSON (optional)", behavior=P.File, optional=True)
    add_input(model, cam, 50, 170)
    add_input(model, q.QgsProcessingParameterNumber("water_level", "Water-surface elevation (m, optional: oblique views)",
                                                     q.QgsProcessingParameterNumber.Double, optional=True), 50, 230)
    add_input(model, q.QgsProcessingParameterNumber("resolution", "Ground resolution (m/px)",
                                                     q.QgsProcessingParameterNumber.Double, 0.01, minValue=0.0005), 50, 290)
    add_input(model, q.QgsProcessingParameterExtent("extent", "Ortho extent (optional: the GCP area)", optional=True), 50, 350)
    add_input(model, q.QgsProcessingParameterNumber("end_frame", "Last frame (-1 = all)",
                                                     q.QgsProcessingParameterNumber.Integer, -1, minValue=-1), 50, 410)
    add_input(model, P("homography", "Pixel-to-map homography JSON (optional, instead of GCPs: RIVeR's "
                       "transformation.json)", behavior=P.File, optional=True), 200, 50)
    add_input(model, q.QgsProcessingParameterNumber("fps", "Frame rate of the recording (optional; required for image "
                                                     "sequences and clips without a rate)",
                                                     q.QgsProcessingParameterNumber.Double, optional=True,
                                                     minValue=0.0), 200, 110)
    add_input(model, q.QgsProcessingParameterVectorLayer("aoi", "Area of interest polygons (optional)",
                                                          [q.QgsProcessing.TypeVectorPolygon], optional=True), 200, 170)


def georeference_child(model):
    return add_child(
        model, "riverflow:georeferencevideo", "georeference", "Georeference UAV video",
        {"INPUT": src_param("video"), "GCPS": src_param("gcps"), "CAMERA": src_param("camera"),
         "WATER_LEVEL": src_param("water_level"), "RESOLUTION": src_param("resolution"),
         "EXTENT": src_param("extent"), "END_FRAME": src_param("end_frame"),
         "HOMOGRAPHY": src_param("homography"), "FPS": src_param("fps"), "AOI": src_param("aoi")},
        {"OUTPUT": "Frame stack", "OUTPUT_GCPS": "GCP residuals", "OUTPUT_FOOTPRINT": "Ortho footprint"},
        350, 100)


def velocity_inputs(model):
    q = _q()
    add_input(model, q.QgsProcessingParameterEnum("method", "Velocity method", options=METHODS, defaultValue=0), 50, 470)
    add_input(model, q.QgsProcessingParameterNumber("frame_stride", "Frame stride (stack frames between compared frames, 0 = auto)",
                                                     q.QgsProcessingParameterNumber.Integer, 0, minValue=0), 50, 530)
    add_input(model, q.QgsProcessingParameterVectorLayer("water_mask", "Water area polygons (optional)",
                                                          [q.QgsProcessing.TypeVectorPolygon], optional=True), 50, 590)


def velocity_child(model):
    return add_child(
        model, "riverflow:estimatevelocity", "velocity", "Estimate surface velocity",
        {"FRAMES": src_child("georeference", "OUTPUT"), "METHOD": src_param("method"),
         "FRAME_STRIDE": src_param("frame_stride"), "MASK": src_param("water_mask")},
        {"OUTPUT": "Velocity raster", "OUTPUT_VECTORS": "Velocity arrows"},
        650, 200)


def model_help(summary, steps, model):
    """The model's help: what it does, every step it runs, every output by the name scripts give it.

    Plain text, one line per step and output: QGIS 3.40's `qgis_process help` prints a model's stored
    description as it is (3.22 printed the model's shortHelpString, which processing_provider turns
    into plain text), and the toolbox dialog shows each line as a paragraph.
    """
    outputs = []
    for child_id, child in sorted(model.childAlgorithms().items()):
        for label, output in child.modelOutputs().items():
            outputs.append(f"- {child_id}:{label} ({output.childOutputName()} of {child_id})")
    text = "\n".join([summary, "", "Steps:"] + [f"- {s}" for s in steps] + [
        "", "Outputs (name them on the qgis_process command line as \"step:Output\"=path; unnamed ones are "
        "temporary files, gone when the run ends):"] + outputs)
    return {"ALG_DESC": text, "ALG_CREATOR": "RiverFlow", "ALG_HELP_CREATOR": "RiverFlow"}


def survey_to_velocity():
    q = _q()
    model = q.QgsProcessingModelAlgorithm("Survey to velocity", "Workflows")
    survey_inputs(model)
    velocity_inputs(model)
    georeference_child(model)
    velocity_child(model)
    model.setHelpContent(model_help(
        "UAV video + GCPs + camera calibration -> orthorectified frame stack -> surface velocity raster (m/s) and "
        "arrows. Uses the bundled MF-RAFT weights by default.",
        ["georeference (riverflow:georeferencevideo): the video, GCPs and lens model -> the frame stack "
         "(kept: name 'georeference:Frame stack' to reuse it with riverflow:estimatevelocity)",
         "velocity (riverflow:estimatevelocity): METHOD at FRAME_STRIDE (0 = auto, from the motion check) -> "
         "the velocity raster and arrows; its log warns where the result does not move with the water"],
        model))
    return model


def survey_to_validated_velocity():
    q = _q()
    model = q.QgsProcessingModelAlgorithm("Survey to validated velocity", "Workflows")
    survey_inputs(model)
    velocity_inputs(model)
    add_input(model, q.QgsProcessingParameterMeshLayer("mesh", "FEM mesh with a velocity dataset"), 50, 650)
    add_input(model, q.QgsProcessingParameterFile("mesh_dataset", "Extra mesh dataset file (optional, e.g. .dat)",
                                                   behavior=q.QgsProcessingParameterFile.File, optional=True), 50, 710)
    add_input(model, q.QgsProcessingParameterVectorLayer("field_points", "Field measurement points",
                                                          [q.QgsProcessing.TypeVectorPoint]), 50, 770)
    # optional, with the documented defaults: qgis_process 3.22 does not apply a field parameter's default
    # and calls it missing; left empty, riverflow:validatefield takes the fields named speed and direction
    add_input(model, q.QgsProcessingParameterField("speed_field", "Measured speed field (m/s; default speed)", "speed",
                                                    "field_points", q.QgsProcessingParameterField.Numeric,
                                                    optional=True), 50, 830)
    add_input(model, q.QgsProcessingParameterField("direction_field",
                                                    "Measured direction field (azimuth deg; default direction)",
                                                    "direction", "field_points",
                                                    q.QgsProcessingParameterField.Numeric, optional=True), 50, 890)
    georeference_child(model)
    velocity_child(model)
    add_child(model, "riverflow:meshtoraster", "fem", "Rasterize FEM velocity field",
              {"INPUT": src_param("mesh"), "DATASET_FILE": src_param("mesh_dataset"),
               "REFERENCE": src_child("georeference", "OUTPUT"), "MASK": src_param("water_mask")},
              {"OUTPUT": "FEM velocity raster"}, 650, 400)
    add_child(model, "riverflow:validatefield", "validate", "Validate against field measurements",
              {"MEASUREMENTS": src_param("field_points"), "SPEED_FIELD": src_param("speed_field"),
               "DIRECTION_FIELD": src_param("direction_field"),
               "PREDICTION": src_child("velocity", "OUTPUT"), "REFERENCE": src_child("fem", "OUTPUT")},
              {"OUTPUT": "Field points with errors", "OUTPUT_REPORT": "Validation report",
               "OUTPUT_TABLE": "Validation table"}, 950, 300)
    # Optional discharge (issue: discharge joins this model): runs only when sections are given.
    add_input(model, q.QgsProcessingParameterVectorLayer("sections", "Cross-sections for discharge (optional)",
                                                          [q.QgsProcessing.TypeVectorLine], optional=True), 50, 950)
    add_input(model, q.QgsProcessingParameterVectorLayer("bathymetry", "Bed elevation points (optional)",
                                                          [q.QgsProcessing.TypeVectorPoint], optional=True), 50, 1010)
    add_input(model, q.QgsProcessingParameterField("elevation_field", "Bed elevation field", "elevation",
                                                    "bathymetry", q.QgsProcessingParameterField.Numeric,
                                                    optional=True), 50, 1070)
    add_input(model, q.QgsProcessingParameterNumber("alpha", "Alpha: depth-averaged / surface velocity (discharge)",
                                                     q.QgsProcessingParameterNumber.Double, 0.85, minValue=0.01),
              50, 1130)
    add_input(model, q.QgsProcessingParameterNumber(
        "max_filled_fraction", "Max share of the discharge from filled stations (discharge refuses a section above)",
        q.QgsProcessingParameterNumber.Double, 0.5, minValue=0.0, maxValue=1.0), 50, 1190)
    add_child(model, "native:condition", "has_sections", "Cross-sections given?", {}, {}, 650, 600)
    branch = model.childAlgorithm("has_sections")
    branch.setConfiguration({"conditions": [
        {"name": "sections given", "expression": "@sections_minx IS NOT NULL"}]})
    model.setChildAlgorithm(branch)
    add_child(model, "riverflow:discharge", "discharge", "Discharge through cross-sections",
              {"VELOCITY": src_child("velocity", "OUTPUT"), "SECTIONS": src_param("sections"),
               "BATHYMETRY": src_param("bathymetry"), "ELEVATION_FIELD": src_param("elevation_field"),
               "WATER_LEVEL": src_param("water_level"), "ALPHA": src_param("alpha"),
               "MAX_FILLED_FRACTION": src_param("max_filled_fraction"),
               # a refused section must not discard the velocity and validation already written
               "REFUSAL_AS_WARNING": src_static(True)},
              {"OUTPUT_PROFILE": "Discharge profile", "OUTPUT_TABLE": "Discharge table",
               "OUTPUT_REPORT": "Discharge report"}, 950, 600,
              depends=[("has_sections", "sections given")])
    model.setHelpContent(model_help(
        "The paper's full evaluation: frame stack, surface velocity, the FEM model on the same grid, the three-way "
        "comparison with field measurements (Table 6) in an HTML report and, when cross-sections are given, the "
        "discharge.",
        ["georeference (riverflow:georeferencevideo): the video, GCPs and lens model -> the frame stack "
         "(kept: name 'georeference:Frame stack' to reuse it)",
         "velocity (riverflow:estimatevelocity): METHOD at FRAME_STRIDE (0 = auto, from the motion check) -> the "
         "velocity raster and arrows",
         "fem (riverflow:meshtoraster): the FEM mesh's velocity on the frame stack's grid",
         "validate (riverflow:validatefield): velocity and FEM against the field points (speed_field, "
         "direction_field) -> points with errors, HTML report, CSV table",
         "discharge (riverflow:discharge), only when sections are given: discharge through each section with the "
         "bathymetry, water_level, alpha and max_filled_fraction; a refused section is a warning (the outputs "
         "before it are kept) and the discharge results are NaN"],
        model))
    return model


def survey_to_training_patches():
    q = _q()
    model = q.QgsProcessingModelAlgorithm("Survey to training patches", "Workflows")
    add_input(model, q.QgsProcessingParameterRasterLayer("frames", "Frame stack"), 50, 50)
    add_input(model, q.QgsProcessingParameterMeshLayer("mesh", "FEM mesh with a velocity dataset"), 50, 110)
    add_input(model, q.QgsProcessingParameterFile("mesh_dataset", "Extra mesh dataset file (optional, e.g. .dat)",
                                                   behavior=q.QgsProcessingParameterFile.File, optional=True), 50, 170)
    add_input(model, q.QgsProcessingParameterVectorLayer("zone", "Zone where target points may fall (water)",
                                                          [q.QgsProcessing.TypeVectorPolygon]), 50, 230)
    add_input(model, q.QgsProcessingParameterString("survey_id", "Survey id (keeps train/validation apart)",
                                                     "survey"), 50, 290)
    add_input(model, q.QgsProcessingParameterNumber("points", "Target points K", q.QgsProcessingParameterNumber.Integer,
                                                     180, minValue=1), 50, 350)
    add_input(model, q.QgsProcessingParameterString("resolutions", "Patch ground resolutions (m/px, comma separated)",
                                                     "0.010,0.012,0.014,0.016,0.018,0.020"), 50, 410)
    add_input(model, q.QgsProcessingParameterString("strides", "Frame strides (comma separated)", "4,5,6"), 50, 470)
    add_input(model, q.QgsProcessingParameterNumber("sequence_length", "Frames per instance",
                                                     q.QgsProcessingParameterNumber.Integer, 10, minValue=2), 50, 530)
    add_input(model, q.QgsProcessingParameterNumber("patch_size", "Patch size (px)",
                                                     q.QgsProcessingParameterNumber.Integer, 512, minValue=32), 50, 590)
    add_child(model, "riverflow:meshtoraster", "fem", "Rasterize FEM velocity field",
              {"INPUT": src_param("mesh"), "DATASET_FILE": src_param("mesh_dataset"),
               "REFERENCE": src_param("frames")},
              {"OUTPUT": "FEM velocity raster"}, 350, 100)
    add_child(model, "riverflow:extractpatches", "patches", "Extract training patches",
              {"FRAMES": src_param("frames"), "REFERENCE_FLOW": src_child("fem", "OUTPUT"),
               "ZONE": src_param("zone"), "SURVEY_ID": src_param("survey_id"), "POINTS": src_param("points"),
               "RESOLUTIONS": src_param("resolutions"), "STRIDES": src_param("strides"),
               "SEQUENCE_LENGTH": src_param("sequence_length"), "PATCH_SIZE": src_param("patch_size")},
              {"OUTPUT_DIR": "Training patches", "OUTPUT_POINTS": "Patch target points"}, 650, 150)
    model.setHelpContent(model_help(
        "Frame stack + FEM mesh -> FEM velocity on the stack's grid -> rotated multi-resolution training patches "
        "(paper sec. 2.5) ready for riverflow:trainmodel.",
        ["fem (riverflow:meshtoraster): the FEM mesh's velocity on the frame stack's grid",
         "patches (riverflow:extractpatches): K target points in the zone, patches at each resolution and stride"],
        model))
    return model


if __name__ == "__main__":
    main()
