"""The undamped critical-speed map: critical speeds against support stiffness (log axis).

:func:`critical_map_figure` builds the figure (the tests read its data back);
:func:`critical_map_png` gives PNG bytes without metadata.  One line per
rank of critical speed (1st, 2nd, ...), the supports' own stiffness as
vertical lines, the operating range shaded when given.
"""

from __future__ import annotations

import math
from typing import Any

from asymrotor_cli.outputs.figure_files import figure_bytes, new_figure
from asymrotor_cli.outputs.plot_setup import prepare

prepare()  # before matplotlib is imported: its configuration folder

from matplotlib.figure import Figure  # noqa: E402

__all__ = ["critical_map_figure", "critical_map_png"]

RPM_PER_RAD_S = 30.0 / math.pi
_STYLES = ("-", "--", "-.", ":")


def critical_map_figure(result: Any, operating_range: tuple[float, float] | None = None, title: str = "") -> Figure:
    """Undamped critical speeds [rpm] against the supports' direct stiffness [N/m].

    Parameters
    ----------
    result : CriticalSpeedMap
        From :func:`~asymrotor_cli.analyses.undamped_criticals.critical_speed_map`.
    operating_range : tuple of float or None
        ``(N_min, N_max)`` [rad/s], shaded.
    title : str
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
        Its axes' first lines are the ranks' curves (x stiffness, y rpm).
    """
    figure = new_figure((7.0, 4.8))
    axes = figure.add_subplot()
    for rank in range(result.speeds.shape[1]):
        axes.plot(result.stiffnesses, result.speeds[:, rank] * RPM_PER_RAD_S, color="tab:blue",
                  ls=_STYLES[rank % len(_STYLES)], lw=1.5, marker="o", ms=2.5, label=f"critical speed {rank + 1}")
    for k, stiffness in enumerate(sorted({value for _, value in result.bundled if value > 0})):
        names = ", ".join(name for name, value in result.bundled if value == stiffness)
        axes.axvline(stiffness, color="tab:green", lw=1.2, label=f"supports' stiffness ({names})" if k < 3 else None)
    if operating_range is not None:
        axes.axhspan(operating_range[0] * RPM_PER_RAD_S, operating_range[1] * RPM_PER_RAD_S, color="tab:orange",
                     alpha=0.18, lw=0, label="operating range")
    axes.set_xscale("log")
    axes.set_xlim(result.stiffnesses[0], result.stiffnesses[-1])
    axes.set_ylim(0.0, result.top_speed * RPM_PER_RAD_S)
    axes.set_xlabel("support direct stiffness [N/m] (every support)")
    axes.set_ylabel("undamped critical speed [rpm]")
    axes.set_title(title or "Undamped critical-speed map", fontsize="medium")
    axes.grid(True, which="both", alpha=0.3)
    axes.legend(loc="upper left", fontsize="x-small", ncols=2 if result.speeds.shape[1] > 6 else 1)
    return figure


def critical_map_png(result: Any, operating_range: tuple[float, float] | None = None, title: str = "", fmt: str = "png") -> bytes:
    """PNG bytes of :func:`critical_map_figure`."""
    return figure_bytes(critical_map_figure(result, operating_range, title), fmt)

