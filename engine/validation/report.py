"""Validation reports: a self-contained HTML page and a CSV table.

The HTML opens offline (no scripts, no web fonts, plots embedded as base64
PNG from matplotlib's Agg backend) so that it can be mailed or archived with
the survey. It reads top-down: headline numbers, what each metric means,
the tables, the plots, then the details (skipped points, settings, notes).
"""

import base64
import csv
import datetime
import html
import io
import math
import os

import numpy as np

from ..atomic import atomic_path
from .metrics import AAE_EQ11, PLAIN_ANGLE

CSS = """
body{font-family:-apple-system,'Segoe UI',Helvetica,Arial,sans-serif;margin:2em auto;max-width:1100px;
color:#1d2a33;line-height:1.45;padding:0 1em}
h1{font-size:1.6em;margin-bottom:.1em}h2{font-size:1.2em;margin-top:1.8em;border-bottom:1px solid #d5dde3;
padding-bottom:.2em}.sub{color:#5a6b78;margin-top:0}
.cards{display:flex;flex-wrap:wrap;gap:.8em;margin:1.2em 0}.card{border:1px solid #d5dde3;border-radius:6px;
padding:.6em 1em;min-width:150px;background:#f6f9fb}.card .v{font-size:1.55em;font-weight:600}
.card .k{color:#5a6b78;font-size:.85em}
table{border-collapse:collapse;margin:.6em 0;font-size:.92em}th,td{border:1px solid #d5dde3;padding:.3em .6em;
text-align:right}th{background:#eef3f6}td.l,th.l{text-align:left}
dl.m dt{font-weight:600;float:left;clear:left;width:9.5em}dl.m dd{margin-left:10em;margin-bottom:.3em}
.note{background:#fff8e5;border-left:4px solid #e0a800;padding:.4em .8em;margin:.4em 0}
figure{margin:1em 0}figure img{max-width:100%;border:1px solid #e3e8ec}figcaption{color:#5a6b78;font-size:.9em}
.plots{display:flex;flex-wrap:wrap;gap:1em}.plots figure{flex:1 1 480px}
footer{color:#7a8a96;font-size:.85em;margin-top:2em}
"""


# --------------------------------------------------------------------------
# Formatting
# --------------------------------------------------------------------------

def _ok(x):
    return x is not None and isinstance(x, (int, float, np.floating)) and math.isfinite(x)


def fmt(x, digits=3, unit=""):
    if not _ok(x):
        return "n/a"
    return f"{x:.{digits}f}{unit}"


def pm(mean, std, digits=3):
    if not _ok(mean):
        return "n/a"
    return f"{mean:.{digits}f} ± {std:.{digits}f}" if _ok(std) else f"{mean:.{digits}f}"


def esc(text):
    return html.escape(str(text))


def metric_definitions(percentile, aae_kind):
    """One line per metric, as shown under the headline numbers."""
    aae_line = ("angle between the space-time vectors (u, v, 1) of the pixel displacements, paper Eq. 11; "
                "the +1 keeps it defined for near-zero motion" if aae_kind == AAE_EQ11 else
                "plain angle between the predicted and reference flow directions (0-180°); Eq. 11 needs pixel "
                "displacements, which need the frame interval dT")
    return [
        ("EPE_phys", "length of the difference vector between prediction and reference, in m/s "
                     "(paper Eq. 9 in pixels, converted with Eq. 10); lower is better."),
        ("MAPE", "mean of |speed_p − speed_r| / speed_r in %: the speed error relative to the reference speed; "
                 "large when the reference is slow."),
        ("AAE", f"shown here: {aae_line}."),
        ("RMSE", "root mean squared difference of speed in m/s; weighs large errors more than EPE."),
        ("FL", "share of vectors with EPE_px > 3 px and > 5 % of the reference length (outliers)."),
        (f"slowest {percentile:g} % removed", "the same metrics after dropping the points with the lowest "
                                             "reference speeds, as in the paper's Tables 3-5."),
    ]


