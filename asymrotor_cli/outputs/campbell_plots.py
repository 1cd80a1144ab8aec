"""The Campbell diagram and the log decrement of each mode against speed.

Both draw :class:`~asymrotor_cli.analyses.campbell.CampbellData`: the fixed
set of modes below the sweep's frequency limit (stated on the plot), so that
no mode appears part-way across.  :func:`campbell_figure` and
:func:`log_decrement_figure` build the figures (the tests read their data
back); the ``_png`` functions give PNG bytes without metadata.

Colour is by log decrement on a fixed, clipped scale whose bands are the
ones an engineer reads: below 0 unstable (reds), 0 to 0.1 below the API 617
minimum (orange), then increasingly damped (yellow to blue).  Unstable roots
are drawn last, larger and edged in black, so that no stable root covers
them; unstable ranges are shaded.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from asymrotor_cli.outputs.figure_files import figure_bytes, new_figure
from asymrotor_cli.outputs.plot_setup import prepare

prepare()  # before matplotlib is imported: its configuration folder

from matplotlib.colors import BoundaryNorm, ListedColormap  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

__all__ = [
    "DECREMENT_BOUNDARIES",
    "API_617_MINIMUM",
    "campbell_figure",
    "campbell_png",
    "log_decrement_figure",
    "log_decrement_png",
]

RPM_PER_RAD_S = 30.0 / math.pi
#: The API 617 minimum log decrement for a stable design.
API_617_MINIMUM = 0.1
#: Edges of the colour bands of the log decrement [-]; values beyond the ends
#: take the end colours.
DECREMENT_BOUNDARIES = (-0.5, -0.1, 0.0, 0.1, 0.3, 1.0, 3.0)
_BAND_COLOURS = ("#67000d", "#d7301f", "#fd8d3c", "#fed976", "#91bfdb", "#4575b4")
_UNDER, _OVER = "#3f0008", "#313695"
_STYLES = ("-", "--", ":", "-.")
_MARKERS = ("o", "s", "^", "D", "v", "P", "X", "*")
_SIZE = (7.5, 5.0)


def _decrement_colours() -> tuple[ListedColormap, BoundaryNorm]:
    colours = ListedColormap(_BAND_COLOURS).with_extremes(under=_UNDER, over=_OVER)
    return colours, BoundaryNorm(DECREMENT_BOUNDARIES, colours.N, extend="neither")


def _figure() -> tuple[Figure, Any]:
    figure = new_figure(_SIZE)
    return figure, figure.add_subplot()


def _shade(axes: Any, data: Any) -> None:
    for k, speed_range in enumerate(data.unstable_ranges):
        axes.axvspan(speed_range.start_rpm, speed_range.end_rpm, color="tab:red", alpha=0.13, lw=0,
                     label="unstable range" if k == 0 else None, zorder=0)


def campbell_figure(data: Any, title: str = "") -> Figure:
    """Fixed-frame whirl frequency of every mode against speed, with the 1x and 2x lines.

    Parameters
    ----------
    data : CampbellData
        From :func:`~asymrotor_cli.analyses.campbell.campbell_data`.
    title : str
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
        Its axes' collections are, in order: the stable forward roots, the
        stable backward roots, the unstable roots, the critical speeds
        (offsets in rpm and Hz).
    """
    figure, axes = _figure()
    colours, norm = _decrement_colours()
    rpm = np.asarray(data.speeds) * RPM_PER_RAD_S
    _shade(axes, data)
    for k in data.orders:
        axes.plot(rpm, k * rpm / 60.0, color="0.15", lw=0.9, ls=("--", "-.", ":", (0, (5, 1, 1, 1)))[(k - 1) % 4],
                  zorder=1)
        if rpm.size and rpm[-1] > 0:
            end = min(rpm[-1], 60.0 * data.frequency_limit_hz / k)
            axes.annotate(f"{k}x", (end, k * end / 60.0), textcoords="offset points", xytext=(-22, -12),
                          fontsize="small")
    for curve in data.curves:
        axes.plot(curve.speeds * RPM_PER_RAD_S, curve.frequencies_hz, color="0.6", lw=0.6, zorder=1)
    points = [(c.speeds * RPM_PER_RAD_S, c.frequencies_hz, c.log_decrements, c.forward, c.unstable)
              for c in data.curves]
    if points:
        x, y, d, forward, unstable = (np.concatenate(column) for column in zip(*points))
    else:
        x = y = d = np.zeros(0)
        forward = unstable = np.zeros(0, dtype=bool)
    shown = np.nan_to_num(d, nan=DECREMENT_BOUNDARIES[-1] + 1.0)  # a non-whirling root: no decrement, drawn damped
    artist = None
    for mask, marker, label in ((forward & ~unstable, "o", "forward whirl"), (~forward & ~unstable, "v", "backward whirl")):
        artist = axes.scatter(x[mask], y[mask], c=shown[mask], cmap=colours, norm=norm, marker=marker, s=15,
                              edgecolors="0.3", linewidths=0.3, label=label, zorder=3)
    axes.scatter(x[unstable], y[unstable], c=shown[unstable], cmap=colours, norm=norm, marker="o", s=46,
                 edgecolors="black", linewidths=1.1, label="unstable root", zorder=5)
    critical = data.critical_speeds
    axes.scatter([c.speed_rpm for c in critical], [c.frequency_hz for c in critical], marker="D", s=30,
                 facecolors=["white" if c.whirl == "forward" else "0.75" for c in critical], edgecolors="black",
                 linewidths=0.9, label=f"critical speed ({', '.join(f'{k}x' for k in data.orders)})", zorder=6)
    span = float(rpm[-1] - rpm[0]) if rpm.size > 1 else 1.0
    labelled: list[tuple[float, float]] = []
    for c in critical:  # forward meetings labelled, at most 12, none on top of another
        if c.whirl != "forward" or c.event == "unlocks" or len(labelled) >= 12:
            continue
        if any(abs(c.speed_rpm - x0) < 0.04 * span and abs(c.frequency_hz - y0) < 0.04 * data.frequency_limit_hz
               for x0, y0 in labelled):
            continue
        labelled.append((c.speed_rpm, c.frequency_hz))
        axes.annotate(f"{c.speed_rpm:.0f}", (c.speed_rpm, c.frequency_hz), textcoords="offset points",
                      xytext=(4, -10), fontsize="x-small", zorder=7)
    if artist is not None:
        bar = figure.colorbar(artist, ax=axes, extend="both", ticks=DECREMENT_BOUNDARIES, fraction=0.05, pad=0.02)
        bar.set_label("log decrement [-] (< 0 unstable; API 617 minimum 0.1)")
    if rpm.size:
        axes.set_xlim(rpm[0], rpm[-1] if rpm[-1] > rpm[0] else rpm[0] + 1.0)
    axes.set_ylim(0.0, data.frequency_limit_hz)
    axes.set_xlabel("running speed [rpm]")
    axes.set_ylabel("whirl frequency, fixed frame [Hz]")
    axes.text(0.99, 0.01, f"every mode below {data.frequency_limit_hz:.4g} Hz is shown at every speed",
              transform=axes.transAxes, ha="right", va="bottom", fontsize="x-small", color="0.3")
    axes.set_title(title or "Campbell diagram", fontsize="medium")
    axes.legend(loc="upper left", fontsize="x-small")
    axes.grid(True, alpha=0.3)
    return figure


def campbell_png(data: Any, title: str = "", fmt: str = "png") -> bytes:
    """PNG bytes of :func:`campbell_figure`."""
    return figure_bytes(campbell_figure(data, title), fmt)


def log_decrement_figure(data: Any, title: str = "") -> Figure:
    """Log decrement of every mode against speed, with the 0 and API 617 (0.1) lines.

    Parameters
    ----------
    data : CampbellData
        From :func:`~asymrotor_cli.analyses.campbell.campbell_data`.
    title : str
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
        Its axes' first lines are the modes' curves, in the order of
        ``data.curves`` (x in rpm, y the log decrement, NaN where undefined).
    """
    figure, axes = _figure()
    _shade(axes, data)
    finite = []
    for k, curve in enumerate(data.curves):
        style, marker = _STYLES[k % len(_STYLES)], _MARKERS[(k // len(_STYLES)) % len(_MARKERS)]
        axes.plot(curve.speeds * RPM_PER_RAD_S, curve.log_decrements, ls=style, marker=marker, ms=3, lw=1.2,
                  label=f"mode {curve.mode}", zorder=3)
        finite.append(curve.log_decrements[np.isfinite(curve.log_decrements)])
    axes.axhline(0.0, color="black", lw=1.0, zorder=2)
    axes.axhline(API_617_MINIMUM, color="tab:red", lw=1.0, ls="--", label="API 617 minimum 0.1", zorder=2)
    values = np.concatenate(finite) if finite else np.zeros(0)
    low = min(float(values.min(initial=0.0)), 0.0)
    axes.set_ylim(low - 0.1 * max(abs(low), 0.5), min(max(float(values.max(initial=1.0)), 0.5), 3.0) * 1.05)
    rpm = np.asarray(data.speeds) * RPM_PER_RAD_S
    if rpm.size:
        axes.set_xlim(rpm[0], rpm[-1] if rpm[-1] > rpm[0] else rpm[0] + 1.0)
    axes.set_xlabel("running speed [rpm]")
    axes.set_ylabel("log decrement [-] (clipped at 3)")
    axes.set_title(title or f"Log decrement of the modes below {data.frequency_limit_hz:.4g} Hz", fontsize="medium")
    axes.legend(loc="best", fontsize="x-small", ncols=2 if len(data.curves) > 6 else 1)
    axes.grid(True, alpha=0.3)
    return figure


def log_decrement_png(data: Any, title: str = "", fmt: str = "png") -> bytes:
    """PNG bytes of :func:`log_decrement_figure`."""
    return figure_bytes(log_decrement_figure(data, title), fmt)
