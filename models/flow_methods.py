"""MF-RAFT and two-frame RAFT as velocity methods of the engine's registry.

Importing this module registers both in ``engine.velocity.methods`` (the
provider and the scripts import it; torch is only imported when a method is
opened). MF-RAFT feeds the whole window to the network (the Fuse-GRU fuses the
per-frame features before the correlation volume, paper Fig. 3); RAFT
(2 frames) is the same network family fed two frames at a time, the window's
field being the mean over its pairs.

Orientation averaging (``symmetries`` 4 or 8): the window is also run
mirrored left-right, top-bottom and both (and, with 8, transposed in each of
those ways), every flow is mapped back (mirroring x negates dx, transposing
swaps dx and dy) and the results are averaged. Physics does not care which way
the drone faced; a network trained on a small budget does: on the `small`
synthetic survey its median error ranged 0.062-0.097 m/s over the eight
orientations of the same footage and its median speed 0.80-1.00 of the truth,
while the 4-flip average gave 0.060 m/s (8: 0.062) whatever the orientation.
"""

import os

import numpy as np

from ..engine.errors import MissingDependencyError, RiverFlowError
from ..engine.velocity import methods, preprocess
from ..engine.velocity.options import ORIENTATION_PASSES

#: orientation-averaging choices: passes -> (mirror x, mirror y, transpose) of each pass
SYMMETRY_PASSES = {
    1: ((False, False, False),),
    4: ((False, False, False), (True, False, False), (False, True, False), (True, True, False)),
    8: tuple((fx, fy, t) for t in (False, True) for fx, fy in ((False, False), (True, False), (False, True),
                                                                (True, True))),
}
assert tuple(sorted(SYMMETRY_PASSES)) == ORIENTATION_PASSES

#: orientation averaging of the networks by default: the 4 mirror images of each window (4x the
#: time). The bundled weights' error depends on the footage's orientation (see above);
#: a velocity map must not depend on which way the drone faced.
DEFAULT_SYMMETRIES = 4

#: displacement per stride (px) the shipped weights were trained on: 5th and 99th percentiles of the
#: training targets over valid pixels (models/README.md: 0.3 / 1.37 median / 5.2 at 95 % / 8.0 px, in
#: the pixels the network sees), and the displacement per stride (stack px) FRAME_STRIDE 0 aims at.
#: That aim was the targets' median, 1.4 px, until it was measured: on the 12 unseen scenes of
#: benchmarks/bench_unseen_scenes.py (another seed than its table's), at the default NETWORK_SCALE,
#: aiming at 3 px instead of 1.4 lowered the mean EPE from 6.6 % to 5.4 % of the mean speed and the mean
#: |along-flow ratio - 1| from 0.026 to 0.015 (worst 0.914 -> 0.977: foam streaks at 2 m/s read 0.914 at
#: 1.7 px per stride and 0.988 at 3.3 px); aiming at 4.5 px read the fast scenes 5-6 % fast (5.8 px,
#: beyond the trained range as the network sees it at 1.5). A known translation reads the same way:
#: 0.89-0.92 at 0.5 px, 0.95-1.01 at 1.5 px, 0.95-1.02 at 3 px (benchmarks/results/exact_motion.md, one
#: draw of each texture); over 10 draws of the synthetic textures 0.887-1.031 at 0.5 px and 0.991-1.046
#: at 3 px: the reading depends least on the texture there (exact_motion_realisations.md).
SHIPPED_TRAINED_DISPLACEMENT = (0.3, 8.0, 3.0)

