"""riverflow:extractpatches: training patches for MF-RAFT (paper sec. 2.5).

Thin skin: parameters in, polygons transformed to the frame stack's CRS and
handed to the engine as WKT, the engine writes the dataset folder atomically,
then the per-instance points are written to the sink.
"""

import os

from qgis.core import (QgsCoordinateReferenceSystem, QgsFeatureRequest, QgsProcessing, QgsProcessingException,
                       QgsProcessingParameterBoolean, QgsProcessingParameterFeatureSink,
                       QgsProcessingParameterFeatureSource, QgsProcessingParameterFolderDestination,
                       QgsProcessingParameterNumber, QgsProcessingParameterRasterLayer,
                       QgsProcessingParameterString, QgsProcessingOutputNumber)

from .base import RiverFlowAlgorithm
from .field_types import DOUBLE, INT, STRING
from .point_sinks import point_fields, write_points
from .run_files import layer_file

HELP = """<p>Cuts the training dataset of MF-RAFT out of a georeferenced frame stack and its reference velocity raster, as in section 2.5 of the paper: K random target points inside the water zone, a square patch around each point at every ground resolution and every temporal stride (Eq. 8: K x |S| x |D| instances), each patch rotated by a random angle in [0, 90] deg plus one to three multiples of 90 deg. The imagery is sampled once from the rotated patch grid and the velocity vectors are rotated with it (Eq. 5), so image motion and target flow stay physically consistent.</p>
<p><b>Frame stack</b> (FRAMES): the orthorectified 8-bit stack of riverflow:georeferencevideo (its RIVERFLOW_FPS gives dt).<br>
<b>Reference velocity raster</b> (REFERENCE_FLOW): u, v in m/s (east, north), e.g. from riverflow:meshtoraster, in the stack's CRS (best: rasterised with REFERENCE = the frame stack).<br>
<b>Water zone</b> (ZONE): polygons where target points may fall and where targets are valid (the GCP-constrained water area). Points are drawn only where the reference raster also has data. Other CRSs are transformed.<br>
<b>Excluded areas</b> (EXCLUDE, optional): non-flow polygons (banks, piers, vegetation) removed from the zone, for both the target points and the valid mask.<br>
<b>Target points</b> (POINTS): K, the number of random points, uniform in area (paper: 180).<br>
<b>Ground resolutions</b> (RESOLUTIONS): comma-separated m/px of the patches (paper: 0.010 to 0.020 in 0.002 steps). Coarser than the stack = more context per patch.<br>
<b>Temporal strides</b> (STRIDES): comma-separated stack frames between consecutive patch frames (paper: 4,5,6); dt = stride / fps s (Eq. 7).<br>
<b>Sequence length</b> (SEQUENCE_LENGTH): frames per instance, N >= 2 (paper: 10). The stack needs (N - 1) x max stride + 1 frames.<br>
<b>Patch size</b> (PATCH_SIZE): side in px, at least 32 (paper: 512; the bundled model uses 128-192).<br>
<b>Rotate</b> (ROTATE): random rotation augmentation; off = north-up patches.<br>
<b>Seed</b> (SEED): the same seed and inputs give the same dataset, bit for bit.<br>
<b>Survey id</b> (SURVEY_ID): written with every instance so that training and validation can be split by survey without leakage (empty: the stack's file name).<br>
<b>Frame rate</b> (FPS, optional): overrides the stack's RIVERFLOW_FPS (frames per second); 0 = from the stack.<br>
<b>Compress</b> (COMPRESS): store instances with numpy.savez_compressed; a 512 px, 10-frame instance takes about 4.8 MiB uncompressed. The trainer reads both.<br>
<b>Dataset folder</b> (OUTPUT_DIR): dataset.json, index.csv and instances/NNNNNN.npz (frames uint8, flow float32 [dx, dy] in px per stride with dx right and dy down in the rotated patch, valid uint8); see engine/patches/dataset_format.py. An existing patch dataset there is replaced; a folder with other files is refused.<br>
<b>Instance points</b> (OUTPUT_POINTS): one point per instance (its target point) with resolution (m/px), stride (frames), rotation (deg, counter-clockwise), valid_fraction (0-1), survey_id, dt (s), start_frame (stack frame of the first entry) and file.</p>"""


