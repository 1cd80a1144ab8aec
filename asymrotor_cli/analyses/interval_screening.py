"""The continuous maximum of every root's real part between two grid speeds."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize_scalar

from asymrotor_cli.analyses.root_evaluation import RootEvaluator
from asymrotor_cli.analyses.root_tracking import (
    FollowFailed,
    RootFollower,
    matching_root,
)
from asymrotor_cli.analyses.speed_grids import RPM_PER_RAD_S, SPEED_XTOL
from asymrotor_cli.analyses.sweep_results import SweepResult, UndecidedInterval

__all__ = [
    "PROBES_PER_CRITICAL_INTERVAL",
    "probe_criticals",
    "SCREEN_DEPTH",
    "SCREEN_MIN_WIDTH",
    "MATCH_FRACTION",
    "SCREEN_BUDGET",
    "screen_intervals",
]


PROBES_PER_CRITICAL_INTERVAL = 4


def _critical_intervals(swept: SweepResult) -> list[tuple[float, float, float | None]]:
    """Grid intervals that probably hold a critical speed: (low, high, estimate).

    A synchronous instability of an asymmetric shaft sits where a mode's
    rotating-frame frequency omega' passes through zero (its critical
    speed), and the unstable band can be far narrower than the grid
    spacing.  Such a place shows on the grid as a local minimum of
    ``|Im S|`` along a tracked mode that is small compared with the change of
    ``Im S`` from one speed to the next.  ``estimate`` is where the two
    straight arms of the V through the neighbours meet zero (None if they do
    not give one).
    """
    tracks: dict[int, list[tuple[int, float]]] = {}
    for k, (rs, modes) in enumerate(zip(swept.root_sets, swept.modes)):
        for root, mode in zip(rs.roots, modes):
            tracks.setdefault(mode, []).append((k, abs(root.value.imag)))
    speeds = swept.speeds
    found = []
    for track in tracks.values():
        for j in range(1, len(track) - 1):
            (kl, left), (k, here), (kr, right) = track[j - 1], track[j], track[j + 1]
            if kl != k - 1 or kr != k + 1 or not (here <= left and here <= right):
                continue
            if left == 0.0 and right == 0.0:
                continue  # inside a band of real roots: the grid sees it already
            if here > 2.0 * max(left - here, right - here):
                continue  # a shallow minimum far from zero: no critical speed
            found.append((speeds[k - 1], speeds[k + 1], _v_estimate(speeds, k, left, here, right)))
    return found


def _v_estimate(speeds: Sequence[float], k: int, left: float, here: float, right: float) -> float | None:
    """Speed where |omega'| would reach zero, from the steeper side's slope."""
    slope_left = (left - here) / (speeds[k] - speeds[k - 1])
    slope_right = (right - here) / (speeds[k + 1] - speeds[k])
    slope = max(slope_left, slope_right)
    if slope <= 0:
        return None
    # the shallower side points towards the zero
    shift = here / slope
    return speeds[k] + shift if slope_right < slope_left else speeds[k] - shift


def probe_criticals(evaluator: RootEvaluator, swept: SweepResult) -> None:
    """Search extra speeds around probable critical speeds (results stay in the cache)."""
    probes: list[float] = []
    for low, high, estimate in _critical_intervals(swept):
        probes.extend(np.linspace(low, high, 2 * PROBES_PER_CRITICAL_INTERVAL + 1)[1:-1])
        if estimate is not None and low < estimate < high:
            probes.append(estimate)
    known = np.array(swept.speeds)
    spacing = float(np.min(np.diff(known))) if known.size > 1 else 1.0
    chosen = []
    for speed in sorted(probes):
        # skip grid speeds and probes already taken (overlapping intervals)
        if np.min(np.abs(known - speed)) > 1e-3 * spacing:
            chosen.append(float(speed))
            known = np.append(known, speed)
    # one batched certified search, each probe starting from its nearest grid speed
    evaluator.root_sets(chosen)


# --------------------------------------------------------------------------
# the largest real part between the speeds searched
# --------------------------------------------------------------------------

#: Bisections of an interval whose roots cannot be matched end to end (roots
#: meeting on or near the real axis, a root entering the region): down to
#: 2**-SCREEN_DEPTH of it, and not below :data:`SCREEN_MIN_WIDTH`.
SCREEN_DEPTH: int = 10
#: Narrowest interval that is still bisected [rad/s] (0.02 rpm).
SCREEN_MIN_WIDTH: float = 2.0 * SPEED_XTOL
#: Two roots at the ends of an interval are the same root when each predicts
#: the other (first-order Taylor in speed, from its dS/dOmega) to within this
#: fraction of the distance to the nearest other root at either end.
MATCH_FRACTION: float = 0.25
#: Extra certified searches the screening may spend, per speed searched
#: before it (plus 32); beyond that the remaining intervals are undecided.
SCREEN_BUDGET: int = 4


@dataclass(frozen=True)
class _IntervalPlan:
    """What an interval between two speeds searched needs.

    ``followed`` holds ``(i, j)``: root i at the low end and root j at the
    high end are one root whose real part may rise above its tolerance in
    between (its maximum is to be located and certified).  ``irregular`` is
    True when some root that may do so cannot be matched end to end.
    ``unresolved`` is True when such a root may do so even by the estimate
    that holds on short intervals (a pair of roots meeting at one speed
    inside); ``bound`` is the largest real part an unmatched root may reach
    by that estimate [1/s].
    """

    followed: tuple[tuple[int, int], ...]
    irregular: bool
    bound: float
    unresolved: bool = False


def _hermite_maximum(low: float, high: float, slope_low: float, slope_high: float) -> float:
    """Largest value on [0, 1] of the cubic with these end values and end slopes (per unit t)."""
    # p'(t) = a t^2 + b t + c
    a = 6.0 * low + 3.0 * slope_low - 6.0 * high + 3.0 * slope_high
    b = -6.0 * low - 4.0 * slope_low + 6.0 * high - 2.0 * slope_high
    c = slope_low
    candidates = [0.0, 1.0]
    if abs(a) > 1e-300:
        disc = b * b - 4.0 * a * c
        if disc >= 0.0:
            root = math.sqrt(disc)
            candidates += [(-b + root) / (2.0 * a), (-b - root) / (2.0 * a)]
    elif abs(b) > 1e-300:
        candidates.append(-c / b)
    best = max(low, high)
    for x in candidates:
        if 0.0 < x < 1.0:
            h00, h10 = 2 * x**3 - 3 * x**2 + 1, x**3 - 2 * x**2 + x
            h01, h11 = -2 * x**3 + 3 * x**2, x**3 - x**2
            best = max(best, h00 * low + h10 * slope_low + h01 * high + h11 * slope_high)
    return best


#: A root of a periodic system (Hill's method) within this of ``Im S = k Omega``,
#: relative to max(|S|, Omega), is its own conjugate modulo ``2 i Omega``
#: (real for even k, locked inside a band for odd k).
SELF_CONJUGATE_TOLERANCE: float = 1e-9


def _self_conjugate(values: np.ndarray, speed: float, periodic: bool) -> np.ndarray:
    """Whether each root is its own conjugate: real, or for a periodic system at ``Im S = k Omega``."""
    if not periodic:
        return values.imag == 0.0
    k = np.round(values.imag / speed)
    return np.abs(values.imag - k * speed) <= SELF_CONJUGATE_TOLERANCE * np.maximum(np.abs(values), speed)


def _images(values: np.ndarray, slopes: np.ndarray, speed: float, periodic: bool) -> tuple[np.ndarray, np.ndarray]:
    """Each root's conjugate image nearest to it, and that image's dS/dOmega.

    For a time-invariant system the conjugate; for a periodic one the
    conjugate shifted by ``2 i k Omega`` (``k = round(Im S / Omega)``), an
    equivalent exponent: a root about to lock at ``Im S = Omega`` meets that
    image as a complex root meets its conjugate on the real axis.
    """
    if not periodic:
        return values.conj(), slopes.conj()
    k = np.round(values.imag / speed)
    return values.conj() + 2j * k * speed, slopes.conj() + 2j * k


def _separations(values: np.ndarray, speed: float, periodic: bool) -> np.ndarray:
    """Distance of each root to the nearest other root, conjugate images included [1/s]."""
    if values.size == 0:
        return values.real
    n = values.size
    images, _ = _images(values, np.zeros_like(values), speed, periodic)
    pool = np.concatenate([values, images])
    gaps = np.abs(values[:, None] - pool[None, :])
    gaps[np.arange(n), np.arange(n)] = np.inf
    own = np.flatnonzero(_self_conjugate(values, speed, periodic))
    gaps[own, own + n] = np.inf  # a real (or locked) root is its own conjugate
    return np.min(gaps, axis=1)


def _interval_plan(evaluator: RootEvaluator, a: float, b: float) -> _IntervalPlan:
    """Match the roots at a and b and pick those whose real part may come above its tolerance.

    A matched root's real part is bounded by the cubic Hermite interpolant
    of its values and speed derivatives at both ends plus twice the
    trapezoid error of the complex root over the interval (how far the root
    departs from a smooth path); an unmatched root's from its own end by its
    value plus the interval width times its slope (the secant to the nearest
    root at the other end where the slope is not finite) plus its distance
    to the nearest other root (roots meeting on the real axis split by at
    most that).  Roots already unstable at an end are left out: the range
    location deals with them.

    Kept whole: the matching and the two kinds of bound share the cost
    matrix and the separations, and read as one argument.
    """
    from scipy.optimize import linear_sum_assignment

    from asymrotor_cli.solvers.root_sets import stability_tolerance

    low_set, high_set = evaluator.root_set(a), evaluator.root_set(b)
    slopes = evaluator.slopes([a, b])
    sa, sb = low_set.values, high_set.values
    da, db = slopes[a], slopes[b]
    h = b - a
    if evaluator.real_tolerance is None:
        ta = stability_tolerance(sa, low_set.region.size)
        tb = stability_tolerance(sb, high_set.region.size)
    else:
        ta = np.full(sa.size, evaluator.real_tolerance)
        tb = np.full(sb.size, evaluator.real_tolerance)
    periodic = low_set.method in ("hill", "floquet")
    own_a = _self_conjugate(sa, a, periodic)
    own_b = _self_conjugate(sb, b, periodic)
    matched_a = np.zeros(sa.size, dtype=bool)
    matched_b = np.zeros(sb.size, dtype=bool)
    followed: list[tuple[int, int]] = []
    bound = -math.inf
    if sa.size and sb.size:
        with np.errstate(all="ignore"):
            ahead = sa + h * da
            back = sb - h * db
            cost = np.abs(ahead[:, None] - sb[None, :]) + np.abs(back[None, :] - sa[:, None])
        cost = np.where(np.isfinite(cost), cost, 1e300)
        rows, cols = linear_sum_assignment(cost)
        gap_a, gap_b = _separations(sa, a, periodic), _separations(sb, b, periodic)
        for i, j in zip(rows, cols):
            if not cost[i, j] <= MATCH_FRACTION * min(gap_a[i], gap_b[j]):
                continue
            if own_a[i] != own_b[j]:
                continue
            matched_a[i] = matched_b[j] = True
            trapezoid = abs(sb[j] - sa[i] - 0.5 * h * (da[i] + db[j]))
            peak = _hermite_maximum(sa[i].real, sb[j].real, h * da[i].real, h * db[j].real) + 2.0 * trapezoid
            bound = max(bound, peak)
            if sa[i].real > ta[i] or sb[j].real > tb[j]:
                continue  # already unstable at an end
            if peak > min(ta[i], tb[j]):
                followed.append((int(i), int(j)))
    irregular = False
    unresolved = False
    ends = ((sa, da, ta, matched_a, sb, own_a, a), (sb, db, tb, matched_b, sa, own_b, b))
    for values, slope, tol, matched, others, own, speed in ends:
        images, image_slopes = _images(values, slope, speed, periodic)
        pool = np.concatenate([values, images])
        pool_slopes = np.concatenate([slope, image_slopes])
        for k in np.flatnonzero(~matched):
            value = values[k]
            if value.real > tol[k]:
                continue  # already unstable at an end: the range location deals with it
            motion = h * abs(slope[k]) if np.isfinite(slope[k]) else math.inf
            rate = slope[k].real
            if not math.isfinite(rate):
                nearest = others[np.argmin(np.abs(others - value))] if others.size else value
                rate = (nearest.real - value.real) / h
            # a neighbour within reach of the root's motion is the partner it meets or
            # leaves (a conjugate for a complex root about to reach the real axis, its
            # image for a root of a periodic system about to lock at Im S = Omega);
            # farther, the root enters or leaves the region alone
            gaps = np.abs(pool - value)
            gaps[k] = np.inf
            if own[k]:
                gaps[k + values.size] = np.inf  # a real (or locked) root is its own conjugate
            partner = int(np.argmin(gaps)) if gaps.size else -1
            if partner >= 0 and gaps[partner] <= 4.0 * motion:
                mate = pool[partner]
                if partner < values.size and mate.real > tol[partner]:
                    continue  # its partner is unstable there: the range location deals with both
                reach = value.real + h * abs(rate) + gaps[partner]
                # Near the speed where they meet, the pair is the root pair of a
                # quadratic with coefficients smooth in speed: its largest real part
                # is its centroid's plus half the square root of a discriminant that
                # is monotone over a short enough interval, so it is largest at an end.
                centre_rate = 0.5 * (slope[k] + pool_slopes[partner]).real
                if not math.isfinite(centre_rate):
                    centre_rate = rate
                short_reach = max(value.real, mate.real) + h * abs(centre_rate)
            else:
                reach = short_reach = value.real + h * abs(rate)
            bound = max(bound, short_reach)
            if reach > tol[k]:
                irregular = True
            if short_reach > tol[k]:
                unresolved = True
    return _IntervalPlan(tuple(followed), irregular, bound, unresolved)


def _followed_maximum(evaluator: RootEvaluator, a: float, b: float, i: int, j: int) -> tuple[float, "RootFollower"]:
    """Speed in [a, b] of the largest real part of root i at a (root j at b), followed.

    Bounded scalar maximisation to :data:`SPEED_XTOL` on the root followed
    from a (:class:`RootFollower`, uncertified); the followed root must arrive
    at b on root j, else :class:`FollowFailed`.
    """
    follower = evaluator.follower(evaluator.root_set(a), i)
    found = minimize_scalar(
        lambda s: -follower.real(s), bounds=(a, b), method="bounded", options={"xatol": SPEED_XTOL}
    )
    high_set = evaluator.root_set(b)
    arrival = follower.value(b)
    target = complex(high_set.values[j])
    if abs(arrival - target) > 1e-6 * high_set.region.size:
        raise FollowFailed(f"the followed root did not arrive at {b * RPM_PER_RAD_S:.6g} rpm")
    return float(found.x), follower


def screen_intervals(evaluator: RootEvaluator) -> list[UndecidedInterval]:
    """Locate and certify every maximum of a root's real part between the speeds searched.

    For every interval between neighbouring speeds searched so far, the
    roots at its ends are matched (:func:`_interval_plan`); each matched
    root whose real part may come above its tolerance in between is
    followed and its maximum located (:func:`_followed_maximum`), and the
    speed of the maximum gets a certified search (it lands in the cache,
    where the range location finds it).  An interval with an unmatched root
    that may do so, or whose followed root does not arrive or is not the
    certified root at its maximum, is bisected with certified searches,
    down to :data:`SCREEN_DEPTH` levels and :data:`SCREEN_MIN_WIDTH`.

    Returns
    -------
    list of UndecidedInterval
        Intervals left undecided (bisection or budget exhausted):
        an instability there cannot be ruled out.  Empty when every interval
        was decided.
    """
    speeds, _ = evaluator.samples()
    pending = [(float(x), float(y), 0) for x, y in zip(speeds[:-1], speeds[1:])]
    budget = SCREEN_BUDGET * len(speeds) + 32
    notes: list[UndecidedInterval] = []
    while pending:
        evaluator.slopes(sorted({s for x, y, _ in pending for s in (x, y)}))
        bisect: list[tuple[float, float, int]] = []
        peaks: list[tuple[float, float, int, float, RootFollower]] = []
        for a, b, depth in pending:
            plan = _interval_plan(evaluator, a, b)
            if not plan.followed and not plan.irregular:
                continue
            can_split = depth < SCREEN_DEPTH and b - a > SCREEN_MIN_WIDTH
            if plan.irregular:
                if can_split:
                    bisect.append((a, b, depth))
                    continue
                if plan.unresolved:
                    notes.append(_undecided_note(a, b, "the roots could not be matched across it"))
            for i, j in plan.followed:
                try:
                    speed, follower = _followed_maximum(evaluator, a, b, i, j)
                except FollowFailed:
                    if can_split:
                        bisect.append((a, b, depth))
                    else:
                        notes.append(_undecided_note(a, b, "a root could not be followed across it"))
                    break
                if a + SPEED_XTOL < speed < b - SPEED_XTOL:
                    peaks.append((a, b, depth, speed, follower))
        bisect = sorted(set(bisect))
        targets = sorted({(a + b) / 2.0 for a, b, _ in bisect} | {p[3] for p in peaks})
        if len(targets) > budget:
            notes.extend(_undecided_note(a, b, "the screening's budget of searches ran out") for a, b, _ in bisect)
            notes.extend(_undecided_note(p[0], p[1], "the screening's budget of searches ran out") for p in peaks)
            break
        budget -= len(targets)
        guesses = {p[3]: p[4].values_at(p[3]) for p in peaks}
        evaluator.root_sets(targets, guesses)
        pending = []
        for a, b, depth in bisect:
            middle = (a + b) / 2.0
            pending += [(a, middle, depth + 1), (middle, b, depth + 1)]
        for a, b, depth, speed, follower in peaks:
            if matching_root(evaluator.root_set(speed), follower.value(speed)) is None and depth < SCREEN_DEPTH:
                # the certified search disagrees with the followed root: look again on both sides
                pending += [(a, speed, depth + 1), (speed, b, depth + 1)]
        pending = sorted(set(pending))
    return notes


def _undecided_note(a: float, b: float, why: str) -> UndecidedInterval:
    return UndecidedInterval(float(a), float(b), why)
