"""Complex eigenvalues of a rotor at one running speed, with a certified count.

The transfer-matrix roots are found by Newton's method on the boundary
determinant with deflation of the roots already found (the paper's eq. 24,
corrected in the reading notes), applied to a batch of iterates at once
(each iterate is deflated by all the others, which is the Aberth-Ehrlich form
of the same step).  The number of zeros inside the search region is counted
independently by the argument principle on the region's boundary; the search
keeps adding starting points until the roots found account for every zero, and
reports the result as incomplete otherwise.

The dense formulation (:mod:`asymrotor_cli.solvers.dense_eigenproblem`) is available as a second
method and as a fallback.
"""

from __future__ import annotations

import numpy as np

from asymrotor_cli.errors import OptionError
from asymrotor_cli.model.rotor import RotorModel
from asymrotor_cli.solvers.blas_threads import one_blas_thread
from asymrotor_cli.solvers.boundary_systems import boundary_system
from asymrotor_cli.solvers.newton import newton_batch
from asymrotor_cli.solvers.root_recovery import (
    certified_root_set,
    checked_dense_root_set,
    dense_root_set,
)
from asymrotor_cli.solvers.root_sets import (
    Root,
    RootSet,
    SearchRegion,
    classify_root,
    default_region,
    sorted_roots,
)
from asymrotor_cli.solvers.transfer import transfer_system
from asymrotor_cli.solvers.zero_search import search_zeros

__all__ = [
    "predicted_values",
    "find_roots",
    "polish_roots",
    "find_roots_series",
]


def predicted_values(previous: RootSet, speed: float) -> np.ndarray:
    """Starting points at a new speed from the roots at a nearby speed.

    A complex root keeps its fixed-frame whirl frequency omega_f, so its
    rotating-frame frequency becomes ``|omega_f - speed|``; a real
    (synchronous) root stays real.

    Parameters
    ----------
    previous : RootSet
        Roots at a nearby speed.
    speed : float
        The new running speed [rad/s].
    """
    out = []
    for root in previous.roots:
        if root.value.imag == 0.0:
            out.append(root.value)
        else:
            out.append(complex(root.value.real, abs(root.whirl_frequency - speed)))
    return np.array(out, dtype=complex)


@one_blas_thread
def find_roots(
    model: RotorModel,
    speed: float,
    *,
    region: SearchRegion | None = None,
    method: str = "tmm",
    previous: RootSet | None = None,
    frequency_factor: float | None = None,
    max_rounds: int = 8,
    dense_fallback: bool = True,
) -> RootSet:
    """Every eigenvalue of the rotor inside a search region at one speed.

    Parameters
    ----------
    model : RotorModel
        The lumped rotor.
    speed : float
        Running speed Omega [rad/s].
    region : SearchRegion, optional
        Where to search.  By default every root whose fixed-frame whirl
        frequency is below ``frequency_factor`` times the top speed of the
        model's speed range (or of ``speed`` when it has none).
    method : {"tmm", "dense"}
        Transfer-matrix determinant (with certified count) or dense matrices.
    previous : RootSet, optional
        Roots at a nearby speed, used as starting points (continuation).
    frequency_factor : float, optional
        Overrides ``model.frequency_factor`` for the default region.
    max_rounds : int
        Search rounds with new starting points before giving up.
    dense_fallback : bool
        Whether an incomplete search may take starting points (and, as a
        last resort, roots) from the dense formulation, for models of up to
        :data:`DENSE_FALLBACK_STATIONS` stations.

    Returns
    -------
    RootSet
    """
    if region is None:
        region = default_region(model, speed, frequency_factor)
    return find_roots_series(
        model, [speed], regions=[region], method=method, previous=previous, max_rounds=max_rounds,
        dense_fallback=dense_fallback,
    )[0]


