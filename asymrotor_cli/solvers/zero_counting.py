"""The number of zeros of the boundary determinant inside a region, by the argument principle."""

from __future__ import annotations

import math

import numpy as np

from asymrotor_cli.solvers.determinant_values import DeterminantValues
from asymrotor_cli.solvers.root_sets import REAL_TOLERANCE, SearchRegion
from asymrotor_cli.solvers.transfer import TransferSystem

__all__ = [
    "zero_count",
    "zero_counts",
    "zeros_represented",
    "circle_phase_steps",
    "with_multiplicities",
    "multiple_zeros_near",
    "DOUBLE_ZERO_SEPARATION",
    "cluster_zeros",
]




# --------------------------------------------------------------------------
# argument principle


def _upper_contour(region: SearchRegion, per_edge: int) -> np.ndarray:
    """Points along the upper half of the region boundary, counter-clockwise.

    From ``(max_real, 0)`` up, across the top and down to ``(min_real, 0)``.
    By the symmetry ``Delta(conj S) = conj Delta(S)`` the lower half adds the
    same change of argument.
    """
    xr, xl, yt = region.max_real, region.min_real, region.max_imag
    # In a thin region every zero inside lies close to a long edge: steps along
    # the edges no longer than twice the short side keep such a zero from
    # hiding between two points (two zeros passed at 0.1 and 0.4 of a 107 rad/s
    # step, each turning the phase by about pi, looked like no change at all in
    # a region 0.54 1/s wide; tests/test_properties.py, thin regions)
    short = min(yt, xr - xl)
    vertical = max(per_edge, math.ceil(yt / (2.0 * short)))
    horizontal = max(per_edge, math.ceil((xr - xl) / (2.0 * short)))
    up = np.linspace(0.0, 1.0, vertical + 1)
    across = np.linspace(0.0, 1.0, horizontal + 1)[:-1]
    right = xr + 1j * yt * up[:-1]
    top = (xr + (xl - xr) * across) + 1j * yt
    left = xl + 1j * yt * up[::-1]
    return np.concatenate([right, top, left])


def zero_count(
    system: TransferSystem,
    region: SearchRegion,
    per_edge: int = 8,
    max_rounds: int = 14,
    max_step: float = 1.2,
) -> tuple[int, bool]:
    """Number of zeros of the boundary determinant inside a region.

    See :func:`zero_counts`; this is the single-speed form.

    Returns
    -------
    tuple
        ``(count, reliable)``.
    """
    counts, reliable = zero_counts(system, [region], None, per_edge, max_rounds, max_step)
    return int(counts[0]), bool(reliable[0])


def zero_counts(
    system: TransferSystem,
    regions: list[SearchRegion],
    groups: list[int] | None = None,
    per_edge: int = 8,
    max_rounds: int = 14,
    max_step: float = 1.2,
) -> tuple[np.ndarray, np.ndarray]:
    """Zeros of the boundary determinant inside regions, by the argument principle.

    The change of ``arg Delta`` around each region's boundary is summed from
    small steps; a step is subdivided until its phase change is below
    ``max_step`` and agrees with the change predicted by the log-derivative
    (which guards against a phase change of 2 pi hiding between two points).
    All regions are evaluated together in one batch per subdivision round.

    Parameters
    ----------
    system : TransferSystem
        Transfer chain (at one or several speeds).
    regions : list of SearchRegion
        Region of each count.
    groups : list of int, optional
        Speed index in ``system`` of each region (default all 0).
    per_edge : int
        Initial points per edge.
    max_rounds : int
        Subdivision rounds before giving up.
    max_step : float
        Largest accepted phase change between neighbouring points [rad].

    Returns
    -------
    tuple of numpy.ndarray
        Counts (complex pairs counted twice, real roots once, i.e. the full
        number of zeros in the symmetric region) and whether the sampling
        resolved the phase, each of shape (len(regions),).
    """
    groups = [0] * len(regions) if groups is None else list(groups)
    points = [_upper_contour(r, per_edge) for r in regions]
    values = _evaluate_groups(system, points, groups)
    phases = [v.phase for v in values]
    logds = [v.log_derivative for v in values]
    pending = list(range(len(regions)))
    for _ in range(max_rounds):
        mids: list[np.ndarray] = []
        where: list[tuple[int, np.ndarray]] = []
        for i in pending:
            pieces = _unresolved_steps(points[i], phases[i], logds[i], max_step)
            idx = np.nonzero(pieces)[0]
            if idx.size:
                # each unsettled step cut into its number of equal pieces
                at = np.repeat(idx, pieces[idx] - 1)
                fraction = np.concatenate([np.arange(1, m) / m for m in pieces[idx]])
                mids.append(points[i][at] + fraction * (points[i][at + 1] - points[i][at]))
                where.append((i, at))
        if not where:
            pending = []
            break
        new_values = _evaluate_groups(system, mids, [groups[i] for i, _ in where])
        for (i, idx), mid, value in zip(where, mids, new_values):
            points[i] = np.insert(points[i], idx + 1, mid)
            phases[i] = np.insert(phases[i], idx + 1, value.phase)
            logds[i] = np.insert(logds[i], idx + 1, value.log_derivative)
        pending = [i for i, _ in where]
    counts = np.zeros(len(regions), dtype=int)
    reliable = np.ones(len(regions), dtype=bool)
    reliable[pending] = False
    for i in range(len(regions)):
        # Full winding = 2 * (upper-half change) / (2 pi).
        winding = float(np.sum(_phase_steps(points[i], phases[i], logds[i]))) / math.pi
        if not math.isfinite(winding):
            counts[i], reliable[i] = 0, False
            continue
        counts[i] = int(round(winding))
        reliable[i] &= abs(winding - counts[i]) < 0.05
    return counts, reliable


