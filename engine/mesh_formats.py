"""FEM mesh and velocity file formats: SMS 2DM + ASCII DAT, Selafin, COMSOL text.

Writers produce files that QGIS opens through MDAL (2DM, DAT, Selafin) or that
``riverflow:pointstoraster`` reads (COMSOL text exports). Readers return plain
numpy arrays, so the rasteriser never needs QGIS.

Index conventions in memory: ``nodes`` (N, 2|3) map coordinates, ``faces``
(M, 3|4) 0-based node indices; quads are listed counter-clockwise or
clockwise, either works. On disk 2DM and Selafin are 1-based.

Every writer goes through :func:`.atomic.atomic_path`: a failed write leaves
nothing at the destination.
"""

import dataclasses
import os
import re
import struct

import numpy as np

from .atomic import atomic_path
from .errors import RiverFlowError


def _as_nodes(nodes):
    nodes = np.asarray(nodes, dtype=np.float64)
    if nodes.ndim != 2 or nodes.shape[1] not in (2, 3):
        raise ValueError(f"nodes must be (N, 2) or (N, 3), got {nodes.shape}")
    return nodes


def _as_faces(faces, n_nodes, allowed=(3, 4)):
    faces = np.asarray(faces)
    if faces.ndim != 2 or faces.shape[1] not in allowed:
        raise ValueError(f"faces must be (M, {' or '.join(map(str, allowed))}), got {faces.shape}")
    if not np.issubdtype(faces.dtype, np.integer):
        if not np.all(faces == np.round(faces)):
            raise ValueError("faces must hold integer node indices")
    faces = faces.astype(np.int64)
    valid = faces >= 0
    if faces.size and (faces[valid].max(initial=0) >= n_nodes):
        raise ValueError(f"faces refer to node {faces[valid].max()} but there are only {n_nodes} nodes")
    return faces


# --------------------------------------------------------------------------
# SMS 2DM
# --------------------------------------------------------------------------

def write_2dm(path, nodes, faces, crs_wkt=None, name=None):
    """Write an SMS 2DM mesh (``MESH2D``; ``E3T`` / ``E4Q`` elements; ``ND`` nodes).

    ``faces`` may be (M, 3), (M, 4), or (M, 4) with -1 in the last column for
    triangles in a mixed mesh. With ``crs_wkt`` a ``.prj`` is written beside
    the mesh (MDAL reads it as the layer CRS). Returns ``path``.
    """
    nodes = _as_nodes(nodes)
    faces = _as_faces(faces, len(nodes))
    z = nodes[:, 2] if nodes.shape[1] == 3 else np.zeros(len(nodes))
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="ascii", newline="\n") as out:
            out.write("MESH2D\n")
            if name:
                out.write(f'MESHNAME "{name}"\n')
            ids = np.arange(1, len(faces) + 1)
            one_based = faces + 1
            # 2DM elements end with a material id; 1 for all.
            if faces.shape[1] == 3 or np.all(faces[:, 3] >= 0):
                card = "E3T" if faces.shape[1] == 3 else "E4Q"
                np.savetxt(out, np.column_stack([ids, one_based, np.ones(len(faces), np.int64)]),
                           fmt=card + " %d" * (faces.shape[1] + 2))
            else:
                for i in range(len(faces)):
                    f = one_based[i]
                    if faces[i, 3] < 0:
                        out.write(f"E3T {ids[i]} {f[0]} {f[1]} {f[2]} 1\n")
                    else:
                        out.write(f"E4Q {ids[i]} {f[0]} {f[1]} {f[2]} {f[3]} 1\n")
            # 17 significant digits: coordinates survive the text round trip bit for bit.
            np.savetxt(out, np.column_stack([np.arange(1, len(nodes) + 1), nodes[:, :2], z]),
                       fmt="ND %d %.17g %.17g %.17g")
    if crs_wkt:
        prj = os.path.splitext(path)[0] + ".prj"
        with atomic_path(prj) as tmp:
            with open(tmp, "w", encoding="utf-8") as out:
                out.write(crs_wkt)
    return path


