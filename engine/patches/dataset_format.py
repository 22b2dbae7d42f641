"""The on-disk patch dataset: the contract between patch extraction and training.

A dataset folder holds::

    dataset.json            what the dataset is (below)
    index.csv               one row per instance (INDEX_COLUMNS)
    instances/000000.npz    one instance per file, numpy.savez, no pickle

``dataset.json``::

    {"format": "riverflow-patches", "version": 1,
     "sequence_length": N, "patch_size": P, "channels": 1 or 3,
     "flow_units": "px per stride", "flow_axes": "dx right (+col), dy down (+row)",
     "count": n, "surveys": [ids], "created_by": "...", "parameters": {...}}

``index.csv`` columns: ``id,file,survey_id,resolution,stride,rotation_deg,x,y,
valid_fraction,fps,dt``; ``x, y`` is the target point in map coordinates of the
frame stack's CRS, ``resolution`` the patch ground resolution (m/px),
``rotation_deg`` the counter-clockwise rotation of the patch content (Eq. 5),
``dt = stride / fps`` seconds (Eq. 7).

Each ``instances/<id:06d>.npz`` holds

* ``frames`` uint8 ``(N, P, P)`` gray or ``(N, P, P, 3)`` RGB; consecutive
  entries are ``stride`` stack frames apart;
* ``flow`` float32 ``(2, P, P)`` = ``[dx, dy]``, the pixel displacement between
  consecutive entries (px per stride at the patch resolution, in the rotated
  patch frame: dx right, dy down);
* ``valid`` uint8 ``(P, P)``, 1 where the target is valid (water, inside the
  reference, inside the frame-stack footprint).

A loader reads ``index.csv`` and opens one ``.npz`` at a time
(:func:`load_instance`), so a dataset never has to fit in memory. Physical
velocity in the patch frame is ``u' = dx * R / dt``, ``v' = -dy * R / dt``.
"""

import csv
import json
import os

import numpy as np

from ..errors import RiverFlowError

FORMAT = "riverflow-patches"
VERSION = 1
FLOW_UNITS = "px per stride"
FLOW_AXES = "dx right (+col), dy down (+row)"
DATASET_JSON = "dataset.json"
INDEX_CSV = "index.csv"
INSTANCES_DIR = "instances"
INDEX_COLUMNS = ("id", "file", "survey_id", "resolution", "stride", "rotation_deg",
                 "x", "y", "valid_fraction", "fps", "dt")
_COLUMN_TYPES = {"id": int, "file": str, "survey_id": str, "resolution": float, "stride": int,
                 "rotation_deg": float, "x": float, "y": float, "valid_fraction": float,
                 "fps": float, "dt": float}
_REQUIRED_FIELDS = ("sequence_length", "patch_size", "channels", "count", "surveys")


def instance_file(instance_id):
    """Relative file name of instance ``instance_id`` (``instances/000042.npz``)."""
    return f"{INSTANCES_DIR}/{int(instance_id):06d}.npz"


def write_instance(dataset_dir, instance_id, frames, flow, valid, compress=False):
    """Write one instance; returns its file name relative to ``dataset_dir``.

    Shapes and dtypes are checked here so that a trainer never meets a
    malformed file: frames uint8 (N, P, P[, 3]), flow float32 (2, P, P),
    valid uint8 (P, P). ``compress`` uses ``numpy.savez_compressed`` (smaller,
    slower to read); :func:`numpy.load` reads both the same way.
    """
    frames = np.asarray(frames)
    flow = np.asarray(flow, dtype=np.float32)
    valid = np.asarray(valid).astype(np.uint8)
    if frames.dtype != np.uint8:
        raise ValueError(f"frames must be uint8, got {frames.dtype}")
    if frames.ndim not in (3, 4) or (frames.ndim == 4 and frames.shape[3] != 3):
        raise ValueError(f"frames must be (N, P, P) or (N, P, P, 3), got {frames.shape}")
    n, p = frames.shape[0], frames.shape[1]
    if frames.shape[2] != p or n < 2:
        raise ValueError(f"frames must hold >= 2 square patches, got {frames.shape}")
    if flow.shape != (2, p, p):
        raise ValueError(f"flow must be (2, {p}, {p}), got {flow.shape}")
    if valid.shape != (p, p):
        raise ValueError(f"valid must be ({p}, {p}), got {valid.shape}")
    rel = instance_file(instance_id)
    path = os.path.join(dataset_dir, rel)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    # A file object keeps numpy from appending a second ".npz".
    with open(path, "wb") as fh:
        (np.savez_compressed if compress else np.savez)(fh, frames=frames, flow=flow, valid=valid)
    return rel


