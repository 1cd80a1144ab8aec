"""A study's figures: the distribution of the threshold, the probability of instability, sensitivities, grid maps."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from asymrotor_cli.analyses.speed_grids import RPM_PER_RAD_S
from asymrotor_cli.analyses.study_statistics import probability_curve
from asymrotor_cli.analyses.study_summary import (
    case_outputs,
    output_columns,
)
from asymrotor_cli.outputs.figure_files import figure_bytes, new_figure
from asymrotor_cli.outputs.study_tables import parameter_columns

__all__ = [
    "CURVE_POINTS",
    "distribution_figure",
    "probability_figure",
    "sensitivity_figure",
    "grid_map_figure",
    "study_figures",
]

#: Speeds at which the probability of instability is drawn.
CURVE_POINTS: int = 400


def _outputs(result: Any) -> list[dict[str, Any]]:
    return [case_outputs(r, result.analysis, result.scan_unit) for r in result.records]


def distribution_figure(result: Any) -> Any:
    """Histogram and empirical CDF of the threshold (or of the parameter crossing), running speeds marked."""
    rows = _outputs(result)
    decided = [row for row, r in zip(rows, result.records) if r["status"] == "ok"]
    threshold = result.analysis.type == "threshold"
    column = "threshold_speed_rpm" if threshold else output_columns(result.analysis, result.scan_unit)[0]
    values = np.sort(np.array([row[column] for row in decided if row[column] is not None], dtype=float))
    label = "threshold speed [rpm]" if threshold else f"stabilising value [{result.scan_unit}]"
    figure = new_figure((10.0, 4.2))
    histogram, cdf = figure.subplots(1, 2)
    if values.size:
        histogram.hist(values, bins=max(5, min(40, int(math.sqrt(values.size)) + 1)), color="#4477aa", edgecolor="white")
        fraction = np.arange(1, values.size + 1) / len(decided)
        cdf.step(values, fraction, where="post", color="#4477aa")
    beyond = len(decided) - values.size
    if threshold:
        for speed in result.analysis.running_speeds:
            for axis in (histogram, cdf):
                axis.axvline(speed * RPM_PER_RAD_S, color="#cc3311", linestyle="--", linewidth=1.2)
            cdf.annotate(f"{speed * RPM_PER_RAD_S:.6g} rpm", (speed * RPM_PER_RAD_S, 0.02), color="#cc3311",
                         rotation=90, ha="right", va="bottom", fontsize=8)
    histogram.set_xlabel(label)
    histogram.set_ylabel("cases")
    cdf.set_xlabel(label)
    cdf.set_ylabel("fraction of cases at or below")
    cdf.set_ylim(0.0, 1.0)
    cdf.grid(True, alpha=0.3)
    what = "stable over the speed range" if threshold else "without a crossing"
    figure.suptitle(f"{result.study.name}: {len(decided)} cases with an answer ({beyond} {what}), "
                    f"{result.summary.failed} failed")
    return figure


def probability_figure(result: Any) -> Any:
    """Probability of instability against speed (threshold) or at the running speeds (peak-real), 95 % intervals."""
    figure = new_figure((8.0, 4.5))
    axis = figure.subplots()
    analysis = result.analysis
    if analysis.type == "threshold" and analysis.grid:
        speeds = np.linspace(analysis.grid[0], analysis.grid[-1], CURVE_POINTS)
        decided = [r["result"]["unstable_ranges_rad_s"] for r in result.records if r["status"] == "ok"]
        estimate, low, high = probability_curve(decided, speeds)
        axis.fill_between(speeds * RPM_PER_RAD_S, low, high, color="#4477aa", alpha=0.25, linewidth=0,
                          label="95 % interval (Wilson)")
        axis.plot(speeds * RPM_PER_RAD_S, estimate, color="#4477aa", label="fraction of cases unstable")
    for speed, found in result.summary.running:
        if found.estimate is None:
            continue
        x = speed * RPM_PER_RAD_S
        axis.errorbar([x], [found.estimate], yerr=[[max(0.0, found.estimate - found.low)], [max(0.0, found.high - found.estimate)]],
                      fmt="o", color="#cc3311", capsize=4)
        axis.annotate(f"{x:.6g} rpm: {found.estimate:.3g}", (x, found.estimate), textcoords="offset points",
                      xytext=(6, 6), fontsize=8, color="#cc3311")
    axis.set_xlabel("running speed [rpm]")
    axis.set_ylabel("fraction of the designs unstable" if result.design.method == "grid" else "probability of instability")
    axis.set_ylim(-0.02, 1.02)
    axis.grid(True, alpha=0.3)
    if axis.get_legend_handles_labels()[0]:
        axis.legend(loc="upper left", fontsize=8)
    axis.set_title(f"{result.study.name}: {result.summary.ok} cases with an answer, {result.summary.failed} failed")
    return figure


def sensitivity_figure(result: Any) -> Any | None:
    """Sobol first-order and total indices with their intervals, or Spearman rank correlations as a tornado."""
    found = result.summary.sensitivities
    if not found:
        return None
    figure = new_figure((5.0 * len(found), 0.6 * len(found[0].names) + 2.2))
    axes = np.atleast_1d(figure.subplots(1, len(found)))
    for axis, each in zip(axes, found):
        positions = np.arange(len(each.names))
        if each.method == "sobol":
            axis.barh(positions - 0.2, each.first, height=0.4, xerr=each.first_conf, color="#4477aa",
                      capsize=3, label="first order S1")
            axis.barh(positions + 0.2, each.total, height=0.4, xerr=each.total_conf, color="#ee7733",
                      capsize=3, label="total ST")
            axis.set_xlabel("Sobol index (95 % interval)")
            axis.legend(fontsize=8, loc="lower right")
        else:
            rho = np.nan_to_num(np.array(each.first, dtype=float))
            order = np.argsort(np.abs(rho))
            axis.barh(positions, rho[order], color=np.where(rho[order] >= 0, "#4477aa", "#cc3311"))
            axis.set_yticks(positions, [each.names[k] for k in order])
            axis.set_xlim(-1.05, 1.05)
            axis.axvline(0.0, color="black", linewidth=0.8)
            axis.set_xlabel("Spearman rank correlation")
        if each.method == "sobol":
            axis.set_yticks(positions, list(each.names))
        axis.set_title(each.output, fontsize=10)
        axis.grid(True, axis="x", alpha=0.3)
    figure.suptitle(f"{result.study.name}: sensitivity")
    return figure


def _geometric(values: np.ndarray) -> bool:
    """Whether grid values are evenly spaced in the logarithm over at least a factor of 10 (drawn on a log axis)."""
    if values.size < 3 or not (values > 0).all() or values.max() < 10 * values.min():
        return False
    steps = np.diff(np.log(values))
    return bool(np.allclose(steps, steps[0], rtol=1e-6))


def grid_map_figure(result: Any) -> Any | None:
    """For a grid of one or two parameters: the threshold (or first output) over the grid, failures marked."""
    if result.design.method != "grid" or len(result.study.parameters) > 2:
        return None
    rows = _outputs(result)
    column = output_columns(result.analysis, result.scan_unit)[0]
    values = np.array([math.nan if row[column] is None else float(row[column]) for row in rows])
    failed = np.array([r["status"] != "ok" for r in result.records])
    names = parameter_columns(result.study)
    figure = new_figure((7.5, 5.0))
    axis = figure.subplots()
    axes = [np.array(p.grid_values, dtype=float) for p in result.study.parameters]
    if len(axes) == 1:
        axis.plot(axes[0], values, "o-", color="#4477aa")
        axis.plot(axes[0][failed], np.zeros(int(failed.sum())), "x", color="#cc3311", label="failed")
        axis.set_xlabel(names[0])
        axis.set_ylabel(column)
        if _geometric(axes[0]):
            axis.set_xscale("log")
    else:
        grid = values.reshape(len(axes[0]), len(axes[1]))
        mesh = axis.pcolormesh(axes[1], axes[0], grid, shading="nearest", cmap="viridis")
        figure.colorbar(mesh, ax=axis, label=column)
        yy, xx = np.meshgrid(axes[0], axes[1], indexing="ij")
        empty = np.isnan(grid) & ~failed.reshape(grid.shape)
        axis.plot(xx[empty], yy[empty], "s", markerfacecolor="none", color="#228833",
                  label="no value (stable in range / no crossing)")
        axis.plot(xx[failed.reshape(grid.shape)], yy[failed.reshape(grid.shape)], "x", color="#cc3311", label="failed")
        axis.set_xlabel(names[1])
        axis.set_ylabel(names[0])
        if _geometric(axes[1]):
            axis.set_xscale("log")
        if _geometric(axes[0]):
            axis.set_yscale("log")
    if axis.get_legend_handles_labels()[0]:
        axis.legend(fontsize=8, loc="best")
    axis.set_title(f"{result.study.name}: {column} over the grid")
    return figure


def study_figures(result: Any, fmt: str = "png") -> dict[str, bytes]:
    """Every figure of a study as file bytes, by file-name suffix (e.g. ``"threshold"``)."""
    figures: dict[str, Any] = {}
    if result.analysis.type in ("threshold", "parameter-threshold"):
        figures["threshold" if result.analysis.type == "threshold" else "crossing"] = distribution_figure(result)
    if result.analysis.running_speeds or result.analysis.type == "threshold":
        figures["probability"] = probability_figure(result)
    figures["sensitivity"] = sensitivity_figure(result)
    figures["map"] = grid_map_figure(result)
    return {name: figure_bytes(figure, fmt) for name, figure in figures.items() if figure is not None}