def read_2dm(path):
    """Read an SMS 2DM mesh: ``(nodes (N, 3), faces (M, 4) with -1 for triangles)``.

    Node ids may have gaps; faces are returned as 0-based indices into ``nodes``.
    """
    if not os.path.exists(path):
        raise RiverFlowError(f"Mesh file not found: {path}")
    node_ids, coords, elems = [], [], []
    with open(path, encoding="utf-8", errors="replace") as inp:
        first = inp.readline().strip()
        if not first.startswith("MESH2D"):
            raise RiverFlowError(f"{path} is not an SMS 2DM mesh (first line should be MESH2D, got '{first[:40]}').")
        for line in inp:
            parts = line.split()
            if not parts:
                continue
            card = parts[0]
            if card == "ND":
                node_ids.append(int(parts[1]))
                coords.append([float(parts[2]), float(parts[3]), float(parts[4]) if len(parts) > 4 else 0.0])
            elif card == "E3T":
                elems.append([int(parts[2]), int(parts[3]), int(parts[4]), 0])
            elif card == "E4Q":
                elems.append([int(parts[2]), int(parts[3]), int(parts[4]), int(parts[5])])
    if not coords:
        raise RiverFlowError(f"{path} holds no nodes (ND lines).")
    node_ids = np.asarray(node_ids)
    lookup = np.full(node_ids.max() + 1, -1, dtype=np.int64)
    lookup[node_ids] = np.arange(len(node_ids))
    elems = np.asarray(elems, dtype=np.int64).reshape(-1, 4)
    faces = np.where(elems > 0, lookup[np.clip(elems, 0, None)], -1)
    if np.any(faces[:, :3] < 0):
        raise RiverFlowError(f"{path}: an element refers to a node id that has no ND line.")
    return np.asarray(coords, dtype=np.float64), faces


# --------------------------------------------------------------------------
# ASCII DAT (SMS / MDAL "new format")
# --------------------------------------------------------------------------

def write_dat_vector(path, name, times, values, n_faces=None, time_units="seconds", n_nodes=None):
    """Write an ASCII DAT vector dataset (``BEGVEC``, one ``TS`` block a time step).

    ``values`` (T, N, 2) node-centred ``(u, v)``; ``times`` (T,) in
    ``time_units`` (MDAL reads seconds / minutes / hours). ``n_faces``, when
    given, is written as the ``NC`` card (MDAL checks it against the mesh).
    Attach it to the 2DM in QGIS with ``dataProvider().addDataset(path)``.

    Face-centred data (T, M, 2): give ``n_nodes`` (the ``ND`` card MDAL checks)
    and a file name containing ``_els``, which is how MDAL tells them apart.
    """
    values = np.asarray(values, dtype=np.float64)
    times = np.atleast_1d(np.asarray(times, dtype=np.float64))
    if values.ndim == 2:
        values = values[None]
    if values.ndim != 3 or values.shape[2] != 2:
        raise ValueError(f"values must be (T, N, 2), got {values.shape}")
    if len(times) != values.shape[0]:
        raise ValueError(f"{len(times)} times for {values.shape[0]} time steps")
    if '"' in name:
        raise ValueError("dataset name must not contain double quotes")
    if n_nodes is not None:
        if "_els" not in os.path.basename(path):
            raise ValueError("face-centred DAT files need '_els' in the file name (MDAL's convention)")
        n_faces = values.shape[1]
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="ascii", newline="\n") as out:
            out.write('DATASET\nOBJTYPE "mesh2d"\nBEGVEC\n')
            out.write(f"ND {values.shape[1] if n_nodes is None else int(n_nodes)}\n")
            if n_faces is not None:
                out.write(f"NC {int(n_faces)}\n")
            out.write(f'NAME "{name}"\n')
            out.write(f"TIMEUNITS {time_units}\n")
            for t, step in zip(times, values):
                # status flag 0: no per-element active flags follow
                out.write(f"TS 0 {t:.17g}\n")
                np.savetxt(out, step, fmt="%.17g")
            out.write("ENDDS\n")
    return path


