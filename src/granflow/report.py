"""``report.html``: one self-contained page with the figures and the key numbers of a run.

The figures are embedded as base64 PNG images and the style sheet is inline, so the page needs
no other file and no network: it can be mailed or archived on its own.  The tables come from
``summary.json``.  Without figures (``--no-figures``) the page holds the tables only.
"""

from __future__ import annotations

import base64
import html
import math
from pathlib import Path

_CAPTIONS = {
    "mesh.png": "Characteristic mesh, mirrored to the full hopper; thick lines: stress discontinuities "
                "(reference paper, figure 4).",
    "stress.png": "Principal stresses: at each point two perpendicular bars along the principal directions, "
                  "each as long as its principal stress (figure 5).",
    "velocity.png": "Velocity direction, coloured by speed, with the discontinuity lines (figure 6).",
    "wall_pressure.png": "Normal wall stress against height, with the Jenike radial field, the EN 1991-4 "
                         "discharge pressure and slice equilibrium (figure 7's quantity).",
}

_STYLE = """
body { font-family: sans-serif; margin: 1.5em auto; max-width: 70em; color: #222; }
h1 { font-size: 1.4em; } h2 { font-size: 1.15em; margin-top: 1.6em; }
table { border-collapse: collapse; margin: 0.5em 0; font-size: 0.9em; }
th, td { border: 1px solid #bbb; padding: 0.2em 0.6em; text-align: left; }
th { background: #eee; } td.num { text-align: right; font-variant-numeric: tabular-nums; }
figure { display: inline-block; margin: 0.5em; vertical-align: top; max-width: 46%; }
figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: 0.85em; }
p.note { font-size: 0.85em; color: #555; }
"""

#: Units of the summary keys shown in the results table.
_RESULT_ROWS = (
    ("status", "", "status (0: success)"),
    ("message", "", "message"),
    ("nodes", "", "nodes"),
    ("regions", "", "regions"),
    ("x_top", "m", "top height above the apex"),
    ("x_outlet", "m", "outlet height above the apex"),
    ("wall_psi_deg", "deg", "psi on the wall"),
    ("wall_sigma_n_max", "Pa", "largest normal wall stress"),
    ("wall_sigma_n_mean", "Pa", "mean normal wall stress"),
    ("wall_force_normal", "N/m", "normal force on one wall"),
    ("wall_force_shear", "N/m", "shear force on one wall"),
    ("outlet_force", "N/m", "vertical force on the outlet section (full width)"),
    ("discharge_rate", "m^2/s", "discharge rate (full width, per metre out of plane)"),
    ("negative_work_fraction", "", "share of the deforming area with sigma : D < 0"),
    ("velocity", "", "velocity"),
    ("runtime_s", "s", "run time"),
    ("granflow_version", "", "granflow version"),
)

#: A conical run's resultants are over the full circumference (docs/conical.md).
_CONICAL_ROWS = {
    "wall_force_normal": ("N", "normal force on the whole conical wall"),
    "wall_force_shear": ("N", "shear force on the whole conical wall"),
    "outlet_force": ("N", "vertical force on the outlet circle"),
    "discharge_rate": ("m^3/s", "discharge rate through the outlet circle"),
    "negative_work_fraction": ("", "share of the deforming volume with sigma : D < 0"),
}


def _result_rows(summary):
    conical = summary.get("inputs", {}).get("geometry") == "conical"
    for key, unit, label in _RESULT_ROWS:
        if key in summary:
            if conical and key in _CONICAL_ROWS:
                unit, label = _CONICAL_ROWS[key]
            yield label, summary[key], unit, key
    bin_, transition = summary.get("bin"), summary.get("transition")
    if bin_:  # a silo: its bin and the wall stress across the transition
        yield "bin height", bin_["height"], "m", "bin.height"
        yield "Janssen's asymptotic wall stress rho g A / (U tan phi_w)", bin_["janssen_sigma_n"], "Pa", "bin.janssen_sigma_n"
    if transition:
        yield "transition height above the apex", transition["x"], "m", "transition.x"
        yield "wall normal stress just above the transition", transition["sigma_n_above"], "Pa", "transition.sigma_n_above"
        yield "wall normal stress just below the transition", transition["sigma_n_below"], "Pa", "transition.sigma_n_below"
        yield f"their ratio ({transition['structure']})", transition["ratio"], "", "transition.ratio"

