"""riverflow:estimatevelocity: surface velocity from a frame stack (INTERFACE.md)."""

from qgis.core import (QgsFeatureRequest, QgsProcessing, QgsProcessingException,
                       QgsProcessingParameterBoolean, QgsProcessingParameterDefinition, QgsProcessingParameterEnum,
                       QgsProcessingParameterFeatureSink, QgsProcessingParameterFeatureSource,
                       QgsProcessingParameterFile, QgsProcessingParameterFileDestination,
                       QgsProcessingParameterNumber, QgsProcessingOutputNumber, QgsProcessingOutputString,
                       QgsProcessingParameterRasterDestination, QgsProcessingParameterRasterLayer,
                       QgsCoordinateReferenceSystem)

from ..engine.velocity.options import (BACKGROUND_CHOICES, DEVICES, METHOD_LABELS, ORIENTATION_LABELS,
                                       ORIENTATION_PASSES)
from .base import RiverFlowAlgorithm, apply_style_on_load
from .field_types import DOUBLE
from .point_sinks import point_fields, write_points
from .run_files import layer_file


class EstimateVelocityAlgorithm(RiverFlowAlgorithm):
    group_key = "velocity"
    #: torch only for the network methods: checked in run_step() once METHOD is known
    extra_requirements = ("scipy",)

    def name(self):
        return "estimatevelocity"

    def displayName(self):
        return "Estimate surface velocity"

    def shortHelpString(self):
        return (
            "Surface velocity (m/s) of the water from a georeferenced frame stack "
            "(riverflow:georeferencevideo), by MF-RAFT (paper: multi-frame RAFT with Fuse-GRU) or a classical "
            "method, time-averaged over every window of the stack.<br>"
            "<b>Frame stack</b>: north-up GeoTIFF, one band per frame (or three, RGB), with RIVERFLOW_FPS.<br>"
            "<b>Method</b>: MF-RAFT (bundled weights or MODEL; one field per window of SEQUENCE_LENGTH frames); "
            "RAFT (2 frames): the same network on frame pairs; LSPIV: FFT cross-correlation of interrogation "
            "windows with Gaussian sub-pixel peak, peak-ratio and normalised median outlier tests; Farneback and "
            "DIS (OpenCV dense optical flow).<br>"
            "<b>Model</b>: network weights (.safetensors) from riverflow:trainmodel; empty = the bundled weights "
            "(MF-RAFT: models/mfraft_bundled.safetensors; RAFT (2 frames): the two-frame baseline trained by the "
            "same recipe, models/raft2_baseline.safetensors).<br>"
            "<b>Frame stride</b> (stack frames; 0 = auto, the default): spacing of the frames of a window, "
            "dT = stride / fps seconds. Before any method runs, a motion check measures how far the water surface "
            "moves: a quick DIS probe on frame pairs over the water at two strides, the second twice the first. "
            "Real surface motion doubles when the stride doubles; a lock onto the bed seen through calm clear "
            "water, fixed glare or residual camera motion does not. Auto chooses the stride that brings the "
            "median motion nearest what the method reads best (about 3 px per stride for the bundled networks, "
            "measured, 2 px for DIS and Farneback, a quarter of PIV_SEARCH for LSPIV), shortens it where the "
            "fastest tenth of the water would move further than the method reads well (the networks: their "
            "trained 8 px as they see the stack, 5.3 px at NETWORK_SCALE 1.5), and lengthens it where the probe still "
            "reads more than 10 % short there (something static pulls the readings down), within what the method "
            "measures well and keeping two windows. After the run the method's median displacement is compared "
            "with the probe's, for every method and any stride: a warning says where the result moves less (or "
            "more) than the surface and what to try. On a short clip the probe reads the frames as they are, and "
            "where its own reading grows faster than the stride (a static bed pulls it low) the warning gives a "
            "bound instead (\"up to N % high\", \"at least N % low\"). The log, the results STRIDE_USED and MOTION_RATIO and the "
            "raster's RIVERFLOW_FRAME_STRIDE_REASON / RIVERFLOW_MOTION_PROBE / RIVERFLOW_WARNINGS metadata say "
            "which stride was used and why. Longer strides suit slow flows, shorter ones fast turbulent flows "
            "(paper Table 4). The log also warns where the displacement lies outside what the method handles: "
            "the bundled networks were trained on 0.3-8 px per stride; LSPIV cannot find more than PIV_SEARCH px."
            "<br>"
            "<b>Sequence length</b> (frames, 0 = the model's, 2 for the other methods): frames per window. One "
            "window spans 1 + (N-1) x stride stack frames; windows follow each other through the stack. For "
            "LSPIV, N above 2 correlates the window's N-1 pairs as one ensemble (their correlation planes summed "
            "before the peak search, as pyorc's ensemble correlation): faster and steadier on sparse seeding, "
            "but one spoilt pair (a gust, glare) then spoils the window, where the default (pairs, median over "
            "them) votes it out.<br>"
            "<b>Iterations</b> (12): recurrent refinement steps of the network.<br>"
            "<b>Water mask</b> (polygons, optional): velocities only inside; tiles without water are skipped.<br>"
            "<b>Device</b>: auto = CUDA when PyTorch sees a GPU, else CPU with all cores.<br>"
            "<b>Velocity raster</b>: band 1 u (east, m/s), 2 v (north, m/s), 3 speed (m/s), 4 speed_std (m/s, "
            "spread of the speed over windows, nodata with one window), 5 valid_fraction (share of windows "
            "that gave a value, 0..1); nodata -9999 outside the water and data. u = dx R / dT, v = -dy R / dT "
            "(paper Eq. 3 / Eq. 10; R = stack resolution in m/px).<br>"
            "<b>Velocity vectors</b>: points every VECTOR_SPACING metres (default 0.5) inside the water with u, v, "
            "speed (m/s), direction (degrees clockwise from north, towards), speed_std, valid_fraction; loaded "
            "as arrows whose length and colour show speed.<br>"
            "<b>FPS</b> (frames/s, 0 = the stack's RIVERFLOW_FPS): required when the stack does not record it.<br>"
            "<b>PIV window</b> (px, 32), <b>PIV overlap</b> (%, 50), <b>PIV search margin</b> (px, 16; largest "
            "displacement per stride LSPIV can find): LSPIV only.<br>"
            "<b>Subtract background</b> (auto = median for LSPIV, Farneback and DIS; for the networks median where "
            "the surface pattern travels 48 px or more over the stack (the motion check measures it), weighted cell "
            "by cell by the local motion so that slow water keeps its raw frames; else none, as the log says; median "
            "on every stack for MODEL weights whose metadata says they learnt from frames with the median removed "
            "(input median-removed)): remove the temporal median / mean of the stack, i.e. the "
            "static river bed seen through clear water and fixed glare, which otherwise pull velocities towards "
            "zero. "
            "It needs a stack long enough for the surface pattern to move well beyond its own size; on very "
            "short stacks choose none.<br>"
            "<b>Contrast normalisation</b> (on): local mean / standard deviation normalisation of each frame.<br>"
            "<b>Tile size</b> (px of the stack; 0 = auto: for the networks about the model's training patch size as "
            "the network sees it, 128 px for the bundled weights, which at their NETWORK_SCALE 1.5 is 85 px of the "
            "stack; 512 px for the classical methods) and <b>tile overlap</b> (px; -1 = auto: a "
            "quarter of the tile for the networks, 64 px otherwise): rasters are "
            "processed in overlapping tiles blended with smooth weights; memory grows with the tile size, not "
            "with the raster.<br>"
            "<b>Orientation averaging</b> (networks only; default: mirror images, 4 passes): each window is also "
            "run mirrored left-right, top-bottom and both (8 passes: transposed too), the flows are mapped back "
            "and averaged. The result then no longer depends on which way the drone faced: with the bundled "
            "weights the error on one synthetic survey ranged 0.062-0.097 m/s over the 8 orientations of the "
            "same footage, 0.060 m/s with the 4-pass average. When the stack holds at least as many windows as "
            "passes, each window is run in one orientation, in turn, and the median over the windows averages "
            "the orientations at the cost of one pass per window; with fewer windows every window is run in "
            "every orientation (4 or 8 times the network time). Choose none for a quick look.<br>"
            "<b>Window step</b> (stack frames; 0 = auto: for the classical methods (SEQUENCE_LENGTH - 1) x "
            "FRAME_STRIDE, each window starting where the last one ended, so no frame pair counts twice; for the "
            "networks FRAME_STRIDE, so that they, too, use every window of the stack): where the next window "
            "starts. Smaller "
            "steps average more, overlapping windows; larger ones skip part of the stack and save time on long "
            "stacks (the time grows with the number of windows, reported as WINDOWS). Windows are averaged as "
            "they come: up to 24 by their exact per-pixel median, more (long clips) by the median of 24 "
            "consecutive group means, so memory does not grow with the length of the clip.<br>"
            "<b>Adaptation steps</b> (networks; -1 = auto, the default; 0 = off): before measuring, a copy of the "
            "network is fine-tuned on this stack itself, inside the water, with losses that need no reference: "
            "each frame must match the next ones moved back by the flow (census photometric loss on the "
            "background-subtracted frames, over pairs 1-3 strides apart, as a steady surface flow allows), plus "
            "a smoothness term, to narrow the gap between the synthetic training surveys and your river. Auto "
            "chooses a step count costing about as long as the inference, and does not adapt where the surface "
            "pattern travels less than about 16 px over the whole clip: there the background still holds the "
            "pattern, and a loss that sees the static bed reads the motion low (the log says so; give a positive "
            "count to adapt anyway). Auto does not adapt the bundled MF-RAFT weights at their auto NETWORK_SCALE either: "
            "there adapting read the speed 4-15 % low on the held-out test surveys and on real white water. The "
            "log shows the loss step by step. A stack with too little textured water "
            "to learn from is measured with the unadapted weights, and the log says so.<br>"
            "<b>Adapted network weights</b> (optional .safetensors): the adapted weights, with the stack, steps "
            "and loss in their metadata; give them as MODEL (with ADAPTATION_STEPS 0) for later flights over the "
            "same site.<br>"
            "<b>Consensus check</b> (networks; on by default): DIS optical flow also runs over the same frames at the "
            "same stride, pair by pair, as the toolbox runs DIS, and the ratio of the network's along-flow speed to "
            "DIS's (median over the faster 70 % of the water, both projected on their common direction) is logged "
            "and returned as CONSENSUS_RATIO, with a warning outside 0.9-1.1, where independent methods stop "
            "agreeing and neither speed should be trusted unchecked.<br>"
            "<b>Network scale</b> (networks, advanced; 0 = auto, the default): the networks see each tile "
            "resampled by this factor (bicubic) and their flow comes back to the stack's cells by area averaging. "
            "Auto is 1.5 for the bundled MF-RAFT weights, which read low on texture that is fine in pixels and on "
            "narrow water (on the held-out synthetic surveys 1.5 lowered the error in 8 of 10 cases and put it "
            "below DIS's and Farneback's in all 10, for 1.5-1.9 x the time), less (down to 1) where the moving "
            "texture is coarse in pixels (large foam rafts or debris, a low flight, a fine RESOLUTION), which at "
            "1.5 they read fast: the log gives the texture's grain and the scale it chose; and the weights' own setting (1 = "
            "the stack's resolution) for other weights, from riverflow:trainmodel or the two-frame baseline; "
            "adapted weights (OUTPUT_MODEL) keep the scale they were adapted at. 1 gives the behaviour before "
            "2026-12-22. TILE_SIZE is in stack pixels: the network sees TILE_SIZE x the scale.<br>"
            "<b>Velocity vectors as CSV</b> (optional): x, y, u, v, speed, direction, speed_std, valid_fraction, "
            "one row per arrow point, the CRS (WKT) in a first '# CRS:' line.<br>"
            "<b>Velocity raster as NetCDF</b> (optional): CF-1.8 NetCDF with coordinates x, y (cell centres) and "
            "variables u, v, speed, speed_std, valid_fraction with units and grid_mapping (what pyorc and xarray "
            "read).")

    def initAlgorithm(self, config=None):
        self.addParameter(QgsProcessingParameterRasterLayer("FRAMES", "Frame stack"))
        self.addParameter(QgsProcessingParameterEnum("METHOD", "Method", options=list(METHOD_LABELS), defaultValue=0))
        self.addParameter(QgsProcessingParameterFile("MODEL", "MF-RAFT model (empty = bundled weights)",
                                                     optional=True))
        self.addParameter(QgsProcessingParameterNumber("FRAME_STRIDE", "Frame stride (stack frames, 0 = auto)",
                                                       QgsProcessingParameterNumber.Integer, 0, minValue=0))
        self.addParameter(QgsProcessingParameterNumber(
            "SEQUENCE_LENGTH", "Sequence length (frames per window, 0 = from the model / method)",
            QgsProcessingParameterNumber.Integer, 0, minValue=0))
        self.addParameter(QgsProcessingParameterNumber("ITERATIONS", "Refinement iterations",
                                                       QgsProcessingParameterNumber.Integer, 12, minValue=1))
        self.addParameter(QgsProcessingParameterFeatureSource("MASK", "Water mask",
                                                              [QgsProcessing.TypeVectorPolygon], optional=True))
        self.addParameter(QgsProcessingParameterEnum("DEVICE", "Device", options=list(DEVICES), defaultValue=0))
        self.addParameter(QgsProcessingParameterRasterDestination("OUTPUT", "Velocity raster"))
        self.addParameter(QgsProcessingParameterFeatureSink("OUTPUT_VECTORS", "Velocity vectors",
                                                            QgsProcessing.TypeVectorPoint, optional=True))
        self.addParameter(QgsProcessingParameterNumber("VECTOR_SPACING", "Vector spacing (m)",
                                                       QgsProcessingParameterNumber.Double, 0.5, minValue=1e-6))
        self.addParameter(QgsProcessingParameterNumber("FPS", "Frames per second of the stack (0 = from the stack)",
                                                       QgsProcessingParameterNumber.Double, 0.0, minValue=0.0))
        self.addParameter(QgsProcessingParameterNumber("PIV_WINDOW", "LSPIV interrogation window (px)",
                                                       QgsProcessingParameterNumber.Integer, 32, minValue=8))
        self.addParameter(QgsProcessingParameterNumber("PIV_OVERLAP", "LSPIV window overlap (%)",
                                                       QgsProcessingParameterNumber.Integer, 50, minValue=0,
                                                       maxValue=99))
        self.addParameter(QgsProcessingParameterNumber("PIV_SEARCH", "LSPIV search margin (px)",
                                                       QgsProcessingParameterNumber.Integer, 16, minValue=2))
        self.addParameter(QgsProcessingParameterEnum("SUBTRACT_BACKGROUND", "Subtract temporal background",
                                                     options=list(BACKGROUND_CHOICES), defaultValue=3))
        self.addParameter(QgsProcessingParameterBoolean("CONTRAST_NORMALISATION", "Local contrast normalisation",
                                                        defaultValue=True))
        self.addParameter(QgsProcessingParameterNumber("TILE_SIZE", "Tile size (px, 0 = auto)",
                                                       QgsProcessingParameterNumber.Integer, 0, minValue=0))
        self.addParameter(QgsProcessingParameterNumber("TILE_OVERLAP", "Tile overlap (px, -1 = auto)",
                                                       QgsProcessingParameterNumber.Integer, -1, minValue=-1))
        self.addParameter(QgsProcessingParameterEnum("ORIENTATION_AVERAGING", "Orientation averaging (networks)",
                                                     options=list(ORIENTATION_LABELS), defaultValue=1))
        self.addParameter(QgsProcessingParameterNumber(
            "WINDOW_STEP", "Window step (stack frames, 0 = auto: every window, one stride apart for the networks)",
            QgsProcessingParameterNumber.Integer, 0, minValue=0))
        self.addParameter(QgsProcessingParameterNumber(
            "ADAPTATION_STEPS", "Self-supervised adaptation steps (networks; -1 = auto, 0 = off)",
            QgsProcessingParameterNumber.Integer, -1, minValue=-1))
        self.addParameter(QgsProcessingParameterFileDestination(
            "OUTPUT_MODEL", "Adapted network weights (networks, optional)", "Safetensors (*.safetensors)",
            optional=True, createByDefault=False))
        self.addParameter(QgsProcessingParameterBoolean(
            "CONSENSUS_CHECK", "Consensus check against DIS (networks)", defaultValue=True))
        scale = QgsProcessingParameterNumber(
            "NETWORK_SCALE", "Network scale (networks; 0 = auto: 1.5 for the bundled weights, less on coarse texture)",
            QgsProcessingParameterNumber.Double, 0.0, minValue=0.0, maxValue=3.0)
        scale.setFlags(scale.flags() | QgsProcessingParameterDefinition.FlagAdvanced)
        self.addParameter(scale)
        self.addParameter(QgsProcessingParameterFileDestination(
            "OUTPUT_CSV", "Velocity vectors as CSV (optional)", "CSV files (*.csv)", optional=True,
            createByDefault=False))
        self.addParameter(QgsProcessingParameterFileDestination(
            "OUTPUT_NETCDF", "Velocity raster as CF-1.8 NetCDF (optional)", "NetCDF files (*.nc)", optional=True,
            createByDefault=False))
        self.addOutput(QgsProcessingOutputNumber("CONSENSUS_RATIO", "Along-flow speed of the network / DIS's"))
        self.addOutput(QgsProcessingOutputNumber("WINDOWS", "Time windows averaged"))
        self.addOutput(QgsProcessingOutputNumber("DT", "Time between the frames of a window (s)"))
        self.addOutput(QgsProcessingOutputNumber("MEDIAN_SPEED", "Median surface speed (m/s)"))
        self.addOutput(QgsProcessingOutputNumber("STRIDE_USED", "Frame stride used (given, or chosen by auto)"))
        self.addOutput(QgsProcessingOutputNumber(
            "MOTION_RATIO", "Median displacement of the method / the motion check's (about 1 when it follows the water)"))
        self.addOutput(QgsProcessingOutputString("WARNINGS", "Warnings of the run, one per line (empty: none)"))

    def extra_requirements_for(self, method):
        """What METHOD (enum index) needs beyond the base requirements: the registered method says."""
        from ..engine.velocity.methods import flow_method

        return ("scipy",) + tuple(flow_method(method).requirements)

    def velocity_options(self, parameters, context):
        """The engine's :class:`VelocityOptions` from the dialog's parameters."""
        from ..engine.velocity.options import VelocityOptions

        fps = self.parameterAsDouble(parameters, "FPS", context)
        return VelocityOptions(
            method=self.parameterAsEnum(parameters, "METHOD", context),
            model_path=self.parameterAsFile(parameters, "MODEL", context) or None,
            frame_stride=self.parameterAsInt(parameters, "FRAME_STRIDE", context),
            sequence_length=self.parameterAsInt(parameters, "SEQUENCE_LENGTH", context) or None,
            iterations=self.parameterAsInt(parameters, "ITERATIONS", context),
            device=DEVICES[self.parameterAsEnum(parameters, "DEVICE", context)],
            fps=fps if fps > 0 else None,
            background=BACKGROUND_CHOICES[self.parameterAsEnum(parameters, "SUBTRACT_BACKGROUND", context)],
            contrast=self.parameterAsBool(parameters, "CONTRAST_NORMALISATION", context),
            piv_window=self.parameterAsInt(parameters, "PIV_WINDOW", context),
            piv_overlap=self.parameterAsInt(parameters, "PIV_OVERLAP", context),
            piv_search=self.parameterAsInt(parameters, "PIV_SEARCH", context),
            tile_size=self.parameterAsInt(parameters, "TILE_SIZE", context),
            tile_overlap=self.parameterAsInt(parameters, "TILE_OVERLAP", context),
            vector_spacing=self.parameterAsDouble(parameters, "VECTOR_SPACING", context),
            symmetries=ORIENTATION_PASSES[self.parameterAsEnum(parameters, "ORIENTATION_AVERAGING", context)],
            window_step=self.parameterAsInt(parameters, "WINDOW_STEP", context),
            adaptation_steps=self.parameterAsInt(parameters, "ADAPTATION_STEPS", context),
            adapted_model_path=self.optional_file_output(parameters, "OUTPUT_MODEL", context),
            consensus_check=self.parameterAsBool(parameters, "CONSENSUS_CHECK", context),
            network_scale=self.parameterAsDouble(parameters, "NETWORK_SCALE", context))

    def optional_file_output(self, parameters, name, context):
        """An optional file destination: its path, or None when left empty."""
        value = parameters.get(name)
        if value is None or (isinstance(value, str) and not value.strip()):
            return None
        path = self.parameterAsFileOutput(parameters, name, context)
        return path or None

    def run_step(self, parameters, context, feedback):
        from ..engine.dependencies import install_hint, missing
        from ..engine.velocity.run import estimate_velocity
        from ..engine.velocity.water_mask import rasterize_polygons
        from ..engine.geotiff import read_grid
        from ..models import flow_methods  # noqa: F401 (registers the network methods with the engine)

        layer = self.parameterAsRasterLayer(parameters, "FRAMES", context)
        if layer is None:
            raise QgsProcessingException("FRAMES: choose a frame stack raster (from riverflow:georeferencevideo).")
        method = self.parameterAsEnum(parameters, "METHOD", context)
        lacking = missing(self.extra_requirements_for(method))
        if lacking:
            raise QgsProcessingException(install_hint(lacking) + " Or choose METHOD LSPIV, Farneback or DIS."
                                         if "torch" in lacking else install_hint(lacking))
        frames_path = layer_file(layer)
        grid = read_grid(frames_path)
        stack_crs = layer.crs()

        mask = None
        source = self.parameterAsSource(parameters, "MASK", context)
        if source is not None:
            request = QgsFeatureRequest()
            if stack_crs.isValid():
                request.setDestinationCrs(stack_crs, context.transformContext())
            wkts = [f.geometry().asWkt() for f in source.getFeatures(request) if f.hasGeometry()]
            mask = rasterize_polygons(grid, wkts)

        output = self.parameterAsOutputLayer(parameters, "OUTPUT", context)
        options = self.velocity_options(parameters, context)
        csv_path = self.optional_file_output(parameters, "OUTPUT_CSV", context)
        netcdf_path = self.optional_file_output(parameters, "OUTPUT_NETCDF", context)
        if options.adapted_model_path:
            from ..models.adaptation import check_writable

            check_writable(options.adapted_model_path)  # before any work
        result = estimate_velocity(frames_path, output_path=output, mask=mask, options=options,
                                   progress=self.progress(feedback))
        from ..engine.velocity.exports import write_vectors_csv, write_velocity_netcdf

        if csv_path:
            write_vectors_csv(csv_path, result.vectors, result.crs_wkt)
        if netcdf_path:
            write_velocity_netcdf(netcdf_path, output, {"riverflow_method": result.method})
        feedback.pushInfo(f"{result.windows} window(s), {result.tiles} tile(s), {result.valid_pixels} water pixels, "
                          f"median speed {result.median_speed:.3f} m/s.")
        apply_style_on_load(context, output, "velocity_speed.qml", "Surface speed")
        results = {"OUTPUT": output, "WINDOWS": result.windows, "DT": result.dt,
                   "MEDIAN_SPEED": result.median_speed, "CONSENSUS_RATIO": result.consensus_ratio,
                   "STRIDE_USED": result.frame_stride, "MOTION_RATIO": result.motion_ratio,
                   "WARNINGS": "\n".join(result.warnings)}
        for name, path in (("OUTPUT_CSV", csv_path), ("OUTPUT_NETCDF", netcdf_path),
                           ("OUTPUT_MODEL", options.adapted_model_path)):
            if path and (name != "OUTPUT_MODEL" or (result.adaptation is not None and result.adaptation.adapted)):
                results[name] = path

        # the sink is created only now that all computation has succeeded: nothing half-written
        names = ("u", "v", "speed", "direction", "speed_std", "valid_fraction")
        fields = point_fields([(name, DOUBLE) for name in names])
        crs = stack_crs if stack_crs.isValid() else QgsCoordinateReferenceSystem(result.crs_wkt)
        vec = result.vectors
        dest = write_points(self, parameters, "OUTPUT_VECTORS", context, fields, crs,
                            ((vec["x"][i], vec["y"][i], [vec[n][i] for n in names]) for i in range(len(vec["x"]))))
        if dest is not None:
            results["OUTPUT_VECTORS"] = dest
            apply_style_on_load(context, dest, "velocity_arrows.qml", "Velocity vectors")
        return results
