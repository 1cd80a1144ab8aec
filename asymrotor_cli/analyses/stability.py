"""Speed sweeps and instability thresholds of one rotor model."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import Any

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from asymrotor_cli.analyses import root_tracking, zero_crossings
from asymrotor_cli.analyses.interval_screening import probe_criticals, screen_intervals
from asymrotor_cli.analyses.root_evaluation import RootEvaluator
from asymrotor_cli.analyses.root_tracking import (
    FollowFailed,
    RootFollower,
    has_matching_root,
    matching_root,
    track_modes,
)
from asymrotor_cli.analyses.speed_grids import (
    REAL_TOLERANCE_FACTOR,
    RPM_PER_RAD_S,
    SPEED_XTOL,
    ProgressCallback,
    validated_speeds,
)
from asymrotor_cli.analyses.sweep_results import (
    SpeedRange,
    SweepResult,
    ThresholdResult,
    root_set_margin,
)
from asymrotor_cli.analyses.zero_crossings import (
    interpolated_ranges,
    located_ranges,
    peak_bracket,
    unstable_runs,
)
from asymrotor_cli.model.rotor import RotorModel
from asymrotor_cli.solvers.blas_threads import one_blas_thread

__all__ = [
    "sign_change_partner",
    "sweep",
    "threshold",
    "default_real_tolerance",
]


def _analyse(
    evaluator: RootEvaluator, grid: np.ndarray, progress: ProgressCallback | None, locate: bool
) -> tuple[SweepResult, tuple[SpeedRange, ...], float]:
    """Grid sweep, probes at critical speeds, screening between speeds, located ranges and refined peak speed."""
    swept = _sweep_result(evaluator, grid, evaluator.grid_root_sets(grid, progress))
    probe_criticals(evaluator, swept)
    evaluator.undecided.extend(screen_intervals(evaluator))
    speeds, margins = evaluator.samples()
    if root_tracking.FOLLOW_ROOTS and evaluator.method == "tmm":
        return (swept, *_locate_and_refine(evaluator, speeds, margins, locate))
    if locate:
        ranges = located_ranges(evaluator, speeds, margins)
    else:
        ranges = interpolated_ranges(speeds, margins)
    return swept, ranges, zero_crossings.refined_peak(evaluator)


def _locate_and_refine(
    evaluator: RootEvaluator, speeds: np.ndarray, margins: np.ndarray, locate: bool
) -> tuple[tuple[SpeedRange, ...], float]:
    """Range ends and peak as :func:`located_ranges` and :func:`~asymrotor_cli.analyses.zero_crossings.refined_peak` find them, cheaper.

    Between the certified speeds searched so far, the root that decides (the
    least stable root at the unstable end of a bracket, or at the best
    speed) is followed by uncertified Newton steps (:class:`RootFollower`):
    brentq and the bounded maximisation run on its real part.  Then the
    speeds to be reported are searched with the certified search, all in one
    batch: for a range end, the two speeds brentq ends on (less than
    :data:`SPEED_XTOL` apart), which must be unstable and stable, with the
    followed root the least stable root at the unstable one (the one brentq
    returns is reported); for the peak, the refined speed, where the followed root
    must be the least stable root.  Whatever fails that (or cannot be
    followed) is located again with a certified search at every step, as
    :func:`located_ranges` and :func:`~asymrotor_cli.analyses.zero_crossings.refined_peak` do.
    """
    last = len(speeds) - 1
    runs = unstable_runs(margins)
    brackets: list[tuple[float, float]] = []
    if locate:
        for first, end in runs:
            if first > 0:
                brackets.append((float(speeds[first - 1]), float(speeds[first])))
            if end < last:
                brackets.append((float(speeds[end]), float(speeds[end + 1])))
    plans: dict[tuple[float, float], tuple[float, float, float, RootFollower] | None] = {}
    for a, b in brackets:
        try:
            plans[(a, b)] = _followed_crossing(evaluator, a, b)
        except FollowFailed:
            plans[(a, b)] = None
    try:
        peak_plan: tuple[float, float | None, RootFollower | None] | None = _followed_peak(
            evaluator, *evaluator.peak_samples()
        )
    except FollowFailed:
        peak_plan = None
    # the speeds to report, certified in one batch, starting from the followed roots
    guesses: dict[float, np.ndarray | None] = {}
    for plan in plans.values():
        if plan is not None:
            _, inside, outside, follower = plan
            guesses[inside] = follower.points.get(inside)
            guesses[outside] = follower.points.get(outside)
    if peak_plan is not None and peak_plan[1] is not None:
        guesses[peak_plan[1]] = peak_plan[2].points.get(peak_plan[1])  # type: ignore[union-attr]
    evaluator.root_sets(list(guesses), {s: v for s, v in guesses.items() if v is not None})

    located: dict[tuple[float, float], float] = {}
    for (a, b), plan in plans.items():
        if plan is not None and _certified_crossing(evaluator, *plan[1:]):
            located[(a, b)] = plan[0]
        else:
            located[(a, b)] = zero_crossings.locate_crossing(evaluator, a, b)
    if locate:
        ranges = []
        for first, end in runs:
            start = speeds[0] if first == 0 else located[(float(speeds[first - 1]), float(speeds[first]))]
            stop = speeds[last] if end == last else located[(float(speeds[end]), float(speeds[end + 1]))]
            ranges.append(SpeedRange(float(start), float(stop), first > 0, end < last))
        found_ranges = tuple(ranges)
    else:
        found_ranges = interpolated_ranges(speeds, margins)

    if peak_plan is None:
        return found_ranges, zero_crossings.refined_peak(evaluator)
    best, refined, follower = peak_plan
    if refined is None:
        return found_ranges, best
    if not has_matching_root(evaluator.root_set(refined), follower.value(refined)):  # type: ignore[union-attr]
        return found_ranges, zero_crossings.refined_peak(evaluator)
    return found_ranges, (refined if evaluator.peak_value(refined) >= evaluator.peak_value(best) else best)


def _followed_crossing(
    evaluator: RootEvaluator, a: float, b: float
) -> tuple[float, float, float, RootFollower]:
    """Where the least stable root at the unstable end of [a, b] crosses the tolerance.

    Returns ``(located, inside, outside, follower)``: the speed brentq
    returns and the two speeds it ends on, less than :data:`SPEED_XTOL`
    apart, the first unstable and the last stable by the followed root
    (``located`` is one of them; either may be a bracket end), not yet
    certified.
    """
    unstable, stable = (b, a) if evaluator.margin(b) > 0 else (a, b)
    follower = evaluator.follower(evaluator.root_set(unstable))
    level = evaluator.level
    seen: dict[float, float] = {}

    def margin(speed: float) -> float:
        speed = float(speed)
        if speed == stable or speed == unstable:
            value = evaluator.margin(speed)  # the certified bracket ends
        else:
            value = follower.real(speed) - level  # the followed root's crossing of zero
        seen[speed] = value
        return value

    located = float(brentq(margin, a, b, xtol=SPEED_XTOL))
    partner = sign_change_partner(seen, located)
    if partner is None or abs(partner - located) > SPEED_XTOL:
        raise FollowFailed("brentq did not close in on a change of sign")
    inside, outside = (located, partner) if seen[located] > 0 else (partner, located)
    return located, inside, outside, follower


def sign_change_partner(seen: Mapping[float, float], located: float) -> float | None:
    """The evaluated point nearest to ``located`` where the function has the other sign.

    brentq returns a point it evaluated, and stops when a point of the other
    sign lies within its tolerance.
    """
    if located not in seen:
        return None
    positive = seen[located] > 0
    others = [s for s, v in seen.items() if (v > 0) != positive]
    return min(others, key=lambda s: (abs(s - located), s)) if others else None


def _certified_crossing(evaluator: RootEvaluator, inside: float, outside: float, follower: RootFollower) -> bool:
    """Whether the certified searches confirm a followed range end (see :func:`_locate_and_refine`)."""
    found_inside, found_outside = evaluator.root_set(inside), evaluator.root_set(outside)
    root = matching_root(found_inside, follower.value(inside))
    return (
        found_outside.complete
        and evaluator.margin(outside) <= 0
        and root is not None
        and root.real > evaluator.level
    )


def _followed_peak(
    evaluator: RootEvaluator, speeds: np.ndarray, margins: np.ndarray
) -> tuple[float, float | None, RootFollower | None]:
    """The bracket of :func:`~asymrotor_cli.analyses.zero_crossings.refined_peak`, maximised on the followed least stable root.

    Returns ``(best sample, refined speed or None, follower)``; None when
    :func:`~asymrotor_cli.analyses.zero_crossings.refined_peak` would not refine either.
    """
    k, lo, hi = peak_bracket(speeds, margins)
    best = float(speeds[k])
    if lo is None:
        return best, None, None
    follower = evaluator.follower(evaluator.root_set(best))
    found = minimize_scalar(
        lambda s: -follower.real(s),
        bounds=(lo, hi),
        method="bounded",
        options={"xatol": SPEED_XTOL},
    )
    return best, float(found.x), follower


# --------------------------------------------------------------------------
# public analyses
# --------------------------------------------------------------------------


@one_blas_thread
def sweep(
    model: RotorModel,
    speeds: Sequence[float] | np.ndarray,
    *,
    method: str = "tmm",
    frequency_factor: float | None = None,
    real_tolerance: float | None = None,
    progress: ProgressCallback | None = None,
) -> SweepResult:
    """Roots over a grid of running speeds, tracked into modes.

    Parameters
    ----------
    model : RotorModel
        The rotor.
    speeds : sequence of float
        Running speeds, strictly increasing, non-negative [rad/s].
    method : {"tmm", "dense"}
        Root-search method.
    frequency_factor : float or None
        Search every root whose fixed-frame whirl frequency is below this
        factor times the top speed; None takes ``model.frequency_factor``.
    real_tolerance : float or None
        Real part above which a root counts as unstable [1/s]; None takes
        ``1e-7`` times the top speed.
    progress : callable or None
        ``progress(done, total)`` after each speed.

    Returns
    -------
    SweepResult
        Roots and mode numbers on the grid; unstable ranges with ends
        interpolated between the speeds searched, which include probes near
        critical speeds (see :func:`threshold`, which locates the ends).
    """
    grid = validated_speeds(speeds)
    evaluator = RootEvaluator(model, float(grid[-1]), method, frequency_factor, real_tolerance)
    swept = _sweep_result(evaluator, grid, evaluator.grid_root_sets(grid, progress))
    if len(grid) < 3:
        return swept
    # look between grid speeds near the critical speeds, and follow every root
    # that may become unstable between them, so that a narrow unstable band
    # does not pass for stable
    probe_criticals(evaluator, swept)
    undecided = screen_intervals(evaluator)
    samples, margins = evaluator.samples()
    return replace(
        swept,
        unstable_ranges=interpolated_ranges(samples, margins),
        sample_speeds=tuple(float(v) for v in samples),
        sample_max_real=tuple(float(evaluator.root_set(v).max_real) for v in samples),
        sample_margins=tuple(float(m) for m in margins),
        undecided=tuple(undecided),
        uncertified_speeds=tuple(sorted(evaluator.incomplete)),
    )


def _sweep_result(evaluator: RootEvaluator, grid: np.ndarray, root_sets: tuple[Any, ...]) -> SweepResult:
    modes = track_modes([[r.value for r in rs.roots] for rs in root_sets], grid)
    margins = np.array([max(root_set_margin(rs, evaluator.real_tolerance), -1e300) for rs in root_sets])
    return SweepResult(
        speeds=tuple(float(s) for s in grid),
        root_sets=root_sets,
        modes=modes,
        method=evaluator.method,
        frequency_factor=evaluator.frequency_factor,
        real_tolerance=evaluator.real_tolerance,
        unstable_ranges=interpolated_ranges(grid, margins),
    )


@one_blas_thread
def threshold(
    model: RotorModel,
    speeds: Sequence[float] | np.ndarray,
    *,
    method: str = "tmm",
    frequency_factor: float | None = None,
    real_tolerance: float | None = None,
    progress: ProgressCallback | None = None,
    locate: bool = True,
    start_roots: Any = None,
) -> ThresholdResult:
    """Threshold speed of instability, unstable ranges and peak real part.

    Parameters
    ----------
    model : RotorModel
        The rotor.
    speeds : sequence of float
        Grid of running speeds [rad/s], at least two, strictly increasing.
        Between grid speeds, probable critical speeds (local minima of a
        mode's rotating-frame frequency near zero) are probed with extra
        searches, so that narrow synchronous instabilities are not missed;
        other instabilities narrower than the grid spacing can be.
    method, frequency_factor, real_tolerance, progress
        As for :func:`sweep`.
    locate : bool
        Locate the ends of the unstable ranges by brentq (default).  False
        interpolates them linearly between the speeds searched and only
        refines the peak (faster; used by scans between curve points).
    start_roots : RootSet or None
        Starting points for the search at the first speed, e.g. the roots of
        a neighbouring model in a parameter scan.  A sequence of RootSets,
        one per grid speed (e.g. the neighbouring model's grid sweep,
        ``result.sweep.root_sets``), gives starting points at every grid
        speed instead.

    Returns
    -------
    ThresholdResult
        Every unstable range with both ends located by brentq on the largest
        real part against speed (to :data:`SPEED_XTOL`), the threshold (start
        of the first range), and the peak real part with its speed, refined
        by bounded scalar maximisation between the grid neighbours of the
        grid peak.  For a stable rotor the peak is the least-stable margin.
    """
    grid = validated_speeds(speeds, minimum=2)
    grid_guesses = None
    if isinstance(start_roots, (list, tuple)):
        grid_guesses = _grid_guesses(grid, start_roots)
        start_roots = start_roots[0] if start_roots else None
    evaluator = RootEvaluator(
        model, float(grid[-1]), method, frequency_factor, real_tolerance, start_roots
    )
    evaluator.grid_guesses = grid_guesses
    return _threshold_from(evaluator, grid, progress, locate)


def _grid_guesses(grid: np.ndarray, found: Sequence[Any]) -> dict[float, Any] | None:
    """Root sets of a neighbouring model by grid speed, if they are at exactly the grid speeds."""
    if len(found) != len(grid) or any(float(f.speed) != float(s) for f, s in zip(found, grid)):
        return None
    if not all(len(f.roots) for f in found):
        return None
    return {float(s): f for s, f in zip(grid, found)}


def _threshold_from(
    evaluator: RootEvaluator, grid: np.ndarray, progress: ProgressCallback | None, locate: bool
) -> ThresholdResult:
    swept, ranges, peak_speed = _analyse(evaluator, grid, progress, locate)
    peak_set = evaluator.root_set(peak_speed)
    samples = evaluator.samples()[0]
    notes = list(evaluator.warnings())
    if ranges and not ranges[0].start_located:
        notes.append(
            f"unstable already at the lowest speed analysed ({grid[0] * RPM_PER_RAD_S:.6g} rpm): "
            "the threshold lies at or below it"
        )
    if ranges and not ranges[-1].end_located:
        notes.append(
            f"still unstable at the highest speed analysed ({grid[-1] * RPM_PER_RAD_S:.6g} rpm)"
        )
    notes.extend(str(u) for u in evaluator.undecided)
    return ThresholdResult(
        sweep=replace(swept, undecided=tuple(evaluator.undecided), uncertified_speeds=tuple(sorted(evaluator.incomplete))),
        unstable_ranges=ranges,
        peak_speed=peak_speed,
        peak_root=peak_set.least_stable,
        complete=not evaluator.incomplete and not evaluator.undecided,
        warnings=tuple(notes),
        evaluations=evaluator.evaluations,
        sample_speeds=tuple(float(v) for v in samples),
        sample_max_real=tuple(float(evaluator.root_set(v).max_real) for v in samples),
        peak_root_set=peak_set,
        sample_margins=tuple(float(evaluator.margin(v)) for v in samples),
    )




def default_real_tolerance(top_speed: float) -> float:
    """Default real part above which a root counts as unstable [1/s].

    Parameters
    ----------
    top_speed : float
        Top analysis speed [rad/s].
    """
    return REAL_TOLERANCE_FACTOR * max(float(top_speed), 1.0)


# The scans build on the functions above and live in their own module; their