# --------------------------------------------------------------------------
# Selafin / SERAFIN (TELEMAC)
# --------------------------------------------------------------------------

def _fortran_record(out, payload):
    # Fortran sequential unformatted: big-endian byte count before and after.
    n = struct.pack(">i", len(payload))
    out.write(n)
    out.write(payload)
    out.write(n)


def write_selafin(path, nodes, triangles, variables, times, title="", double_precision=False):
    """Write a binary Selafin (SERAFIN) file: big-endian Fortran records.

    ``variables``: ordered mapping name -> (T, N) node values; names are
    padded to 16 characters (units column left blank). ``VELOCITY U`` /
    ``VELOCITY V`` make MDAL show one vector dataset group ``velocity``.
    The integer part of the lower-left node is stored as the mesh origin
    (IPARAM 3 and 4), so single-precision coordinates keep millimetres even
    in UTM.
    """
    nodes = _as_nodes(nodes)
    triangles = _as_faces(triangles, len(nodes), allowed=(3,))
    times = np.atleast_1d(np.asarray(times, dtype=np.float64))
    names = list(variables)
    arrays = []
    for key in names:
        arr = np.asarray(variables[key], dtype=np.float64)
        if arr.ndim == 1:
            arr = arr[None]
        if arr.shape != (len(times), len(nodes)):
            raise ValueError(f"variable {key}: shape {arr.shape}, expected {(len(times), len(nodes))}")
        arrays.append(arr)
    real = ">f8" if double_precision else ">f4"
    origin = np.floor(nodes[:, :2].min(axis=0)) if len(nodes) else np.zeros(2)
    if np.any(np.abs(origin) > 2**31 - 1):
        origin = np.zeros(2)
    kind = "SERAFIND" if double_precision else "SERAFIN "
    head = (title[:72]).ljust(72) + kind
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as out:
            _fortran_record(out, head.encode("ascii", "replace"))
            _fortran_record(out, struct.pack(">ii", len(names), 0))
            for key in names:
                _fortran_record(out, key[:16].ljust(16).encode("ascii", "replace") + b" " * 16)
            iparam = np.zeros(10, dtype=">i4")
            iparam[0] = 1
            iparam[2], iparam[3] = int(origin[0]), int(origin[1])
            _fortran_record(out, iparam.tobytes())
            _fortran_record(out, struct.pack(">iiii", len(triangles), len(nodes), 3, 1))
            _fortran_record(out, (triangles + 1).astype(">i4").tobytes())
            _fortran_record(out, np.zeros(len(nodes), dtype=">i4").tobytes())  # IPOBO
            _fortran_record(out, (nodes[:, 0] - origin[0]).astype(real).tobytes())
            _fortran_record(out, (nodes[:, 1] - origin[1]).astype(real).tobytes())
            for k, t in enumerate(times):
                _fortran_record(out, np.array([t], dtype=real).tobytes())
                for arr in arrays:
                    _fortran_record(out, arr[k].astype(real).tobytes())
    return path


@dataclasses.dataclass
class SelafinMesh:
    title: str
    nodes: np.ndarray          # (N, 2)
    triangles: np.ndarray      # (M, 3) 0-based
    variables: dict            # name -> (T, N)
    times: np.ndarray          # (T,)


