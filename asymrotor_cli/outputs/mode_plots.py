"""Mode-shape plots: the deflected shaft in both rotor-fixed planes over the rotor's outline.

:func:`mode_shape_figure` builds the figure (the tests read its data back);
:func:`mode_shape_png` gives its PNG bytes.  The upper axes show, for each
plane, the shape at the instant the reference component peaks
(``Re(xi*)``, ``Re(eta*)``) as lines with markers and the amplitude envelope
``+-|xi*|``, ``+-|eta*|`` shaded; the lower axes the shaft's outline to scale
in diameter (each field drawn at the diameter of a round shaft of the same
larger second moment), disks where a station's inertia is that of a disk
wider than the shaft, and the bearings as triangles under their stations.
"""

from __future__ import annotations

import io
import math
from typing import Any

import numpy as np

from asymrotor_cli.outputs.plot_setup import prepare

prepare()  # before matplotlib is imported: its configuration folder

from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

__all__ = [
    "mode_shape_figure",
    "mode_shape_png",
    "outline_diameters",
    "disk_diameters",
]

RPM_PER_RAD_S = 30.0 / math.pi
#: A station is drawn as a disk when the diameter of the thin disk of its mass
#: and polar inertia, sqrt(8 Jp / m), exceeds the shaft beside it by this factor.
DISK_FACTOR = 1.2
_PLANES = (("xi plane", "tab:blue", "-", "o"), ("eta plane", "tab:orange", "--", "s"))


def outline_diameters(model: Any) -> np.ndarray:
    """Diameter drawn for each field: the round shaft of its larger second moment, shape (N-1,) [m]."""
    return np.array([(64.0 * max(f.second_moment_xi, f.second_moment_eta) / math.pi) ** 0.25 for f in model.fields])


def disk_diameters(model: Any) -> np.ndarray:
    """Diameter of the disk drawn at each station, 0 where none is drawn, shape (N,) [m].

    ``sqrt(8 Jp / m)``, the thin disk of the station's mass and polar
    inertia, where it is wider than :data:`DISK_FACTOR` times the shaft
    beside the station (a station of lumped shaft mass alone has about the
    shaft's own diameter).
    """
    shaft = outline_diameters(model)
    drawn = np.zeros(model.station_count)
    for i, station in enumerate(model.stations):
        if station.mass <= 0 or station.polar_inertia <= 0:
            continue
        beside = [shaft[j] for j in (i - 1, i) if 0 <= j < shaft.size]
        diameter = math.sqrt(8.0 * station.polar_inertia / station.mass)
        if beside and diameter > DISK_FACTOR * max(beside):
            drawn[i] = diameter
    return drawn


def _draw_outline(axes: Any, model: Any, z: np.ndarray) -> None:
    shaft = outline_diameters(model)
    if shaft.size:
        radius = np.append(shaft, shaft[-1]) / 2  # field i spans z[i]..z[i+1]
        axes.fill_between(z, -radius, radius, step="post", facecolor="0.82", edgecolor="0.4", lw=0.7)
    disks = disk_diameters(model)
    length = float(z[-1] - z[0]) or 1.0
    for i in np.flatnonzero(disks):
        width = 0.015 * length
        axes.add_patch(Rectangle((z[i] - width / 2, -disks[i] / 2), width, disks[i], facecolor="0.35",
                                 edgecolor="0.2", lw=0.6))
    tallest = max(float(shaft.max(initial=0.0)), float(disks.max(initial=0.0))) or 0.01 * length
    for support in model.supports:
        i = support.station_index
        below = -max(shaft[max(i - 1, 0)], shaft[min(i, shaft.size - 1)]) / 2 if shaft.size else 0.0
        axes.plot([z[i]], [below - 0.08 * tallest], marker="^", ms=9, color="tab:green", ls="none")
    axes.set_xlim(z[0] - 0.02 * length, z[-1] + 0.02 * length)
    axes.set_ylim(-0.75 * tallest, 0.6 * tallest)
    axes.set_yticks([])
    axes.set_xlabel("axial position z [m]")


def mode_shape_figure(result: Any, index: int, title: str = "") -> Figure:
    """The figure of one mode of a :class:`~asymrotor_cli.analyses.mode_shapes.ModeShapeResult`.

    Parameters
    ----------
    result : ModeShapeResult
        The modes at one speed.
    index : int
        Which mode (0: the least stable).
    title : str
        Prefix of the title (the rotor's name); the mode's number, speed,
        frequency, whirl and log decrement follow.

    Returns
    -------
    matplotlib.figure.Figure
        Its first axes' first two lines are ``Re(xi*)`` and ``Re(eta*)``
        against z [m].
    """
    mode = result.modes[index]
    root = mode.root
    z = result.axial_positions
    figure = Figure(figsize=(7.0, 5.0), dpi=120, layout="constrained")
    FigureCanvasAgg(figure)
    shape_axes, outline_axes = figure.subplots(2, 1, sharex=True, height_ratios=(3, 1))
    for plane, (label, colour, style, marker) in enumerate(_PLANES):
        values = mode.translations[:, plane]
        shape_axes.plot(z, values.real, color=colour, ls=style, marker=marker, ms=3.5, lw=1.5,
                        label=f"{label}, Re (at the reference's peak)")
    for plane, (label, colour, _, _) in enumerate(_PLANES):
        envelope = mode.amplitudes[:, plane]
        shape_axes.fill_between(z, -envelope, envelope, color=colour, alpha=0.12, lw=0,
                                label=f"{label}, amplitude envelope")
    for support in result.model.supports:
        shape_axes.axvline(z[support.station_index], color="tab:green", lw=0.8, alpha=0.6)
    shape_axes.axhline(0.0, color="0.5", lw=0.6)
    shape_axes.set_ylim(-1.1, 1.1)
    shape_axes.set_ylabel("normalised deflection [-]")
    shape_axes.grid(True, alpha=0.3)
    shape_axes.legend(loc="best", fontsize="x-small")
    decrement = root.log_decrement
    decrement_text = f"{decrement:.3g}" if math.isfinite(decrement) else ("inf" if decrement > 0 else "-inf")
    shape_axes.set_title(
        f"{title}mode {index + 1} at {result.speed * RPM_PER_RAD_S:.6g} rpm: {root.whirl_frequency_hz:.5g} Hz, "
        f"{root.whirl} whirl ({root.forward_fraction:.0%} forward), log dec {decrement_text}",
        fontsize="medium",
    )
    _draw_outline(outline_axes, result.model, z)
    return figure


def mode_shape_png(result: Any, index: int, title: str = "") -> bytes:
    """PNG bytes of :func:`mode_shape_figure` (no timestamp or software metadata)."""
    buffer = io.BytesIO()
    mode_shape_figure(result, index, title).savefig(buffer, format="png", metadata={"Software": None})
    return buffer.getvalue()
