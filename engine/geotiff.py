"""GeoTIFF I/O shared by every stage: the grid, velocity rasters, frame stacks.

The file conventions are the toolbox contract (INTERFACE.md):

* Velocity raster: Float32, band 1 ``u`` (east, m/s), band 2 ``v`` (north,
  m/s), band 3 ``speed``, further named bands optional; nodata ``-9999``.
* Frame stack: north-up, one band per frame (gray) or three per frame (RGB,
  bands ``3k+1..3k+3`` are frame ``k``), metadata ``RIVERFLOW_FPS``,
  ``RIVERFLOW_FRAMES``, ``RIVERFLOW_CHANNELS``, ``RIVERFLOW_SOURCE``, band
  descriptions ``frame <k> t=<seconds>``.

Arrays are row-major ``(row, col)``; row 0 is the northern edge. In memory,
nodata is ``NaN``.
"""

import dataclasses
import math
import os
import shutil

import numpy as np

from .atomic import atomic_path
from .errors import RiverFlowError

NODATA = -9999.0

#: Refuse outputs larger than this unless the caller raises it (bytes).
DEFAULT_SIZE_LIMIT = 200 * 1024**3


def _gdal():
    from osgeo import gdal, osr

    gdal.UseExceptions()
    osr.UseExceptions()
    return gdal, osr


@dataclasses.dataclass(frozen=True)
class Grid:
    """A north-up raster grid: origin at the top-left corner, square cells.

    ``x0, y0`` are the map coordinates of the top-left corner of cell (0, 0);
    cell (r, c) has its centre at ``(x0 + (c + .5) * res, y0 - (r + .5) * res)``.
    """

    x0: float
    y0: float
    res: float
    width: int
    height: int
    crs_wkt: str = ""

    @classmethod
    def from_extent(cls, xmin, ymin, xmax, ymax, res, crs_wkt=""):
        """The grid of cell size ``res`` that covers the extent (snapped outwards)."""
        if not res > 0:
            raise RiverFlowError(f"Resolution must be a positive number of metres per pixel, got {res}.")
        if not (xmax > xmin and ymax > ymin):
            raise RiverFlowError(
                f"The extent is empty ({xmin}, {ymin}, {xmax}, {ymax}): give xmin < xmax and ymin < ymax.")
        width = int(math.ceil((xmax - xmin) / res - 1e-9))
        height = int(math.ceil((ymax - ymin) / res - 1e-9))
        return cls(float(xmin), float(ymax), float(res), width, height, crs_wkt)

    @property
    def geotransform(self):
        return (self.x0, self.res, 0.0, self.y0, 0.0, -self.res)

    @property
    def extent(self):
        """(xmin, ymin, xmax, ymax)."""
        return (self.x0, self.y0 - self.height * self.res, self.x0 + self.width * self.res, self.y0)

    @property
    def shape(self):
        return (self.height, self.width)

    def cell_centres(self):
        """Map coordinates (X, Y) of every cell centre, each of shape (height, width)."""
        xs = self.x0 + (np.arange(self.width) + 0.5) * self.res
        ys = self.y0 - (np.arange(self.height) + 0.5) * self.res
        return np.meshgrid(xs, ys)

    def map_to_pixel(self, x, y):
        """Fractional (col, row) of map coordinates; cell centres are at .5."""
        return (np.asarray(x) - self.x0) / self.res, (self.y0 - np.asarray(y)) / self.res

    def pixel_to_map(self, col, row):
        return self.x0 + np.asarray(col) * self.res, self.y0 - np.asarray(row) * self.res

    def with_crs(self, crs_wkt):
        return dataclasses.replace(self, crs_wkt=crs_wkt)