def summary_table(rows, first_columns=("Comparison", "Points")):
    """HTML table of :class:`~.metrics.MetricSummary` rows (Table 3/5/6 layout)."""
    head = "".join(f'<th class="l">{c}</th>' if i == 0 else f"<th>{c}</th>" for i, c in enumerate(
        list(first_columns) + ["Subset", "EPE_phys (m/s)", "MAPE (%)", "AAE (°)", "Angle (°)", "RMSE (m/s)",
                               "FL (%)"]))
    body = []
    for first, s in rows:
        cells = [f'<td class="l">{esc(first[0])}</td>'] + [f"<td>{esc(c)}</td>" for c in first[1:]]
        subset = s.subset + (f" (kept ≥ {s.speed_threshold:.3f} m/s)" if _ok(s.speed_threshold) else "")
        cells += [f'<td class="l">{esc(subset)}</td>', f"<td>{pm(s.epe_mean, s.epe_std)}</td>",
                  f"<td>{pm(s.mape, s.mape_std, 1)}</td>", f"<td>{pm(s.aae_mean, s.aae_std, 2)}</td>",
                  f"<td>{pm(s.angle_mean, s.angle_std, 2)}</td>", f"<td>{fmt(s.rmse)}</td>",
                  f"<td>{fmt(s.fl_pct, 1)}</td>"]
        body.append("<tr>" + "".join(cells) + "</tr>")
    return f"<table><tr>{head}</tr>{''.join(body)}</table>"


def aae_caption(kind):
    if kind == AAE_EQ11:
        return ("AAE column: Eq. 11 on pixel displacements (with the +1 terms). Angle column: plain angle between "
                "the flow directions.")
    return ("AAE column: the plain angle between the flow directions (pixel displacements unknown, so Eq. 11 "
            "cannot be computed). Angle column: the same angle.")


def _page(title, subtitle, sections):
    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    return (f"<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>{esc(title)}</title>"
            f"<style>{CSS}</style></head><body><h1>{esc(title)}</h1><p class=\"sub\">{subtitle}</p>"
            + "".join(sections)
            + f"<footer>Written by RiverFlow on {now}. Metrics as defined in section 2.7 of the MF-RAFT paper."
              "</footer></body></html>")


def _cards(summary, count_label, extra=()):
    cards = [("EPE_phys", pm(summary.epe_mean, summary.epe_std) + " m/s", "mean ± std of the vector error"),
             ("MAPE", fmt(summary.mape, 1, " %"), "relative speed error"),
             ("AAE", fmt(summary.aae_mean, 1, "°"),
              "Eq. 11 (pixel displacements)" if summary.aae_kind == AAE_EQ11 else "angle between directions"),
             ("RMSE", fmt(summary.rmse) + " m/s", "of speed"),
             (count_label, str(summary.count), "compared")] + list(extra)
    return '<div class="cards">' + "".join(
        f'<div class="card"><div class="k">{esc(k)}</div><div class="v">{esc(v)}</div>'
        f'<div class="k">{esc(d)}</div></div>' for k, v, d in cards) + "</div>"


def _definitions(percentile, kind):
    return "<dl class=\"m\">" + "".join(f"<dt>{esc(k)}</dt><dd>{esc(v)}</dd>"
                                        for k, v in metric_definitions(percentile, kind)) + "</dl>"


def _notes(notes):
    return "".join(f'<div class="note">{esc(n)}</div>' for n in notes)


def _figures(figures):
    return '<div class="plots">' + "".join(
        f'<figure><img alt="{esc(cap)}" src="data:image/png;base64,{b64}"><figcaption>{esc(cap)}</figcaption>'
        "</figure>" for cap, b64 in figures) + "</div>"


# --------------------------------------------------------------------------
# Plots
# --------------------------------------------------------------------------

def _pyplot():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def _png(fig, name, png_dir):
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    _pyplot().close(fig)
    data = buf.getvalue()
    if png_dir:
        os.makedirs(png_dir, exist_ok=True)
        with atomic_path(os.path.join(png_dir, name + ".png")) as tmp:
            with open(tmp, "wb") as f:
                f.write(data)
    return base64.b64encode(data).decode("ascii")


