"""The files one run reads and writes, from the algorithm's parameter definitions.

:class:`RunFiles` lists the input files (file parameters, layer sources,
multiple layers) and the output paths (destination parameters) of a run
without opening anything (a mesh opened by QGIS can crash on a corrupt file,
see ``mesh_to_raster``), so that the base class can, before any work:

* refuse an output that is one of the run's inputs (the run would overwrite
  what it reads), two outputs on one file, and a folder output that holds an
  input (folder outputs are replaced as a whole);
* refuse an output whose folder cannot be created or written;
* remove partial files a killed run left at the destinations;

and, after a failure or a cancel, remove what this run left half-written.
"""

import os

from ..engine import atomic
from ..engine.errors import RiverFlowError

#: parameter types whose value is (or names) a file the run reads
_INPUT_TYPES = {"file", "raster", "vector", "source", "mesh", "layer", "multilayer", "pointcloud"}
#: values of a destination that name no file
_NO_FILE = {"", "TEMPORARY_OUTPUT", "memory:"}


def layer_file(source):
    """The file behind a layer or a layer source string: ``/a/b.gpkg|layername=x``,
    ``"/a/b.tif"``, ``file:///a/b.tif`` or ``ogr:dbname='/a/b.gpkg' table=...`` -> ``/a/b.gpkg``.

    The one parser of layer paths in the provider (a QGIS layer's ``source()`` may carry
    ``|layername=``, ``|option:`` parts or quotes)."""
    if hasattr(source, "source"):
        source = source.source()
    return _file_and_layer(source)[0]



def _file_and_layer(text):
    """``(file path, layer or table name or None)`` of a layer source or an ``ogr:`` destination."""
    import re

    text = str(text).strip()
    layer = None
    if text.startswith("ogr:"):
        match = re.search(r"dbname='([^']*)'|dbname=(\S+)", text)
        table = re.search(r"table=\"([^\"]*)\"|table=(\S+)", text)
        layer = (table.group(1) or table.group(2)) if table else None
        text = (match.group(1) or match.group(2)) if match else text[4:]
    else:
        match = re.search(r"\|layername=([^|]*)", text)
        layer = match.group(1) if match else None
    text = text.split("|")[0].strip().strip('"')
    if text.startswith("file://"):
        text = text[len("file://"):]
    return text, layer


def _first_layer(path):
    """Name of the first layer of a vector file (what QGIS opens from a bare GeoPackage path), or None."""
    from osgeo import gdal

    gdal.PushErrorHandler("CPLQuietErrorHandler")
    try:
        ds = gdal.OpenEx(path, gdal.OF_VECTOR)
        return ds.GetLayer(0).GetName() if ds is not None and ds.GetLayerCount() else None
    except RuntimeError:  # GDAL in exception mode: not a vector file
        return None
    finally:
        gdal.PopErrorHandler()


def _same_file(a, b):
    if os.path.realpath(a) == os.path.realpath(b):
        return True
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


def _inside(path, folder):
    folder = os.path.realpath(folder)
    try:
        return os.path.commonpath([os.path.realpath(path), folder]) == folder
    except ValueError:  # different drives (Windows)
        return False


