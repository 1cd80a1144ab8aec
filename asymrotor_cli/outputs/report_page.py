"""The one-page HTML report of a rotor: self-contained, figures embedded.

:func:`report_html` turns a :class:`~asymrotor_cli.analyses.rotor_report.RotorReport`
into one HTML document with no outside reference: figures are PNGs in
``data:`` URLs, styles inline, and the only script counts the figures that
rendered into ``<html data-figures="rendered/total">`` (what the browser
test reads).  Sections, in order: the verdict, the rotor drawn to scale, the
model (stations, sections, supports), the Campbell and log-decrement plots,
the real parts, the critical speeds with their margins and the critical-speed
map, the mode shapes of the least stable modes, the solver's certificates and
the provenance.  The same report gives the same bytes (no timestamp).
"""

from __future__ import annotations

import base64
import html
import math
from collections.abc import Sequence
from typing import Any

from asymrotor_cli.outputs.figure_files import figure_bytes, new_figure
from asymrotor_cli.outputs.formatting import (
    RPM_PER_RAD_S,
    RotorSource,
    format_float,
    tolerance_text,
)
from asymrotor_cli.outputs.plot_setup import prepare

prepare()  # before matplotlib is imported: its configuration folder


__all__ = [
    "report_html",
    "rotor_drawing_png",
]

_STYLE = """
body { font-family: sans-serif; max-width: 60em; margin: 2em auto; padding: 0 1em; color: #222; }
h1 { margin-bottom: 0.2em; } h2 { border-bottom: 1px solid #bbb; margin-top: 2em; }
.verdict { font-size: 1.3em; font-weight: bold; padding: 0.5em 0.8em; border-radius: 4px; }
.unstable { background: #fde0dc; color: #8b0000; } .stable { background: #dff3e4; color: #14532d; }
.unknown { background: #fff3cd; color: #7a5b00; }
table { border-collapse: collapse; font-size: 0.85em; margin: 0.5em 0; }
th, td { border: 1px solid #ccc; padding: 0.2em 0.5em; text-align: right; }
th { background: #f2f2f2; } td.text { text-align: left; }
figure { margin: 1em 0; } figure img { max-width: 100%; } figcaption { font-size: 0.85em; color: #555; }
.note { font-size: 0.85em; color: #555; }
"""

_FIGURE_CHECK = """
window.addEventListener("load", function () {
  var images = Array.prototype.slice.call(document.images);
  var rendered = images.filter(function (i) { return i.complete && i.naturalWidth > 0; }).length;
  document.documentElement.setAttribute("data-figures", rendered + "/" + images.length);
});
"""


def _number(value: float | None, spec: str = ".6g") -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-" if value is None else str(value)
    return format(value + 0.0, spec)


def _figure(png: bytes, caption: str) -> str:
    data = base64.b64encode(png).decode("ascii")
    text = html.escape(caption)
    return f'<figure><img src="data:image/png;base64,{data}" alt="{text}"><figcaption>{text}</figcaption></figure>'


