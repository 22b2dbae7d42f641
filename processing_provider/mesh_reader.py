"""QGIS mesh layers -> plain arrays for the engine (the provider-side adapter of meshtoraster).

Everything that speaks QgsMesh lives here, so that ``mesh_to_raster`` only orchestrates and the
engine (:mod:`..engine.reference_flow`) only sees numpy arrays: node coordinates, faces (-1 padded
quads), and the (u, v) values of one dataset on vertices or faces.
"""

import os

import numpy as np
from qgis.core import QgsMesh, QgsMeshDatasetGroupMetadata, QgsMeshDatasetIndex, QgsMeshLayer

from ..engine.errors import RiverFlowError

#: QgsMesh has no bulk accessor in QGIS 3.22: nodes and faces are read in chunks of this many,
#: reporting progress and honouring cancel between them
CHUNK = 65536


def private_copy(layer, dataset_file):
    """A copy of the mesh ``layer`` with its extra datasets and ``dataset_file`` attached.

    Attaching DATASET_FILE must not change the user's layer, hence the copy."""
    mesh_layer = QgsMeshLayer(layer.source(), layer.name(), layer.providerType())
    provider = mesh_layer.dataProvider()
    if not mesh_layer.isValid() or provider is None:
        raise RiverFlowError(f"QGIS cannot reopen the mesh {layer.source()}.")
    for extra in layer.dataProvider().extraDatasets():
        provider.addDataset(extra)
    if dataset_file:
        if not os.path.exists(dataset_file):
            raise RiverFlowError(f"DATASET_FILE not found: {dataset_file}")
        before = provider.datasetGroupCount()
        if not provider.addDataset(dataset_file) or provider.datasetGroupCount() == before:
            raise RiverFlowError(
                f"The dataset file {os.path.basename(dataset_file)} cannot be attached to this mesh: its node "
                "or element count does not match the mesh, or the format is not one MDAL reads (ASCII/binary "
                "DAT, XMDF, ...). Write the dataset for this very mesh.")
    return mesh_layer, provider


def time_step(provider, group, name, wanted):
    """``(QgsMeshDatasetIndex, step, count, time in hours)`` for TIME_INDEX ``wanted`` (-1 = the last)."""
    count = provider.datasetCount(group)
    if count == 0:
        raise RiverFlowError(f"The dataset group '{name}' holds no time step.")
    t = count + wanted if wanted < 0 else wanted
    if not 0 <= t < count:
        raise RiverFlowError(f"TIME_INDEX {wanted} is outside the {count} time step(s) of '{name}' "
                             f"(0..{count - 1}, or -1 for the last).")
    index = QgsMeshDatasetIndex(group, t)
    return index, t, count, provider.datasetMetadata(index).time()


def geometry(provider, progress):
    """Node coordinates ``xs``, ``ys`` and faces (n, 4) int64, -1 where a triangle has no 4th node."""
    mesh = QgsMesh()
    provider.populateMesh(mesh)
    n_nodes, n_faces = mesh.vertexCount(), mesh.faceCount()
    if n_faces == 0:
        raise RiverFlowError("The mesh has no 2D faces (only edges?): a velocity field needs triangles or quads.")
    xs = np.empty(n_nodes)
    ys = np.empty(n_nodes)
    for start in range(0, n_nodes, CHUNK):
        progress.update(0.1 * start / max(n_nodes + n_faces, 1), "reading the mesh")
        points = [mesh.vertex(i) for i in range(start, min(n_nodes, start + CHUNK))]
        xs[start:start + len(points)] = [p.x() for p in points]
        ys[start:start + len(points)] = [p.y() for p in points]
    faces = np.full((n_faces, 4), -1, dtype=np.int64)
    larger = 0
    for start in range(0, n_faces, CHUNK):
        progress.update(0.1 * (n_nodes + start) / max(n_nodes + n_faces, 1), "reading the mesh")
        for i in range(start, min(n_faces, start + CHUNK)):
            face = mesh.face(i)
            if len(face) > 4:
                larger += 1
                continue
            faces[i, :len(face)] = face
    if larger:
        raise RiverFlowError(f"{larger} face(s) of the mesh have more than 4 nodes; only triangles and quads are "
                             "supported. Triangulate the mesh first.")
    progress.update(0.1)
    return xs, ys, faces


def vector_values(provider, index, name, step, meta, n_nodes, faces, progress):
    """``(u, v, faces, on_vertices)`` of the dataset at ``index``; inactive (dry) faces are dropped
    (with their values when the dataset lives on faces)."""
    n_faces = len(faces)
    location = meta.dataType()
    if location not in (QgsMeshDatasetGroupMetadata.DataOnVertices, QgsMeshDatasetGroupMetadata.DataOnFaces):
        raise RiverFlowError(f"The dataset group '{name}' is defined on edges or volumes (3D layers); choose a "
                             "2D group on vertices or faces.")
    on_vertices = location == QgsMeshDatasetGroupMetadata.DataOnVertices
    n_values = n_nodes if on_vertices else n_faces
    block = provider.datasetValues(index, 0, n_values)
    if not block.isValid() or block.count() != n_values:
        raise RiverFlowError(f"QGIS could not read the values of '{name}' at time step {step}.")
    values = np.asarray(block.values(), dtype=np.float64).reshape(n_values, 2)
    u, v = values[:, 0].copy(), values[:, 1].copy()
    active = provider.areFacesActive(index, 0, n_faces)
    if active.isValid():
        inactive = np.zeros(n_faces, dtype=bool)
        for start in range(0, n_faces, CHUNK):
            progress.update(0.1 + 0.05 * start / n_faces, "reading active faces")
            inactive[start:start + CHUNK] = [not active.active(i) for i in range(start, min(n_faces, start + CHUNK))]
        if inactive.any():
            progress.info(f"{int(inactive.sum())} inactive (dry) face(s) give nodata.")
            faces = faces[~inactive]
            if not on_vertices:
                u, v = u[~inactive], v[~inactive]
            if not len(faces):
                raise RiverFlowError(f"Every face is inactive (dry) at time step {step} of '{name}'.")
    progress.update(0.15)
    return u, v, faces, on_vertices
