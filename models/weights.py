"""MF-RAFT weights on disk: the safetensors format, written and read with numpy.

Why not ``torch.save``: a PyTorch file is a pickle, and unpickling runs
whatever code the file names. A model file is something users download and
share, so RiverFlow never unpickles one. safetensors
(https://huggingface.co/docs/safetensors) is raw tensor bytes behind a JSON
header; we implement it here (no extra package):

    8 bytes       little-endian unsigned header length n
    n bytes       UTF-8 JSON: {name: {"dtype": "F32", "shape": [..], "data_offsets": [begin, end]},
                               "__metadata__": {str: str}}   (padded with spaces to 8-byte alignment)
    rest          the tensors' little-endian bytes; offsets relative to the end of the header

The metadata of an MF-RAFT file (all values strings, JSON where structured):
``format`` = "riverflow-mfraft", ``format_version``, ``config`` (every
hyper-parameter, enough to rebuild the network), ``config_name``,
``sequence_length`` (the N it was trained with), ``parameters`` (count),
``training_data``, ``recipe``, ``metrics``, ``created``.
"""

import datetime
import json
import os

import numpy as np

from ..engine.atomic import atomic_path
from ..engine.errors import RiverFlowError

FORMAT = "riverflow-mfraft"
FORMAT_VERSION = 1
#: the ``input`` metadata of weights trained on frames with the stack's temporal median removed and the
#: contrast normalised (``exact_motion.make_clip_instance``): the engine then always removes the median
#: before them, at full weight, whatever the clip's length. Weights without it learnt from raw frames.
INPUT_MEDIAN_REMOVED = "median-removed"
#: the weights shipped with the plugin
BUNDLED_WEIGHTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "mfraft_bundled.safetensors")

_DTYPES = {  # safetensors name -> numpy little-endian dtype
    "F64": "<f8", "F32": "<f4", "F16": "<f2", "I64": "<i8", "I32": "<i4", "I16": "<i2", "I8": "i1",
    "U8": "u1", "BOOL": "?",
}
_MAX_HEADER = 100 * 1024 * 1024
_JSON_FIELDS = ("config", "training_data", "recipe", "metrics")


# --- the file format -------------------------------------------------------

def write_safetensors(path, tensors, metadata=None):
    """Write ``tensors`` (name -> torch tensor or numpy array) and string ``metadata`` atomically."""
    arrays = {}
    for name, value in tensors.items():
        arr = value.detach().cpu().numpy() if hasattr(value, "detach") else np.asarray(value)
        arrays[name] = arr
    header = {}
    offset = 0
    for name in sorted(arrays):
        arr = arrays[name]
        code = _code_of(arr.dtype, name)
        nbytes = arr.size * arr.dtype.itemsize
        header[name] = {"dtype": code, "shape": list(arr.shape), "data_offsets": [offset, offset + nbytes]}
        offset += nbytes
    meta = {str(k): str(v) for k, v in (metadata or {}).items()}
    if meta:
        header["__metadata__"] = meta
    blob = json.dumps(header, separators=(",", ":")).encode("utf-8")
    blob += b" " * (-len(blob) % 8)
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as out:
            out.write(np.uint64(len(blob)).astype("<u8").tobytes())
            out.write(blob)
            for name in sorted(arrays):
                arr = arrays[name]
                out.write(np.ascontiguousarray(arr, dtype=arr.dtype.newbyteorder("<")).tobytes())


def read_safetensors(path):
    """``(tensors as torch tensors, metadata dict)``; a file of any other format is refused, never executed."""
    import torch

    path = os.fspath(path)
    if not os.path.isfile(path):
        raise RiverFlowError(f"Model file {path} does not exist. Choose an existing .safetensors file.")
    with open(path, "rb") as f:
        data = f.read()
    _refuse_foreign(path, data)
    n = int(np.frombuffer(data[:8], dtype="<u8")[0])
    try:
        header = json.loads(data[8:8 + n].decode("utf-8"))
    except (UnicodeDecodeError, ValueError) as err:
        raise _not_safetensors(path, f"its header is not valid JSON ({err})") from None
    if not isinstance(header, dict):
        raise _not_safetensors(path, "its header is not a JSON object")
    metadata = header.pop("__metadata__", {}) or {}
    body = memoryview(data)[8 + n:]
    tensors = {}
    for name, entry in header.items():
        try:
            dtype = np.dtype(_DTYPES[entry["dtype"]])
            shape = tuple(int(s) for s in entry["shape"])
            begin, end = (int(o) for o in entry["data_offsets"])
        except (KeyError, TypeError, ValueError):
            raise _not_safetensors(path, f"tensor {name!r} has an unreadable entry {entry!r}") from None
        count = int(np.prod(shape, dtype=np.int64))
        if not 0 <= begin <= end <= len(body) or end - begin != count * dtype.itemsize:
            raise _not_safetensors(path, f"tensor {name!r} lies outside the file or has the wrong size "
                                         "(the file is truncated or damaged)")
        arr = np.frombuffer(body[begin:end], dtype=dtype).reshape(shape)
        tensors[name] = torch.from_numpy(arr.astype(dtype.newbyteorder("="), copy=True))
    return tensors, dict(metadata)