def read_selafin(path):
    """Read a Selafin file written by :func:`write_selafin` or TELEMAC (2D, triangles)."""
    if not os.path.exists(path):
        raise RiverFlowError(f"Selafin file not found: {path}")
    with open(path, "rb") as inp:
        data = inp.read()
    pos = [0]

    def record():
        (n,) = struct.unpack_from(">i", data, pos[0])
        payload = data[pos[0] + 4: pos[0] + 4 + n]
        (n2,) = struct.unpack_from(">i", data, pos[0] + 4 + n)
        if n2 != n or len(payload) != n:
            raise RiverFlowError(f"{path} is not a valid Selafin file (broken Fortran record at byte {pos[0]}).")
        pos[0] += n + 8
        return payload

    try:
        head = record().decode("ascii", "replace")
        real = ">f8" if head[72:80].strip() == "SERAFIND" else ">f4"
        nbv1, _ = struct.unpack(">ii", record())
        names = [record()[:16].decode("ascii", "replace").strip() for _ in range(nbv1)]
        iparam = np.frombuffer(record(), dtype=">i4")
        if iparam[9] == 1:
            record()
        nelem, npoin, ndp, _ = struct.unpack(">iiii", record())
        if ndp != 3:
            raise RiverFlowError(f"{path} has {ndp} nodes per element; only 2D triangle Selafin files are supported.")
        ikle = np.frombuffer(record(), dtype=">i4").astype(np.int64).reshape(nelem, ndp) - 1
        record()  # IPOBO
        x = np.frombuffer(record(), dtype=real).astype(np.float64) + iparam[2]
        y = np.frombuffer(record(), dtype=real).astype(np.float64) + iparam[3]
        series = {name: [] for name in names}
        times = []
        while pos[0] < len(data):
            times.append(float(np.frombuffer(record(), dtype=real)[0]))
            for name in names:
                series[name].append(np.frombuffer(record(), dtype=real).astype(np.float64))
    except struct.error as err:
        raise RiverFlowError(f"{path} is truncated or not a Selafin file ({err}).") from err
    return SelafinMesh(head[:72].strip(), np.column_stack([x, y]), ikle,
                       {k: np.asarray(v).reshape(len(times), npoin) for k, v in series.items()},
                       np.asarray(times))


# --------------------------------------------------------------------------
# Pre-checks: QGIS's mesh library (MDAL) trusts the file; a truncated or
# corrupt one can crash QGIS outright (a 2DM cut off mid-element: exit 139).
# These read the structure only, naming the line or byte that is wrong.
# --------------------------------------------------------------------------

#: 2DM element cards and their node count (MDAL's 2D and 1D elements)
_2DM_ELEMENTS = {"E2L": 2, "E3L": 3, "E3T": 3, "E6T": 6, "E4Q": 4, "E8Q": 8, "E9Q": 9}
_FIX_FILE = "Export the mesh again from the modelling software (the file may have been cut off while copying)."


def check_mesh_file(path):
    """Check a mesh or dataset file that QGIS is about to open; raise :class:`RiverFlowError` if broken.

    2DM (``.2dm``), ASCII DAT (``.dat``) and Selafin (``.slf``, ``.selafin``,
    ``.srf``, ``.res``, ``.geo``) are checked; other formats pass unchecked.
    """
    ext = os.path.splitext(path)[1].lower()
    if not os.path.isfile(path):
        return
    if ext == ".2dm":
        check_2dm(path)
    elif ext == ".dat":
        check_dat(path)
    elif ext in (".slf", ".selafin", ".srf", ".res", ".geo"):
        check_selafin(path)


def _numbers(parts, kind, path, line_no, line, what):
    try:
        return [kind(t) for t in parts]
    except ValueError:
        raise RiverFlowError(f"{path}, line {line_no}: {what} holds a value that is not a number: "
                             f"'{line.strip()[:60]}'. {_FIX_FILE}") from None


