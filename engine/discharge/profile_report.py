"""HTML report of riverflow:velocityprofile: a summary table and one profile plot per line.

Plots are drawn with matplotlib's Agg backend and embedded as base64 PNG
(one self-contained file, as the discharge and validation reports). Written
atomically.
"""

import base64
import datetime
import html
import io

import numpy as np

from ..atomic import atomic_path


def _fmt(x, digits=3):
    return f"{x:.{digits}f}" if x is not None and np.isfinite(x) else "n/a"


def _profile_png(profile):
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure

    s = profile.stations
    fig = Figure(figsize=(9, 4.8), dpi=100)
    ax = fig.subplots()
    speed = profile.speed
    std = profile.speed_std
    if np.isfinite(std).any():
        ax.fill_between(s, speed - std, speed + std, color="#a6cee3", alpha=0.6, lw=0,
                        label="speed ± speed_std (across time windows)")
    ax.plot(s, speed, "-", color="#1f78b4", lw=1.8, label="speed |(u, v)|")
    ax.plot(s, profile.normal_speed, "-", color="#33a02c", lw=1.4,
            label="normal speed (downstream positive)")
    ax.plot(s, profile.u, ":", color="#6a3d9a", lw=1.0, label="u (east)")
    ax.plot(s, profile.v, "--", color="#ff7f00", lw=1.0, label="v (north)")
    missing = ~profile.measured
    if missing.any():
        # along the bottom of the axes, not at 0 m/s: a station without data has no velocity, not zero
        ax.plot(s[missing], np.full(int(missing.sum()), 0.02), "x", color="#a50026", ms=4,
                transform=ax.get_xaxis_transform(), label="no data")
    ax.axhline(0, color="0.6", lw=0.8)
    ax.set_xlabel("station (m from the line's first vertex)")
    ax.set_ylabel("velocity (m/s)")
    ax.set_xlim(0, max(float(s[-1]), 1e-9))
    ax.set_title(f"Line {profile.line_id}: mean speed {_fmt(profile.mean(speed))} m/s, mean normal speed "
                 f"{_fmt(profile.mean(profile.normal_speed))} m/s", fontsize=11)
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return base64.b64encode(buf.getvalue()).decode("ascii")


def _row(cells, tag="td"):
    return "<tr>" + "".join(f"<{tag}>{html.escape(str(c))}</{tag}>" for c in cells) + "</tr>"


def write_profile_report(path, profiles, inputs, progress=None):
    """Write the report for ``profiles`` (list of :class:`~.profile.VelocityProfile`)."""
    e = html.escape
    parts = [
        "<!DOCTYPE html><html><head><meta charset='utf-8'><title>RiverFlow velocity profile</title>",
        "<style>body{font-family:sans-serif;margin:2em;max-width:1000px}table{border-collapse:collapse}"
        "td,th{border:1px solid #bbb;padding:3px 8px;text-align:right}th{background:#eee}"
        ".warn{color:#a50026}img{max-width:100%}</style></head><body>",
        "<h1>Velocity along lines</h1>",
        f"<p>RiverFlow, {datetime.datetime.now().isoformat(timespec='seconds')}. Velocity raster: "
        f"{e(str(inputs.get('velocity', '')))}. Lines: {e(str(inputs.get('lines', '')))}.</p>",
        "<h2>Summary</h2><table>",
        _row(["line", "length (m)", "stations", "with data", "mean speed (m/s)", "max speed (m/s)",
              "mean normal speed (m/s)", "drawn from", "normal azimuth (deg)", "mean flow azimuth (deg)"], "th"),
    ]
    for p in profiles:
        speed = p.speed
        parts.append(_row([p.line_id, f"{p.line.length:.2f}", len(p.stations), int(p.measured.sum()),
                           _fmt(p.mean(speed)), _fmt(np.nanmax(speed)) if p.measured.any() else "n/a",
                           _fmt(p.mean(p.normal_speed)), p.drawn_from if p.measured.any() else "n/a",
                           _fmt(p.normal_azimuth, 1), _fmt(p.flow_azimuth, 1)]))
    parts.append("</table>")
    spacing = profiles[0].spacing if profiles else float("nan")
    parts.append(
        "<h2>Method</h2><p>Stations every "
        f"{spacing:g} m along each line from its first vertex, plus its end. u and v are sampled bilinearly between "
        "cell centres (cells without data drop out of the weights; a station nearer missing data than data is "
        "left empty, never zero); speed = |(u, v)|. The normal speed is the velocity component on the line's unit "
        "normal, turned so that the mean flow through the line is positive (downstream), as riverflow:discharge "
        "does: a line drawn from either bank gives the same values, and flow against the mean (an eddy) is "
        "negative. Means are weighted by the length of line each station stands for.</p>")
    for p in profiles:
        if progress is not None:
            progress.check_cancelled()
        parts.append(f"<h2>Line {e(p.line_id)}</h2>")
        parts.append(f"<p>{e(p.line.describe())}" + (f"; {e(p.orientation)}" if p.measured.any() else "") + ".</p>")
        for w in p.warnings:
            parts.append(f"<p class='warn'>{e(w)}</p>")
        if p.measured.any():
            parts.append(f"<img alt='velocity profile of line {e(p.line_id)}' "
                         f"src='data:image/png;base64,{_profile_png(p)}'/>")
        parts.append("<details><summary>Stations</summary><table>")
        parts.append(_row(["station (m)", "x", "y", "u (m/s)", "v (m/s)", "speed (m/s)", "normal speed (m/s)",
                           "speed_std (m/s)"], "th"))
        speed = p.speed
        for i in range(len(p.stations)):
            parts.append(_row([f"{p.stations[i]:.3f}", f"{p.xy[i, 0]:.3f}", f"{p.xy[i, 1]:.3f}", _fmt(p.u[i]),
                               _fmt(p.v[i]), _fmt(speed[i]), _fmt(p.normal_speed[i]), _fmt(p.speed_std[i])]))
        parts.append("</table></details>")
    parts.append("</body></html>")
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8") as f:
            f.write("\n".join(parts))
    return path