#: NETWORK_SCALE 0 (auto) for the bundled MF-RAFT weights: the network sees each tile resampled to 1.5 x
#: the stack's resolution, and its flow comes back to the stack's cells by area averaging. These weights
#: read low where the moving texture is fine in pixels and where the textured window is small (an exact
#: translation of real river texture: 0.950-0.976 of the truth as it is, 0.981-1.033 resampled x1.5;
#: windows of 96 / 128 / 192 px: 0.89-1.00 / 0.95-1.02 / 1.02-1.03, benchmarks/results/exact_motion.md).
#: At 1.5 the held-out surveys' error fell in 8 of 10 cases and lies below DIS's and Farneback's in all
#: 10 (fast 0.137 -> 0.111 m/s, DIS 0.114; small, a 4 m river 80 px wide, 0.080 -> 0.061, DIS 0.074;
#: calm 0.046 -> 0.048, DIS 0.067; benchmarks/results/heldout.md), and the Navizence clip reads 0.970 of
#: the classical methods instead of 0.934 (real_footage.md), for 1.5-1.9 x the time. Other weights (the
#: two-frame baseline too, not measured at 1.5): their metadata's ``network_scale`` (adapted copies
#: record theirs), else 1, the pixels they were trained on.
SHIPPED_NETWORK_SCALE = 1.5
#: ... except where the moving texture is coarse. Resampled by 1.5, a coarse texture looks coarser still
#: than any the weights were shown to read right, and they read it fast: the exact translation of real river
#: texture resampled x2 read 1.01-1.06 (exact_motion.md); a synthetic scene of sparse debris 8-20 px across
#: (grain 6.8 px) read 1.090 of the true along-flow speed at 1.5 (benchmarks/results/unseen_scenes.md).
#: Auto therefore keeps the grain the network sees (``engine.velocity.texture``: the half-width of the
#: moving pattern's autocorrelation) at or below this many of its pixels, the coarsest at which 1.5 was
#: measured to read right (the held-out `fast` survey: grain 4.2 px, x 1.5 = 6.3 px, 1.009 / 0.998 of the
#: truth; the other held-out surveys 3.0-3.8 px, Navizence 2.9 px), and never goes below 1 (no measurement
#: there, and it would make the displacements smaller than the stack's pixels).
SHIPPED_MAX_NETWORK_GRAIN_PX = 6.3
#: NETWORK_SCALE range offered (0 = auto)
NETWORK_SCALE_RANGE = (0.5, 3.0)


def texture_scale(grain):
    """NETWORK_SCALE auto of the bundled MF-RAFT weights for a surface texture of ``grain`` px: 1.5, or less
    (to 1, to the nearest 0.05) where 1.5 would show the network a grain above SHIPPED_MAX_NETWORK_GRAIN_PX."""
    scale = min(SHIPPED_NETWORK_SCALE, max(1.0, SHIPPED_MAX_NETWORK_GRAIN_PX / float(grain)))
    return round(scale * 20.0) / 20.0


def inference_module():
    """``models.inference``, or a clear error naming what is missing."""
    try:
        import torch  # noqa: F401
    except Exception as err:  # noqa: BLE001
        raise MissingDependencyError(
            "MF-RAFT and RAFT need PyTorch, which this Python cannot import "
            f"({err}). Install python3-torch (Debian/Ubuntu) or 'pip install torch' into QGIS's Python, "
            "or choose METHOD LSPIV, Farneback or DIS.") from err
    from . import inference

    return inference


def transform_frames(frames, mirror_x, mirror_y, transpose):
    """Frames (N, H, W[, C]) seen in another orientation (transpose first, then the mirrors)."""
    if transpose:
        frames = np.swapaxes(frames, 1, 2)
    if mirror_x:
        frames = frames[:, :, ::-1]
    if mirror_y:
        frames = frames[:, ::-1]
    return np.ascontiguousarray(frames)


def resample_frames(frames, rows, cols):
    """Frames (N, h, w) resampled to (N, rows, cols) by bicubic interpolation (the network's view of a
    tile at NETWORK_SCALE)."""
    import cv2

    return np.stack([cv2.resize(np.ascontiguousarray(f, dtype=np.float32), (cols, rows),
                                interpolation=cv2.INTER_CUBIC) for f in frames])


def flow_to_tile(flow, rows, cols):
    """A flow (2, H, W) in px of the resampled tile, back on the tile's (rows, cols) cells: each cell the
    area average of the flow over it, the displacements scaled from the resampled pixels to the tile's."""
    import cv2

    h, w = flow.shape[1:]
    if (h, w) == (rows, cols):
        return flow
    dx = cv2.resize(np.ascontiguousarray(flow[0]), (cols, rows), interpolation=cv2.INTER_AREA) * (cols / w)
    dy = cv2.resize(np.ascontiguousarray(flow[1]), (cols, rows), interpolation=cv2.INTER_AREA) * (rows / h)
    return np.stack([dx, dy]).astype(np.float32)