def check_2dm(path):
    """Counts and references of an SMS 2DM file: every element names existing nodes; no line is cut short."""
    import array

    node_ids = array.array("q")
    refs, ref_lines = array.array("q"), array.array("q")
    n_elements = 0
    with open(path, "rb") as raw:
        data = raw.read()
    ends_cleanly = data.endswith((b"\n", b"\r"))
    lines = data.decode("utf-8", "replace").splitlines()
    first = next((i for i, line in enumerate(lines) if line.strip()), None)
    if first is None:
        raise RiverFlowError(f"{path} is empty. {_FIX_FILE}")
    if not lines[first].split()[0] in ("MESH2D", "MESH1D"):
        raise RiverFlowError(f"{path} is not an SMS 2DM mesh: line {first + 1} should be MESH2D, got "
                             f"'{lines[first].strip()[:40]}'.")
    last = len(lines)
    for line_no, line in enumerate(lines[first + 1:], start=first + 2):
        parts = line.split()
        if not parts:
            continue
        card = parts[0]
        cut = line_no == last and not ends_cleanly
        if card == "ND":
            if len(parts) < 5:
                raise RiverFlowError(f"{path}, line {line_no}: the node line has {len(parts) - 1} of its 4 values "
                                     f"(id x y z){' - the file ends there, cut off' if cut else ''}: "
                                     f"'{line.strip()[:60]}'. {_FIX_FILE}")
            node_ids.append(_numbers(parts[1:2], int, path, line_no, line, "the node line")[0])
            _numbers(parts[2:5], float, path, line_no, line, "the node line")
        elif card in _2DM_ELEMENTS:
            k = _2DM_ELEMENTS[card]
            if len(parts) < k + 2:
                raise RiverFlowError(f"{path}, line {line_no}: the {card} element has {max(len(parts) - 2, 0)} of its "
                                     f"{k} node ids{' - the file ends there, cut off' if cut else ''}: "
                                     f"'{line.strip()[:60]}'. {_FIX_FILE}")
            ids = _numbers(parts[2:k + 2], int, path, line_no, line, f"the {card} element")
            refs.extend(ids)
            ref_lines.extend([line_no] * k)
            n_elements += 1
    if not len(node_ids):
        raise RiverFlowError(f"{path} holds no nodes (ND lines). {_FIX_FILE}")
    nodes = np.frombuffer(node_ids, dtype=np.int64)
    if nodes.min() < 1:
        bad = int(np.flatnonzero(nodes < 1)[0])
        raise RiverFlowError(f"{path}: node id {nodes[bad]} is not positive (2DM ids start at 1). {_FIX_FILE}")
    unique, counts = np.unique(nodes, return_counts=True)
    if np.any(counts > 1):
        raise RiverFlowError(f"{path}: node id {unique[counts > 1][0]} is defined {counts[counts > 1][0]} times. "
                             f"{_FIX_FILE}")
    if len(refs):
        r = np.frombuffer(refs, dtype=np.int64)
        missing = ~np.isin(r, unique)
        if missing.any():
            i = int(np.flatnonzero(missing)[0])
            raise RiverFlowError(
                f"{path}, line {ref_lines[i]}: an element refers to node {r[i]}, which has no ND line (the file "
                f"defines {len(unique)} nodes, ids {unique[0]}..{unique[-1]}). {_FIX_FILE}")
    return len(unique), n_elements


def check_dat(path):
    """An ASCII DAT dataset: header cards, then each TS block with ND (``*_els*``: NC) rows of 1 or 2 numbers, ENDDS."""
    with open(path, "rb") as raw:
        head = raw.read(4)
    if len(head) == 4 and struct.unpack("<i", head)[0] == 3000:
        return  # binary DAT: left to MDAL
    with open(path, encoding="utf-8", errors="replace") as inp:
        lines = inp.read().splitlines()
    width = n_values = None
    n_cells = 0
    i = 0
    steps = 0
    while i < len(lines):
        parts = lines[i].split()
        i += 1
        if not parts:
            continue
        card = parts[0].upper()
        if card in ("BEGSCL", "BEGVEC"):
            width = 1 if card == "BEGSCL" else 2
        elif card == "ND" and len(parts) > 1:
            n_values = _numbers(parts[1:2], int, path, i, lines[i - 1], "the ND card")[0]
        elif card == "NC" and len(parts) > 1:
            n_cells = _numbers(parts[1:2], int, path, i, lines[i - 1], "the NC card")[0]
        elif card == "TS":
            if width is None or n_values is None:
                raise RiverFlowError(f"{path}, line {i}: a time step (TS) before the BEGSCL/BEGVEC and ND cards. "
                                     f"{_FIX_FILE}")
            if len(parts) < 3:
                raise RiverFlowError(f"{path}, line {i}: the TS card needs a status flag and a time: "
                                     f"'{lines[i - 1].strip()[:60]}'. {_FIX_FILE}")
            flag, _ = _numbers(parts[1:3], float, path, i, lines[i - 1], "the TS card")
            # MDAL's convention: a file named *_els* holds one value per face (NC), else one per node (ND)
            per_row = n_cells if "_els" in os.path.basename(path) else n_values
            rows = (n_cells if flag else 0) + per_row
            block = lines[i:i + rows]
            if len(block) < rows or (len(block) and not block[-1].strip()):
                raise RiverFlowError(
                    f"{path}, line {i}: time step {steps + 1} should hold {rows} value rows, but the file ends "
                    f"at row {len(block)}: it is cut off. {_FIX_FILE}")
            for k, row in enumerate(block):
                values = row.split()
                need = 1 if (flag and k < n_cells) else width
                if len(values) < need:
                    raise RiverFlowError(f"{path}, line {i + k + 1}: {len(values)} value(s), {need} expected "
                                         f"({'vector u v' if need == 2 else 'one value'}). {_FIX_FILE}")
                _numbers(values[:need], float, path, i + k + 1, row, "the value row")
            i += rows
            steps += 1
        elif card == "ENDDS":
            width = n_values = None
            n_cells = 0
    if steps and width is not None:
        raise RiverFlowError(f"{path}: the last dataset has no ENDDS line: the file is cut off after "
                             f"{steps} time step(s). {_FIX_FILE}")