def _phase_steps(points: np.ndarray, phases: np.ndarray, logds: np.ndarray) -> np.ndarray:
    """Change of ``arg Delta`` along each step of a sampled path [rad].

    The sampled phases are known modulo 2 pi; the trapezoidal integral of
    ``Im(Delta'/Delta dS)`` predicts each step, and the step taken is the
    one congruent to the sampled change that is nearest to the prediction.
    """
    predicted = np.imag(0.5 * (logds[1:] + logds[:-1]) * np.diff(points))
    predicted = np.where(np.isfinite(predicted), predicted, 0.0)
    return predicted + _wrap(np.diff(phases) - predicted)


def _unresolved_steps(points: np.ndarray, phases: np.ndarray, logds: np.ndarray, max_step: float) -> np.ndarray:
    """Into how many pieces each step of a sampled path must be cut (0: settled).

    A step is settled when the log-derivative ``L = Delta'/Delta`` changes
    little along it, ``|L(b) - L(a)| |b - a| <= 0.85 max_step``, and the sampled
    change of phase agrees with the trapezoidal prediction to within
    ``0.4 max_step``.  Far from zeros ``L`` is smooth (the many zeros outside
    the region only make the phase turn steadily), so long steps are fine
    there; a zero within about a step of the segment makes ``L`` change by
    about ``1/distance`` between its ends (``|L(b) - L(a)| |b - a|`` is about
    0.8 for a zero one step from the middle, 4 for one on the segment, where
    the sampled change would be ambiguous by pi), and the step is halved until
    the zero is resolved.  The change of phase per step is kept below
    ``3 max_step`` as a bound on what the prediction is trusted for.

    An unsettled step is cut in two, or, where ``L`` changes a lot, into about
    ``sqrt(|L(b) - L(a)| |b - a| / (0.85 max_step))`` pieces (at most 8): the
    change of ``L`` across a piece falls about with the square of its length
    (for a zero farther away than the piece), so fewer rounds of evaluations
    are needed near a zero close to the path.
    """
    h = np.diff(points)
    predicted = np.imag(0.5 * (logds[1:] + logds[:-1]) * h)
    mismatch = _wrap(np.diff(phases) - predicted)
    variation = np.abs(np.diff(logds)) * np.abs(h) / (0.85 * max_step)
    bad = np.abs(mismatch) > 0.4 * max_step
    bad |= variation > 1.0
    bad |= np.abs(predicted) > 3.0 * max_step
    bad |= ~np.isfinite(mismatch) | ~np.isfinite(predicted)
    with np.errstate(invalid="ignore"):
        pieces = np.clip(np.ceil(np.sqrt(np.where(np.isfinite(variation), variation, 4.0))), 2, 8)
    return np.where(bad, pieces, 0).astype(int)


def _evaluate_groups(system: TransferSystem, points: list[np.ndarray], groups: list[int]):
    """Evaluate several point sets (each at its own speed index) in one batch."""
    lengths = [len(p) for p in points]
    if sum(lengths) == 0:
        return []
    allpoints = np.concatenate(points)
    allgroups = np.concatenate([np.full(n, g, dtype=int) for n, g in zip(lengths, groups)])
    values = system.evaluate(allpoints, allgroups if system.speeds.size > 1 else None)
    out = []
    offset = 0
    for n in lengths:
        sl = slice(offset, offset + n)
        out.append(DeterminantValues(values.s[sl], values.det_scaled[sl], values.log_scale[sl], values.log_derivative[sl]))
        offset += n
    return out


def _wrap(angle: np.ndarray) -> np.ndarray:
    """Wrap angles into (-pi, pi]."""
    return (angle + np.pi) % (2.0 * np.pi) - np.pi