class ExtractPatchesAlgorithm(RiverFlowAlgorithm):
    group_key = "learning"

    def name(self):
        return "extractpatches"

    def displayName(self):
        return "Extract training patches"

    def shortHelpString(self):
        return HELP

    def initAlgorithm(self, config=None):
        self.addParameter(QgsProcessingParameterRasterLayer("FRAMES", "Frame stack"))
        self.addParameter(QgsProcessingParameterRasterLayer("REFERENCE_FLOW", "Reference velocity raster (m/s)"))
        self.addParameter(QgsProcessingParameterFeatureSource(
            "ZONE", "Water zone (targets fall here)", [QgsProcessing.TypeVectorPolygon]))
        self.addParameter(QgsProcessingParameterFeatureSource(
            "EXCLUDE", "Excluded non-flow areas", [QgsProcessing.TypeVectorPolygon], optional=True))
        self.addParameter(QgsProcessingParameterNumber(
            "POINTS", "Target points K", QgsProcessingParameterNumber.Integer, 180, minValue=1))
        self.addParameter(QgsProcessingParameterString(
            "RESOLUTIONS", "Ground resolutions (m/px, comma separated)", "0.010,0.012,0.014,0.016,0.018,0.020"))
        self.addParameter(QgsProcessingParameterString(
            "STRIDES", "Temporal strides (frames, comma separated)", "4,5,6"))
        self.addParameter(QgsProcessingParameterNumber(
            "SEQUENCE_LENGTH", "Frames per instance N", QgsProcessingParameterNumber.Integer, 10, minValue=2))
        self.addParameter(QgsProcessingParameterNumber(
            "PATCH_SIZE", "Patch size (px)", QgsProcessingParameterNumber.Integer, 512, minValue=32))
        self.addParameter(QgsProcessingParameterBoolean("ROTATE", "Random rotation (Eq. 5)", True))
        self.addParameter(QgsProcessingParameterNumber(
            "SEED", "Random seed", QgsProcessingParameterNumber.Integer, 0))
        self.addParameter(QgsProcessingParameterString("SURVEY_ID", "Survey id", "", optional=True))
        self.addParameter(QgsProcessingParameterNumber(
            "FPS", "Frame rate override (frames/s, 0 = from the stack)", QgsProcessingParameterNumber.Double,
            0.0, minValue=0.0, optional=True))
        self.addParameter(QgsProcessingParameterBoolean(
            "COMPRESS", "Compress instances (smaller, slower to read)", False, optional=True))
        self.addParameter(QgsProcessingParameterFolderDestination("OUTPUT_DIR", "Patch dataset folder"))
        self.addParameter(QgsProcessingParameterFeatureSink(
            "OUTPUT_POINTS", "Instance points", QgsProcessing.TypeVectorPoint, optional=True,
            createByDefault=True))
        self.addOutput(QgsProcessingOutputNumber("COUNT", "Instances written"))

    def run_step(self, parameters, context, feedback):
        from ..engine.patches.extract import PatchOptions, extract_patches

        frames = self.parameterAsRasterLayer(parameters, "FRAMES", context)
        reference = self.parameterAsRasterLayer(parameters, "REFERENCE_FLOW", context)
        if frames is None or reference is None:
            raise QgsProcessingException("FRAMES and REFERENCE_FLOW must be raster layers or GeoTIFF files.")
        stack_crs = frames.crs()
        zone = self._polygons_wkt(parameters, "ZONE", context, stack_crs)
        if not zone:
            raise QgsProcessingException("The ZONE layer has no polygon: draw the water area where targets may "
                                         "fall.")
        exclude = self._polygons_wkt(parameters, "EXCLUDE", context, stack_crs)
        frames_path = _file_of(frames)
        survey_id = (self.parameterAsString(parameters, "SURVEY_ID", context) or "").strip() or \
            os.path.splitext(os.path.basename(frames_path))[0]
        output_dir = self.parameterAsFileOutput(parameters, "OUTPUT_DIR", context)
        options = PatchOptions(
            points=self.parameterAsInt(parameters, "POINTS", context),
            resolutions=self.parameterAsString(parameters, "RESOLUTIONS", context),
            strides=self.parameterAsString(parameters, "STRIDES", context),
            sequence_length=self.parameterAsInt(parameters, "SEQUENCE_LENGTH", context),
            patch_size=self.parameterAsInt(parameters, "PATCH_SIZE", context),
            rotate=self.parameterAsBool(parameters, "ROTATE", context),
            seed=self.parameterAsInt(parameters, "SEED", context),
            survey_id=survey_id,
            fps=self.parameterAsDouble(parameters, "FPS", context) or None,
            compress=self.parameterAsBool(parameters, "COMPRESS", context))
        result = extract_patches(frames_path, _file_of(reference), zone, exclude or None, options,
                                 output_dir=output_dir, progress=self.progress(feedback).sub(0.0, 0.97))
        outputs = {"OUTPUT_DIR": output_dir, "COUNT": len(result.rows)}
        # The sink is created only now: a failed extraction leaves no layer behind.
        fields = point_fields([("id", INT), ("file", STRING), ("survey_id", STRING), ("resolution", DOUBLE),
                               ("stride", INT), ("rotation", DOUBLE), ("valid_fraction", DOUBLE), ("dt", DOUBLE),
                               ("start_frame", INT)])
        keys = ("id", "file", "survey_id", "resolution", "stride", "rotation_deg", "valid_fraction", "dt",
                "start_frame")
        dest = write_points(self, parameters, "OUTPUT_POINTS", context, fields, stack_crs,
                            ((row["x"], row["y"], [row[k] for k in keys]) for row in result.rows))
        if dest is not None:
            outputs["OUTPUT_POINTS"] = dest
        feedback.setProgress(100)
        feedback.pushInfo(f"{len(result.rows)} instances (Eq. 8) written to {output_dir}")
        return outputs

    def _polygons_wkt(self, parameters, name, context, crs):
        source = self.parameterAsSource(parameters, name, context)
        if source is None:
            return []
        request = QgsFeatureRequest().setDestinationCrs(QgsCoordinateReferenceSystem(crs),
                                                         context.transformContext())
        out = []
        for feat in source.getFeatures(request):
            geom = feat.geometry()
            if geom is not None and not geom.isEmpty():
                out.append(geom.asWkt())
        return out


def _file_of(layer):
    """The file behind a raster layer (GDAL source strings may carry '|' options)."""
    return layer_file(layer)
