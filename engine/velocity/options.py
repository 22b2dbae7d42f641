"""Every setting of the velocity stage, defined once.

The toolbox (``processing_provider/estimate_velocity.py``), the engine's
keyword entry point and the benchmarks all build one
:class:`VelocityOptions`; the engine reads nothing else and writes the
``RIVERFLOW_*`` metadata of the velocity raster from it. The enum choices of
the toolbox (method labels, devices, background, orientation passes) live
here too, in the order of ``INTERFACE.md``, so the provider and the engine
cannot drift apart.
"""

import dataclasses
from typing import Optional

from ..errors import RiverFlowError

#: METHOD enum of the toolbox (INTERFACE order) and the engine name of each
METHOD_LABELS = ("MF-RAFT", "RAFT (2 frames)", "LSPIV", "Farneback", "DIS")
METHODS = ("mf-raft", "raft", "lspiv", "farneback", "dis")
#: DEVICE enum
DEVICES = ("auto", "cpu", "cuda")
#: SUBTRACT_BACKGROUND enum, in the toolbox's order (``auto`` last: it was added last)
BACKGROUND_CHOICES = ("none", "mean", "median", "auto")
#: ORIENTATION_AVERAGING enum: passes per window, and the labels the dialog shows
ORIENTATION_PASSES = (1, 4, 8)
ORIENTATION_LABELS = ("none (1 pass)", "mirror images (4 passes)", "mirror images and transposes (8 passes)")

#: classical methods: tile size and overlap (px) when the options leave them to the method
DEFAULT_TILE_SIZE = 512
DEFAULT_TILE_OVERLAP = 64
#: ADAPTATION_STEPS: -1 = a step count chosen from the stack size (``models.adaptation``)
AUTO_ADAPTATION = -1


def method_name(method):
    """Engine name of a METHOD given as enum index, label or name."""
    if isinstance(method, bool):
        raise RiverFlowError(f"METHOD {method!r} is not a method; choose one of {', '.join(METHOD_LABELS)}.")
    if isinstance(method, int) or type(method).__name__.startswith(("int", "uint")):
        index = int(method)
        if not 0 <= index < len(METHODS):
            raise RiverFlowError(f"METHOD {index} is not one of 0..{len(METHODS) - 1} ({', '.join(METHOD_LABELS)}).")
        return METHODS[index]
    key = str(method).strip().lower()
    for name, label in zip(METHODS, METHOD_LABELS):
        if key in (name, label.lower()):
            return name
    raise RiverFlowError(f"METHOD '{method}' is unknown; choose one of {', '.join(METHOD_LABELS)}.")


def method_label(name):
    """The toolbox label of an engine method name."""
    return METHOD_LABELS[METHODS.index(name)]


@dataclasses.dataclass(frozen=True)
class VelocityOptions:
    """The settings of one ``riverflow:estimatevelocity`` run (toolbox names in the comments).

    ``None`` means "the method's own default" wherever it appears.
    """

    method: str = "mf-raft"            # METHOD (engine name, label or enum index)
    model_path: Optional[str] = None   # MODEL (networks; None = the shipped weights)
    frame_stride: int = 5              # FRAME_STRIDE (stack frames between the frames of a window; 0 = auto)
    sequence_length: Optional[int] = None  # SEQUENCE_LENGTH (None/0 = the model's, or 2)
    iterations: int = 12               # ITERATIONS (networks)
    device: str = "auto"               # DEVICE
    fps: Optional[float] = None        # FPS (None/0 = the stack's RIVERFLOW_FPS)
    background: str = "auto"           # SUBTRACT_BACKGROUND (auto = the method's)
    contrast: bool = True              # CONTRAST_NORMALISATION
    piv_window: int = 32               # PIV_WINDOW (LSPIV, px)
    piv_overlap: int = 50              # PIV_OVERLAP (LSPIV, %)
    piv_search: int = 16               # PIV_SEARCH (LSPIV, px)
    tile_size: Optional[int] = None    # TILE_SIZE (None/0 = the method's)
    tile_overlap: Optional[int] = None  # TILE_OVERLAP (None/-1 = the method's)
    tile_grids: Optional[int] = None   # tile grids the windows go to, in runs (None/0 = the method's)
    window_step: int = 0               # WINDOW_STEP (0 = the method's)
    vector_spacing: float = 0.5        # VECTOR_SPACING (m)
    symmetries: Optional[int] = None   # ORIENTATION_AVERAGING (networks; passes 1, 4 or 8)
    adaptation_steps: int = 0          # ADAPTATION_STEPS (networks; -1 = auto, 0 = off)
    adapted_model_path: Optional[str] = None  # OUTPUT_MODEL (networks; the adapted weights)
    consensus_check: bool = False      # CONSENSUS_CHECK (networks: DIS on the same frame pairs)
    network_scale: float = 0.0         # NETWORK_SCALE (networks: tiles resampled by it; 0 = the weights')
    seed: int = 0                      # seed of the adaptation's sampling and of nothing else

    def normalised(self):
        """A copy with the method as its engine name and every setting checked (clear errors)."""
        method = method_name(self.method)
        if self.device not in DEVICES:
            raise RiverFlowError(f"DEVICE '{self.device}' is unknown; choose auto, cpu or cuda.")
        if self.background not in BACKGROUND_CHOICES:
            raise RiverFlowError(f"SUBTRACT_BACKGROUND '{self.background}' is unknown; choose auto, none, mean or "
                                 "median.")
        if self.symmetries is not None and int(self.symmetries) not in ORIENTATION_PASSES:
            raise RiverFlowError(f"Orientation averaging with {self.symmetries} passes is not offered; choose 1, 4 "
                                 "or 8.")
        if int(self.adaptation_steps) < AUTO_ADAPTATION:
            raise RiverFlowError(f"ADAPTATION_STEPS is {self.adaptation_steps}; give -1 (auto), 0 (off) or a "
                                 "positive number of steps.")
        if int(self.frame_stride) < 0:
            raise RiverFlowError(f"FRAME_STRIDE is {self.frame_stride}; give 0 (auto) or a whole number of stack "
                                 "frames, 1 or more.")
        fps = float(self.fps) if self.fps and float(self.fps) > 0 else None
        return dataclasses.replace(
            self, method=method, frame_stride=int(self.frame_stride),
            sequence_length=int(self.sequence_length) if self.sequence_length else None,
            iterations=int(self.iterations), fps=fps,
            tile_size=int(self.tile_size) if self.tile_size else None,
            tile_overlap=int(self.tile_overlap) if self.tile_overlap is not None and self.tile_overlap >= 0 else None,
            tile_grids=int(self.tile_grids) if self.tile_grids else None,
            window_step=int(self.window_step) if self.window_step and self.window_step > 0 else 0,
            adaptation_steps=int(self.adaptation_steps), seed=int(self.seed),
            network_scale=float(self.network_scale or 0.0))

    @classmethod
    def from_keywords(cls, method="mf-raft", **keywords):
        """Options from the engine's keyword names (``estimate_velocity``); unknown names are an error."""
        fields = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(keywords) - fields)
        if unknown:
            raise TypeError(f"unknown velocity option(s): {', '.join(unknown)}")
        return cls(method=method, **keywords)