def polish_roots(
    model: RotorModel,
    speed: float,
    starts: "np.ndarray | list[complex]",
    *,
    region: SearchRegion | None = None,
    harmonics: int | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Newton-converge a few roots from nearby starting points, without certification.

    Every starting point is iterated with the deflated Newton step of
    :func:`find_roots`, deflated by the other iterates (so that two starting
    points do not settle on the same root).  Nothing is counted: the values
    are roots of the determinant but there is no guarantee that they are all
    the roots anywhere.  Use it to follow known roots between speeds whose
    root sets were certified (e.g. to locate where one real part crosses
    zero), and certify the speed finally reported with :func:`find_roots`.

    Parameters
    ----------
    model : RotorModel
        The lumped rotor.
    speed : float
        Running speed Omega [rad/s].
    starts : array_like of complex
        Starting points [1/s] in the rotating frame, e.g. roots at a nearby
        speed moved by :func:`predicted_values`; upper half plane.
    region : SearchRegion, optional
        Sets the tolerances and the distance beyond which an iterate is
        abandoned (default: :func:`default_region`).
    harmonics : int, optional
        For a rotor with anisotropic supports: N of Hill's method (the
        ``harmonics`` of the root set the starts come from; default
        ``START_HARMONICS + 1``).

    Returns
    -------
    tuple of numpy.ndarray
        Final iterates (upper half plane, real roots on the real axis) and a
        boolean mask of those that converged, each of shape (len(starts),).
    """
    if region is None:
        region = default_region(model, speed)
    starts = np.atleast_1d(np.asarray(starts, dtype=complex)).ravel()
    starts = np.where(starts.imag < 0, starts.conj(), starts)
    if model.has_anisotropic_supports():
        from asymrotor_cli.solvers.periodic_roots import START_HARMONICS

        system = boundary_system(model, float(speed), START_HARMONICS + 1 if harmonics is None else harmonics)
    else:
        system = boundary_system(model, float(speed))
    x, ok = newton_batch(
        system, starts, np.zeros(starts.size, dtype=int), [np.zeros(0, dtype=complex)],
        np.array([region.size]), regions=[region],
    )
    x = np.where(x.imag < 0, x.conj(), x)
    return x, ok


def find_roots_series(
    model: RotorModel,
    speeds: "np.ndarray | list[float]",
    *,
    regions: list[SearchRegion] | None = None,
    method: str = "tmm",
    previous: RootSet | None = None,
    frequency_factor: float | None = None,
    max_rounds: int = 8,
    block: int = 16,
    guesses: "list[RootSet | None] | None" = None,
    dense_fallback: bool = True,
) -> tuple[RootSet, ...]:
    """Roots at a series of speeds, with continuation from speed to speed.

    The speeds are processed in blocks evaluated together (one batched
    transfer chain per block); the roots at the last speed of a block are
    the starting points of the next block.  Every speed is certified on its
    own by the argument principle; a speed whose count is not met by the
    continued roots gets its own search with fresh starting points.

    Parameters
    ----------
    model : RotorModel
        The lumped rotor.
    speeds : array_like of float
        Running speeds [rad/s], ideally ordered.
    regions : list of SearchRegion, optional
        Search region per speed (default: :func:`default_region`).
    method : {"tmm", "dense"}
        Transfer-matrix determinant or dense matrices.
    previous : RootSet, optional
        Roots at a speed near the first one (continuation).
    frequency_factor : float, optional
        Overrides ``model.frequency_factor`` for the default regions.
    max_rounds : int
        Search rounds with new starting points before a speed is reported
        incomplete.
    block : int
        Speeds evaluated together.
    guesses : list of RootSet or None, optional
        Per speed, roots of a neighbouring model at the same speed (e.g. the
        previous value of a parameter scan): used as the starting points at
        that speed instead of continuation in speed.
    dense_fallback : bool
        See :func:`find_roots`.

    Returns
    -------
    tuple of RootSet
    """
    speeds = [float(s) for s in speeds]
    if regions is None:
        regions = [default_region(model, s, frequency_factor) for s in speeds]
    if len(regions) != len(speeds):
        raise OptionError("need one search region per speed")
    if guesses is not None and len(guesses) != len(speeds):
        raise OptionError("need one guess (or None) per speed")
    if method == "dense":
        return tuple(checked_dense_root_set(model, s, r) for s, r in zip(speeds, regions))
    if method == "floquet":
        from asymrotor_cli.solvers.floquet_roots import floquet_root_set

        # at standstill nothing turns: the equations are time-invariant, solved exactly by the dense formulation
        return tuple(floquet_root_set(model, s, r) if s != 0.0 else dense_root_set(model, s, r)
                     for s, r in zip(speeds, regions))
    if method == "tmm" and model.has_anisotropic_supports():
        # periodic coefficients: Hill's method in the same chain
        return _periodic_series(model, speeds, regions, previous, guesses, max_rounds)
    if method != "tmm":
        raise OptionError(f"unknown method {method!r}; expected 'tmm', 'dense' or 'floquet'")
    out: list[RootSet] = []
    anchor = previous
    start = 0
    if guesses is not None and all(g is not None and len(g.roots) for g in guesses):
        for first in range(0, len(speeds), block):
            sl = slice(first, first + block)
            out.extend(
                _search_block(model, speeds[sl], regions[sl], None, max_rounds, guesses=guesses[sl],
                              dense_fallback=dense_fallback)
            )
        return tuple(out)
    if anchor is None and speeds:
        # a fresh search at the first speed alone, then continuation from it
        out.extend(_search_block(model, speeds[:1], regions[:1], None, max_rounds, dense_fallback=dense_fallback))
        anchor, start = out[0], 1
    before = None
    while start < len(speeds):
        chunk = speeds[start : start + block]
        sets = _search_block(
            model, chunk, regions[start : start + block], anchor, max_rounds, before, dense_fallback=dense_fallback
        )
        out.extend(sets)
        anchor, before = sets[-1], (sets[-2] if len(sets) > 1 else anchor)
        start += block
    return tuple(out)


def _periodic_series(
    model: RotorModel,
    speeds: list[float],
    regions: list[SearchRegion],
    previous: RootSet | None,
    guesses: "list[RootSet | None] | None",
    max_rounds: int,
) -> tuple[RootSet, ...]:
    """Exponents by Hill's method, continued in speed or started from per-speed guesses.

    At standstill the anisotropic supports are time-invariant (the rotor frame
    does not turn): the roots there are the dense formulation's, exact.
    """
    from asymrotor_cli.solvers.periodic_roots import find_periodic_roots

    out: list[RootSet] = []
    for i, (speed, region) in enumerate(zip(speeds, regions)):
        start = guesses[i] if guesses is not None and guesses[i] is not None else previous
        if speed == 0.0:
            found = dense_root_set(model, speed, region)
        else:
            found = find_periodic_roots(model, speed, region=region, previous=start, max_rounds=max_rounds)
        out.append(found)
        previous = found
    return tuple(out)


def _seeds_for(anchor: RootSet, before: RootSet | None, speeds: list[float]) -> list[np.ndarray]:
    """Starting points at each speed from the roots at one or two earlier speeds.

    Each root of the anchor set is extrapolated linearly in speed from its
    match in the set before (the root nearest to where the constant-whirl
    predictor puts it), or moved by :func:`predicted_values` when there is
    no set before or no clear match.
    """
    base = [predicted_values(anchor, s) for s in speeds]
    if before is None or not len(before.roots) or before.speed == anchor.speed:
        return base
    back = predicted_values(anchor, before.speed)
    previous = before.values
    size = anchor.region.size
    velocity = np.zeros(len(anchor.roots), dtype=complex)
    usable = np.zeros(len(anchor.roots), dtype=bool)
    for j, target in enumerate(back):
        gaps = np.abs(previous - target)
        nearest = int(np.argmin(gaps))
        if gaps[nearest] < 0.02 * size and (anchor.values[j].imag == 0) == (previous[nearest].imag == 0):
            velocity[j] = (anchor.values[j] - previous[nearest]) / (anchor.speed - before.speed)
            usable[j] = True
    out = []
    for s, constant in zip(speeds, base):
        linear = anchor.values + velocity * (s - anchor.speed)
        linear = np.where(linear.imag < 0, linear.conj(), linear)
        out.append(np.where(usable, linear, constant))
    return out


def _search_block(
    model: RotorModel,
    speeds: list[float],
    regions: list[SearchRegion],
    anchor: RootSet | None,
    max_rounds: int,
    before: RootSet | None = None,
    guesses: "list[RootSet] | None" = None,
    dense_fallback: bool = True,
) -> list[RootSet]:
    """Certified roots at a block of speeds evaluated in one batched chain."""
    system = transfer_system(model, np.array(speeds))
    p = len(speeds)
    seeds: list[np.ndarray] | None = None
    known = None
    if guesses is not None:
        seeds = [g.values for g in guesses]
    elif anchor is not None and len(anchor.roots):
        seeds = _seeds_for(anchor, before, speeds)
        known = anchor.values
    search = search_zeros(
        system, model, speeds, regions, seeds=seeds, known=known, max_rounds=max_rounds, dense_fallback=dense_fallback
    )
    found = search.zeros
    all_values = np.concatenate(found) if p else np.zeros(0, dtype=complex)
    all_groups = np.concatenate([np.full(f.size, i) for i, f in enumerate(found)])
    shapes = (
        system.mode_shapes(all_values, all_groups if p > 1 else None)
        if all_values.size
        else np.zeros((0, model.station_count, 4), dtype=complex)
    )
    sets = []
    offset = 0
    for i, speed in enumerate(speeds):
        n = found[i].size
        roots = []
        for s, shape in zip(found[i], shapes[offset : offset + n]):
            whirl, fraction = classify_root(complex(s), shape[:, 0:2], speed)
            roots.append(Root(complex(s), whirl, fraction, speed))
        offset += n
        sets.append(
            certified_root_set(
                speed, sorted_roots(roots), search.regions[i], int(search.counts[i]), bool(search.reliable[i]),
                search.notes[i],
            )
        )
    return sets