def _code_of(dtype, name):
    for code, np_name in _DTYPES.items():
        if np.dtype(np_name) == dtype.newbyteorder("<") or np.dtype(np_name) == dtype:
            return code
    raise ValueError(f"tensor {name!r} has dtype {dtype}, which the weights file does not store")


def _refuse_foreign(path, data):
    if len(data) >= 9:
        n = int(np.frombuffer(data[:8], dtype="<u8")[0])
        if 2 <= n <= min(_MAX_HEADER, len(data) - 8) and data[8:9] == b"{":
            return  # a safetensors header; its entries are checked by the reader
    if data[:4] == b"PK\x03\x04":
        raise RiverFlowError(
            f"Model file {path} is a PyTorch torch.save archive (a zip holding a pickle), not a safetensors "
            "file. RiverFlow never opens pickled files, because unpickling can run any code hidden in them. "
            "Convert it where you trust it: load it in Python and save the state dict with "
            "riverflow.models.weights.save_model (or safetensors.torch.save_file), then choose the "
            ".safetensors file.")
    if data[:1] == b"\x80" or data[:2] in (b"(d", b"}q", b"(l", b"cc"):
        raise RiverFlowError(
            f"Model file {path} is a Python pickle, not a safetensors file. RiverFlow never opens pickled "
            "files, because unpickling can run any code hidden in them. Use a .safetensors model written by "
            "riverflow:trainmodel (or convert the pickle where you trust it).")
    if len(data) < 8:
        raise _not_safetensors(path, "it is shorter than the 8-byte header length")
    raise _not_safetensors(path, "it does not start with a safetensors header")


def _not_safetensors(path, why):
    return RiverFlowError(f"Model file {path} is not a safetensors weights file: {why}. Choose a .safetensors "
                          "model written by riverflow:trainmodel, or the bundled model (leave MODEL empty).")


# --- MF-RAFT models --------------------------------------------------------

def save_model(path, model, sequence_length, training_data=None, recipe=None, metrics=None, extra=None,
               extra_tensors=None, compact_tensors=None):
    """Weights + metadata of ``model`` (an :class:`~.mfraft.MFRAFT`) to ``path``, atomically.

    ``extra_tensors`` (name -> tensor) are stored beside the weights under
    their own names (training checkpoints keep the optimizer state there).
    ``compact_tensors``: the tensors of ``compact_state.encode_state`` in place
    of the float32 weights and of ``extra_tensors`` (a compact checkpoint).
    """
    from .mfraft import parameter_count

    metadata = {
        "format": FORMAT,
        "format_version": str(FORMAT_VERSION),
        "config": json.dumps(model.config, sort_keys=True),
        "config_name": _config_name(model.config),
        "sequence_length": str(int(sequence_length)),
        "parameters": str(parameter_count(model)),
        "training_data": json.dumps(training_data or {}, sort_keys=True),
        "recipe": json.dumps(recipe or {}, sort_keys=True),
        "metrics": json.dumps(metrics or {}, sort_keys=True),
        "created": datetime.datetime.now(datetime.timezone.utc).replace(microsecond=0).isoformat(),
    }
    for key, value in (extra or {}).items():
        metadata[key] = value if isinstance(value, str) else json.dumps(value, sort_keys=True)
    if compact_tensors is not None:
        tensors = dict(compact_tensors)
    else:
        tensors = {f"model.{k}": v for k, v in model.state_dict().items()}
        for key, value in (extra_tensors or {}).items():
            tensors[key] = value
    write_safetensors(path, tensors, metadata)


def read_model_file(path):
    """``(model state dict, other tensors, parsed metadata)`` of an MF-RAFT weights file."""
    tensors, metadata = read_safetensors(path)
    if metadata.get("format") != FORMAT:
        raise RiverFlowError(f"Model file {path} is a safetensors file but not an MF-RAFT model of RiverFlow "
                             f"(metadata format {metadata.get('format')!r}, expected {FORMAT!r}). Choose a "
                             "model written by riverflow:trainmodel.")
    if int(metadata.get("format_version", "0")) > FORMAT_VERSION:
        raise RiverFlowError(f"Model file {path} has format version {metadata['format_version']}, newer than "
                             f"this RiverFlow reads ({FORMAT_VERSION}). Update the plugin.")
    parsed = dict(metadata)
    for key in _JSON_FIELDS:
        try:
            parsed[key] = json.loads(metadata.get(key) or "{}")
        except ValueError:
            raise RiverFlowError(f"Model file {path}: metadata {key!r} is not valid JSON; the file is damaged.") \
                from None
    for key in ("sequence_length", "parameters"):
        if key in parsed:
            parsed[key] = int(parsed[key])
    state = {k[len("model."):]: v for k, v in tensors.items() if k.startswith("model.")}
    others = {k: v for k, v in tensors.items() if not k.startswith("model.")}
    if any(k.startswith("model24.") for k in tensors):
        # a compact file (models/compact_state.py): 24-bit weights, 8-bit AdamW moments
        from .compact_state import decode_state

        weights, moments = decode_state(tensors)
        state.update(weights)
        others = {k: v for k, v in others.items() if not k.startswith(("model24", "optimizer8."))}
        others.update(moments)
    return state, others, parsed


