"""The velocity methods behind one small interface, and their registry.

A method is a :class:`FlowMethod`: it knows its name, what it needs to run,
its defaults, and how to :meth:`~FlowMethod.open` an estimator for one run.
An estimator (:class:`WindowFlow`) turns the prepared frames of one time
window of one tile into a displacement field ``(2, h, w)`` in px per stride
([dx right, dy down]). The velocity engine (``run.py``) only ever talks to
this interface; it never branches on a method's name.

The classical methods (LSPIV, Farneback, DIS) are registered here. The
networks (MF-RAFT, two-frame RAFT) live in ``models/`` (``models.flow_methods``),
which registers them when it is imported: the provider imports it, and so does
any script that wants the networks. The engine itself never imports ``models``:
every arrow points down.

Adding a method: subclass :class:`FlowMethod`, implement ``open`` returning a
:class:`WindowFlow`, add its name and label to ``options.METHODS`` /
``METHOD_LABELS`` (the toolbox enum) and call :func:`register`.
"""

from ..errors import RiverFlowError
from .options import DEFAULT_TILE_OVERLAP, DEFAULT_TILE_SIZE, METHOD_LABELS, METHODS, method_label, method_name


class WindowFlow:
    """One run's estimator: ``flow = estimator(frames, window, windows)`` for frames (N, h, w) in 0..255,
    the ``window``-th of ``windows`` of the run (a network spreads its orientation passes over them).

    Attributes the engine reads (defaults suit a classical method):

    * ``sequence_length``: frames per window when SEQUENCE_LENGTH is not given;
    * ``tile_size`` and :meth:`tile_overlap_for`: tiling when TILE_SIZE / TILE_OVERLAP are not given;
    * ``tile_grids``: how many tile grids, a fraction of the tile step apart, the windows go to
      in consecutive runs of whole cycles (``tiling.tile_plans``; the maps are averaged): 2 for a network, whose reading
      depends a little on where a cell lies in its tile, 1 for a method that reads the same anywhere;
    * ``background``: SUBTRACT_BACKGROUND when ``auto``; ``background_min_travel_px``: if set, that
      background only where the surface pattern travels at least this far over the stack (the motion
      check's probe), else none (the median of a short clip still holds the moving pattern);
      ``background_note``: a line for the log on what auto chose and why (None: nothing to say);
    * ``window_step_strides``: strides between window starts when WINDOW_STEP is 0
      (None: ``N-1``, windows that share only their end frame);
    * ``trained_displacement``: ``(low, high, target)`` px per stride the method is
      known to read well (advice in the log), or None;
    * ``target_displacement``: px per stride FRAME_STRIDE 0 (auto) aims at;
    * ``largest_displacement``: px per stride beyond which the method stops reading well;
    * ``metadata``: extra ``RIVERFLOW_*`` items for the velocity raster.

    After the motion check the engine hands the surface texture's grain to :meth:`fit_to_texture`
    (a network picks the scale it sees the stack at); then it tiles. The engine calls :meth:`start_tile` before each tile's first window, then :meth:`flows` on up to
    :meth:`window_batch` windows at a time (a network runs them in one forward pass); a classical
    method answers them one by one.
    """

    sequence_length = 2
    tile_size = DEFAULT_TILE_SIZE
    background = "median"
    background_min_travel_px = None
    #: why SUBTRACT_BACKGROUND auto is what it is for this method, for the log (None: nothing to say)
    background_note = None
    window_step_strides = None
    trained_displacement = None
    #: dense optical flow reads a few px per stride best: sub-pixel steps lose relative precision,
    #: large ones leave the coarse-to-fine pyramid's reach on turbulent water
    target_displacement = 2.0
    #: the largest displacement per stride (px) the method reads reliably: FRAME_STRIDE 0 (auto) stays
    #: below it when it lengthens the stride against a static pull
    largest_displacement = 8.0
    tile_grids = 1
    is_network = False

    def __init__(self, flow_of, metadata=None):
        self._flow_of = flow_of
        self.metadata = dict(metadata or {})

    def __call__(self, frames, window=0, windows=1):
        return self._flow_of(frames)

    def flows(self, windows_frames, numbers=0, windows=1):
        """The flows of windows ``numbers`` (their numbers in the run, or the first of consecutive ones)
        of the run's ``windows``: a network runs them in one batch."""
        return [self(frames, k, windows) for k, frames in zip(window_numbers(numbers, len(windows_frames)),
                                                             windows_frames)]

    def fit_to_texture(self, grain):
        """The surface texture's grain (px, ``texture.texture_grain``; NaN: unknown) is known: a method
        that reads differently by texture scale adapts to it here. Returns a log line, or None."""
        return None

    def start_tile(self):
        """A new tile begins (a network drops what it kept of the previous tile's frames)."""

    def window_batch(self, rows, cols):
        """How many windows of a ``rows`` x ``cols`` tile the engine hands to :meth:`flows` at once."""
        return 1

    def window_cycle(self, windows):
        """How many consecutive windows form a cycle of systematically different runs (1: none)."""
        return 1

    def tile_overlap_for(self, tile_size):
        """TILE_OVERLAP (px) when not given, for tiles of ``tile_size`` px."""
        return DEFAULT_TILE_OVERLAP

    def check_tile(self, tile, grid):
        """Raise a clear error when a tile is too small for the method (LSPIV's interrogation areas)."""

    def adapt(self, sampler, options, tiles, windows, progress):
        """Self-supervised adaptation to the stack (networks); a classical method has nothing to adapt."""
        return None