def speed_scatter(series, xlabel, png_dir=None, name="speed_scatter", title="Speed: prediction vs reference"):
    """Predicted (y) vs reference (x) speed with the 1:1 line; ``series`` = [(label, x, y)]."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(5.2, 5.0))
    top = 0.0
    many = any(np.size(x) > 3000 for _, x, _ in series)
    for (label, x, y), marker in zip(series, ("o", "s", "^")):
        good = np.isfinite(x) & np.isfinite(y)
        x, y = np.asarray(x)[good], np.asarray(y)[good]
        if x.size == 0:
            continue
        top = max(top, float(np.nanmax(x)), float(np.nanmax(y)))
        if many:
            hb = ax.hexbin(x, y, gridsize=60, bins="log", mincnt=1, cmap="viridis")
            fig.colorbar(hb, ax=ax, shrink=0.7, label="cells per hexagon (log)")
        else:
            ax.scatter(x, y, s=26, marker=marker, alpha=0.75, edgecolors="none", label=label)
    top = top * 1.05 or 1.0
    ax.plot([0, top], [0, top], color="0.3", lw=1, ls="--", label="1:1")
    ax.set_xlim(0, top)
    ax.set_ylim(0, top)
    ax.set_aspect("equal")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("predicted speed (m/s)")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title(title)
    return _png(fig, name, png_dir)


def angle_histogram(angles, kind, png_dir=None, name="angle_histogram"):
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(5.2, 3.8))
    a = np.asarray(angles, dtype=np.float64)
    a = a[np.isfinite(a)]
    top = max(10.0, float(np.ceil(np.percentile(a, 99) / 5.0) * 5.0)) if a.size else 90.0
    ax.hist(np.clip(a, 0, top), bins=np.linspace(0, top, 37), color="#3b7dbf", edgecolor="white")
    if a.size:
        ax.axvline(a.mean(), color="#c0392b", lw=1.5, label=f"mean {a.mean():.1f}°")
        ax.legend(fontsize=8)
    ax.set_xlabel("AAE, Eq. 11 (°)" if kind == AAE_EQ11 else "angle between directions (°)")
    ax.set_ylabel("count")
    ax.set_title("Angular error")
    ax.grid(alpha=0.3)
    return _png(fig, name, png_dir)


def _display_stride(grid, limit=900):
    return max(1, int(math.ceil(max(grid.width, grid.height) / limit)))


def _map_axes(ax):
    from matplotlib.ticker import MaxNLocator

    ax.xaxis.set_major_locator(MaxNLocator(4))
    ax.yaxis.set_major_locator(MaxNLocator(5))
    ax.ticklabel_format(useOffset=False, style="plain")
    ax.set_xlabel("x (map units of the raster CRS)")
    ax.set_ylabel("y")


def error_map(raster, x, y, epe, skipped_x=(), skipped_y=(), png_dir=None, name="error_map"):
    """Per-point EPE over the predicted speed raster."""
    plt = _pyplot()
    k = _display_stride(raster.grid)
    speed = raster.speed[::k, ::k]
    xmin, ymin, xmax, ymax = raster.grid.extent
    fig, ax = plt.subplots(figsize=(7.5, 6.5))
    im = ax.imshow(speed, extent=(xmin, xmax, ymin, ymax), cmap="Blues", interpolation="nearest")
    fig.colorbar(im, ax=ax, shrink=0.7, pad=0.12, orientation="horizontal", label="predicted speed (m/s)")
    if np.size(x):
        top = float(np.nanpercentile(epe, 95)) if np.isfinite(epe).any() else 1.0
        sc = ax.scatter(x, y, c=epe, cmap="YlOrRd", vmin=0, vmax=max(top, 1e-3), s=40, edgecolors="black",
                        linewidths=0.6, zorder=3)
        fig.colorbar(sc, ax=ax, shrink=0.75, label="EPE_phys at the point (m/s)")
    if np.size(skipped_x):
        ax.scatter(skipped_x, skipped_y, marker="x", color="0.35", s=30, zorder=3, label="skipped (no data)")
        ax.legend(loc="lower right", fontsize=8)
        # show skipped points that lie off the raster too, so the reader sees where they are
        allx = np.concatenate([np.asarray(x, float), np.asarray(skipped_x, float), [xmin, xmax]])
        ally = np.concatenate([np.asarray(y, float), np.asarray(skipped_y, float), [ymin, ymax]])
        padx, pady = 0.03 * (allx.max() - allx.min()), 0.03 * (ally.max() - ally.min())
        ax.set_xlim(allx.min() - padx, allx.max() + padx)
        ax.set_ylim(ally.min() - pady, ally.max() + pady)
    _map_axes(ax)
    ax.set_title("Error at the field points")
    return _png(fig, name, png_dir)


def raster_error_map(comparison, png_dir=None, name="error_map"):
    plt = _pyplot()
    grid = comparison.prediction.grid
    k = _display_stride(grid)
    epe = comparison.as_map(comparison.errors.epe_ms)[::k, ::k]
    xmin, ymin, xmax, ymax = grid.extent
    fig, ax = plt.subplots(figsize=(7.5, 6.0))
    top = float(np.nanpercentile(epe, 98)) if np.isfinite(epe).any() else 1.0
    im = ax.imshow(epe, extent=(xmin, xmax, ymin, ymax), cmap="YlOrRd", vmin=0, vmax=max(top, 1e-3),
                   interpolation="nearest")
    fig.colorbar(im, ax=ax, shrink=0.75, label="EPE_phys (m/s)")
    w = comparison.window * grid.res
    nr, nc = comparison.coverage.shape
    if nr * nc <= 400:
        for i in range(1, nc):
            ax.axvline(xmin + i * w, color="0.2", lw=0.7, alpha=0.8)
        for j in range(1, nr):
            ax.axhline(ymax - j * w, color="0.2", lw=0.7, alpha=0.8)
    if nr * nc <= 80:
        # each window's valid-pixel coverage, the quantity Table 5 groups by
        for j in range(nr):
            for i in range(nc):
                cx = xmin + (i + 0.5) * w
                cy = ymax - (j + 0.5) * w
                if comparison.coverage[j, i] > 0 and xmin <= cx <= xmax and ymin <= cy <= ymax:
                    ax.text(cx, cy, f"{100 * comparison.coverage[j, i]:.0f}%", ha="center", va="center",
                            fontsize=7, color="black",
                            bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.7))
    _map_axes(ax)
    ax.set_title(f"Error per cell; {comparison.window} px windows with their valid-pixel coverage")
    return _png(fig, name, png_dir)


# --------------------------------------------------------------------------
# CSV
# --------------------------------------------------------------------------

def write_csv_table(path, summaries):
    """One row per :class:`~.metrics.MetricSummary`, units in the column names; written atomically."""
    rows = [s.as_row() for s in summaries]
    with atomic_path(path) as tmp:
        with open(tmp, "w", newline="", encoding="utf-8") as f:
            writer = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
            writer.writeheader()
            for row in rows:
                writer.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in row.items()})
    return path


def _write_html(path, text):
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)
    return path


# --------------------------------------------------------------------------
# Reports
# --------------------------------------------------------------------------

def field_report_html(validation, prediction_name, reference_name=None, settings=(), png_dir=None):
    v = validation
    main = v.main
    s = main.full
    skipped = v.skipped()
    n_skipped = sum(skipped.values())
    subtitle = (f"Prediction <b>{esc(prediction_name)}</b> against {s.count} field measurement point(s)"
                + (f" and reference <b>{esc(reference_name)}</b>" if reference_name else "") + ".")
    sections = [_cards(s, "Points", [("Skipped", str(n_skipped), "outside data, not counted")]),
                "<h2>What the numbers mean</h2>", _definitions(v.percentile, s.aae_kind)]
    rows = []
    for p in v.pairs:
        rows += [((p.label, p.full.count), p.full), ((p.label, p.filtered.count), p.filtered)]
    title = "Comparisons (Table 6)" if len(v.pairs) > 1 else "Prediction vs measured"
    sections += [f"<h2>{title}</h2>", summary_table(rows), f"<p class=\"sub\">{esc(aae_caption(s.aae_kind))} "
                 "In each row the second name is the truth: MAPE is relative to its speed and the slowest share is "
                 "removed by its speed. The paper's Table 6 calls the rows Measured vs MF-RAFT, SWE-FE vs Measured "
                 "and SWE-FE vs MF-RAFT.</p>"]
    m = v.measurements
    figures = []
    series = [("prediction", main.errors.speed_r, main.errors.speed_p)]
    if len(v.pairs) > 1:
        series.append(("reference", v.pairs[1].errors.speed_r, v.pairs[1].errors.speed_p))
    figures.append(("Predicted (and reference) speed against the measured speed; the dashed line is 1:1.",
                    speed_scatter(series, "measured speed (m/s)", png_dir, title="Speed at the field points")))
    figures.append((f"Distribution of the angular error, prediction vs measured ({main.errors.aae_kind}).",
                    angle_histogram(main.errors.shown_angle[v.used], main.errors.aae_kind, png_dir)))
    figures.append(("EPE_phys at each point over the predicted speed; grey crosses: points skipped.",
                    error_map(v.prediction, m.x[v.used], m.y[v.used], main.errors.epe_ms[v.used],
                              m.x[~v.used], m.y[~v.used], png_dir)))
    sections += ["<h2>Plots</h2>", _figures(figures)]
    if n_skipped:
        listed = [f"<tr><td class=\"l\">{esc(name)}</td><td class=\"l\">{esc(st)}</td></tr>"
                  for name, st, used in zip(m.names, v.status, v.used) if not used][:50]
        sections += ["<h2>Skipped points</h2>",
                     "<p>" + esc(", ".join(f"{k}: {c}" for k, c in sorted(skipped.items()))) + ". These points are "
                     "left out of every metric (never counted as zero velocity).</p>",
                     "<table><tr><th class=\"l\">Point</th><th class=\"l\">Why</th></tr>" + "".join(listed)
                     + "</table>" + ("<p>(first 50 listed)</p>" if n_skipped > 50 else "")]
    sections += ["<h2>Settings and notes</h2>", _settings(settings), _notes(v.notes)]
    return _page("RiverFlow field validation", subtitle, sections)


def raster_report_html(comparison, prediction_name, reference_name, settings=(), png_dir=None):
    c = comparison
    s = c.full
    subtitle = (f"Prediction <b>{esc(prediction_name)}</b> against reference <b>{esc(reference_name)}</b> "
                f"on {s.count} common valid cells.")
    sections = [_cards(s, "Cells", [("FL", fmt(s.fl_pct, 1, " %"), "outliers (3 px and 5 %)")]),
                "<h2>What the numbers mean</h2>", _definitions(c.percentile, s.aae_kind),
                "<h2>Overall (Tables 3-4)</h2>",
                summary_table([(("All cells", c.full.count), c.full), (("All cells", c.filtered.count), c.filtered)],
                              ("Set", "Cells")),
                f"<h2>By valid-pixel coverage of {c.window} px windows (Table 5)</h2>"]
    rows = []
    for label, windows, g_full, g_filtered in c.groups:
        rows += [((label, windows, g_full.count), g_full), ((label, windows, g_filtered.count), g_filtered)]
    sections += [summary_table(rows, ("Valid pixels", "Windows", "Cells")),
                 f"<p class=\"sub\">{esc(aae_caption(s.aae_kind))} A window's coverage is the share of its cells "
                 "valid in both rasters; the slow-speed threshold is the one of the whole raster.</p>"]
    e = c.errors
    figures = [("Predicted against reference speed per cell (log-density when many); dashed line 1:1.",
                speed_scatter([("cells", e.speed_r, e.speed_p)], "reference speed (m/s)", png_dir)),
               (f"Distribution of the angular error ({e.aae_kind}).",
                angle_histogram(e.shown_angle, e.aae_kind, png_dir)),
               ("EPE_phys per cell.", raster_error_map(c, png_dir))]
    sections += ["<h2>Plots</h2>", _figures(figures), "<h2>Settings and notes</h2>", _settings(settings),
                 _notes(c.notes)]
    return _page("RiverFlow raster comparison", subtitle, sections)


def _settings(settings):
    if not settings:
        return ""
    return "<table>" + "".join(f"<tr><th class=\"l\">{esc(k)}</th><td class=\"l\">{esc(v)}</td></tr>"
                               for k, v in settings) + "</table>"


def write_field_report(path, validation, prediction_name, reference_name=None, settings=(), png_dir=None):
    return _write_html(path, field_report_html(validation, prediction_name, reference_name, settings, png_dir))


def write_raster_report(path, comparison, prediction_name, reference_name, settings=(), png_dir=None):
    return _write_html(path, raster_report_html(comparison, prediction_name, reference_name, settings, png_dir))


def field_summaries(validation):
    out = []
    for p in validation.pairs:
        out += [p.full, p.filtered]
    return out


def raster_summaries(comparison):
    out = [comparison.full, comparison.filtered]
    for _, _, g_full, g_filtered in comparison.groups:
        out += [g_full, g_filtered]
    return out


__all__ = ["write_csv_table", "write_field_report", "write_raster_report", "field_summaries", "raster_summaries",
           "AAE_EQ11", "PLAIN_ANGLE"]