def zeros_represented(values: np.ndarray, size: float) -> int:
    """Zeros represented by upper-half roots: 2 per complex root, 1 per real."""
    return int(sum(1 if abs(v.imag) <= REAL_TOLERANCE * size else 2 for v in values))


def circle_phase_steps(
    system: TransferSystem, centres: np.ndarray, radii: np.ndarray, groups: np.ndarray, points: int
) -> np.ndarray:
    """Change of ``arg Delta`` between neighbouring points on small circles [rad].

    ``points`` equally spaced points on the circle of radius ``radii[j]``
    around ``centres[j]`` (speed index ``groups[j]``), all circles evaluated
    in one batch; returns shape (len(centres), points), the last step closing
    the circle.
    """
    theta = np.linspace(0.0, 2.0 * np.pi, points + 1)[:-1]
    circles = centres[:, None] + radii[:, None] * np.exp(1j * theta)[None, :]
    order = np.argsort(groups, kind="stable")  # runs of one speed, as evaluate likes them
    evaluated = system.evaluate(
        circles[order].ravel(), np.repeat(groups[order], points) if system.speeds.size > 1 else None
    )
    phase = np.empty((centres.size, points))
    phase[order] = evaluated.phase.reshape(-1, points)
    return _wrap(np.diff(np.concatenate([phase, phase[:, :1]], axis=1), axis=1))


def with_multiplicities(system: TransferSystem, found: np.ndarray, group: int, size: float) -> np.ndarray:
    """Repeat every multiple root (e.g. coinciding roots of a symmetric rotor).

    A value around which a small circle holds m > 1 zeros is replaced by the
    m zeros that the circle's contour moments give (:func:`cluster_zeros`,
    on a circle with no zero near its contour: :func:`_clean_cluster`):
    a double root of a symmetric or undamped rotor comes out to the accuracy
    of a simple one, not to the square root of the determinant's rounding
    that a Newton iterate reaches there.
    """
    out = []
    for s in found:
        zeros = _clean_cluster(system, complex(s), group, 1e-5 * size, size)[0]
        out.extend(zeros if zeros.size > 1 else [complex(s)])
    return np.array(out, dtype=complex)


def multiple_zeros_near(system: TransferSystem, found: np.ndarray, candidates: list[complex], group: int,
                        region: SearchRegion) -> np.ndarray:
    """Add the multiple or nearly multiple zeros that sit near rejected Newton iterates.

    Newton converges only linearly to a double zero and its iterates stall
    about the square root of the determinant's rounding away, where the
    resolution test rejects them; a conjugate pair closer to the real axis
    than ``REAL_TOLERANCE`` (two roots about to meet there, as the forward
    and backward roots of a round rotor do at a critical speed) cannot be
    reached at all by iterates put on the axis.  Around each rejected
    iterate (those inside the circle of an earlier one skipped) a circle of
    radius ``1e-5 x size`` (or smaller, see :func:`_clean_cluster`) that
    winds two or more times gives its zeros from the contour moments
    (:func:`cluster_zeros`), as accurate as simple ones; they replace the
    values found inside it, in the upper-half representation (a complex
    pair once, real zeros each time); only zeros inside ``region`` count.

    Returns
    -------
    numpy.ndarray
        ``found`` with the zeros added.
    """
    size = region.size
    out = np.asarray(found, dtype=complex)
    done: list[tuple[complex, float]] = []
    for c in candidates:
        c = complex(c.real, abs(c.imag))
        if not region.contains(c) or any(abs(c - d) <= r for d, r in done):
            continue
        zeros, radius = _clean_cluster(system, c, group, 1e-5 * size, size)
        done.append((c, max(radius, 1e-7 * size)))
        if zeros.size < 2:
            continue
        # the circle is clean: its zeros are all the zeros inside it, found ones included
        kept = out[np.abs(out - c) > radius]
        inside = [complex(z) for z in zeros if z.imag >= 0 and region.contains(complex(z))]
        out = np.concatenate([kept, np.array(inside, dtype=complex)])
    return out


def _clean_cluster(system: TransferSystem, centre: complex, group: int, radius: float,
                   size: float) -> tuple[np.ndarray, float]:
    """:func:`cluster_zeros` on a circle with no zero near its contour, and its radius; or nothing.

    The contour moments are exact only while every zero is well inside or
    well outside the circle (the trapezoid rule's error goes as the ratio of
    the radius to the distance of the nearest zero outside, to the power of
    the points): the zeros they give must lie within half the radius, and
    circles of 0.7 and 1.5 times the radius must wind as often.  Else
    the next circle, ten times smaller, is tried (three sizes in all).
    """
    for _ in range(3):
        zeros = cluster_zeros(system, centre, group, radius, size)
        if zeros.size >= 2 and np.all(np.abs(zeros - centre) <= 0.5 * radius):
            if all(cluster_zeros(system, centre, group, f * radius, size).size == zeros.size for f in (0.7, 1.5)):
                return zeros, radius
        radius *= 0.1
    return np.zeros(0, dtype=complex), 0.0


