"""PNG plots of sweeps' real parts, thresholds and scans (the Campbell diagram: campbell_plots).

Each function takes a result object from :mod:`asymrotor_cli.analyses` and
returns the PNG file's bytes, for :func:`asymrotor_cli.outputs.atomic_files.write_files` to
write atomically.  Figures are built as :class:`matplotlib.figure.Figure`
objects on the Agg canvas: no pyplot, no global state, no display needed.
PNGs carry no timestamp or software metadata, so the same result gives the
same bytes.

Speeds are plotted in rpm, real parts in 1/s, whirl frequencies in Hz and
diameters in cm (as in the paper's figures).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from asymrotor_cli.outputs.figure_files import figure_bytes, new_figure
from asymrotor_cli.outputs.plot_setup import prepare

prepare()  # before matplotlib is imported: its configuration folder

from matplotlib.figure import Figure  # noqa: E402
from matplotlib.ticker import FixedLocator, MaxNLocator, ScalarFormatter  # noqa: E402

__all__ = [
    "real_part_figure",
    "real_part_png",
    "diameter_peak_figure",
    "diameter_peak_png",
    "diameter_family_figure",
    "diameter_family_png",
    "parameter_figure",
    "parameter_png",
]

RPM_PER_RAD_S = 30.0 / math.pi
_SIZE = (7.0, 4.5)
_UNSTABLE_COLOUR = "tab:red"


def _new_figure() -> tuple[Figure, Any]:
    figure = new_figure(_SIZE)
    return figure, figure.add_subplot()


def _shade_ranges(axes: Any, ranges: Sequence[Any], label: str = "unstable") -> None:
    for k, speed_range in enumerate(ranges):
        axes.axvspan(
            speed_range.start_rpm,
            speed_range.end_rpm,
            color=_UNSTABLE_COLOUR,
            alpha=0.15,
            label=label if k == 0 else None,
        )


def _focus_limits(curve: np.ndarray) -> tuple[float, float] | None:
    """y limits that show a curve fully with a margin, or None to autoscale."""
    finite = curve[np.isfinite(curve)]
    if finite.size == 0:
        return None
    lo, hi = float(finite.min()), float(finite.max())
    span = hi - lo
    if span == 0.0:
        span = max(abs(hi), 1.0)
    return min(lo - 0.5 * span, -0.1 * span), max(hi + 0.5 * span, 0.1 * span)


_STYLES = ("-", "--", "-.", ":")
_MARKERS = ("o", "s", "^", "v", "D", "P", "X", "*")


def real_part_figure(sweep: Any, unstable_ranges: Sequence[Any] | None = None, title: str = "",
                     peak: tuple[float, float] | None = None) -> Figure:
    """Real part of every mode's root against speed, the largest on top, unstable ranges shaded (Fig. 5).

    The y axis is linear around zero, out to 1.5 times the largest |real part|
    of the top curve, and logarithmic beyond (``symlog``), so that no mode is
    clipped however damped while the sign change stays readable.  Each mode
    has its own colour, line style and marker.

    Parameters
    ----------
    sweep : SweepResult
        Tracked roots over speed.
    unstable_ranges : sequence of SpeedRange or None
        Ranges to shade; None takes ``sweep.unstable_ranges``.
    title : str
        Figure title.
    peak : tuple of float or None
        ``(speed [rad/s], real part [1/s])`` of the peak to mark (a threshold's
        refined peak); None marks the largest value the sweep searched.

    Returns
    -------
    matplotlib.figure.Figure
        Its axes' lines: one per mode (by mode number), then the largest real
        part, then the peak marker.
    """
    figure, axes = _new_figure()
    rpm = sweep.speeds_rpm
    curves = sorted(_mode_curves(sweep).items())
    for k, (mode, points) in enumerate(curves):
        axes.plot(points[0], points[1], lw=1.0, alpha=0.75, ls=_STYLES[k % len(_STYLES)],
                  marker=_MARKERS[(k // len(_STYLES)) % len(_MARKERS)], ms=2.5, color=f"C{k % 10}",
                  label=f"mode {mode}" if len(curves) <= 12 else None)
    speeds, max_real = _sweep_curve(sweep)
    axes.plot(speeds * RPM_PER_RAD_S, max_real, lw=2.2, color="black", label="largest real part", zorder=4)
    if peak is None and np.isfinite(max_real).any():
        k = int(np.nanargmax(np.where(np.isfinite(max_real), max_real, np.nan)))
        peak = (float(speeds[k]), float(max_real[k]))
    if peak is not None and math.isfinite(peak[1]):
        axes.plot([peak[0] * RPM_PER_RAD_S], [peak[1]], marker="*", ms=13, color="tab:red", mec="black", ls="none",
                  label=f"peak {peak[1]:.4g} 1/s at {peak[0] * RPM_PER_RAD_S:.6g} rpm", zorder=5)
    _shade_ranges(axes, sweep.unstable_ranges if unstable_ranges is None else unstable_ranges)
    axes.axhline(0.0, color="black", lw=0.8)
    finite_top = np.abs(max_real[np.isfinite(max_real)])
    every = np.array([v for _, (_, ys) in curves for v in ys] + list(max_real), dtype=float)
    every = every[np.isfinite(every)]
    if every.size:
        linear = max(1.5 * float(finite_top.max(initial=0.0)), 1e-3)
        axes.set_yscale("symlog", linthresh=linear, linscale=2.0)
        low, high = min(float(every.min()) * 1.3, -linear), max(float(every.max()) * 1.3, linear)
        axes.set_ylim(low, high)
        axes.yaxis.set_major_locator(FixedLocator(_symlog_ticks(low, high, linear)))
        axes.yaxis.set_major_formatter(ScalarFormatter())
    axes.set_xlim(rpm[0], rpm[-1] if rpm[-1] > rpm[0] else rpm[0] + 1.0)
    axes.set_xlabel("running speed [rpm]")
    axes.set_ylabel("real part of root λ [1/s] (linear near 0, log beyond)")
    axes.set_title(title or "Real part of the roots (positive: unstable)")
    axes.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize="x-small")
    axes.grid(True, alpha=0.3)
    return figure


def _symlog_ticks(low: float, high: float, linear: float) -> list[float]:
    """Ticks of a symlog axis: round values inside the linear band, decades beyond it."""
    inside = [float(t) for t in MaxNLocator(6).tick_values(-linear, linear) if -linear <= t <= linear]
    decades = [sign * 10.0**k for sign in (-1.0, 1.0) for k in range(int(math.floor(math.log10(linear))) + 1, 9)
               if low <= sign * 10.0**k <= high and 10.0**k > linear]
    return sorted(set(inside + decades))


def real_part_png(sweep: Any, unstable_ranges: Sequence[Any] | None = None, title: str = "", fmt: str = "png",
                  peak: tuple[float, float] | None = None) -> bytes:
    """The file bytes (format ``fmt``) of :func:`real_part_figure`."""
    return figure_bytes(real_part_figure(sweep, unstable_ranges, title, peak), fmt)


def _sweep_curve(sweep: Any) -> tuple[np.ndarray, np.ndarray]:
    """Largest real part against speed [rad/s, 1/s] on every speed searched."""
    if sweep.sample_speeds:
        return np.asarray(sweep.sample_speeds), np.asarray(sweep.sample_max_real)
    return np.asarray(sweep.speeds), sweep.max_real


def _mode_curves(sweep: Any) -> dict[int, tuple[list[float], list[float]]]:
    curves: dict[int, tuple[list[float], list[float]]] = {}
    for speed, mode, root in sweep.mode_rows():
        x, y = curves.setdefault(mode, ([], []))
        x.append(speed * RPM_PER_RAD_S)
        y.append(root.real_per_s)
    return curves


def diameter_peak_figure(scan: Any, title: str = "") -> Figure:
    """Peak real part against major diameter (the paper's Fig. 6).

    Parameters
    ----------
    scan : DiameterScanResult
        The diameter scan.
    title : str
        Figure title.
    """
    figure, axes = _new_figure()
    order = np.argsort(scan.diameters)
    axes.plot(scan.diameters[order] * 100.0, scan.peak_reals[order], "o-", color="tab:blue",
              label="peak real part over the speed range")
    axes.axhline(0.0, color="black", lw=0.8)
    for k, diameter in enumerate(scan.crossings):
        axes.axvline(diameter * 100.0, color=_UNSTABLE_COLOUR, ls="--", lw=1.0,
                     label=f"stabilising D = {diameter * 100:.4g} cm" if k == 0 else None)
    axes.set_xlabel("major diameter D [cm]")
    axes.set_ylabel("peak real part λ [1/s]")
    axes.set_title(title or "Peak real part of the least stable root vs major diameter")
    axes.legend(loc="best", fontsize="small")
    axes.grid(True, alpha=0.3)
    return figure


def diameter_family_figure(scan: Any, title: str = "") -> Figure:
    """Largest real part against speed, one curve per diameter (the paper's Fig. 5).

    Parameters
    ----------
    scan : DiameterScanResult
        The diameter scan.
    title : str
        Figure title.
    """
    figure, axes = _new_figure()
    colours = _colour_ramp(len(scan.points))
    curves = []
    for k, (point, colour) in enumerate(zip(scan.points, colours)):
        speeds, max_real = _finest_curve(point.threshold)
        axes.plot(speeds * RPM_PER_RAD_S, max_real, color=colour, lw=1.2, ls=_STYLES[k % len(_STYLES)],
                  label=f"D = {point.major_diameter * 100:.4g} cm")
        curves.append(max_real)
    axes.axhline(0.0, color="black", lw=0.8)
    if curves:
        limits = _focus_limits(np.concatenate(curves))
        if limits is not None:
            axes.set_ylim(*limits)
    axes.set_xlabel("running speed [rpm]")
    axes.set_ylabel("largest real part λ [1/s]")
    axes.set_title(title or "Largest real part vs speed for each major diameter")
    if len(scan.points) <= 12:
        axes.legend(loc="best", fontsize="small")
    elif scan.points:
        axes.legend(handles=[axes.lines[0], axes.lines[len(scan.points) - 1]], fontsize="small")
    axes.grid(True, alpha=0.3)
    return figure


def _finest_curve(result: Any) -> tuple[np.ndarray, np.ndarray]:
    """Largest real part against speed [rad/s, 1/s], on every speed searched."""
    if result.sample_speeds:
        return np.asarray(result.sample_speeds), np.asarray(result.sample_max_real)
    return np.asarray(result.sweep.speeds), result.sweep.max_real


def _colour_ramp(count: int) -> list[Any]:
    from matplotlib import colormaps

    ramp = colormaps["viridis"]
    return [ramp(x) for x in np.linspace(0.0, 0.9, max(count, 1))][:count]


def parameter_figure(result: Any, unit: str = "", scale: float = 1.0, title: str = "") -> Figure:
    """Peak real part over the speed range against a parameter (the paper's Fig. 10).

    Parameters
    ----------
    result : ParameterThresholdResult
        The parameter curve.
    unit : str
        Unit to plot the parameter in ("" for SI).
    scale : float
        SI value of one ``unit``.
    title : str
        Figure title.
    """
    figure, axes = _new_figure()
    values = np.asarray(result.values) / scale
    axes.plot(values, result.peak_reals, "o-", color="tab:blue", label="peak real part over the speed range")
    axes.axhline(0.0, color="black", lw=0.8)
    for k, crossing in enumerate(result.crossings):
        axes.axvline(crossing / scale, color=_UNSTABLE_COLOUR, ls="--", lw=1.0,
                     label=f"threshold {crossing / scale:.4g} {unit}".rstrip() if k == 0 else None)
    axes.set_xlabel(f"{result.path} [{unit or 'SI'}]")
    axes.set_ylabel("peak real part λ [1/s]")
    axes.set_title(title or "Stability threshold of a parameter")
    axes.legend(loc="best", fontsize="small")
    axes.grid(True, alpha=0.3)
    return figure


def diameter_peak_png(scan: Any, title: str = "", fmt: str = "png") -> bytes:
    """The file bytes (format ``fmt``) of :func:`diameter_peak_figure`."""
    return figure_bytes(diameter_peak_figure(scan, title), fmt)


def diameter_family_png(scan: Any, title: str = "", fmt: str = "png") -> bytes:
    """The file bytes (format ``fmt``) of :func:`diameter_family_figure`."""
    return figure_bytes(diameter_family_figure(scan, title), fmt)


def parameter_png(result: Any, unit: str = "", scale: float = 1.0, title: str = "", fmt: str = "png") -> bytes:
    """The file bytes (format ``fmt``) of :func:`parameter_figure`."""
    return figure_bytes(parameter_figure(result, unit, scale, title), fmt)