class RunFiles:
    """Inputs ``[(parameter, path)]`` and outputs ``[(parameter, path, is_folder)]`` of one run."""

    def __init__(self, alg, parameters, context):
        self.inputs = []
        self.outputs = []
        #: layer names within the files: {(parameter, path): layer}; an ``ogr:`` destination adds a
        #: table to a GeoPackage without rewriting the file, so only the same table is a clash there
        self._layers = {}
        for definition in alg.parameterDefinitions():
            name = definition.name()
            value = parameters.get(name)
            if value is None:
                continue
            if definition.isDestination():
                path, layer = self._destination_path(alg, definition, parameters, context)
                if path:
                    self.outputs.append((name, os.path.abspath(path), definition.type() == "folderDestination"))
                    self._layers[(name, os.path.abspath(path))] = layer
            elif definition.type() in _INPUT_TYPES:
                for item in value if isinstance(value, (list, tuple)) else [value]:
                    path, layer = self._input_path(item, context)
                    if path and os.path.exists(path):
                        self.inputs.append((name, os.path.abspath(path)))
                        self._layers[(name, os.path.abspath(path))] = layer

    @staticmethod
    def _static(value):
        from qgis.core import QgsProcessingFeatureSourceDefinition, QgsProcessingOutputLayerDefinition, QgsProperty

        if isinstance(value, QgsProcessingOutputLayerDefinition):
            value = value.sink
        elif isinstance(value, QgsProcessingFeatureSourceDefinition):
            value = value.source
        if isinstance(value, QgsProperty):
            value = value.staticValue() if value.propertyType() == QgsProperty.StaticProperty else None
        return value

    def _destination_path(self, alg, definition, parameters, context):
        value = self._static(parameters.get(definition.name()))
        if not isinstance(value, str) or value.strip() in _NO_FILE or value.startswith("memory:"):
            return None, None  # temporary outputs get fresh names; expressions are left to QGIS
        if value.startswith(("postgres:", "postgis:", "spatialite:", "mssql:", "oracle:")):
            return None, None
        path, layer = _file_and_layer(value)
        return path, (layer if value.startswith("ogr:") else None)

    def _input_path(self, value, context):
        from qgis.core import QgsMapLayer, QgsProcessingUtils

        value = self._static(value)
        if isinstance(value, QgsMapLayer):
            return _file_and_layer(value.source())
        if not isinstance(value, str) or not value.strip():
            return None, None
        if os.path.exists(layer_file(value)):
            return _file_and_layer(value)
        # a layer id or name in the project: its source, without loading anything new
        layer = QgsProcessingUtils.mapLayerFromString(value, context, allowLoadingNewLayers=False)
        return _file_and_layer(layer.source()) if layer is not None else (None, None)

    def destinations(self):
        return [(name, path) for name, path, _ in self.outputs]

    def refuse_overwriting_inputs(self):
        """A run must never write onto what it reads, nor two outputs onto one file."""
        for out_name, out_path, is_folder in self.outputs:
            for in_name, in_path in self.inputs:
                if _same_file(out_path, in_path):
                    out_layer = self._layers.get((out_name, out_path))
                    if out_layer is not None:
                        in_layer = self._layers.get((in_name, in_path)) or _first_layer(in_path)
                        if in_layer is not None and in_layer.lower() != out_layer.lower():
                            continue  # another table of the same GeoPackage
                    raise RiverFlowError(
                        f"{out_name} ({out_path}) is the input {in_name} itself: the run would overwrite the file "
                        f"it reads. Choose another file name for {out_name}.")
                if is_folder and os.path.isdir(out_path) and _inside(in_path, out_path):
                    raise RiverFlowError(
                        f"The folder {out_name} ({out_path}) holds the input {in_name} ({in_path}), and the output "
                        f"folder is replaced as a whole. Choose a new or empty folder for {out_name}, or move the "
                        "input out of it.")
        seen = {}
        for name, path, _ in self.outputs:
            key = os.path.realpath(path)
            if key in seen:
                raise RiverFlowError(f"{seen[key]} and {name} are the same file ({path}): each output needs its own "
                                     "file name.")
            seen[key] = name

    def check_output_folders(self):
        """Every output's folder exists or can be made, and can be written: said before the work, not after."""
        for name, path, is_folder in self.outputs:
            folder = os.path.dirname(path)
            probe = folder
            while probe and not os.path.exists(probe):
                parent = os.path.dirname(probe)
                if parent == probe:
                    break
                probe = parent
            if probe and os.path.exists(probe) and not os.path.isdir(probe):
                raise RiverFlowError(
                    f"Cannot write {name} ({path}): {probe} is a file, not a folder. Choose an output inside a "
                    "folder.")
            if probe and os.path.isdir(probe) and not os.access(probe, os.W_OK | os.X_OK):
                raise RiverFlowError(
                    f"Cannot write {name} ({path}): the folder {probe} is read-only for you (permission denied). "
                    "Choose a folder you can write to.")
            if not is_folder and os.path.isdir(path):
                raise RiverFlowError(f"{name} ({path}) is a folder: give a file name.")

    #: files a writer puts beside an output (GDAL statistics, SQLite journals, shapefile parts)
    SIDE_CARS = (".aux.xml", "-wal", "-shm", "-journal")
    SHAPEFILE_PARTS = (".shx", ".dbf", ".prj", ".cpg", ".qix", ".qmd")

    def _output_files(self):
        for name, path, is_folder in self.outputs:
            if is_folder:
                continue  # replaced atomically by the engine
            yield path
            for suffix in self.SIDE_CARS:
                yield path + suffix
            stem, ext = os.path.splitext(path)
            if ext.lower() == ".shp":
                for part in self.SHAPEFILE_PARTS:
                    yield stem + part

    def note_existing_outputs(self):
        """Remember which output files exist before the run (those are never removed)."""
        self._existed = {path for path in self._output_files() if os.path.lexists(path)}

    def remove_new_outputs(self):
        """After a failure: output files this run created (QGIS sinks are written in place, not atomically)."""
        existed = getattr(self, "_existed", None)
        if existed is None:
            return
        for path in self._output_files():
            if path not in existed and os.path.isfile(path):
                try:
                    os.remove(path)
                except OSError:
                    pass

    def make_output_folders(self):
        """Create the missing folders of the outputs (QGIS's vector writers do not); remembered for undo."""
        self._created = []
        for _, path, is_folder in self.outputs:
            folder = os.path.dirname(path)
            missing = []
            while folder and not os.path.exists(folder):
                missing.append(folder)
                parent = os.path.dirname(folder)
                if parent == folder:
                    break
                folder = parent
            if missing:
                os.makedirs(missing[0], exist_ok=True)
                self._created += missing  # deepest first

    def remove_made_folders(self):
        """After a failure: the folders :meth:`make_output_folders` created, where still empty."""
        for folder in getattr(self, "_created", []):
            try:
                os.rmdir(folder)
            except OSError:
                pass

    def remove_stale_partials(self, started):
        """Partial files of these destinations that a killed run left behind."""
        removed = []
        for _, path, _ in self.outputs:
            removed += atomic.remove_stale_partials(path, started)
        return removed

    def remove_partials(self, started):
        """What this run left half-written at its destinations (after a cancel or an error)."""
        for _, path, _ in self.outputs:
            atomic.remove_own_partials(path, started)