def window_numbers(numbers, count):
    """``numbers`` as a list of ``count`` window numbers: given, or ``count`` consecutive from an int."""
    if isinstance(numbers, int):
        return list(range(numbers, numbers + count))
    numbers = [int(k) for k in numbers]
    if len(numbers) != count:
        raise ValueError(f"{len(numbers)} window numbers for {count} windows")
    return numbers


class FlowMethod:
    """A velocity method: name, requirements and a factory of estimators."""

    #: engine name (``options.METHODS``)
    name = ""
    #: import names needed beyond numpy / GDAL / OpenCV (the provider checks them before running)
    requirements = ()
    is_network = False

    @property
    def label(self):
        return method_label(self.name)

    def open(self, options, progress):
        """A :class:`WindowFlow` for a run with ``options`` (normalised :class:`~.options.VelocityOptions`)."""
        raise NotImplementedError


class _Lspiv(WindowFlow):
    def check_tile(self, tile, grid):
        need = int(self.metadata["RIVERFLOW_PIV_WINDOW"]) + 2 * int(self.metadata["RIVERFLOW_PIV_SEARCH"])
        if min(tile.rows, tile.cols) < need:
            raise RiverFlowError(
                f"The frame stack ({grid.width} x {grid.height} px) or TILE_SIZE is smaller than one LSPIV "
                f"interrogation area ({need} px = PIV_WINDOW + 2 x PIV_SEARCH). Use a smaller PIV_WINDOW / PIV_SEARCH.")


class LspivMethod(FlowMethod):
    name = "lspiv"

    def open(self, options, progress):
        from . import lspiv

        window, overlap, search = options.piv_window, options.piv_overlap, options.piv_search

        def flow_of(frames):
            return lspiv.correlate_window(frames, window, overlap, search)

        estimator = _Lspiv(flow_of, {"RIVERFLOW_PIV_WINDOW": window, "RIVERFLOW_PIV_OVERLAP": overlap,
                                     "RIVERFLOW_PIV_SEARCH": search})
        # a quarter of the search margin: the peak's sub-pixel error is then small next to the
        # displacement, and even the fastest tracers stay well inside the search area
        estimator.target_displacement = max(1.0, 0.25 * float(search))
        # half the margin: the search area bounds each component, and the fastest tracers run well
        # above the median
        estimator.largest_displacement = max(1.0, 0.5 * float(search))
        return estimator


class FarnebackMethod(FlowMethod):
    name = "farneback"

    def open(self, options, progress):
        from . import classical

        return WindowFlow(classical.farneback_window)


class DisMethod(FlowMethod):
    name = "dis"

    def open(self, options, progress):
        from . import classical

        return WindowFlow(classical.dis_window)


_REGISTRY = {}


def register(method):
    """Make ``method`` (a :class:`FlowMethod` instance) available by its name; returns it."""
    if method.name not in METHODS:
        raise ValueError(f"{method.name!r} is not a METHOD of the toolbox contract ({', '.join(METHODS)})")
    _REGISTRY[method.name] = method
    return method


def registered():
    """Names of the registered methods, in toolbox order."""
    return [name for name in METHODS if name in _REGISTRY]


def flow_method(method):
    """The registered :class:`FlowMethod` for a METHOD given as index, label or name."""
    name = method_name(method)
    try:
        return _REGISTRY[name]
    except KeyError:
        raise RiverFlowError(
            f"METHOD {METHOD_LABELS[METHODS.index(name)]} is not available in this session: the network methods "
            "come with the package riverflow.models (import riverflow.models.flow_methods, as the toolbox does), "
            f"and need PyTorch. Available now: {', '.join(method_label(n) for n in registered())}.") from None


for _method in (LspivMethod(), FarnebackMethod(), DisMethod()):
    register(_method)