def check_state_matches(model, state, source):
    """Raise :class:`RiverFlowError` naming the keys / shapes in which ``state`` differs from ``model``."""
    expected = {k: tuple(v.shape) for k, v in model.state_dict().items()}
    got = {k: tuple(v.shape) for k, v in state.items()}
    missing = sorted(set(expected) - set(got))
    unexpected = sorted(set(got) - set(expected))
    reshaped = sorted(k for k in set(expected) & set(got) if expected[k] != got[k])
    if not (missing or unexpected or reshaped):
        return
    parts = []
    if missing:
        parts.append(f"{len(missing)} missing ({_first(missing)})")
    if unexpected:
        parts.append(f"{len(unexpected)} unexpected ({_first(unexpected)})")
    if reshaped:
        parts.append(f"{len(reshaped)} of another shape ("
                     + _first([f"{k}: file {got[k]} vs model {expected[k]}" for k in reshaped]) + ")")
    raise RiverFlowError(f"{source} does not fit the MF-RAFT configuration {_config_name(model.config)!r}: "
                         f"its weights differ in keys: {'; '.join(parts)}. It was saved from another "
                         "configuration or is damaged; use a model trained with this configuration.")


def load_model(path=None, device="cpu"):
    """``(model in eval mode on device, metadata)`` from a weights file (default: the bundled weights)."""
    from .mfraft import MFRAFT

    if path is None or str(path) == "":
        path = BUNDLED_WEIGHTS
        if not os.path.isfile(path):
            raise RiverFlowError(f"The bundled MF-RAFT weights ({path}) are missing from this installation. "
                                 "Reinstall the plugin, or choose a model trained with riverflow:trainmodel.")
    state, _, metadata = read_model_file(path)
    check_config_size(metadata.get("config"), state, path)
    try:
        model = MFRAFT(metadata["config"])
    except (ValueError, TypeError, KeyError) as err:
        raise RiverFlowError(f"Model file {path}: its configuration cannot be built ({err}). The file was "
                             "written by another RiverFlow version or is damaged.") from None
    check_state_matches(model, state, f"Model file {path}")
    model.load_state_dict(state, strict=True)
    model.to(device)
    model.eval()
    return model, metadata


#: no channel count of a configuration may exceed this (the full paper network uses 256)
MAX_CONFIG_CHANNELS = 2048


def config_parameter_count(config):
    """Parameters the configuration would build, counted without allocating them (meta tensors),
    or None where this torch cannot build on the meta device (torch < 2.0)."""
    import torch

    from .mfraft import MFRAFT

    if not hasattr(torch.device("meta"), "__enter__"):
        return None
    with torch.device("meta"):
        return sum(p.numel() for p in MFRAFT(config).parameters())


def check_config_size(config, state, path):
    """Refuse, before any allocation, a configuration far larger than the weights the file holds."""
    held = sum(int(t.numel()) for t in state.values())

    def channels(value):
        if isinstance(value, bool):
            return []
        if isinstance(value, int):
            return [value]
        if isinstance(value, (list, tuple)):
            return [c for v in value for c in channels(v)]
        if isinstance(value, dict):
            return [c for v in value.values() for c in channels(v)]
        return []

    if not isinstance(config, dict):
        return
    largest = max(channels(config) or [0])
    try:
        wanted = config_parameter_count(config)
    except Exception:  # noqa: BLE001 (a malformed configuration fails in the builder, with its own message)
        wanted = None
    if (wanted is not None and wanted > 2 * max(held, 1)) or largest > MAX_CONFIG_CHANNELS:
        size = f"{wanted:,} parameters ({4 * wanted / 2 ** 30:.1f} GiB)" if wanted else \
            f"{largest} channels in a layer (at most {MAX_CONFIG_CHANNELS})"
        raise RiverFlowError(f"Model file {path}: its configuration asks for {size}, but the file holds "
                             f"{held:,} weights. The file is damaged or not a RiverFlow model; nothing was "
                             "allocated. Choose a model written by riverflow:trainmodel.")


def _config_name(config):
    from .mfraft import CONFIGS

    for name, c in CONFIGS.items():
        if json.dumps(c, sort_keys=True) == json.dumps(config, sort_keys=True):
            return name
    return "custom"


def _first(items, n=6):
    shown = ", ".join(items[:n])
    return shown + (f", ... {len(items) - n} more" if len(items) > n else "")