class _ResampledSampler:
    """An adaptation sampler whose crops the network sees at its NETWORK_SCALE (as at inference)."""

    def __init__(self, sampler, scale):
        self.sampler = sampler
        self.scale = float(scale)
        self.candidates = sampler.candidates
        self.input_frames = sampler.input_frames

    def draw(self, rng, crop):
        import cv2

        frames, loss_frames, water = self.sampler.draw(rng, crop)
        rows, cols = (int(round(n * self.scale)) for n in frames.shape[1:])
        water = cv2.resize(water.astype(np.uint8), (cols, rows), interpolation=cv2.INTER_NEAREST).astype(bool)
        return resample_frames(frames, rows, cols), resample_frames(loss_frames, rows, cols), water


def flow_back(flow, mirror_x, mirror_y, transpose):
    """Inverse of :func:`transform_frames` for a flow (2, h, w) [dx right, dy down] found on them."""
    dx, dy = flow[0], flow[1]
    if mirror_y:
        dx, dy = dx[::-1], -dy[::-1]
    if mirror_x:
        dx, dy = -dx[:, ::-1], dy[:, ::-1]
    if transpose:
        dx, dy = dy.T, dx.T
    return np.stack([dx, dy])


class NetworkFlow(methods.WindowFlow):
    """A loaded network, called on one window of frames."""

    # the networks learnt from raw frames, static bed and glare included (README.md), and read them right
    # where the bed is faint; where the stack is long enough for a clean temporal median, removing it
    # takes the bed's pull off their reading (engine/velocity/preprocess.py)
    background = "median"
    background_min_travel_px = preprocess.NETWORK_BACKGROUND_MIN_TRAVEL_PX
    is_network = True
    #: spread the orientation passes over the windows when there are enough of them (see __call__)
    rotate_orientations = True
    #: every window, as the classical methods use every pair: windows start one stride apart
    #: (overlapping when N > 2), so the median and the speed spread are over all of the stack
    window_step_strides = 1
    #: the reading depends a little on where a cell lies in its tile (no context beyond the edge, and a
    #: window's later frames bring pattern in from outside): two tile grids half a step apart, the
    #: windows split between them in consecutive runs of whole orientation cycles, the maps averaged
    #: (engine/velocity/tiling.py). On the Navizence clip that took the speed's dependence on the tile
    #: phase from 0.961-1.034 to 0.985-1.007 (benchmarks/results/tile_seams.md)
    tile_grids = 2

    #: the frames' encodings of this run (made on first use, see _network_flows)
    encodings = None
    #: NETWORK_SCALE in use (set from the weights in __init__): the network sees tiles resampled by it
    scale = 1.0
    #: NETWORK_SCALE auto with the bundled MF-RAFT weights: the texture's grain may lower it (fit_to_texture)
    scale_follows_texture = False

    def __init__(self, model_path=None, device="auto", iterations=12, pairwise=False, symmetries=1, scale=0.0):
        super().__init__(None)
        if int(symmetries) not in SYMMETRY_PASSES:
            raise RiverFlowError(f"Orientation averaging with {symmetries} passes is not offered; choose 1, 4 or 8.")
        self.passes = SYMMETRY_PASSES[int(symmetries)]
        self.inference = inference_module()
        if iterations < 1:
            raise RiverFlowError(f"ITERATIONS is {iterations}; give 1 or more refinement iterations (12 as trained).")
        self.iterations = int(iterations)
        self.pairwise = pairwise
        try:
            self.device = self.inference.select_device(device)
        except RiverFlowError:
            raise
        except Exception as err:  # noqa: BLE001 (torch raises many kinds)
            raise RiverFlowError(f"DEVICE '{device}' cannot be used here ({err}). Choose auto or cpu.") from err
        # (a stand-in inference module of the tests may offer the MF-RAFT weights only)
        two_frame = getattr(self.inference, "default_two_frame_model_path", self.inference.default_model_path)
        shipped = (self.inference.default_model_path(), two_frame())
        path = model_path or (shipped[1] if pairwise else shipped[0])
        if not path or not os.path.isfile(path):
            if model_path:
                raise RiverFlowError(f"MODEL file not found: {model_path}. Choose an existing .safetensors file "
                                     "written by riverflow:trainmodel, or leave MODEL empty for the bundled weights.")
            raise RiverFlowError(f"The bundled MF-RAFT weights are missing ({path}). Reinstall the plugin, or "
                                 "give a MODEL file written by riverflow:trainmodel.")
        self.path = path
        # the shipped weights: the training range the velocity log advises on is theirs, not other weights'
        self.shipped = os.path.realpath(path) in {os.path.realpath(p) for p in shipped if p}
        # NETWORK_SCALE auto's 1.5 was measured for the bundled MF-RAFT weights only (not the two-frame
        # baseline, which keeps the stack's own pixels)
        self.shipped_mfraft = bool(shipped[0]) and os.path.realpath(path) == os.path.realpath(shipped[0])
        self.trained_displacement = SHIPPED_TRAINED_DISPLACEMENT if self.shipped else None
        # FRAME_STRIDE 0 aims at the displacement the bundled weights read best (other weights: the same guess)
        self.target_displacement = SHIPPED_TRAINED_DISPLACEMENT[2]
        try:
            self.model, self.metadata_of_weights = self.inference.load_model(path, device=self.device)
        except RiverFlowError:
            raise
        except Exception as err:  # noqa: BLE001 (a foreign file can fail in any way inside torch.load)
            raise RiverFlowError(
                f"MODEL {path} is not RiverFlow MF-RAFT weights ({type(err).__name__}: {err}). Choose a .safetensors "
                "file written by riverflow:trainmodel, or leave MODEL empty for the bundled weights.") from err
        weights_metadata = self.metadata_of_weights if isinstance(self.metadata_of_weights, dict) else {}
        try:
            self.model_sequence_length = int(weights_metadata["sequence_length"])
        except (KeyError, TypeError, ValueError) as err:
            raise RiverFlowError(
                f"MODEL {path} does not state the sequence length it was trained for (metadata: "
                f"{sorted(weights_metadata)}). Re-export it with riverflow:trainmodel.") from err
        self.sequence_length = 2 if pairwise else self.model_sequence_length
        from .weights import INPUT_MEDIAN_REMOVED

        if weights_metadata.get("input") == INPUT_MEDIAN_REMOVED:
            # weights that learnt from frames with the stack's temporal median removed (at every clip
            # length, exact_motion.make_clip_instance) get it removed everywhere, at full weight
            self.background_min_travel_px = None
            self.background_note = ("the temporal median is removed before the network, whatever the clip's "
                                    "length: these weights learnt from frames prepared so (their metadata: input "
                                    f"{INPUT_MEDIAN_REMOVED}).")
        self.metadata = {"RIVERFLOW_MODEL": self.path, "RIVERFLOW_ITERATIONS": self.iterations,
                         "RIVERFLOW_SYMMETRY_PASSES": len(self.passes)}
        self._use_scale(self._scale(scale, weights_metadata))
        self.scale_follows_texture = float(scale or 0.0) == 0.0 and self.shipped_mfraft

    def _use_scale(self, scale):
        self.scale = float(scale)
        # the tile in stack pixels: the network sees it at its preferred size once resampled by the scale
        self.tile_size = max(32, int(round(self.preferred_tile_size / self.scale)))
        self.metadata["RIVERFLOW_NETWORK_SCALE"] = f"{self.scale:g}"

    def fit_to_texture(self, grain):
        """NETWORK_SCALE auto for the bundled weights: 1.5, lowered (to 1 at least) so that the grain the
        network sees stays at or below SHIPPED_MAX_NETWORK_GRAIN_PX. Other weights and a given scale keep theirs."""
        if not self.scale_follows_texture:
            return None
        grain = float(grain)
        if not (np.isfinite(grain) and grain > 0):
            return (f"Network scale {self.scale:g} (NETWORK_SCALE auto): the surface texture's grain could not be "
                    "measured, so the bundled weights' 1.5 is used.")
        fitted = texture_scale(grain)
        self._use_scale(fitted)
        if fitted >= SHIPPED_NETWORK_SCALE:
            return (f"Network scale {fitted:g} (NETWORK_SCALE auto): the surface texture's grain is {grain:.1f} px, "
                    f"{grain * fitted:.1f} px as the network sees it.")
        return (f"Network scale {fitted:g} (NETWORK_SCALE auto): the surface texture is coarse (grain {grain:.1f} px), "
                f"so the stack is enlarged less than the bundled weights' 1.5, which would show the network a "
                f"coarser texture ({grain * SHIPPED_NETWORK_SCALE:.1f} px) than it was shown to read right "
                f"({SHIPPED_MAX_NETWORK_GRAIN_PX:g} px).")

    def _scale(self, scale, weights_metadata):
        """NETWORK_SCALE: given (0.5-3), or auto (0): the bundled MF-RAFT weights' 1.5, other weights' own
        metadata ``network_scale`` (adapted copies record it), else 1."""
        scale = float(scale or 0.0)
        low, high = NETWORK_SCALE_RANGE
        if scale == 0.0:
            if self.shipped_mfraft:
                return SHIPPED_NETWORK_SCALE
            try:
                scale = float(weights_metadata.get("network_scale", 1.0))
            except (TypeError, ValueError):
                scale = 1.0
            return scale if low <= scale <= high else 1.0
        if not low <= scale <= high:
            raise RiverFlowError(f"NETWORK_SCALE is {scale:g}; give 0 (auto) or a factor between {low:g} and "
                                 f"{high:g} (1 = the stack's own resolution).")
        return scale

    def _network_size(self, rows, cols):
        return int(round(rows * self.scale)), int(round(cols * self.scale))

    def adapt(self, sampler, options, tiles, windows, progress):
        """Self-supervised adaptation of a copy of the weights to this stack (``models.adaptation``).

        ``tiles`` x ``windows``: the inference to come, which ADAPTATION_STEPS = -1 sizes the step count
        by. The adapted copy replaces the loaded network for this run only; the report says what happened.
        """
        from . import adaptation

        import torch

        if not isinstance(self.model, torch.nn.Module):  # a foreign inference module's own model object
            return adaptation.AdaptationReport(0, [], "this MODEL is not a PyTorch network RiverFlow can train")
        steps = options.adaptation_steps
        if steps < 0:
            passes = 1 if self.window_cycle(windows) > 1 else len(self.passes)
            calls = 1 if not self.pairwise else max(1, self.sequence_length - 1)
            scale = (self.tile_size * self.scale / 128.0) ** 2
            steps = adaptation.auto_steps(tiles * windows * passes * calls * scale)
        model = adaptation.adapted_copy(self.model)
        if self.scale != 1.0:
            sampler = _ResampledSampler(sampler, self.scale)
        report = adaptation.adapt_network(model, sampler, steps, seed=options.seed, progress=progress,
                                          device=self.device)
        if report.adapted:
            self.model = model
            self.encodings = None  # the adapted weights encode frames differently
            first, last = report.loss_change()
            self.metadata.update({"RIVERFLOW_ADAPTATION_STEPS": report.steps,
                                  "RIVERFLOW_ADAPTATION_LOSS": f"{first:.5f} -> {last:.5f}"})
        else:
            self.metadata["RIVERFLOW_ADAPTATION_STEPS"] = 0
        return report

    def save_adapted(self, path, report, stack_path):
        """The adapted weights as safetensors, with the stack, steps and loss in the metadata."""
        from .weights import save_model

        weights = self.metadata_of_weights if isinstance(self.metadata_of_weights, dict) else {}
        first, last = report.loss_change()
        save_model(path, self.model, self.model_sequence_length, training_data=weights.get("training_data"),
                   recipe=weights.get("recipe"), metrics=weights.get("metrics"),
                   extra={"adapted_from": os.path.basename(self.path), "adaptation_stack": stack_path,
                          "adaptation_steps": report.steps, "adaptation_loss_first": first,
                          "adaptation_loss_last": last, "network_scale": self.scale})

    def window_cycle(self, windows):
        # one orientation per window, in turn (see __call__): the engine averages the orientations
        return len(self.passes) if self.rotate_orientations and windows >= len(self.passes) else 1

    def tile_overlap_for(self, tile_size):
        # a quarter of the tile: the networks read worst near a tile's edge, with no context beyond it
        return max(16, int(tile_size) // 4)

    @property
    def preferred_tile_size(self):
        """Tile size (px) for this model: its training patch size rounded up to a multiple of 32,
        with a third more for context (128 px for the bundled weights' 96 px patches); 512 px
        when the weights do not say."""
        metadata = self.metadata_of_weights if isinstance(self.metadata_of_weights, dict) else {}
        patch = None
        training = metadata.get("training_data")
        if isinstance(training, dict):
            patch = (training.get("patches") or {}).get("patch_size")
        if not patch:
            return 512
        return int(max(64, -(-int(round(4 * float(patch) / 3)) // 32) * 32))

    def orientations_of(self, window, windows):
        """The orientation passes window ``window`` of ``windows`` runs in. With at least as many windows as
        passes, each window is run in one orientation, in turn (window k in pass k mod passes): the median
        over the windows then averages the orientations at the cost of one pass per window. Fewer
        windows: every window runs in every orientation and the flows are averaged."""
        if len(self.passes) > 1 and self.rotate_orientations and windows >= len(self.passes):
            return (self.passes[window % len(self.passes)],)
        return self.passes

    def window_batch(self, rows, cols):
        """Windows of a ``rows`` x ``cols`` tile the engine hands to :meth:`flows` at once: as many as fill
        one forward pass of the network (``inference.batch_size``), counting every orientation and pair."""
        per_window = (1 if self.rotate_orientations else len(self.passes)) * (
            max(1, self.sequence_length - 1) if self.pairwise else 1)
        return max(1, int(self.inference.batch_size(*self._network_size(rows, cols))) // per_window)

    def __call__(self, frames, window=0, windows=1):
        """The flow of one window (see :meth:`orientations_of`)."""
        return self.flows([frames], window, windows)[0]

    def start_tile(self):
        # the previous tile's encodings (other pixels) cannot come back: dropped, so that the cache
        # holds one tile's frames at most
        self.encodings = None

    def flows(self, windows_frames, numbers=0, windows=1):
        """The flows of windows ``numbers`` (their numbers in the run, or the first of consecutive ones)
        of the run's ``windows``, each mapped back from its orientation(s) and averaged over them (and,
        pairwise, over its pairs). Every network input of the call goes through
        ``inference.predict_flows`` together (batched)."""
        inputs, owners, sizes = [], [], []
        for j, (number, frames) in enumerate(zip(methods.window_numbers(numbers, len(windows_frames)),
                                                 windows_frames)):
            frames = np.asarray(frames, dtype=np.float32)
            sizes.append(frames.shape[1:])
            seen_size = self._network_size(*frames.shape[1:])
            if seen_size != frames.shape[1:]:
                frames = resample_frames(frames, *seen_size)
            for orientation in self.orientations_of(number, windows):
                seen = transform_frames(frames, *orientation) if any(orientation) else frames
                parts = [seen[k:k + 2] for k in range(len(seen) - 1)] if self.pairwise else [seen]
                for part in parts:
                    inputs.append(part)
                    owners.append((j, orientation))
        results = self._network_flows(inputs)
        total = [None] * len(windows_frames)
        counts = [0] * len(windows_frames)
        for (j, orientation), flow in zip(owners, results):
            flow = np.asarray(flow, dtype=np.float32)
            if any(orientation):
                flow = flow_back(flow, *orientation)
            total[j] = flow if total[j] is None else total[j] + flow
            counts[j] += 1
        return [flow_to_tile((t / c).astype(np.float32) if c > 1 else np.ascontiguousarray(t, dtype=np.float32),
                             *size) for t, c, size in zip(total, counts, sizes)]

    def _network_flows(self, inputs):
        """The network on each input (N, h, w), batched: a list of flows (2, h, w) in px per step. The
        frames' encodings are kept over the run (``inference.EncodingCache``): windows one stride apart
        share most of their frames."""
        if self.encodings is None:
            self.encodings = self.inference.EncodingCache()
        return self.inference.predict_flows(self.model, inputs, self.iterations, self.device,
                                            cache=self.encodings)


class _NetworkMethod(methods.FlowMethod):
    requirements = ("torch",)
    is_network = True
    pairwise = False

    def open(self, options, progress):
        symmetries = DEFAULT_SYMMETRIES if options.symmetries is None else int(options.symmetries)
        network = NetworkFlow(options.model_path, options.device, options.iterations, pairwise=self.pairwise,
                              symmetries=symmetries, scale=options.network_scale)
        n = options.sequence_length or network.sequence_length
        if not self.pairwise and n != network.model_sequence_length:
            progress.info(f"SEQUENCE_LENGTH {n} differs from the {network.model_sequence_length} frames the model "
                          "was trained on; accuracy may suffer.")
        return network


class MFRaftMethod(_NetworkMethod):
    name = "mf-raft"


class TwoFrameRaftMethod(_NetworkMethod):
    name = "raft"
    pairwise = True


for _method in (MFRaftMethod(), TwoFrameRaftMethod()):
    methods.register(_method)