def read_grid(path):
    """The :class:`Grid` of any GDAL raster; refuses rotated or non-square cells."""
    gdal, _ = _gdal()
    ds = _open(path)
    gt = ds.GetGeoTransform()
    if abs(gt[2]) > 1e-12 or abs(gt[4]) > 1e-12:
        raise RiverFlowError(f"{path} is rotated (geotransform {gt}); RiverFlow needs north-up rasters. "
                             "Warp it with gdalwarp first.")
    if gt[5] >= 0:
        raise RiverFlowError(f"{path} is not north-up (pixel height {gt[5]} should be negative).")
    if abs(abs(gt[5]) - gt[1]) > 1e-9 * max(1.0, abs(gt[1])):
        raise RiverFlowError(f"{path} has non-square cells ({gt[1]} x {abs(gt[5])}); resample to square cells.")
    return Grid(gt[0], gt[3], gt[1], ds.RasterXSize, ds.RasterYSize, ds.GetProjection())


def _open(path, update=False):
    gdal, _ = _gdal()
    if not os.path.exists(path):
        raise RiverFlowError(f"Raster not found: {path}")
    try:
        return gdal.Open(path, gdal.GA_Update if update else gdal.GA_ReadOnly)
    except RuntimeError as err:
        raise RiverFlowError(f"GDAL cannot open {path} as a raster: {err}") from err


def creation_options(bigtiff=False, compress="ZSTD"):
    """Tiled, compressed GeoTIFF options (ZSTD when this GDAL has it, else DEFLATE)."""
    gdal, _ = _gdal()
    meta = gdal.GetDriverByName("GTiff").GetMetadataItem("DMD_CREATIONOPTIONLIST") or ""
    if compress == "ZSTD" and "ZSTD" not in meta:
        compress = "DEFLATE"
    opts = ["TILED=YES", "BLOCKXSIZE=256", "BLOCKYSIZE=256", f"COMPRESS={compress}",
            "BIGTIFF=YES" if bigtiff else "BIGTIFF=IF_SAFER"]
    if compress in ("DEFLATE", "ZSTD"):
        opts.append("PREDICTOR=2")
    return opts


def check_output_size(n_bytes, destination, limit=DEFAULT_SIZE_LIMIT, what="output"):
    """Refuse an output larger than ``limit`` or than the free disk, with the estimate."""
    folder = os.path.dirname(os.path.abspath(destination)) or "."
    os.makedirs(folder, exist_ok=True)
    free = shutil.disk_usage(folder).free
    gib = n_bytes / 1024**3
    if n_bytes > limit:
        raise RiverFlowError(
            f"The {what} would be about {gib:.1f} GiB uncompressed, over the limit of "
            f"{limit / 1024**3:.1f} GiB. Use a coarser RESOLUTION, a smaller EXTENT or fewer frames "
            "(END_FRAME / FRAME_STEP).")
    if n_bytes > free:
        raise RiverFlowError(
            f"The {what} would be about {gib:.1f} GiB uncompressed but only {free / 1024**3:.1f} GiB "
            f"are free in {folder}. Free disk space or write elsewhere, or reduce RESOLUTION / EXTENT / frames.")


# --------------------------------------------------------------------------
# Velocity rasters
# --------------------------------------------------------------------------

@dataclasses.dataclass
class VelocityRaster:
    """Velocity on a grid, m/s; NaN where there is no data.

    ``bands`` holds the optional extra bands by description
    (``speed_std``, ``valid_fraction``, ...); ``metadata`` the dataset metadata.
    """

    grid: Grid
    u: np.ndarray
    v: np.ndarray
    bands: dict = dataclasses.field(default_factory=dict)
    metadata: dict = dataclasses.field(default_factory=dict)

    @property
    def speed(self):
        return np.hypot(self.u, self.v)

    @property
    def valid(self):
        return np.isfinite(self.u) & np.isfinite(self.v)