def check_selafin(path):
    """A Selafin file's Fortran records: header sizes, connectivity in range, whole time steps only."""
    size = os.path.getsize(path)
    with open(path, "rb") as inp:
        head = inp.read(4)
        if len(head) < 4:
            raise RiverFlowError(f"{path} is empty or not a Selafin file. {_FIX_FILE}")
        order = ">" if struct.unpack(">i", head)[0] == 80 else "<" if struct.unpack("<i", head)[0] == 80 else None
        if order is None:
            raise RiverFlowError(f"{path} is not a Selafin file (its first record is not the 80-character title).")
        inp.seek(0)

        def record(what, expected=None):
            at = inp.tell()
            marker = inp.read(4)
            if len(marker) < 4:
                raise RiverFlowError(f"{path}: the file ends at byte {at}, before the {what}: it is cut off. "
                                     f"{_FIX_FILE}")
            (n,) = struct.unpack(order + "i", marker)
            if n < 0 or at + 8 + n > size:
                raise RiverFlowError(f"{path}: the {what} record at byte {at} declares {n} bytes, past the end of "
                                     f"the file ({size} bytes): it is cut off or corrupt. {_FIX_FILE}")
            if expected is not None and n != expected:
                raise RiverFlowError(f"{path}: the {what} record at byte {at} has {n} bytes, {expected} expected "
                                     f"from the header. {_FIX_FILE}")
            payload = inp.read(n)
            (n2,) = struct.unpack(order + "i", inp.read(4))
            if n2 != n:
                raise RiverFlowError(f"{path}: the {what} record at byte {at} is broken (its end marker says {n2} "
                                     f"bytes, its start {n}). {_FIX_FILE}")
            return payload

        title = record("title", 80)
        real = 8 if title[72:80].strip() == b"SERAFIND" else 4
        nbv1, nbv2 = struct.unpack(order + "ii", record("variable count", 8))
        if not 0 <= nbv1 <= 1000 or not 0 <= nbv2 <= 1000:
            raise RiverFlowError(f"{path}: the header gives {nbv1} + {nbv2} variables: corrupt. {_FIX_FILE}")
        for k in range(nbv1 + nbv2):
            record(f"name of variable {k + 1}", 32)
        iparam = struct.unpack(order + "10i", record("IPARAM", 40))
        if iparam[9] == 1:
            record("date", 24)
        nelem, npoin, ndp, _ = struct.unpack(order + "4i", record("mesh size", 16))
        if nelem <= 0 or npoin <= 0 or ndp <= 0 or ndp > 8:
            raise RiverFlowError(f"{path}: the header gives {nelem} elements, {npoin} nodes, {ndp} nodes per element: "
                                 f"corrupt. {_FIX_FILE}")
        ikle = np.frombuffer(record("connectivity (IKLE)", 4 * nelem * ndp), dtype=order + "i4")
        if ikle.min() < 1 or ikle.max() > npoin:
            bad = int(np.flatnonzero((ikle < 1) | (ikle > npoin))[0])
            raise RiverFlowError(f"{path}: element {bad // ndp + 1} refers to node {ikle[bad]}, outside 1..{npoin}. "
                                 f"{_FIX_FILE}")
        record("boundary nodes (IPOBO)", 4 * npoin)
        record("x coordinates", real * npoin)
        record("y coordinates", real * npoin)
        start = inp.tell()
        step = (8 + real) + (nbv1 + nbv2) * (8 + real * npoin)
        whole, rest = divmod(size - start, step)
        if rest:
            raise RiverFlowError(
                f"{path}: time step {whole + 1} is cut off at byte {size} (the file holds {whole} whole time steps "
                f"of {step} bytes and {rest} bytes more). {_FIX_FILE}")
        for k in range(int(whole)):  # markers only: a corrupt step is named, values are not read
            inp.seek(start + k * step)
            record(f"time of step {k + 1}", real)
    return npoin, nelem, int(whole)


