"""One discharge run: every section of a layer against one velocity raster and one bed source.

QGIS-free: the Processing algorithm hands in plain coordinates already in the
velocity raster's CRS; this module reads the raster (only the window the
sections need), builds each bed profile, computes discharge and its interval.
"""

import dataclasses

import numpy as np

from ..errors import RiverFlowError
from . import bed as bed_sources
from .sections import SectionLine, read_velocity_near, section_discharge
from .uncertainty import discharge_interval


@dataclasses.dataclass
class SectionInput:
    section_id: str
    xy: np.ndarray
    alpha: float = None        # per-section override (ALPHA_FIELD)
    water_level: float = None  # per-section override (WATER_LEVEL_FIELD)


@dataclasses.dataclass
class BedSource:
    """Exactly one of: ``points`` (n, 3) x, y, elevation; ``table`` path; ``dem`` path."""

    points: np.ndarray = None
    max_offset: float = 1.0
    table: str = None
    dem: str = None
    crs_wkt: str = ""  # CRS of the section coordinates (for a DEM in another CRS)

    def describe(self):
        if self.points is not None:
            return f"{len(self.points)} bathymetry points (within {self.max_offset:g} m of each line)"
        return f"bed table {self.table}" if self.table else f"DEM {self.dem}"


@dataclasses.dataclass
class MonteCarlo:
    samples: int = 2000
    seed: int = 0
    confidence: float = 90.0
    correlation: float = 1.0


def gauge_sections(velocity_path, sections, bed, water_level, settings, monte_carlo=None, progress=None):
    """SectionDischarge (with ``interval``) for each :class:`SectionInput`, in order."""
    settings.check()
    monte_carlo = monte_carlo or MonteCarlo()
    if not sections:
        raise RiverFlowError("The SECTIONS layer has no line: draw at least one cross-section from bank to bank.")
    given = [bed.points is not None, bool(bed.table), bool(bed.dem)]
    if sum(given) != 1:
        raise RiverFlowError("Give exactly one bed source: BATHYMETRY (+ ELEVATION_FIELD), BED_TABLE or BED_DEM "
                             f"({sum(given)} given).")
    ids = [s.section_id for s in sections]
    dupes = sorted({i for i in ids if ids.count(i) > 1})
    if dupes:
        raise RiverFlowError(f"Section ids must be unique, these repeat: {', '.join(dupes[:10])}. "
                             "Choose another ID_FIELD or leave it empty (feature ids).")
    lines = [SectionLine(s.section_id, s.xy) for s in sections]
    allxy = np.concatenate([ln.xy for ln in lines])
    pad = 2 * settings.station_spacing
    velocity = read_velocity_near(velocity_path, allxy[:, 0].min() - pad, allxy[:, 1].min() - pad,
                                  allxy[:, 0].max() + pad, allxy[:, 1].max() + pad)
    table = bed_sources.read_bed_table(bed.table) if bed.table else None
    results = []
    for k, (spec, line) in enumerate(zip(sections, lines)):
        step = progress.sub(k / len(lines), (k + 1) / len(lines)) if progress is not None else None
        if velocity is None:
            raise RiverFlowError(
                f"Section {line.section_id} ({line.describe()}) lies outside the velocity raster {velocity_path}: "
                "it does not cross the water the raster covers. Check the layers' CRS, or draw the section "
                "across the river inside the raster.")
        if bed.points is not None:
            profile = bed_sources.bed_from_points(line, bed.points, bed.max_offset)
        elif table is not None:
            profile = bed_sources.bed_from_table(table, line.section_id, bed.table)
        else:
            profile = bed_sources.bed_from_dem(line, bed.dem, bed.crs_wkt)
        wl = water_level if spec.water_level is None else spec.water_level
        result = section_discharge(velocity, line, profile, wl, settings, alpha=spec.alpha, progress=step)
        if bed.dem:
            for a, b in bed_sources.dem_gaps(profile, max(4 * settings.station_spacing, 1.0)):
                result.warnings.append(f"The DEM has no bed data from station {a:.2f} to {b:.2f} m; "
                                       "the bed is interpolated linearly across.")
        result.interval = discharge_interval(result, monte_carlo.samples, monte_carlo.seed,
                                             monte_carlo.confidence, monte_carlo.correlation)
        if not np.isfinite(result.speed_std[~result.filled]).any():
            # an interval over alpha alone reads narrower than the truth is known: say so where users look
            result.warnings.append(
                "The interval covers the alpha range only: the velocity raster gives no speed_std at this "
                "section, so the surface velocity error is not in it. Estimate the velocity over several time "
                "windows (a longer clip, or a smaller FRAME_STRIDE) to get the speed_std band, or compare "
                "methods on the same stack.")
        if step is not None:
            step.update(1.0)
        results.append(result)
    return results