class VelocityRasterWriter:
    """Write a velocity raster block of rows by block of rows, atomically (INTERFACE layout).

    Memory is bounded by the block, whatever the grid: the mesh rasteriser
    streams 10k x 10k grids through it. Use as a context manager; the file
    appears at ``path`` only when the ``with`` block succeeds.

    ``extra_bands``: names of the bands after ``u``, ``v``, ``speed``
    (``speed_std``, ``valid_fraction``, ...).
    """

    def __init__(self, path, grid, extra_bands=(), metadata=None):
        self.path = path
        self.grid = grid
        self.names = ["u", "v", "speed"] + list(extra_bands)
        self.metadata = {"RIVERFLOW_KIND": "velocity", "RIVERFLOW_UNITS": "m/s"}
        self.metadata.update({k: str(val) for k, val in (metadata or {}).items()})
        self._ctx = None
        self._ds = None

    def __enter__(self):
        gdal, _ = _gdal()
        n_bytes = self.grid.width * self.grid.height * len(self.names) * 4
        opts = [o for o in creation_options(bigtiff=n_bytes > 3.5 * 1024**3, compress="DEFLATE")
                if not o.startswith("PREDICTOR")] + ["PREDICTOR=3"]
        self._ctx = atomic_path(self.path)
        tmp = self._ctx.__enter__()
        try:
            ds = gdal.GetDriverByName("GTiff").Create(tmp, self.grid.width, self.grid.height, len(self.names),
                                                      gdal.GDT_Float32, options=opts)
            ds.SetGeoTransform(self.grid.geotransform)
            if self.grid.crs_wkt:
                ds.SetProjection(self.grid.crs_wkt)
            ds.SetMetadata(self.metadata)
            for i, name in enumerate(self.names, start=1):
                band = ds.GetRasterBand(i)
                band.SetNoDataValue(NODATA)
                band.SetDescription(name)
        except BaseException as err:
            self._ctx.__exit__(type(err), err, err.__traceback__)
            raise
        self._ds = ds
        return self

    def write(self, row0, u, v, extra_bands=None, mask=None):
        """Rows ``row0 ..`` of u, v (m/s, NaN = no data); ``mask`` False -> nodata."""
        u = np.asarray(u, dtype=np.float64)
        v = np.asarray(v, dtype=np.float64)
        invalid = ~(np.isfinite(u) & np.isfinite(v))
        if mask is not None:
            invalid |= ~np.asarray(mask, dtype=bool)
        arrays = [u, v, np.hypot(u, v)] + [np.asarray((extra_bands or {})[n], dtype=np.float64)
                                           for n in self.names[3:]]
        for i, arr in enumerate(arrays, start=1):
            if arr.shape != u.shape:
                raise ValueError(f"band {self.names[i - 1]} {arr.shape} does not match u {u.shape}")
            out = np.where(invalid | ~np.isfinite(arr), NODATA, arr).astype(np.float32)
            self._ds.GetRasterBand(i).WriteArray(out, 0, int(row0))

    def __exit__(self, exc_type, exc, tb):
        if self._ds is not None:
            if exc_type is None:
                self._ds.FlushCache()
            self._ds = None
        return self._ctx.__exit__(exc_type, exc, tb)


def write_velocity_raster(path, grid, u, v, extra_bands=None, metadata=None, mask=None):
    """Write a velocity raster atomically (INTERFACE conventions).

    ``u``, ``v``: arrays (height, width) in m/s, NaN = no data. ``mask``: optional
    boolean array, False cells become nodata. ``extra_bands``: ordered mapping
    description -> array. Returns ``path``.
    """
    u = np.asarray(u, dtype=np.float64)
    v = np.asarray(v, dtype=np.float64)
    if u.shape != grid.shape or v.shape != grid.shape:
        raise ValueError(f"u {u.shape} / v {v.shape} do not match the grid {grid.shape}")
    extra_bands = dict(extra_bands or {})
    with VelocityRasterWriter(path, grid, list(extra_bands), metadata) as writer:
        writer.write(0, u, v, extra_bands, mask)
    return path


