"""PNG plots of forced responses: 1x amplitude, 2x gravity response and orbits.

Each function takes results of :mod:`asymrotor_cli.analyses.response` and returns the
PNG file's bytes for :func:`asymrotor_cli.outputs.atomic_files.write_files`.  Figures are
:class:`matplotlib.figure.Figure` objects on the Agg canvas (no pyplot, no
global state, no display); matplotlib is imported only when a plot is made,
and PNGs carry no software metadata, so the same result gives the same bytes.

Speeds are plotted in rpm and displacements in micrometres.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

__all__ = ["amplitude_figure", "amplitude_png", "twice_figure", "twice_png", "orbit_figure", "orbit_png"]

_SIZE = (7.0, 4.5)
_MICRO = 1e6  # m -> um
_UNSTABLE_COLOUR = "tab:red"
_MAX_ORBIT_PANELS = 6
_STYLES = ("-", "--", "-.", ":")
_MARKERS = ("o", "s", "^", "v", "D", "P")


def _figure(size: tuple[float, float] = _SIZE) -> Any:
    from asymrotor_cli.outputs.figure_files import new_figure  # matplotlib on first use

    return new_figure(size)


def _file(figure: Any, fmt: str) -> bytes:
    """The figure's file bytes (matplotlib is imported here, on first use)."""
    from asymrotor_cli.outputs.figure_files import figure_bytes

    return figure_bytes(figure, fmt)


def _shade_unstable(axes: Any, ranges: Sequence[Any]) -> None:
    for k, speed_range in enumerate(ranges):
        axes.axvspan(speed_range.start_rpm, speed_range.end_rpm, color=_UNSTABLE_COLOUR, alpha=0.15,
                     label="no steady state (unstable)" if k == 0 else None)


def _finite_micro(values: np.ndarray) -> np.ndarray:
    """Metres to micrometres, with infinite values hidden (NaN)."""
    shown = np.asarray(values, dtype=float) * _MICRO
    return np.where(np.isfinite(shown), shown, np.nan)


def _speed_plot(result: Any, amplitudes: np.ndarray, ylabel: str, title: str) -> tuple[Any, Any]:
    figure = _figure()
    axes = figure.add_subplot()
    rpm = result.speeds_rpm
    for j, name in enumerate(result.station_names):  # colour, line style and marker per station
        axes.plot(rpm, _finite_micro(amplitudes[:, j]), lw=1.5, label=name, ls=_STYLES[j % len(_STYLES)],
                  marker=_MARKERS[(j // len(_STYLES)) % len(_MARKERS)], ms=2.5, markevery=max(1, rpm.size // 40))
    _shade_unstable(axes, result.unstable_ranges)
    axes.set_xlim(rpm[0], rpm[-1])
    axes.set_ylim(bottom=0.0)
    axes.set_xlabel("running speed [rpm]")
    axes.set_ylabel(ylabel)
    axes.set_title(title)
    axes.grid(True, alpha=0.3)
    if result.station_names or result.unstable_ranges:
        axes.legend(loc="best", fontsize="small")
    return figure, axes


def _measure(result: Any) -> str:
    """What an amplitude is: the radius of a circular whirl, or the semi-major axis of an elliptic one."""
    return "radius" if result.components is None else "semi-major axis"


def amplitude_figure(result: Any, title: str = "") -> Any:
    """Synchronous (1x) unbalance response against speed (the paper's Figs. 7 and 8).

    Parameters
    ----------
    result : ResponseResult
        The response over speed.
    title : str
        Figure title.
    """
    figure, _ = _speed_plot(result, result.synchronous_amplitude, f"1x amplitude ({_measure(result)}) [µm]",
                            title or "Unbalance response, synchronous (1x)")
    return figure


def twice_figure(result: Any, title: str = "") -> Any:
    """Twice-per-revolution (2x) gravity response against speed (the paper's Fig. 9 discussion).

    A second axis gives the response frequency, twice the running speed.

    Parameters
    ----------
    result : ResponseResult
        The response over speed.
    title : str
        Figure title.
    """
    figure, axes = _speed_plot(result, result.twice_amplitude, f"2x amplitude ({_measure(result)}) [µm]",
                               title or "Gravity response, twice per revolution (2x)")
    top = axes.secondary_xaxis("top", functions=(lambda rpm: rpm / 30.0, lambda hz: hz * 30.0))
    top.set_xlabel("2x response frequency [Hz]")
    return figure


def orbit_figure(point: Any, stations: Sequence[int], names: Sequence[str], title: str = "",
              points: int = 720) -> Any:
    """Fixed-frame orbits over one revolution: sag + 1x + 2x (the paper's Fig. 9(a)).

    One panel per station (at most six), x to the right and y up, equal
    scales.  The dot marks ``Omega t = 0`` (rotor axis xi along x, a
    keyphasor), the cross the static sag about which the rotor whirls.

    Parameters
    ----------
    point : StationResponse
        The response at the orbit speed.
    stations : sequence of int
        Station indices to draw.
    names : sequence of str
        Their names.
    title : str
        Figure title.
    points : int
        Samples over the revolution.
    """
    from asymrotor_cli.analyses.response import orbit

    shown = list(zip(stations, names))[:_MAX_ORBIT_PANELS]
    columns = min(3, max(len(shown), 1))
    rows = max(1, math.ceil(len(shown) / columns))
    figure = _figure((3.2 * columns + 0.6, 3.2 * rows + 0.8))
    for panel, (station, name) in enumerate(shown, start=1):
        axes = figure.add_subplot(rows, columns, panel)
        path = orbit(point, station, points) * _MICRO
        sag = point.sag[station] * _MICRO
        axes.plot(path.real, path.imag, lw=1.2, color="tab:blue")
        axes.plot(path.real[0], path.imag[0], "o", color="tab:blue", ms=4)
        axes.plot(sag.real, sag.imag, "+", color="black", ms=8)
        axes.set_aspect("equal", adjustable="datalim")
        axes.set_title(name, fontsize="medium")
        axes.set_xlabel("x [µm]")
        axes.set_ylabel("y [µm]")
        axes.grid(True, alpha=0.3)
    rpm = point.speed * 30.0 / math.pi
    figure.suptitle(title or f"Orbits at {rpm:.6g} rpm (sag + 1x + 2x; dot: Ωt = 0)")
    return figure


def amplitude_png(result: Any, title: str = "", fmt: str = "png") -> bytes:
    """The file bytes (format ``fmt``) of :func:`amplitude_figure`."""
    return _file(amplitude_figure(result, title), fmt)


def twice_png(result: Any, title: str = "", fmt: str = "png") -> bytes:
    """The file bytes (format ``fmt``) of :func:`twice_figure`."""
    return _file(twice_figure(result, title), fmt)


def orbit_png(point: Any, stations: Sequence[int], names: Sequence[str], title: str = "",
              points: int = 720, fmt: str = "png") -> bytes:
    """The file bytes (format ``fmt``) of :func:`orbit_figure`."""
    return _file(orbit_figure(point, stations, names, title, points), fmt)
