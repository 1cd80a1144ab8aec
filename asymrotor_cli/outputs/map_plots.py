"""The stability map: peak real part over the speed range on a grid of two parameters.

:func:`stability_map_figure` builds the figure (the tests read its data
back); :func:`stability_map_png` gives PNG bytes without metadata.  A heat map
of the peak real part (red: unstable, blue: stable, centred on zero), the
stability boundary (its zero contour) as a thick black line, the API 617
log-decrement minimum 0.1 as a dashed contour, and the grid points marked
(crosses where unstable, circles where undecided).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from asymrotor_cli.outputs.figure_files import figure_bytes, new_figure
from asymrotor_cli.outputs.plot_setup import prepare

prepare()  # before matplotlib is imported: its configuration folder

from matplotlib.colors import TwoSlopeNorm  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

__all__ = ["stability_map_figure", "stability_map_png"]


def _label(paths: tuple[str, ...], unit: str) -> str:
    shown = paths[0] if len(paths) == 1 else f"{paths[0]} (+{len(paths) - 1} more, moved together)"
    return f"{shown} [{unit}]"


def stability_map_figure(result: Any, x_unit: tuple[str, float] = ("SI", 1.0), y_unit: tuple[str, float] = ("SI", 1.0),
                         title: str = "") -> Figure:
    """Heat map of the peak real part with the stability boundary.

    Parameters
    ----------
    result : StabilityMapResult
        From :func:`~asymrotor_cli.analyses.stability_map.stability_map`.
    x_unit, y_unit : tuple of (str, float)
        Unit to plot each axis in and the SI value of one of it.
    title : str
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
        Its first axes hold the mesh (``collections[0]``, values the peak
        real parts row by row) and the boundary contour at level 0.
    """
    figure = new_figure((7.0, 5.0))
    axes = figure.add_subplot()
    x = np.asarray(result.x_values) / x_unit[1]
    y = np.asarray(result.y_values) / y_unit[1]
    peaks = np.asarray(result.peak_reals, dtype=float)
    finite = np.abs(peaks[np.isfinite(peaks)])
    bound = float(finite.max()) if finite.size and finite.max() > 0 else 1.0
    mesh = axes.pcolormesh(x, y, peaks, shading="nearest", cmap="RdBu_r", norm=TwoSlopeNorm(0.0, -bound, bound))
    figure.colorbar(mesh, ax=axes, label="peak real part over the speed range [1/s] (> 0: unstable)")
    handles = []
    if np.nanmin(peaks) < 0 < np.nanmax(peaks):
        axes.contour(x, y, peaks, levels=[0.0], colors="black", linewidths=2.0)
        handles.append(Line2D([], [], color="black", lw=2.0, label="stability boundary"))
    decrements = np.asarray(result.least_log_decrements, dtype=float)
    if np.all(np.isfinite(decrements)) and decrements.min() < 0.1 < decrements.max():
        axes.contour(x, y, decrements, levels=[0.1], colors="0.2", linewidths=1.0, linestyles="--")
        handles.append(Line2D([], [], color="0.2", lw=1.0, ls="--", label="least log decrement 0.1 (API 617)"))
    grid_x, grid_y = np.meshgrid(x, y)
    stable = np.asarray(result.stable, dtype=object)
    unstable = np.array([[s is False for s in row] for row in stable], dtype=bool)
    undecided = np.array([[s is None for s in row] for row in stable], dtype=bool)
    axes.plot(grid_x[unstable], grid_y[unstable], "x", color="black", ms=4, ls="none")
    handles.append(Line2D([], [], marker="x", color="black", ls="none", label="unstable point"))
    if undecided.any():
        axes.plot(grid_x[undecided], grid_y[undecided], "o", mfc="none", color="black", ms=6, ls="none")
        handles.append(Line2D([], [], marker="o", mfc="none", color="black", ls="none", label="undecided point"))
    axes.set_xlabel(_label(result.x_paths, x_unit[0]))
    axes.set_ylabel(_label(result.y_paths, y_unit[0]))
    axes.set_title(title or "Stability map", fontsize="medium")
    figure.legend(handles=handles, loc="outside lower center", ncols=len(handles), fontsize="x-small")
    return figure


def stability_map_png(result: Any, x_unit: tuple[str, float] = ("SI", 1.0), y_unit: tuple[str, float] = ("SI", 1.0),
                      title: str = "", fmt: str = "png") -> bytes:
    """PNG bytes of :func:`stability_map_figure`."""
    return figure_bytes(stability_map_figure(result, x_unit, y_unit, title), fmt)
