"""MF-RAFT on numpy frames: what the velocity engine calls for one window of frames."""

import collections
import hashlib
import os

import numpy as np

from ..engine.errors import RiverFlowError
from .weights import BUNDLED_WEIGHTS, load_model  # noqa: F401 (load_model: part of this module's API)


def default_model_path():
    """The weights shipped with the plugin (models/mfraft_bundled.safetensors)."""
    return BUNDLED_WEIGHTS


def default_two_frame_model_path():
    """The two-frame RAFT baseline shipped beside them (models/raft2_baseline.safetensors), trained by the
    same recipe and budget at sequence length 2; the MF-RAFT weights when it is absent."""
    path = os.path.join(os.path.dirname(BUNDLED_WEIGHTS), "raft2_baseline.safetensors")
    return path if os.path.isfile(path) else BUNDLED_WEIGHTS


def select_device(device="auto"):
    """A ``torch.device`` for "auto" (CUDA when available, else CPU), "cpu" or "cuda" / "cuda:<k>".

    On CPU torch uses every core this process may run on (``torch.set_num_threads``), or
    ``OMP_NUM_THREADS`` when that is set (the usual way to share a machine between jobs).
    """
    import torch

    name = "auto" if device is None else str(device).strip().lower()
    if name == "auto":
        name = "cuda" if torch.cuda.is_available() else "cpu"
    if name.startswith("cuda"):
        if not torch.cuda.is_available():
            why = ("this PyTorch was built without CUDA" if not torch.backends.cuda.is_built()
                   else "no CUDA GPU is visible (driver missing, or CUDA_VISIBLE_DEVICES hides it)")
            raise RiverFlowError(f"DEVICE is 'cuda' but {why}. Choose DEVICE 'cpu' or 'auto', or install a "
                                 "CUDA build of PyTorch and the NVIDIA driver.")
        index = name.split(":", 1)[1] if ":" in name else "0"
        if not index.isdigit() or int(index) >= torch.cuda.device_count():
            raise RiverFlowError(f"DEVICE {device!r}: this machine has {torch.cuda.device_count()} CUDA "
                                 "device(s). Choose 'cuda' or 'cuda:<index>' with a valid index.")
        return torch.device(f"cuda:{index}")
    if name != "cpu":
        raise RiverFlowError(f"DEVICE {device!r} is unknown. Choose 'auto', 'cpu' or 'cuda'.")
    torch.set_num_threads(cpu_threads())
    return torch.device("cpu")


def cpu_threads():
    """``OMP_NUM_THREADS`` if set, else the cores this process may use."""
    try:
        wanted = int(os.environ.get("OMP_NUM_THREADS", "0"))
    except ValueError:
        wanted = 0
    if wanted > 0:
        return wanted
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def frames_to_tensor(frames):
    """numpy (N, H, W) gray or (N, H, W, 3) RGB, 0..255 -> float tensor (1, N, C, H, W)."""
    import torch

    arr = np.asarray(frames)
    if arr.ndim == 3:
        arr = arr[:, None]
    elif arr.ndim == 4 and arr.shape[-1] in (1, 3):
        arr = np.moveaxis(arr, -1, 1)
    else:
        raise RiverFlowError(f"Frames for MF-RAFT must be (N, height, width) gray or (N, height, width, 3) RGB, "
                             f"got an array of shape {arr.shape}.")
    if arr.shape[0] < 2:
        raise RiverFlowError(f"MF-RAFT needs at least 2 frames, got {arr.shape[0]}. Use a longer SEQUENCE_LENGTH "
                             "or a frame stack with more frames.")
    if arr.dtype.kind == "f" and not np.isfinite(arr).all():
        raise RiverFlowError("Frames for MF-RAFT contain NaN or infinite values; fill nodata before estimation.")
    return torch.from_numpy(np.ascontiguousarray(arr, dtype=np.float32)).unsqueeze(0)


