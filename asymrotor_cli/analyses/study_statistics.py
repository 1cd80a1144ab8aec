"""Statistics of a study's cases: threshold percentiles, probabilities of instability, sensitivities.

Failed cases (no certified answer) enter no estimate; they are counted, and
a probability is also given with them all counted unstable, so that a
failure can never make a rotor look safer.  Probabilities carry Wilson's
score interval; Sobol indices and their bootstrap confidence intervals are
SALib's (first-order and total, Saltelli's scheme); for random designs the
sensitivity is Spearman's rank correlation with each parameter (scipy).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

__all__ = [
    "CONFIDENCE",
    "PERCENTILES",
    "Probability",
    "Sensitivity",
    "wilson_interval",
    "probability",
    "threshold_percentiles",
    "probability_curve",
    "sobol_indices",
    "rank_correlations",
]

#: Confidence level of every interval reported.
CONFIDENCE: float = 0.95
#: Percentiles of the threshold speed reported.
PERCENTILES: tuple[float, ...] = (5.0, 10.0, 50.0, 90.0, 95.0)


@dataclass(frozen=True)
class Probability:
    """An estimated probability with its confidence interval.

    Parameters
    ----------
    hits : int
        Decided cases where the event happened (unstable).
    decided : int
        Cases with a certified answer.
    failed : int
        Cases without one.
    estimate : float or None
        hits / decided (None without decided cases).
    low, high : float or None
        Wilson score interval at :data:`CONFIDENCE`.
    worst : float or None
        (hits + failed) / (decided + failed): every failed case counted unstable.
    """

    hits: int
    decided: int
    failed: int
    estimate: float | None
    low: float | None
    high: float | None
    worst: float | None


@dataclass(frozen=True)
class Sensitivity:
    """Sensitivity of one output to each parameter.

    Parameters
    ----------
    output : str
        The output's column name.
    method : {"sobol", "spearman"}
    names : tuple of str
        Parameter names.
    first, first_conf : tuple of float
        Sobol first-order indices and their confidence half-widths, or
        Spearman's rank correlations and (for the plot) zeros.
    total, total_conf : tuple of float
        Sobol total indices and half-widths (empty for Spearman).
    """

    output: str
    method: str
    names: tuple[str, ...]
    first: tuple[float, ...]
    first_conf: tuple[float, ...]
    total: tuple[float, ...] = ()
    total_conf: tuple[float, ...] = ()


def wilson_interval(hits: int, trials: int, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """Wilson's score interval of a binomial proportion.

    Parameters
    ----------
    hits, trials : int
        Successes and trials (trials > 0).
    confidence : float
        Two-sided level.

    Returns
    -------
    (float, float)
    """
    from scipy.stats import norm

    z = float(norm.ppf(0.5 + confidence / 2.0))
    p = hits / trials
    centre = (p + z * z / (2 * trials)) / (1 + z * z / trials)
    half = z * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / (1 + z * z / trials)
    low = 0.0 if hits == 0 else max(0.0, centre - half)  # the closed ends, without rounding's 1e-17
    high = 1.0 if hits == trials else min(1.0, centre + half)
    return low, high


def probability(flags: Sequence[bool | None]) -> Probability:
    """The probability of an event from per-case flags (None: the case has no answer).

    Parameters
    ----------
    flags : sequence of bool or None

    Returns
    -------
    Probability
    """
    hits = sum(1 for f in flags if f is True)
    decided = sum(1 for f in flags if f is not None)
    failed = len(flags) - decided
    if decided == 0:
        return Probability(0, 0, failed, None, None, None, 1.0 if failed else None)
    low, high = wilson_interval(hits, decided)
    return Probability(hits, decided, failed, hits / decided, low, high, (hits + failed) / (decided + failed))


def threshold_percentiles(thresholds: Sequence[float | None], percentiles: Sequence[float] = PERCENTILES) -> tuple[float | None, ...]:
    """Empirical percentiles of the threshold speed, stable cases counted above the range.

    A case stable over the whole speed range has its threshold above the
    range (None in, treated as +inf); a percentile that falls among them is
    None ("above the range").  The empirical quantile is the inverted CDF
    (no interpolation), so it is always one of the cases' values.

    Parameters
    ----------
    thresholds : sequence of float or None
        Per decided case, its threshold [any unit], None if stable in range.
    percentiles : sequence of float
        In percent.

    Returns
    -------
    tuple of float or None
    """
    values = np.array([math.inf if t is None else float(t) for t in thresholds], dtype=float)
    if values.size == 0:
        return tuple(None for _ in percentiles)
    found = np.percentile(values, list(percentiles), method="inverted_cdf")
    return tuple(None if not math.isfinite(v) else float(v) for v in found)


def probability_curve(ranges: Sequence[Sequence[Sequence[float]]], speeds: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Probability that a speed lies in an unstable range, at each speed.

    Parameters
    ----------
    ranges : sequence of sequence of (start, end, ...)
        Per decided case, its unstable ranges [same unit as ``speeds``].
    speeds : ndarray

    Returns
    -------
    estimate, low, high : ndarray
        The fraction of cases unstable at each speed and its Wilson interval.
    """
    speeds = np.asarray(speeds, dtype=float)
    hits = np.zeros(speeds.shape, dtype=int)
    for case in ranges:
        inside = np.zeros(speeds.shape, dtype=bool)
        for start, end, *_ in case:
            inside |= (speeds >= start) & (speeds <= end)
        hits += inside
    trials = len(ranges)
    if trials == 0:
        nan = np.full(speeds.shape, np.nan)
        return nan, nan, nan
    bounds = np.array([wilson_interval(int(h), trials) for h in hits])
    return hits / trials, bounds[:, 0], bounds[:, 1]


