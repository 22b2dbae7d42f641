"""HTML report of a discharge run: results table, method statement, one profile plot per section.

Plots are drawn with matplotlib's Agg backend and embedded as base64 PNG, so
the report is a single self-contained file. Written atomically.
"""

import base64
import datetime
import html
import io

import numpy as np

from ..atomic import atomic_path


def _profile_png(section):
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure

    s = section.stations
    fig = Figure(figsize=(9, 6.5), dpi=100)
    ax1, ax2 = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [1, 1.2]})
    wl = section.water_level
    if section.bed_profile is not None:
        bs, bz = section.bed_profile.stations, section.bed_profile.elevations
    else:
        bs, bz = s, section.bed
    # water between the bed and the level, drawn on the verticals (bed = level where dry)
    ax1.fill_between(s, section.bed, wl, color="#a6cee3", label="water")
    ax1.plot(bs, bz, color="#8c510a", lw=2, label=f"bed ({section.bed_source})")
    ax1.axhline(wl, color="#1f78b4", lw=1.2, ls="--", label=f"water level {wl:.3f} m")
    ax1.set_ylabel("elevation (m)")
    ax1.legend(loc="lower right", fontsize=8)
    ax1.set_title(f"Section {section.section_id}: Q = {section.discharge:.3f} m3/s", fontsize=11)

    meas = ~section.filled
    ax2.plot(s[meas], section.v_normal[meas], "o", ms=4, color="#33a02c", label="surface v normal (measured)")
    if np.any(section.filled & (section.depth > 0)):
        f = section.filled & (section.depth > 0)
        ax2.plot(s[f], section.v_normal[f], "o", ms=4, mfc="none", color="#33a02c",
                 label=f"surface v normal (filled, v/d^{section.depth_exponent:.3g})")
    ax2.set_ylabel("surface velocity normal (m/s)")
    ax2.set_xlabel("station (m from the line's first vertex)")
    ax2.axhline(0, color="0.6", lw=0.8)
    ax3 = ax2.twinx()
    ax3.plot(s, section.unit_q, color="#e31a1c", lw=1.5, label="unit discharge q = alpha v d (m2/s)")
    ax3.set_ylabel("unit discharge (m2/s)", color="#e31a1c")
    lines = ax2.get_legend_handles_labels()
    lines3 = ax3.get_legend_handles_labels()
    ax2.legend(lines[0] + lines3[0], lines[1] + lines3[1], loc="lower center", fontsize=8)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return base64.b64encode(buf.getvalue()).decode("ascii")


def _row(cells, tag="td"):
    return "<tr>" + "".join(f"<{tag}>{html.escape(str(c))}</{tag}>" for c in cells) + "</tr>"