#: largest correlation pyramid predict_flow builds (float32 bytes); ~ a 1000 x 1000 px window
MAX_CORRELATION_BYTES = 4 * 2 ** 30


def correlation_bytes(height, width):
    """Memory of the correlation pyramid for an H x W window: (H W / 64)^2 float32 values, +1/3 for the levels."""
    cells = (-(-int(height) // 8)) * (-(-int(width) // 8))
    return int(4 * cells * cells * 4 / 3)


#: most windows predict_flows runs through the network in one forward pass. On the CPU a batch of one
#: window takes PyTorch's slow convolution path for part of the update block (bundled weights, 6 frames
#: of 128 x 128 px, 2 cores, PyTorch 1.13: 224 ms a window alone, 101 ms in a batch of 2, 83 in one of 8;
#: benchmarks/results/mfraft_speed.md); beyond 8 the activations outgrow the caches and it slows again
MAX_BATCH = 8
#: correlation memory (float32 bytes) one forward pass may hold over its whole batch
BATCH_CORRELATION_BYTES = 512 * 2 ** 20


def batch_size(height, width):
    """How many windows of H x W px :func:`predict_flows` runs at once (1 to :data:`MAX_BATCH`)."""
    return int(max(1, min(MAX_BATCH, BATCH_CORRELATION_BYTES // max(1, correlation_bytes(height, width)))))


def predict_flow(model, frames, iterations=12, device=None, flow_init=None):
    """Flow of one window: numpy float32 (2, H, W) = [dx, dy], px per frame step, dx right, dy down.

    ``frames``: (N, H, W) or (N, H, W, 3), uint8 or float in 0..255,
    consecutive entries one frame step (stride) apart. ``device``: None (the
    model's own), or a name for :func:`select_device`. ``flow_init``: optional
    (2, H, W) first guess in the same units. Memory grows with (H W)^2 (the
    all-pairs correlation, :func:`correlation_bytes`): about 70 MB at 512 x 512 px,
    1.1 GB at 1024 x 1024; larger windows are refused, tile them.
    """
    init = None if flow_init is None else [flow_init]
    return predict_flows(model, [frames], iterations, device, init)[0]


class EncodingCache:
    """Per-frame encodings of the network (a frame's features, and the context of a window's first
    frame), keyed by the frame's content and kept while they fit in ``max_bytes``, the least recently
    used dropped first.

    Windows that start one stride apart share all but one of their frames, and with the orientations
    run in turn a frame comes back in the same orientation in every fourth window: its encoding is
    then computed once, not once per window. The feature encoder normalises each frame on its own
    (instance norm) and the context encoder has no norm across a batch at inference, so an encoding
    does not depend on the window or the batch it was computed in."""

    def __init__(self, max_bytes=256 * 2 ** 20):
        self.max_bytes = int(max_bytes)
        self._items = collections.OrderedDict()
        self._bytes = 0
        self.hits = self.misses = 0

    @staticmethod
    def digest(frame):
        """A frame's identity for the cache: a digest of its pixels and shape (keys are (kind, digest),
        kind 'features' or 'context')."""
        digest = hashlib.blake2b(np.ascontiguousarray(frame).tobytes(), digest_size=16)
        digest.update(repr(tuple(frame.shape)).encode())
        return digest.hexdigest()

    def get(self, key):
        value = self._items.get(key)
        if value is None:
            self.misses += 1
            return None
        self.hits += 1
        self._items.move_to_end(key)
        return value

    def put(self, key, value):
        if key in self._items:
            return
        self._items[key] = value
        self._bytes += value.numel() * value.element_size()
        while self._bytes > self.max_bytes and len(self._items) > 1:
            _, old = self._items.popitem(last=False)
            self._bytes -= old.numel() * old.element_size()


def predict_flows(model, windows, iterations=12, device=None, flow_inits=None, cache=None):
    """:func:`predict_flow` of several windows, run in batches of up to :func:`batch_size` windows of the
    same shape (one forward pass each); the flows in the order of ``windows``.

    The network treats the windows of a batch independently (instance norm per frame, no norm across
    the batch at inference), so a window's flow is the one it gets alone, to float32 rounding
    (< 1e-4 px). ``cache``: an :class:`EncodingCache` (a network's own, kept over the run) reuses
    the encodings of frames seen before instead of computing them again.
    """
    import torch

    tensors = [frames_to_tensor(frames) for frames in windows]
    for x in tensors:
        height, width = x.shape[-2:]
        need = correlation_bytes(height, width)
        if need > MAX_CORRELATION_BYTES:
            raise RiverFlowError(f"A window of {height} x {width} px needs about {need / 2 ** 30:.1f} GiB for the "
                                 "all-pairs correlation volume of MF-RAFT. Split the frames into tiles of at most "
                                 "about 768 x 768 px (the velocity engine tiles large stacks).")
    if device is None:
        device = next(model.parameters()).device
    elif not isinstance(device, torch.device):
        device = select_device(device)
    model.to(device)
    model.eval()
    groups = {}  # windows of one shape go through the network together
    for i, x in enumerate(tensors):
        groups.setdefault(tuple(x.shape[1:]), []).append(i)
    out = [None] * len(tensors)
    for shape, members in groups.items():
        step = batch_size(shape[-2], shape[-1])
        for start in range(0, len(members), step):
            part = members[start:start + step]
            x = torch.cat([tensors[i] for i in part]).to(device)
            init = None
            if flow_inits is not None:
                init = torch.from_numpy(np.stack([np.asarray(flow_inits[i], dtype=np.float32) for i in part]))
                init = init.to(device)
            # inference mode: no autograd bookkeeping at all (about 5 % faster than no_grad on the CPU,
            # the same numbers); the cached encodings are only ever read back inside it
            with torch.inference_mode():
                if cache is None:
                    flow = model(x, iterations=int(iterations), flow_init=init, all_iterations=False)[-1]
                else:
                    flow = _flow_with_cache(model, x, [tensors[i][0] for i in part], iterations, init, cache)
            flow = flow.cpu().numpy().astype(np.float32)
            for j, i in enumerate(part):
                out[i] = flow[j]
    return out


def _flow_with_cache(model, x, frames, iterations, init, cache):
    """The network's forward pass on the batch ``x`` (B, N, C, H, W), each frame's features and each
    window's first-frame context taken from ``cache`` where it has them (``frames``: the windows'
    frames as given, (N, C, H, W) each, for the keys)."""
    import torch

    images, pad = model.prepare(x)
    batch, n = images.shape[:2]
    digests = [[cache.digest(frames[b][k].numpy()) for k in range(n)] for b in range(batch)]
    features = _encodings(cache, "features", model.encode_features,
                          [(digests[b][k], images[b, k]) for b in range(batch) for k in range(n)])
    contexts = _encodings(cache, "context", model.encode_context,
                          [(digests[b][0], images[b, 0]) for b in range(batch)])
    stacked = torch.stack([torch.stack([features[digest] for digest in row]) for row in digests])
    context = torch.stack([contexts[row[0]] for row in digests])
    return model.flow_from_encoding(stacked, context, pad, (x.shape[-2], x.shape[-1]), int(iterations), init,
                                    all_iterations=False)[-1]


def _encodings(cache, kind, encode, frames):
    """``{digest: encoding}`` for ``(digest, image)`` pairs: from the cache where it has them, the others
    encoded together in one call of ``encode`` and kept in the cache."""
    import torch

    found, missing = {}, {}
    for digest, image in frames:
        if digest in found or digest in missing:
            continue
        value = cache.get((kind, digest))
        if value is None:
            missing[digest] = image
        else:
            found[digest] = value
    if missing:
        for digest, value in zip(missing, encode(torch.stack(list(missing.values())))):
            found[digest] = value
            cache.put((kind, digest), value.clone())  # a view would keep the whole batch's tensor alive
    return found
