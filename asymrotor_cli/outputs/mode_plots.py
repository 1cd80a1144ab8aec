"""Mode-shape plots: the deflected shaft in both rotor-fixed planes over the rotor's outline.

:func:`mode_shape_figure` builds the figure (the tests read its data back);
:func:`mode_shape_png` gives its PNG bytes.  The upper axes show, for each
plane, the shape at the instant the reference component peaks
(``Re(xi*)``, ``Re(eta*)``) as lines with markers and the amplitude envelope
``+-|xi*|``, ``+-|eta*|`` shaded; the lower axes the rotor
(:func:`~asymrotor_cli.outputs.rotor_drawing.draw_rotor`).
"""

from __future__ import annotations

import math
from typing import Any

from asymrotor_cli.outputs.figure_files import figure_bytes, new_figure
from asymrotor_cli.outputs.plot_setup import prepare

prepare()  # before matplotlib is imported: its configuration folder

from matplotlib.figure import Figure  # noqa: E402

from asymrotor_cli.outputs.rotor_drawing import draw_rotor  # noqa: E402

__all__ = [
    "mode_shape_figure",
    "mode_shape_png",
]

RPM_PER_RAD_S = 30.0 / math.pi
_PLANES = (("xi plane", "tab:blue", "-", "o"), ("eta plane", "tab:orange", "--", "s"))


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
    figure = new_figure((7.0, 5.0))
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
    draw_rotor(outline_axes, result.model)
    outline_axes.set_yticks([])
    outline_axes.set_xlabel("axial position z [m]")
    return figure


def mode_shape_png(result: Any, index: int, title: str = "", fmt: str = "png") -> bytes:
    """PNG bytes of :func:`mode_shape_figure` (no timestamp or software metadata)."""
    return figure_bytes(mode_shape_figure(result, index, title), fmt)