def write_report(path, sections, settings, inputs, progress=None):
    """Write the report for ``sections`` (list of SectionDischarge with ``interval`` set)."""
    e = html.escape
    parts = [
        "<!DOCTYPE html><html><head><meta charset='utf-8'><title>RiverFlow discharge</title>",
        "<style>body{font-family:sans-serif;margin:2em;max-width:1000px}table{border-collapse:collapse}"
        "td,th{border:1px solid #bbb;padding:3px 8px;text-align:right}th{background:#eee}"
        ".warn{color:#a50026}</style></head><body>",
        "<h1>Discharge through cross-sections</h1>",
        f"<p>RiverFlow, {datetime.datetime.now().isoformat(timespec='seconds')}. Velocity raster: "
        f"{e(str(inputs.get('velocity', '')))}. Bed: {e(str(inputs.get('bed', '')))}.</p>",
        "<h2>Results</h2><table>",
        _row(["section", "Q (m3/s)", "Q low", "Q high", "area (m2)", "width (m)", "mean v (m/s)",
              "mean surface speed, depth-weighted (m/s)", "max depth (m)", "alpha", "filled share", "stations"], "th"),
    ]
    for sec in sections:
        iv = sec.interval
        parts.append(_row([sec.section_id, f"{sec.discharge:.4f}", f"{iv.low:.4f}" if iv else "",
                           f"{iv.high:.4f}" if iv else "", f"{sec.area:.3f}", f"{sec.width:.2f}",
                           f"{sec.mean_velocity:.3f}", f"{sec.mean_surface_velocity:.3f}", f"{sec.max_depth:.3f}",
                           f"{sec.alpha:.3f}", f"{100 * sec.filled_fraction:.1f} %", len(sec.stations)]))
    parts.append("</table>")
    parts.append(
        "<h2>Method</h2><p>Velocity-area method, mid-section integration (ISO 748): "
        "Q = &Sigma; alpha &middot; v<sub>n,i</sub> &middot; d<sub>i</sub> &middot; w<sub>i</sub>, "
        "with verticals every "
        f"{settings.station_spacing:g} m along each line plus the water's edges; surface velocity sampled "
        "bilinearly and projected on the section normal. Q is positive downstream, downstream being the mean flow "
        "direction through the section, whichever way the line was drawn. Missing velocity is filled with the "
        f"velocity index v/d<sup>{settings.depth_exponent:.3g}</sup>, interpolated between measured verticals and "
        "held constant to the banks. Mean velocity = Q / area (depth-averaged, includes alpha).</p>")
    for sec in sections:
        if progress is not None:
            progress.check_cancelled()
        parts.append(f"<h2>Section {e(sec.section_id)}</h2>")
        parts.append(f"<p>{e(sec.line.describe())}; {e(sec.orientation)}; flow meets the section "
                     f"{sec.flow_angle:.1f} deg off its normal.</p>")
        if sec.interval is not None:
            parts.append(f"<p><b>Uncertainty:</b> Q in [{sec.interval.low:.4f}, {sec.interval.high:.4f}] m3/s, "
                         f"{e(sec.interval.describe())}. It does not include bed survey or water level error, "
                         "nor the error of the gap filling.</p>")
        for w in sec.warnings:
            parts.append(f"<p class='warn'>{e(w)}</p>")
        parts.append(f"<img alt='profile of section {e(sec.section_id)}' "
                     f"src='data:image/png;base64,{_profile_png(sec)}'/>")
        parts.append("<details><summary>Stations</summary><table>")
        parts.append(_row(["station (m)", "x", "y", "bed (m)", "depth (m)", "panel width (m)", "surface u (m/s)",
                           "surface v (m/s)", "v normal (m/s)", "unit q (m2/s)", "filled"], "th"))
        for i in range(len(sec.stations)):
            parts.append(_row([f"{sec.stations[i]:.3f}", f"{sec.xy[i, 0]:.3f}", f"{sec.xy[i, 1]:.3f}",
                               f"{sec.bed[i]:.3f}", f"{sec.depth[i]:.3f}", f"{sec.panel_width[i]:.3f}",
                               "" if sec.filled[i] else f"{sec.u[i]:.3f}", "" if sec.filled[i] else f"{sec.v[i]:.3f}",
                               f"{sec.v_normal[i]:.3f}", f"{sec.unit_q[i]:.4f}", "yes" if sec.filled[i] else ""]))
        parts.append("</table></details>")
    parts.append("</body></html>")
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8") as f:
            f.write("\n".join(parts))
    return path


TABLE_COLUMNS = ["section_id", "discharge", "discharge_low", "discharge_high", "area", "width", "mean_velocity",
                 "mean_surface_velocity", "max_depth", "filled_fraction", "alpha", "alpha_min", "alpha_max",
                 "water_level", "stations", "filled_stations", "drawn_from", "normal_azimuth", "flow_azimuth",
                 "flow_angle", "interval", "bed_source", "warnings"]


def table_row(sec):
    iv = sec.interval
    return {
        "section_id": sec.section_id, "discharge": sec.discharge,
        "discharge_low": iv.low if iv else "", "discharge_high": iv.high if iv else "",
        "area": sec.area, "width": sec.width, "mean_velocity": sec.mean_velocity,
        "mean_surface_velocity": sec.mean_surface_velocity, "max_depth": sec.max_depth,
        "filled_fraction": sec.filled_fraction, "alpha": sec.alpha, "alpha_min": sec.alpha_range[0],
        "alpha_max": sec.alpha_range[1], "water_level": sec.water_level, "stations": len(sec.stations),
        "filled_stations": int((sec.filled & (sec.depth > 0)).sum()), "drawn_from": sec.drawn_from,
        "normal_azimuth": round(sec.normal_azimuth, 2), "flow_azimuth": round(sec.flow_azimuth, 2),
        "flow_angle": round(sec.flow_angle, 2), "interval": iv.describe() if iv else "",
        "bed_source": sec.bed_source, "warnings": " | ".join(sec.warnings),
    }


def write_table(path, sections):
    """CSV, one row per section (TABLE_COLUMNS), written atomically."""
    import csv

    with atomic_path(path) as tmp:
        with open(tmp, "w", newline="", encoding="utf-8") as f:
            w = csv.DictWriter(f, fieldnames=TABLE_COLUMNS)
            w.writeheader()
            for sec in sections:
                row = table_row(sec)
                w.writerow({k: (repr(float(v)) if isinstance(v, float) else v) for k, v in row.items()})
    return path