# --------------------------------------------------------------------------
# COMSOL text exports
# --------------------------------------------------------------------------

def write_comsol_text(path, nodes_xy, u, v, header_lines=()):
    """Write a COMSOL "spreadsheet" export: ``%`` header lines, then ``x y u v`` rows.

    ``header_lines`` are written after ``%`` (e.g. ``"Model: river.mph"``);
    a final ``% x y u v`` line names the columns, as COMSOL does.
    """
    xy = np.asarray(nodes_xy, dtype=np.float64)[:, :2]
    u = np.asarray(u, dtype=np.float64).ravel()
    v = np.asarray(v, dtype=np.float64).ravel()
    if not (len(xy) == len(u) == len(v)):
        raise ValueError(f"{len(xy)} points, {len(u)} u and {len(v)} v values")
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8", newline="\n") as out:
            for line in header_lines:
                out.write(f"% {line}\n")
            out.write("% x y u v\n")
            np.savetxt(out, np.column_stack([xy, u, v]), fmt="%.17g")
    return path


@dataclasses.dataclass
class ComsolExport:
    """What a COMSOL text export holds.

    ``columns``: names of the value columns after x, y (from the last ``%``
    header line when it names them, else ``c3, c4, ...``); ``values`` (N, k).
    ``triangles`` (M, 3) 0-based when the export is sectionwise with an
    ``%Elements`` block, else ``None``.
    """

    xy: np.ndarray
    columns: list
    values: np.ndarray
    triangles: object = None
    header: list = dataclasses.field(default_factory=list)

    def column(self, *candidates):
        """Values of the first column whose name matches one of ``candidates`` (case-insensitive)."""
        lowered = [c.lower() for c in self.columns]
        for cand in candidates:
            if cand.lower() in lowered:
                return self.values[:, lowered.index(cand.lower())]
        return None


# Sectionwise block headers ("% Coordinates", "% Elements (triangles)", "% Data (u (m/s))"); the
# spreadsheet header's "% Nodes: 231" / "% Elements: 400" counts carry a colon and are no blocks.
_SECTION = re.compile(r"^%\s*(nodes|coordinates|data|elements)\b(?!\s*:)", re.IGNORECASE)


def _column_names(header_line, n_cols):
    # COMSOL names columns in its last header line, e.g. "% x y u (m/s) v (m/s)"
    # or "% X  Y  spf.U @ t=0"; strip units in brackets and expression prefixes.
    text = re.sub(r"\([^)]*\)|\[[^\]]*\]", " ", header_line.lstrip("%"))
    tokens = [t for t in re.split(r"[\s,;]+", text) if t and t != "@" and not t.startswith("t=")]
    if len(tokens) == n_cols:
        return [t.split(".")[-1] for t in tokens]
    return None