def _moment_roots(unit: np.ndarray, weighted: np.ndarray, count: int) -> np.ndarray:
    """``count`` zeros (in units of the radius, about the centre) from the circle's contour moments.

    ``unit`` are the circle's points divided by its radius, ``weighted`` the
    points' offsets times ``Delta'/Delta``; the power sums ``p_q = mean(unit^q
    weighted)`` (q = 1..count) give the elementary symmetric functions by
    Newton's identities, and the zeros are the roots of that polynomial.  An
    m-fold zero comes out split by about the m-th root of the moments'
    rounding: roots linked by distances below 30 times ``1e-12^(1/count)``
    are taken for one multiple zero, their mean repeated (the mean of a
    cluster is as accurate as a simple zero).
    """
    sums = [complex(np.mean(unit**q * weighted)) for q in range(1, count + 1)]
    elementary = [1.0 + 0j]
    for k in range(1, count + 1):
        elementary.append(sum((-1) ** (i - 1) * elementary[k - i] * sums[i - 1] for i in range(1, k + 1)) / k)
    coefficients = [(-1) ** k * elementary[k] for k in range(count + 1)]
    roots = np.roots(coefficients) if np.all(np.isfinite(coefficients)) else np.full(count, np.nan)
    if roots.size != count or not np.all(np.isfinite(roots)):
        return np.full(count, sums[0] / count)
    # roots closer than a multiple zero's rounding split are one multiple zero: each group
    # (linked by that distance) is replaced by its mean, which is accurate where they are not
    split = 30.0 * 1e-12 ** (1.0 / count)
    group = np.arange(count)
    for i in range(count):
        for j in range(i + 1, count):
            if abs(roots[i] - roots[j]) <= split:
                group[group == group[j]] = group[i]
    for label in np.unique(group):
        members = group == label
        roots[members] = roots[members].mean()
    return roots


#: Two zeros inside a small circle closer together than this fraction of its
#: radius are one double zero (their computed separation is the determinant's
#: rounding there, about 1e-6 of the radius).
DOUBLE_ZERO_SEPARATION = 1e-4


def cluster_zeros(
    system: TransferSystem, centre: complex, group: int, radius: float, size: float, points: int = 48
) -> np.ndarray:
    """The zeros of the determinant inside a small circle, from its contour moments.

    With ``L = Delta'/Delta`` on ``points`` equally spaced points of the
    circle, the trapezoid rule gives ``(1/(2 pi i)) oint (z - c)^q L dz``,
    the sum of ``(z_i - c)^q`` over the zeros inside: their number for q = 0,
    their sum for q = 1, the sum of squares for q = 2 (exponentially accurate
    while every other zero is well outside).  The moments are evaluated far
    from the zeros, where ``L`` is accurate, so a multiple zero comes out as
    accurately as a simple one.  One zero: ``c + p1``; two: the roots of the
    quadratic they solve, one double zero when they are closer than
    :data:`DOUBLE_ZERO_SEPARATION` times the radius; more: the roots of the
    polynomial whose power sums the moments are (Newton's identities), or
    their mean repeated where they lie as close together as the rounding of
    an m-fold zero splits it (:func:`_moment_roots`).

    Returns
    -------
    numpy.ndarray
        The zeros inside (as many as the circle's winding number; empty when
        it does not wind), imaginary parts below ``REAL_TOLERANCE * size``
        snapped to zero.
    """
    theta = np.linspace(0.0, 2.0 * np.pi, points + 1)[:-1]
    offsets = radius * np.exp(1j * theta)
    values = _evaluate_groups(system, [centre + offsets], [group])[0]
    phase = values.phase
    winding = float(np.sum(_wrap(np.diff(np.concatenate([phase, phase[:1]]))))) / (2.0 * np.pi)
    count = int(round(winding))
    if count < 1 or not np.all(np.isfinite(values.log_derivative)):
        return np.zeros(0, dtype=complex)
    moments = [complex(np.mean(offsets ** (q + 1) * values.log_derivative)) for q in range(3)]
    first, second = moments[1], moments[2]
    if count == 1:
        zeros = np.array([centre + first])
    elif count == 2:
        split = np.sqrt(2.0 * second - first * first)
        if abs(split) < DOUBLE_ZERO_SEPARATION * radius:
            split = 0.0
        zeros = centre + (first + np.array([split, -split])) / 2.0
    else:
        zeros = centre + radius * _moment_roots(offsets / radius, offsets * values.log_derivative, count)
    zeros = np.asarray(zeros, dtype=complex)
    snap = np.abs(zeros.imag) <= REAL_TOLERANCE * size
    zeros[snap] = zeros[snap].real
    return zeros