def _table(header: Sequence[str], rows: Sequence[Sequence[Any]], text_columns: Sequence[int] = (0,)) -> str:
    head = "".join(f"<th>{html.escape(str(h))}</th>" for h in header)
    body = []
    for row in rows:
        cells = []
        for k, value in enumerate(row):
            shown = value if isinstance(value, str) else _number(value)
            kind = ' class="text"' if k in text_columns else ""
            cells.append(f"<td{kind}>{html.escape(shown)}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    return f"<table><thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>"


def rotor_drawing_png(model: Any, title: str = "") -> bytes:
    """The rotor to scale (equal lengths along and across), disks and bearings named."""
    from asymrotor_cli.outputs.rotor_drawing import draw_rotor

    figure = new_figure((8.0, 2.6))
    axes = figure.add_subplot()
    draw_rotor(axes, model, labels=True)
    axes.set_aspect("equal", adjustable="box")
    axes.set_xlabel("axial position z [m]")
    axes.set_ylabel("diameter [m]")
    axes.set_title(title or "The rotor, to scale", fontsize="medium")
    return figure_bytes(figure, "png")


def _verdict(stability: Any) -> str:
    ranges = ", ".join(f"{_number(r.start_rpm, '.7g')} to {_number(r.end_rpm, '.7g')} rpm"
                       for r in stability.unstable_ranges)
    speeds = stability.sweep.speeds
    span = f"{_number(speeds[0] * RPM_PER_RAD_S)} to {_number(speeds[-1] * RPM_PER_RAD_S)} rpm"
    if stability.stable is False:
        return f'<p class="verdict unstable">UNSTABLE from {html.escape(ranges)}</p>'
    if stability.stable is True:
        return f'<p class="verdict stable">Stable from {span}</p>'
    return (f'<p class="verdict unknown">Stability UNKNOWN from {span}: a root search could not be certified '
            "complete or a speed interval was left undecided (see Certificates)</p>")


def _model_section(model: Any, speed: float) -> str:
    stations = [(s.name, s.axial_position, s.mass, s.transverse_inertia, s.polar_inertia) for s in model.stations]
    sections: dict[str, list[Any]] = {}
    z = [s.axial_position for s in model.stations]
    for i, f in enumerate(model.fields):
        entry = sections.setdefault(f.name or f"field {i}", [z[i], z[i + 1], f.area, f.second_moment_xi,
                                                           f.second_moment_eta, math.degrees(f.principal_angle)])
        entry[1] = z[i + 1]
    supports = []
    for support in model.supports:
        c = support.coefficients_at(speed)
        supports.append((support.name, model.stations[support.station_index].name, c.stiffness, c.cross_stiffness,
                         c.damping, "anisotropic" if support.anisotropic else "isotropic"))
    return "".join([
        "<h2>Model</h2>",
        f'<p class="note">{len(model.stations)} stations, {len(model.fields)} fields (SI units; support '
        f"coefficients at {_number(speed * RPM_PER_RAD_S)} rpm; anisotropic supports: their isotropic part).</p>",
        "<h3>Sections</h3>",
        _table(["section", "from z [m]", "to z [m]", "area [m^2]", "I_xi [m^4]", "I_eta [m^4]", "angle [deg]"],
               [(name, *values) for name, values in sections.items()]),
        "<h3>Supports</h3>",
        _table(["support", "station", "k [N/m]", "k_cross [N/m]", "c [N s/m]", "kind"], supports, (0, 1, 5)),
        f"<details><summary>Stations ({len(stations)}, with the shaft's mass lumped)</summary>",
        _table(["station", "z [m]", "mass [kg]", "Jt [kg m^2]", "Jp [kg m^2]"], stations),
        "</details>",
    ])


def _critical_section(table: Any) -> str:
    if table is None:
        return ""
    rows = [(f"{r.undamped.order}x", r.undamped.speed_rpm, r.undamped.multiplicity, r.excitation_station,
             None if r.peak_speed is None else r.peak_speed * RPM_PER_RAD_S, r.amplification_factor,
             r.required_margin, r.actual_margin, {True: "meets", False: "FAILS", None: "-"}[r.meets_margin], r.note)
            for r in table.rows]
    operating = table.operating_range
    basis = ("no operating range given: no separation margins" if operating is None else
             f"operating range {_number(operating[0] * RPM_PER_RAD_S)} to {_number(operating[1] * RPM_PER_RAD_S)} rpm")
    return "".join([
        "<h2>Critical speeds</h2>",
        f'<p class="note">Undamped: supports reduced to direct stiffness. Damped: peaks of the 1x unbalance and '
        f"2x gravity responses, amplification factor by the half-power method (API 684), separation margins as "
        f"API 617 asks ({html.escape(basis)}).</p>",
        _table(["order", "undamped [rpm]", "multiplicity", "excited at", "damped [rpm]", "AF", "SM required [%]",
                "SM [%]", "API 617", "note"], rows, (0, 3, 8, 9)),
    ])


def _certificates(report: Any, chain: str) -> str:
    sweep = report.stability.sweep
    searches = len(sweep.sample_speeds) or len(sweep.speeds)
    incomplete = sweep.incomplete_speeds
    lines = [
        f"Transfer chain: {chain}; method {sweep.method}.",
        f"Root searches: {len(sweep.speeds)} grid speeds, {searches} speeds searched in all; every grid search "
        + ("certified complete by the argument principle (zeros counted on the region's contour)."
           if not incomplete else f"NOT certified at {len(incomplete)} speed(s): "
           + ", ".join(_number(s * RPM_PER_RAD_S) for s in incomplete[:10]) + " rpm."),
        f"Undecided speed intervals: {len(sweep.undecided)}.",
        f"A root is unstable when its real part exceeds {tolerance_text(sweep.real_tolerance)}.",
        "Verdict certified: " + ("yes" if report.stability.verdict_certified else "NO") + ".",
        *(f"Warning: {w}" for w in report.stability.warnings[:20]),
        *report.notes,
    ]
    return "<h2>Certificates</h2><ul>" + "".join(f"<li>{html.escape(line)}</li>" for line in lines) + "</ul>"


def report_html(report: Any, source: RotorSource, command: str, chain: str, figures: dict[str, bytes],
                version: str) -> str:
    """The report page.

    Parameters
    ----------
    report : RotorReport
        The analyses.
    source : RotorSource
        The rotor file (name and SHA-256).
    command : str
        The command line that made the report.
    chain : str
        Which transfer chain ran (compiled or numpy, with the reason).
    figures : dict of str to bytes
        PNGs by name: ``rotor``, ``campbell``, ``log_decrement``, ``real_part``,
        ``critical_map`` and ``mode1``, ``mode2``, ... (missing ones are left out).
    version : str
        The tool's version.

    Returns
    -------
    str
        The HTML document.
    """
    model = report.model
    stability = report.stability
    name = html.escape(model.name or source.file_name)
    root = stability.peak_root
    summary = [
        ("threshold speed [rpm]", "none in the range" if stability.threshold_speed_rpm is None
         else _number(stability.threshold_speed_rpm, ".7g")),
        ("unstable ranges [rpm]", "; ".join(f"{_number(r.start_rpm, '.7g')} to {_number(r.end_rpm, '.7g')}"
                                            for r in stability.unstable_ranges) or "none"),
        ("peak real part [1/s]", _number(stability.peak_real)),
        ("at [rpm]", _number(stability.peak_speed_rpm)),
        ("its whirl", "-" if root is None else f"{root.whirl}, {_number(root.whirl_frequency_hz)} Hz, "
                                               f"log decrement {_number(root.log_decrement, '.4g')}"),
    ]
    parts = [
        f'<!DOCTYPE html><html lang="en" data-figures=""><head><meta charset="utf-8">'
        f"<title>asymrotor report: {name}</title><style>{_STYLE}</style></head><body>",
        f"<h1>{name}</h1>",
        f'<p class="note">Stability of the rotor in {html.escape(source.file_name)}, by asymrotor {html.escape(version)}.</p>',
        _verdict(stability),
        _table(["quantity", "value"], summary, (0, 1)),
    ]
    if "rotor" in figures:
        parts.append(_figure(figures["rotor"], "The rotor to scale (lengths and diameters; disk widths schematic): "
                                               "shaft outline, disks (dark) and supports (triangles)"))
    parts.append(_model_section(model, float(stability.peak_speed)))
    parts.append("<h2>Campbell diagram and log decrement</h2>")
    for key, caption in (("campbell", "Campbell diagram: whirl frequency against speed, coloured by log decrement"),
                         ("log_decrement", "Log decrement of each mode against speed"),
                         ("real_part", "Real part of the roots against speed (positive: unstable)")):
        if key in figures:
            parts.append(_figure(figures[key], caption))
    parts.append(_critical_section(report.critical_speeds))
    if "critical_map" in figures:
        parts.append(_figure(figures["critical_map"], "Undamped critical-speed map against support stiffness"))
    if report.modes is not None:
        parts.append(f"<h2>Mode shapes at {_number(report.modes.speed * RPM_PER_RAD_S)} rpm</h2>"
                     '<p class="note">The least stable modes at the speed of the peak real part, normalised to a '
                     "largest amplitude of 1 in the rotor-fixed planes.</p>")
        for k in range(len(report.modes.modes)):
            if f"mode{k + 1}" in figures:
                parts.append(_figure(figures[f"mode{k + 1}"], f"Mode {k + 1}"))
    parts.append(_certificates(report, chain))
    parts.append("<h2>Provenance</h2>" + _table(["item", "value"], [
        ("rotor file", source.file_name), ("SHA-256", source.sha256), ("asymrotor", version),
        ("command", command),
        ("speed grid", f"{len(stability.sweep.speeds)} speeds, {format_float(stability.sweep.speeds[0] * RPM_PER_RAD_S)}"
                       f" to {format_float(stability.sweep.speeds[-1] * RPM_PER_RAD_S)} rpm"),
    ], (0, 1)))
    parts.append(f"<script>{_FIGURE_CHECK}</script></body></html>\n")
    return "".join(parts)