_INPUT_UNITS = {"theta_w": "deg", "phi": "deg", "phi_w": "deg", "top_width": "m", "outlet_width": "m", "bin_height": "m",
                "density": "kg/m^3", "g": "m/s^2", "surcharge": "Pa", "inlet_velocity": "m/s"}


def _fmt(value):
    if isinstance(value, bool) or value is None:
        return html.escape(str(value))
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return "nan" if math.isnan(value) else f"{value:.6g}"
    if isinstance(value, (list, tuple)):
        return "(" + ", ".join(_fmt(v) for v in value) + ")"
    return html.escape(str(value))


def _cell(value):
    cls = ' class="num"' if isinstance(value, (int, float)) and not isinstance(value, bool) else ""
    return f"<td{cls}>{_fmt(value)}</td>"


def _table(header, rows):
    out = ["<table>", "<tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in header) + "</tr>"]
    for row in rows:
        out.append("<tr>" + "".join(_cell(v) for v in row) + "</tr>")
    out.append("</table>")
    return "\n".join(out)


def render(summary, figures=()):
    """The page for ``summary`` (a ``summary.json`` dict) with ``figures``: ``[(name, png_bytes)]``."""
    inputs = summary.get("inputs", {})
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f"<title>granflow report: {html.escape(str(summary.get('message', '')))}</title>",
        f"<style>{_STYLE}</style></head><body>",
        "<h1>granflow hopper report</h1>",
        f"<p>{html.escape(str(summary.get('message', '')))}; granflow "
        f"{html.escape(str(summary.get('granflow_version', '?')))}. Stresses compression positive; "
        "x vertical up from the apex, y horizontal from the axis.</p>",
    ]
    if figures:
        parts.append("<h2>Figures</h2>")
        for name, data in figures:
            encoded = base64.b64encode(data).decode("ascii")
            caption = html.escape(_CAPTIONS.get(name, name))
            parts.append(f'<figure><img alt="{html.escape(name)}" src="data:image/png;base64,{encoded}">'
                         f"<figcaption>{html.escape(name)}: {caption}</figcaption></figure>")
    else:
        parts.append('<p class="note">Figures not drawn (--no-figures).</p>')
    parts.append("<h2>Inputs</h2>")
    parts.append(_table(("input", "value", "unit"), [(k, v, _INPUT_UNITS.get(k, "")) for k, v in inputs.items()]))
    parts.append("<h2>Key results</h2>")
    parts.append(_table(("result", "value", "unit", "key in summary.json"),
                        list(_result_rows(summary))))
    lines = summary.get("discontinuities", [])
    if lines:
        parts.append("<h2>Stress discontinuities</h2>")
        header = ["k", "family", "start x, y (m)", "start on", "end x, y (m)", "end on", "nodes",
                  "min type margin (deg)"]
        keys = ["k", "family", "start", "start_on", "end", "end_on", "nodes", "min_type_margin_deg"]
        extra = [("velocity_jump_max", "largest velocity jump (m/s)"), ("slip_power_min", "least slip power (W/m^2)"),
                 ("mobilised_friction_max", "largest mobilised friction")]
        for key, title in extra:
            if key in lines[0]:
                keys.append(key)
                header.append(title)
        parts.append(_table(header, [[line.get(k) for k in keys] for line in lines]))
    teeth = summary.get("wall_teeth", [])
    if teeth:
        parts.append("<h2>Wall pressure against the Jenike radial field, per wall region</h2>")
        keys = ("region", "x_top", "x_bottom", "peak_ratio", "trough_ratio", "mean_ratio")
        parts.append(_table(("region", "from x (m)", "to x (m)", "peak / radial", "trough / radial",
                             "mean / radial"), [[t[k] for k in keys] for t in teeth]))
    parts.append('<p class="note">Every file of the results folder and every key is described in the '
                 "granflow documentation, docs/results.md.</p>")
    parts.append("</body></html>\n")
    return "\n".join(parts)


def write_report(summary, folder, figure_names=()):
    """Write ``report.html`` into ``folder``, embedding the PNG files ``figure_names`` found there."""
    folder = Path(folder)
    figures = [(name, (folder / name).read_bytes()) for name in figure_names if (folder / name).is_file()]
    path = folder / "report.html"
    path.write_text(render(summary, figures), encoding="utf-8")
    return path