def read_velocity_raster(path):
    """Read a velocity raster; bands found by description, else by position.

    Refuses rasters that are not in m/s (e.g. a raw pixel-displacement export
    that lacks the RiverFlow metadata *and* band names), naming what was found.
    """
    ds = _open(path)
    grid = read_grid(path)
    names = [ds.GetRasterBand(i).GetDescription().strip().lower() for i in range(1, ds.RasterCount + 1)]
    md = ds.GetMetadata() or {}
    if ds.RasterCount < 2:
        raise RiverFlowError(f"{path} has {ds.RasterCount} band(s); a velocity raster needs band 1 u and band 2 v "
                             "(east and north components in m/s).")
    units = md.get("RIVERFLOW_UNITS", "").lower()
    if units and units not in ("m/s", "m s-1"):
        raise RiverFlowError(f"{path} holds velocities in '{units}', not m/s. Convert it with "
                             "riverflow:estimatevelocity (which applies Eq. 10) or rescale u and v to m/s.")

    def band(i):
        b = ds.GetRasterBand(i)
        arr = b.ReadAsArray().astype(np.float64)
        nd = b.GetNoDataValue()
        if nd is not None:
            arr[arr == nd] = np.nan
        arr[~np.isfinite(arr)] = np.nan
        return arr

    iu = names.index("u") + 1 if "u" in names else 1
    iv = names.index("v") + 1 if "v" in names else 2
    extra = {}
    for i, name in enumerate(names, start=1):
        if i in (iu, iv) or name in ("speed", ""):
            continue
        extra[name] = band(i)
    return VelocityRaster(grid, band(iu), band(iv), extra, dict(md))


# --------------------------------------------------------------------------
# Frame stacks
# --------------------------------------------------------------------------

