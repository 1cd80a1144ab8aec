"""Newton's method on the boundary determinant for a batch of iterates, each deflated by the roots found and by the others."""

from __future__ import annotations

import numpy as np

from asymrotor_cli.solvers.root_sets import (
    DUPLICATE_TOLERANCE,
    MAX_ITERATIONS,
    REAL_TOLERANCE,
    STAGNATION_TOLERANCE,
    STEP_TOLERANCE,
    SearchRegion,
)
from asymrotor_cli.solvers.transfer import TransferSystem
from asymrotor_cli.solvers.zero_counting import circle_phase_steps, zeros_represented

__all__ = [
    "newton_batch",
    "newton_round",
    "RESOLVED_RADIUS",
    "resolved_simple_zeros",
    "merged_roots",
]


# --------------------------------------------------------------------------
# deflated Newton


def _deflation_poles(found: np.ndarray, size: float) -> np.ndarray:
    """Found roots and their conjugates (real roots once)."""
    complex_ones = found[np.abs(found.imag) > REAL_TOLERANCE * size]
    return np.concatenate([found, complex_ones.conj()])


def newton_batch(
    system: TransferSystem,
    starts: np.ndarray,
    groups: np.ndarray,
    found: list[np.ndarray],
    sizes: np.ndarray,
    max_iterations: int = MAX_ITERATIONS,
    regions: list[SearchRegion] | None = None,
    missing: np.ndarray | None = None,
    unresolved: np.ndarray | None = None,
    rejected: list[list[complex]] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Deflated Newton iteration on a batch of iterates at once.

    Each iterate ``x_k`` takes the step of eq. 24,
    ``x_k -= 1 / (Delta'/Delta - sum_j 1/(x_k - p_j))``, where the poles
    ``p_j`` are the roots found before at the same speed (and their
    conjugates) and the other iterates at the same speed (and theirs).
    Kept whole: one vectorised loop whose state arrays (iterates, active
    mask, stagnation counters) every stopping rule updates together.

    Parameters
    ----------
    system : TransferSystem
        Transfer chain at one or several speeds.
    starts : numpy.ndarray
        Starting points [1/s], shape (K,).
    groups : numpy.ndarray
        Speed index of each starting point, shape (K,).
    found : list of numpy.ndarray
        Roots already found, per speed index.
    sizes : numpy.ndarray
        Region size per speed index [1/s] (sets the tolerances).
    regions : list of SearchRegion, optional
        With ``missing``: search region per speed index.  Iterates that
        wander far outside their region are abandoned.
    missing : numpy.ndarray, optional
        Zeros (2 per complex root, 1 per real root) still missing per speed
        index; once iterates at a speed have converged inside its region to
        that many, the others at that speed are abandoned.
    unresolved : numpy.ndarray, optional
        Per speed index, incremented by the number of converged iterates
        rejected by :func:`resolved_simple_zeros` (a sign that the
        determinant is rounding noise at the 1e-9 scale there).
    rejected : list of list of complex, optional
        Per speed index, the rejected iterates and those that did not
        converge in ``max_iterations`` are appended (where a multiple or
        nearly multiple zero may sit: see
        :func:`~asymrotor_cli.solvers.zero_counting.multiple_zeros_near`).

    Returns
    -------
    tuple of numpy.ndarray
        Final iterates and a boolean mask of those that converged.
    """
    x = starts.astype(complex).copy()
    g = np.asarray(groups, dtype=int)
    k = x.shape[0]
    size = sizes[g]
    poles = [_deflation_poles(f, sizes[i]) for i, f in enumerate(found)]
    width = max((p.size for p in poles), default=0)
    pole_table = np.full((len(poles), max(width, 1)), np.inf, dtype=complex)
    for i, p in enumerate(poles):
        pole_table[i, : p.size] = p
    state = np.zeros(k, dtype=np.int8)  # 0 iterating, 1 converged, 2 abandoned
    accepted_stalled = np.zeros(k, dtype=bool)
    last_step = np.full(k, np.inf)
    step_before = np.full(k, np.inf)
    multi = system.speeds.size > 1
    for _ in range(max_iterations):
        idx = np.nonzero(state == 0)[0]
        if idx.size == 0:
            break
        xa, ga, sa = x[idx], g[idx], size[idx]
        values = system.evaluate(xa, ga if multi else None)
        alive = np.where(state != 2, x, np.inf)
        alive_conj = np.where(np.abs(alive.imag) > REAL_TOLERANCE * size, alive.conj(), np.inf)
        with np.errstate(all="ignore"):
            same = ga[:, None] == g[None, :]
            diff = np.where(same, xa[:, None] - alive[None, :], np.inf)
            diff[np.arange(idx.size), idx] = np.inf  # not deflated by itself
            conj_diff = np.where(same, xa[:, None] - alive_conj[None, :], np.inf)
            conj_diff[np.arange(idx.size), idx] = np.inf  # nor by its own conjugate
            correction = np.sum(1.0 / diff, axis=1) + np.sum(1.0 / conj_diff, axis=1)
            correction += np.sum(1.0 / (xa[:, None] - pole_table[ga]), axis=1)
            step = 1.0 / (values.log_derivative - correction)
        step[values.det_scaled == 0] = 0.0  # landed exactly on a root
        bad = ~np.isfinite(step)
        big = ~bad & (np.abs(step) > 0.25 * sa)
        step[big] *= 0.25 * sa[big] / np.abs(step[big])
        step[bad] = 0.0
        new = xa - step
        # An iterate this close to the real axis is converging to a real root:
        # put it on the axis, where Delta is real and the deflated step stays real.
        near_axis = np.abs(new.imag) <= REAL_TOLERANCE * sa
        new[near_axis] = new[near_axis].real
        x[idx] = new
        tolerance = np.maximum(STEP_TOLERANCE * sa, 1e-14 * np.abs(xa))
        done = ~bad & (np.abs(step) <= tolerance)
        # The deflated step is also tiny where an iterate sits next to another
        # iterate or a found root (a pole of the deflation) without being a
        # root at all: a zero of Delta needs a small plain Newton step too.
        with np.errstate(all="ignore"):
            plain = np.abs(1.0 / values.log_derivative)
        fake = ~(plain <= 100.0 * np.maximum(np.abs(step), tolerance))
        fake &= values.det_scaled != 0
        # Ill-conditioned roots (e.g. very stiff supports): the determinant is known
        # only to some digits near the root and the steps stop shrinking well above
        # the tolerance.  A small step that is no longer much smaller than the one
        # before is as close as the determinant allows; such roots are verified by
        # their winding number before they are kept (see _verified).
        magnitude = np.abs(step)
        stalled = magnitude <= STAGNATION_TOLERANCE * np.abs(xa) + STEP_TOLERANCE * sa
        stalled &= ~bad & ~done & (magnitude > 0.5 * last_step[idx])
        lost_to_a_pole = (done | stalled) & fake
        done &= ~fake
        stalled &= ~fake
        # A converged iterate whose step before the last did not shrink fast
        # either wandered in rounding noise and landed by chance: check it too.
        erratic = done & (last_step[idx] > 0.1 * step_before[idx])
        accepted_stalled[idx[stalled | erratic]] = True
        done |= stalled
        step_before[idx] = last_step[idx]
        last_step[idx] = magnitude
        lost = bad | (np.abs(new) > 1e3 * sa) | lost_to_a_pole
        state[idx[done]] = 1
        state[idx[lost & ~done]] = 2
        if regions is not None:
            _abandon_needless(x, g, state, regions, missing)
    check = np.nonzero(accepted_stalled & (state == 1))[0]
    if check.size:
        simple = resolved_simple_zeros(system, x[check], g[check], size[check])
        state[check[~simple]] = 2
        if unresolved is not None:
            np.add.at(unresolved, g[check[~simple]], 1)
        if rejected is not None:
            for j in check[~simple]:
                rejected[g[j]].append(complex(x[j]))
    if rejected is not None:
        # iterates still wandering after the last step: near a multiple zero
        # Newton converges slowly, and on the real axis not at all when the
        # zeros are a conjugate pair closer to it than REAL_TOLERANCE
        for j in np.nonzero(state == 0)[0]:
            if np.isfinite(x[j]):
                rejected[g[j]].append(complex(x[j]))
    return x, state == 1


def newton_round(
    system: TransferSystem,
    seeds: dict[int, np.ndarray],
    found: list[np.ndarray],
    counts: np.ndarray,
    sizes: np.ndarray,
    regions: list[SearchRegion],
    noisy: np.ndarray,
    max_iterations: int = MAX_ITERATIONS,
    rejected: list[list[complex]] | None = None,
) -> None:
    """One batched deflated-Newton run from starting points at several speeds.

    ``seeds`` maps a speed index to its starting points [1/s]; the iterates
    that converge inside their speed's region are merged into ``found`` (in
    place), ``noisy`` counts the rejections by the resolution test and
    ``rejected`` (per speed, optional) collects the rejected iterates.
    Iterates at a speed stop once the zeros found there meet ``counts``;
    every iterate stops after ``max_iterations`` Newton steps (continued
    roots from the previous speed get ``CONTINUATION_ITERATIONS``, fresh
    starting points the default ``MAX_ITERATIONS``).
    """
    if not seeds:
        return
    starts = np.concatenate(list(seeds.values()))
    groups = np.concatenate([np.full(len(v), i) for i, v in seeds.items()])
    missing = np.array([counts[i] - zeros_represented(found[i], sizes[i]) for i in range(len(found))])
    x, ok = newton_batch(
        system, starts, groups, found, sizes, max_iterations, regions=regions, missing=missing, unresolved=noisy,
        rejected=rejected,
    )
    for i in seeds:
        found[i] = merged_roots(found[i], x[(groups == i) & ok], regions[i])


#: A root accepted where Newton stagnated must be resolved to this relative
#: accuracy: the determinant must turn like a simple zero on a circle of this
#: relative radius around it (see :func:`resolved_simple_zeros`).
RESOLVED_RADIUS = 1e-9


def resolved_simple_zeros(
    system: TransferSystem, values: np.ndarray, groups: np.ndarray, sizes: np.ndarray, points: int = 16
) -> np.ndarray:
    """Whether each value is a simple zero resolved to ``RESOLVED_RADIUS``.

    On a circle of radius ``RESOLVED_RADIUS * max(|S|, 1e-3 size)`` around the
    value, ``arg Delta`` must turn once, steadily (every step between 0.2 and 3
    times ``2 pi / points``).  A zero within half the radius of the centre
    does that; so does nothing else: where the computed determinant is
    rounding noise at that scale (ill-conditioned roots, the top of a lumped
    spectrum), a Newton iterate can stagnate far from the true root and the
    phase then jumps at random around the circle.  Values that fail are not
    kept as roots (the search goes on, and the recovery may take the dense
    formulation's value).
    """
    radius = RESOLVED_RADIUS * np.maximum(np.abs(values), 1e-3 * sizes)
    steps = circle_phase_steps(system, values, radius, groups, points)
    nominal = 2.0 * np.pi / points
    steady = np.all((steps > 0.2 * nominal) & (steps < 3.0 * nominal), axis=1)
    return steady & np.isfinite(steps).all(axis=1)


def _abandon_needless(
    x: np.ndarray, g: np.ndarray, state: np.ndarray, regions: list[SearchRegion], missing: np.ndarray | None
) -> None:
    """Stop iterates far outside their region, and those of speeds already satisfied."""
    # region bounds of each iterate, widened by half the region size
    bounds = np.array([(r.min_real, r.max_real, r.max_imag, r.size) for r in regions])[g]
    low, high, top, size = bounds.T
    far = 0.5 * size
    with np.errstate(invalid="ignore"):
        outside = (x.real < low - far) | (x.real > high + far) | (np.abs(x.imag) > top + far)
        outside |= ~np.isfinite(x)
        state[(state == 0) & outside] = 2
        if missing is None:
            return
        # zeros (2 per complex root, 1 per real root) converged inside each region
        inside = (state == 1) & (x.real >= low) & (x.real <= high) & (np.abs(x.imag) <= top)
        zeros = np.where(np.abs(x.imag) <= REAL_TOLERANCE * size, 1, 2) * inside
    found = np.bincount(g, weights=zeros, minlength=len(regions))
    satisfied = found[g] >= np.asarray(missing)[g]
    state[(state == 0) & satisfied] = 2


def merged_roots(found: np.ndarray, candidates: np.ndarray, region: SearchRegion) -> np.ndarray:
    """Add candidates inside the region that are new (up to conjugation)."""
    size = region.size
    out = list(found)
    for c in candidates:
        if not np.isfinite(c):
            continue
        c = complex(c.real, abs(c.imag))
        if abs(c.imag) <= REAL_TOLERANCE * size:
            c = complex(c.real, 0.0)
        if not region.contains(c):
            continue
        if any(abs(c - f) <= DUPLICATE_TOLERANCE * size for f in out):
            continue
        out.append(c)
    return np.array(out, dtype=complex)