def sobol_indices(output: str, names: Sequence[str], outputs: np.ndarray, base_count: int, seed: int) -> Sensitivity:
    """First-order and total Sobol indices of one output (SALib, Saltelli's scheme).

    Parameters
    ----------
    output : str
        The output's name.
    names : sequence of str
        Parameter names (D of them).
    outputs : ndarray, shape (N (D + 2),)
        The output of every case, in the design's order; all finite.
    base_count : int
        N.
    seed : int
        Seed of the bootstrap of the confidence intervals.

    Returns
    -------
    Sensitivity
    """
    from SALib.analyze import sobol

    from asymrotor_cli.analyses.study_design import unit_problem

    problem = unit_problem(len(names), names)
    y = np.asarray(outputs, dtype=float)
    if y.shape != (base_count * (len(names) + 2),):
        raise ValueError(f"expected {base_count * (len(names) + 2)} outputs, got {y.shape}")
    found = sobol.analyze(problem, y, calc_second_order=False, conf_level=CONFIDENCE, seed=seed)

    def row(key: str) -> tuple[float, ...]:
        return tuple(float(v) for v in found[key])

    return Sensitivity(output, "sobol", tuple(names), row("S1"), row("S1_conf"), row("ST"), row("ST_conf"))


def rank_correlations(output: str, names: Sequence[str], values: np.ndarray, outputs: np.ndarray) -> Sensitivity:
    """Spearman's rank correlation of one output with each parameter.

    Parameters
    ----------
    output : str
    names : sequence of str
    values : ndarray, shape (n, D)
        The cases' parameter values.
    outputs : ndarray, shape (n,)
        Finite outputs.

    Returns
    -------
    Sensitivity
        ``first`` holds the correlations (NaN for a parameter that does not vary).
    """
    from scipy.stats import spearmanr

    rho = []
    for k in range(len(names)):
        column = values[:, k]
        if np.ptp(column) == 0 or np.ptp(outputs) == 0:
            rho.append(math.nan)
            continue
        rho.append(float(spearmanr(column, outputs).statistic))
    return Sensitivity(output, "spearman", tuple(names), tuple(rho), tuple(0.0 for _ in names))