class FrameStackWriter:
    """Stream frames into a frame-stack GeoTIFF, one frame at a time.

    Memory does not grow with the number of frames: each frame is written
    and flushed as it arrives. The file appears at ``path`` only after
    :meth:`close` succeeds; use as a context manager so that an exception
    (or a cancel) removes the partial file.

    ``frame_count`` must be known up front (GeoTIFF band count is fixed at
    creation); if fewer frames arrive, :meth:`close` rewrites the stack with
    only those (and logs why).
    """

    def __init__(self, path, grid, frame_count, fps, channels=1, source="", dtype=np.uint8,
                 frame_times=None, size_limit=DEFAULT_SIZE_LIMIT, extra_metadata=None, compress_level=1,
                 predictor=False, nodata=None, threads=None, compress=True):
        if channels not in (1, 3):
            raise ValueError("channels must be 1 (gray) or 3 (RGB)")
        if frame_count < 1:
            raise RiverFlowError("No frames to write: check START_FRAME, END_FRAME and FRAME_STEP.")
        self.path = path
        self.grid = grid
        self.frame_count = int(frame_count)
        self.fps = float(fps)
        self.channels = channels
        self.source = source
        self.dtype = np.dtype(dtype)
        self.frame_times = frame_times
        self.extra_metadata = dict(extra_metadata or {})
        # ZSTD level 1 without the horizontal predictor keeps writing at the pace
        # of decoding: level 9 + PREDICTOR=2 is ~20% smaller but ~6x slower
        # (benchmarks/results/georeference.md). predictor=True for archives.
        self.compress_level = compress_level
        self.predictor = predictor
        #: False: tiles stored uncompressed (and tiles that are all nodata not stored at all), for speed:
        #: ZSTD level 1 is most of the CPU time of an RGB frame (about 39 ms of a 2000 x 1500 px frame,
        #: uncompressed 8 ms); the raw stack of real footage is 1.4 times larger (Navizence: 6.6 against
        #: 4.8 MB a frame, benchmarks/results/georeference.md)
        self.compress = bool(compress)
        #: band nodata value (the georeferenced stack uses 0: cells the camera does not see)
        self.nodata = nodata
        #: GDAL's compression threads (NUM_THREADS). Default: the cores left over by the georeferencing
        #: pipeline, which keeps about two busy itself (decoding, rectifying, this writer's thread). On 2
        #: cores GDAL's own threads only add hand-over cost: RGB 1080p -> 2000 x 1500 px ran at 10.7 frames/s
        #: with 2 and 17.7 with 1, the writer alone 74.5 against 41.6 ms a frame
        #: (benchmarks/results/georeference.md)
        self.threads = max(1, int(threads)) if threads else max(1, (os.cpu_count() or 1) - 2)
        n_bytes = grid.width * grid.height * channels * self.frame_count * self.dtype.itemsize
        check_output_size(n_bytes, path, size_limit, what="frame stack")
        self._bigtiff = n_bytes > 3.5 * 1024**3
        self._ctx = None
        self._ds = None
        self._written = 0

    def __enter__(self):
        gdal, _ = _gdal()
        self._ctx = atomic_path(self.path)
        self._tmp = self._ctx.__enter__()
        gdal_type = {np.dtype(np.uint8): gdal.GDT_Byte, np.dtype(np.uint16): gdal.GDT_UInt16,
                     np.dtype(np.float32): gdal.GDT_Float32}[self.dtype]
        opts = self._options()
        if self.dtype == np.float32:
            opts = [o for o in opts if not o.startswith("PREDICTOR")] + ["PREDICTOR=3"]
        self._ds = gdal.GetDriverByName("GTiff").Create(
            self._tmp, self.grid.width, self.grid.height, self.frame_count * self.channels, gdal_type,
            options=opts)
        self._ds.SetGeoTransform(self.grid.geotransform)
        if self.grid.crs_wkt:
            self._ds.SetProjection(self.grid.crs_wkt)
        return self

    def _options(self):
        # GDAL keeps one tile buffer per written band until the file is closed
        # (measured: 64 KiB per band at 256 px tiles). 128 px tiles cap that at
        # 16 KiB per band (48 MB per 1000 RGB frames) at the same compression.
        opts = [o for o in creation_options(bigtiff=self._bigtiff) if not o.startswith("BLOCK")]
        opts += ["BLOCKXSIZE=128", "BLOCKYSIZE=128", "INTERLEAVE=BAND", f"NUM_THREADS={self.threads}"]
        if not self.compress:
            # a tile the camera never sees (all nodata) is left out of the file: it reads back as nodata
            keep = [o for o in opts if not o.startswith(("COMPRESS", "PREDICTOR", "NUM_THREADS"))]
            return keep + ["COMPRESS=NONE"] + (["SPARSE_OK=TRUE"] if self.nodata == 0 else [])
        if not self.predictor:
            opts = [o for o in opts if not o.startswith("PREDICTOR")]
        if self.compress_level is not None:
            opts.append(f"ZSTD_LEVEL={self.compress_level}" if "COMPRESS=ZSTD" in opts
                        else f"ZLEVEL={self.compress_level}")
        return opts

    def write(self, frame, time_s=None):
        """Append one frame: (h, w) gray or (h, w, 3) RGB, in the stack's dtype; or an RGB frame as a list of
        its three (h, w) planes (R, G, B), which saves a strided copy per band."""
        if self._written >= self.frame_count:
            raise ValueError("more frames than announced")
        if isinstance(frame, (list, tuple)):
            planes = [np.asarray(plane) for plane in frame]
            if len(planes) != self.channels:
                raise ValueError(f"{len(planes)} planes for a stack of {self.channels} channel(s)")
        else:
            frame = np.asarray(frame)
            if self.channels == 1 and frame.ndim == 3:
                raise ValueError("gray stack got a colour frame")
            planes = [frame] if self.channels == 1 else [frame[..., c] for c in range(3)]
        k = self._written
        t = time_s if time_s is not None else (
            self.frame_times[k] if self.frame_times is not None else k / self.fps)
        for c, plane in enumerate(planes):
            if plane.shape != self.grid.shape:
                raise ValueError(f"frame {plane.shape} does not match the grid {self.grid.shape}")
            band = self._ds.GetRasterBand(k * self.channels + c + 1)
            band.WriteArray(plane.astype(self.dtype, copy=False))
            band.SetDescription(f"frame {k} t={t:.4f}")
            if self.nodata is not None:
                band.SetNoDataValue(self.nodata)
            band.FlushCache()
        self._written += 1

    @property
    def written(self):
        return self._written

    def __exit__(self, exc_type, exc, tb):
        try:
            if exc_type is None:
                if self._written == 0:
                    raise RiverFlowError("No frame could be written to the frame stack.")
                md = {"RIVERFLOW_FPS": repr(float(self.fps)), "RIVERFLOW_FRAMES": str(self._written),
                      "RIVERFLOW_CHANNELS": str(self.channels), "RIVERFLOW_SOURCE": self.source,
                      "RIVERFLOW_KIND": "frame_stack"}
                md.update({k: str(v) for k, v in self.extra_metadata.items()})
                self._ds.SetMetadata(md)
                self._ds.FlushCache()
                self._ds = None
                if self._written < self.frame_count:
                    self._shrink(self._written)
        except BaseException as err:
            self._ds = None
            self._ctx.__exit__(type(err), err, err.__traceback__)
            raise
        self._ds = None
        return self._ctx.__exit__(exc_type, exc, tb)

    def _shrink(self, frames):
        gdal, _ = _gdal()
        bands = list(range(1, frames * self.channels + 1))
        tmp2 = self._tmp + ".shrunk.tif"
        try:
            gdal.Translate(tmp2, self._tmp, bandList=bands, creationOptions=self._options())
            os.replace(tmp2, self._tmp)
        finally:
            if os.path.exists(tmp2):
                os.remove(tmp2)