def write_index(dataset_dir, rows):
    """Write ``index.csv`` from dict rows holding INDEX_COLUMNS."""
    path = os.path.join(dataset_dir, INDEX_CSV)
    with open(path, "w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=INDEX_COLUMNS, extrasaction="ignore")
        writer.writeheader()
        for row in rows:
            missing = [c for c in INDEX_COLUMNS if c not in row]
            if missing:
                raise ValueError(f"index row lacks {missing}")
            writer.writerow({c: _format_value(row[c]) for c in INDEX_COLUMNS})
    return path


def _format_value(value):
    if isinstance(value, float):  # NumPy 2 floats too: their repr is np.float64(...)
        return repr(float(value))
    return value


def write_dataset_json(dataset_dir, **fields):
    """Write ``dataset.json``; format, version, units and axes are filled in.

    Required: sequence_length, patch_size, channels, count, surveys.
    """
    missing = [f for f in _REQUIRED_FIELDS if f not in fields]
    if missing:
        raise ValueError(f"dataset.json needs {missing}")
    doc = {"format": FORMAT, "version": VERSION,
           "sequence_length": int(fields.pop("sequence_length")),
           "patch_size": int(fields.pop("patch_size")),
           "channels": int(fields.pop("channels")),
           "flow_units": FLOW_UNITS, "flow_axes": FLOW_AXES,
           "count": int(fields.pop("count")),
           "surveys": [str(s) for s in fields.pop("surveys")],
           "created_by": str(fields.pop("created_by", "RiverFlow riverflow:extractpatches")),
           "parameters": fields.pop("parameters", {})}
    doc.update(fields)
    path = os.path.join(dataset_dir, DATASET_JSON)
    with open(path, "w", encoding="utf-8") as fh:
        json.dump(doc, fh, indent=2, sort_keys=False)
        fh.write("\n")
    return path


def read_dataset_json(dataset_dir):
    """The validated ``dataset.json`` of a dataset folder (a dict)."""
    dataset_dir = os.path.abspath(dataset_dir)
    if not os.path.isdir(dataset_dir):
        raise RiverFlowError(f"Patch dataset folder not found: {dataset_dir}. Give a folder written by "
                             "riverflow:extractpatches (its OUTPUT_DIR).")
    path = os.path.join(dataset_dir, DATASET_JSON)
    if not os.path.exists(path):
        what = "is empty" if not os.listdir(dataset_dir) else "has no dataset.json"
        raise RiverFlowError(f"{dataset_dir} {what}: it is not a RiverFlow patch dataset. Give the OUTPUT_DIR "
                             "of riverflow:extractpatches (a folder holding dataset.json, index.csv and "
                             "instances/).")
    try:
        with open(path, encoding="utf-8") as fh:
            doc = json.load(fh)
    except (OSError, ValueError) as err:
        raise RiverFlowError(f"{path} is not readable JSON ({err}). Re-run riverflow:extractpatches "
                             "to rewrite the dataset.") from err
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        found = doc.get("format") if isinstance(doc, dict) else type(doc).__name__
        raise RiverFlowError(f"{path} describes a '{found}' dataset, not '{FORMAT}'. Give a folder written by "
                             "riverflow:extractpatches.")
    if doc.get("version") != VERSION:
        raise RiverFlowError(f"{dataset_dir} is patch dataset version {doc.get('version')}; this RiverFlow reads "
                             f"version {VERSION}. Re-extract it with this version of riverflow:extractpatches.")
    missing = [f for f in _REQUIRED_FIELDS if f not in doc]
    if missing:
        raise RiverFlowError(f"{path} lacks {missing}. Re-run riverflow:extractpatches to rewrite the dataset.")
    return doc


def read_index(dataset_dir):
    """Rows of ``index.csv`` as dicts with typed values (id int, resolution float, ...)."""
    path = os.path.join(dataset_dir, INDEX_CSV)
    if not os.path.exists(path):
        raise RiverFlowError(f"{dataset_dir} has no {INDEX_CSV}: the dataset is incomplete. Re-run "
                             "riverflow:extractpatches.")
    with open(path, newline="", encoding="utf-8") as fh:
        reader = csv.DictReader(fh)
        header = tuple(reader.fieldnames or ())
        missing = [c for c in INDEX_COLUMNS if c not in header]
        if missing:
            raise RiverFlowError(f"{path} lacks the columns {missing} (found {list(header)}). Re-run "
                                 "riverflow:extractpatches.")
        rows = []
        for line, raw in enumerate(reader, start=2):
            try:
                rows.append({c: _COLUMN_TYPES[c](raw[c]) for c in INDEX_COLUMNS})
            except (TypeError, ValueError) as err:
                raise RiverFlowError(f"{path} line {line} is malformed ({err}). Re-run "
                                     "riverflow:extractpatches.") from err
    return rows


def load_instance(dataset_dir, row_or_file):
    """One instance as ``dict(frames, flow, valid)`` (no pickle is ever loaded).

    ``row_or_file``: an index row (dict with ``file``), a relative file name,
    or an integer id.
    """
    if isinstance(row_or_file, dict):
        rel = row_or_file["file"]
    elif isinstance(row_or_file, (int, np.integer)):
        rel = instance_file(row_or_file)
    else:
        rel = str(row_or_file)
    path = rel if os.path.isabs(rel) else os.path.join(dataset_dir, rel)
    if not os.path.exists(path):
        raise RiverFlowError(f"Patch instance {path} is missing: the dataset is incomplete. Re-run "
                             "riverflow:extractpatches.")
    try:
        with np.load(path, allow_pickle=False) as npz:
            out = {k: npz[k] for k in ("frames", "flow", "valid")}
    except KeyError as err:
        raise RiverFlowError(f"{path} lacks the array {err}; it holds frames, flow and valid when written by "
                             "riverflow:extractpatches.") from err
    except ValueError as err:
        raise RiverFlowError(f"{path} cannot be read without pickle ({err}); refusing it. Re-extract the "
                             "dataset with riverflow:extractpatches.") from err
    return out


def list_datasets(folders):
    """Validated absolute dataset folders from a comma-separated string (or a list).

    Each folder must hold a ``riverflow-patches`` dataset with at least one
    instance; otherwise the error names the folder and what it lacks.
    """
    if isinstance(folders, str):
        items = [f.strip() for f in folders.split(",")]
    else:
        items = [str(f).strip() for f in folders]
    items = [f for f in items if f]
    if not items:
        raise RiverFlowError("No patch dataset folder given. Give one or more OUTPUT_DIR folders of "
                             "riverflow:extractpatches, separated by commas.")
    out = []
    for folder in items:
        folder = os.path.abspath(os.path.expanduser(folder))
        doc = read_dataset_json(folder)
        rows = read_index(folder)
        if not rows or int(doc.get("count", 0)) == 0:
            raise RiverFlowError(f"The patch dataset {folder} holds no instances. Extract patches with more "
                                 "POINTS or a larger ZONE.")
        if len(rows) != int(doc["count"]):
            raise RiverFlowError(f"The patch dataset {folder} is inconsistent: dataset.json says {doc['count']} "
                                 f"instances, index.csv lists {len(rows)}. Re-run riverflow:extractpatches.")
        out.append(folder)
    return out