def _data_block_names(line, n_cols):
    """Value names of a sectionwise '% Data (u (m/s), v (m/s))' header; None if they do not fit."""
    inner = re.sub(r"^%\s*data\s*", "", line, flags=re.IGNORECASE).strip()
    if inner.startswith("(") and inner.endswith(")"):
        inner = inner[1:-1]
    inner = re.sub(r"\([^)]*\)|\[[^\]]*\]", " ", inner)
    tokens = [t.strip().split(".")[-1] for t in re.split(r"[,;]|\s+", inner) if t.strip()]
    tokens = [t for t in tokens if t != "@" and not t.startswith("t=")]
    return tokens if len(tokens) == n_cols else None


def read_comsol_text(path):
    """Read a COMSOL text export: spreadsheet (``x y u v`` rows) or sectionwise.

    Sectionwise files have ``% Coordinates`` / ``% Nodes``, ``% Data`` and
    ``% Elements`` blocks; their triangles (1-based in the file) are returned
    as given, so the rasteriser interpolates on COMSOL's own mesh.
    """
    if not os.path.exists(path):
        raise RiverFlowError(f"COMSOL export not found: {path}")
    header, rows, sections = [], [], {}
    current = None
    data_header = ""
    with open(path, encoding="utf-8", errors="replace") as inp:
        for raw in inp:
            line = raw.strip()
            if not line:
                continue
            if line.startswith("%"):
                match = _SECTION.match(line)
                if match:
                    current = match.group(1).lower()
                    current = "nodes" if current == "coordinates" else current
                    sections.setdefault(current, [])
                    if current == "data":
                        data_header = line
                else:
                    header.append(line)
                continue
            try:
                numbers = [float(t) for t in re.split(r"[\s,;]+", line) if t]
            except ValueError:
                raise RiverFlowError(
                    f"{path}: cannot read the line '{line[:60]}' as numbers. COMSOL exports hold "
                    "'%' header lines followed by numeric rows 'x y u v'.") from None
            (sections[current] if current else rows).append(numbers)
    if sections:
        if "nodes" not in sections or "data" not in sections:
            raise RiverFlowError(
                f"{path} looks sectionwise but lacks a %Nodes/%Coordinates or a %Data block "
                f"(found: {', '.join('%' + s for s in sections)}). Export with coordinates and data.")
        xy = np.asarray(sections["nodes"], dtype=np.float64)[:, :2]
        data = np.asarray(sections["data"], dtype=np.float64)
        if data.ndim == 1 or len(data) != len(xy):
            # Data written as one column per expression, blocks of N rows: reshape.
            flat = np.concatenate([np.ravel(r) for r in sections["data"]])
            if flat.size % len(xy):
                raise RiverFlowError(f"{path}: the %Data block has {flat.size} values for {len(xy)} nodes.")
            data = flat.reshape(-1, len(xy)).T
        triangles = None
        if sections.get("elements"):
            elems = np.asarray(sections["elements"], dtype=np.float64)
            if elems.shape[1] != 3:
                raise RiverFlowError(f"{path}: %Elements rows have {elems.shape[1]} nodes; triangles (3) expected.")
            triangles = elems.astype(np.int64) - 1
            if triangles.min() < 0 or triangles.max() >= len(xy):
                raise RiverFlowError(f"{path}: %Elements refer to nodes outside 1..{len(xy)}.")
        names = _data_block_names(data_header, data.shape[1])
        return ComsolExport(xy, names or [f"c{i + 3}" for i in range(data.shape[1])], data, triangles, header)
    if not rows:
        raise RiverFlowError(f"{path} holds no numeric rows.")
    widths = {len(r) for r in rows}
    if len(widths) != 1:
        raise RiverFlowError(f"{path}: rows have different numbers of columns ({sorted(widths)}).")
    table = np.asarray(rows, dtype=np.float64)
    if table.shape[1] < 3:
        raise RiverFlowError(f"{path}: {table.shape[1]} columns; at least x, y and one value are needed.")
    names = _column_names(header[-1], table.shape[1]) if header else None
    if names and names[0].lower() not in ("x", "r", "xcoord", "x_m"):
        names = None  # the last header line is a note, not the column names
    columns = names[2:] if names else [f"c{i + 3}" for i in range(table.shape[1] - 2)]
    return ComsolExport(table[:, :2], columns, table[:, 2:], None, header)