class FrameStack:
    """Read access to a frame stack written by :class:`FrameStackWriter` (or by hand).

    ``fps`` is ``None`` when the file lacks ``RIVERFLOW_FPS``; callers then
    ask the user for it.
    """

    def __init__(self, path):
        self.path = path
        self._ds = _open(path)
        self.grid = read_grid(path)
        md = self._ds.GetMetadata() or {}
        self.metadata = dict(md)
        bands = self._ds.RasterCount
        self.channels = int(md.get("RIVERFLOW_CHANNELS", 3 if bands % 3 == 0 and bands >= 3 and
                                   "RIVERFLOW_FRAMES" in md and int(md["RIVERFLOW_FRAMES"]) * 3 == bands else 1))
        if bands % self.channels:
            raise RiverFlowError(f"{path} has {bands} bands, not a multiple of RIVERFLOW_CHANNELS={self.channels}.")
        self.frame_count = bands // self.channels
        fps = md.get("RIVERFLOW_FPS")
        self.fps = float(fps) if fps not in (None, "") else None
        self.source = md.get("RIVERFLOW_SOURCE", "")

    def frame_time(self, k):
        desc = self._ds.GetRasterBand(k * self.channels + 1).GetDescription()
        if "t=" in desc:
            try:
                return float(desc.split("t=")[1])
            except ValueError:
                pass
        return k / self.fps if self.fps else float(k)

    def read_frame(self, k, window=None, gray=False):
        """Frame ``k`` as (h, w) or (h, w, 3); ``window`` = (col, row, width, height)."""
        if not 0 <= k < self.frame_count:
            raise IndexError(f"frame {k} outside 0..{self.frame_count - 1}")
        xoff, yoff, xs, ys = window if window else (0, 0, self.grid.width, self.grid.height)
        planes = [self._ds.GetRasterBand(k * self.channels + c + 1).ReadAsArray(xoff, yoff, xs, ys)
                  for c in range(self.channels)]
        if self.channels == 1:
            return planes[0]
        rgb = np.stack(planes, axis=-1)
        if gray:
            return (0.299 * rgb[..., 0] + 0.587 * rgb[..., 1] + 0.114 * rgb[..., 2]).astype(np.float32)
        return rgb

    @property
    def nodata(self):
        """The nodata value the frames declare (one for all bands), or None."""
        bands = min(self.channels, self._ds.RasterCount)
        values = {self._ds.GetRasterBand(b).GetNoDataValue() for b in range(1, bands + 1)}
        values.discard(None)
        return values.pop() if len(values) == 1 else None

    def close(self):
        self._ds = None
