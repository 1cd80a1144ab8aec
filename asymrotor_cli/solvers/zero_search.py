"""The search for every zero of a boundary determinant in a region, at a block of speeds.

The rounds of :func:`search_zeros` run on any system with the interface of
:class:`~asymrotor_cli.solvers.transfer.TransferSystem` (``evaluate`` and
``speeds``): the time-invariant chain and the harmonic chain of
:mod:`asymrotor_cli.solvers.hill_chain`.  The number of zeros is counted by
the argument principle (:mod:`asymrotor_cli.solvers.zero_counting`); deflated
Newton (:mod:`asymrotor_cli.solvers.newton`) is started from the given seeds
(continuation), from points where roots meet the real axis, and from fresh
points, until the zeros found account for the count; what is still missing
goes to :func:`~asymrotor_cli.solvers.root_recovery.recover_roots`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from asymrotor_cli.errors import OptionError
from asymrotor_cli.model.limits import MAX_REGION_ZEROS
from asymrotor_cli.model.rotor import RotorModel
from asymrotor_cli.solvers.newton import newton_round
from asymrotor_cli.solvers.root_recovery import (
    NOISY_REJECTIONS,
    distinct_zeros,
    grown_region,
    recover_roots,
)
from asymrotor_cli.solvers.root_sets import (
    CONTINUATION_ITERATIONS,
    DENSE_FALLBACK_STATIONS,
    SearchRegion,
)
from asymrotor_cli.solvers.transfer import TransferSystem
from asymrotor_cli.solvers.zero_counting import (
    multiple_zeros_near,
    with_multiplicities,
    zero_counts,
    zeros_represented,
)

__all__ = ["ZeroSearch", "search_zeros", "seed_points", "axis_event_seeds", "AXIS_EVENT_DISTANCE"]


@dataclass(frozen=True)
class ZeroSearch:
    """The zeros found at each speed of a block, with their certification.

    Parameters
    ----------
    zeros : list of numpy.ndarray
        Distinct zeros found per speed [1/s] (upper half plane, real zeros on
        the axis).
    counts : numpy.ndarray
        Zeros counted by the argument principle per speed (2 per complex
        zero, 1 per real one), int.
    reliable : numpy.ndarray
        Whether each count converged, bool.
    regions : list of SearchRegion
        The regions counted (grown a little where a zero sat on the boundary).
    notes : list of list of str
        What the recovery did, per speed.
    """

    zeros: list
    counts: np.ndarray
    reliable: np.ndarray
    regions: list
    notes: list


def seed_points(
    region: SearchRegion, count: int, round_index: int, found: np.ndarray | None = None
) -> np.ndarray:
    """Starting points for a search round.

    When an odd number of zeros is missing a real root is missing; real
    roots of an asymmetric rotor are born in pairs where a complex pair meets
    the real axis, so the first round tries the real axis around the real
    roots already found (and their mirror images) before anything else.
    Otherwise the first round puts points along the imaginary axis slightly
    into the stable half plane (where lightly damped roots live) and a few
    near the real axis; later rounds scatter points over the whole region,
    half of them near the imaginary axis.
    """
    size = region.size
    rng = np.random.default_rng(12345 + round_index)
    n = max(8, 2 * count) * (round_index + 1)
    if round_index == 0 and count % 2 == 1:
        real = np.array([] if found is None else found[found.imag == 0].real)
        around = np.concatenate([-real, real * 0.5, real * 1.5, real - 0.02 * size, real + 0.02 * size])
        grid = np.linspace(-0.05 * size, 0.05 * size, 7)
        return np.concatenate([around, grid]).astype(complex)
    if round_index == 0:
        imag = np.linspace(0.0, region.max_imag, n + 1)[1:] * (1 - 0.5 / n)
        near_axis = -0.01 * region.max_imag / n + 1j * imag
        real_axis = np.linspace(region.min_real, region.max_real, 5)[1:-1] * 0.05 + 1e-3j * size
        return np.concatenate([near_axis, real_axis])
    re = rng.uniform(region.min_real, region.max_real, n)
    im = rng.uniform(0.0, region.max_imag, n)
    re[: n // 2] *= 0.05
    return re + 1j * im


#: Complex roots this close to the real axis, and real roots this close to
#: each other (relative to the region size), may be about to turn into a pair
#: of real roots or a complex pair: see :func:`_axis_event_seeds`.
AXIS_EVENT_DISTANCE = 0.02


def axis_event_seeds(seeds: np.ndarray, size: float) -> np.ndarray:
    """Extra starting points for roots about to meet on, or leave, the real axis.

    Continuation moves each root on its own, but where a complex pair reaches
    the real axis it becomes two real roots (and two real roots that meet
    become a complex pair): one starting point cannot find both.  For every
    complex seed within ``AXIS_EVENT_DISTANCE * size`` of the axis this adds
    the two real points ``Re +- |Im|``, and for every two neighbouring real
    seeds that close to each other a complex point between them.  Surplus
    iterates are abandoned as soon as the zero count at their speed is met.
    """
    near = AXIS_EVENT_DISTANCE * size
    low = seeds[(seeds.imag != 0) & (np.abs(seeds.imag) < near)]
    extra = [low.real - np.abs(low.imag), low.real + np.abs(low.imag)]
    real = np.sort(seeds[seeds.imag == 0].real)
    if real.size > 1:
        gap = np.diff(real)
        close = gap < near
        extra.append(0.5 * (real[1:] + real[:-1])[close] + 0.5j * gap[close])
    return np.concatenate(extra).astype(complex)


def search_zeros(
    system: TransferSystem,
    model: RotorModel,
    speeds: list[float],
    regions: list[SearchRegion],
    *,
    seeds: "list[np.ndarray] | None" = None,
    known: np.ndarray | None = None,
    max_rounds: int = 8,
    dense_fallback: bool = True,
    axis_events: bool = True,
) -> ZeroSearch:
    """Every zero of the system's determinant in each speed's region, certified by count.

    Kept whole: the search rounds (continued roots, axis-event seeds, fresh
    seeds, recovery) share the per-speed counts and found lists, and their
    order is the algorithm.

    Parameters
    ----------
    system : TransferSystem or HillSystem
        Boundary determinant at the block's speeds (speed index i = speeds[i]).
    model : RotorModel
        The rotor (for the dense recovery).
    speeds : list of float
        Running speeds [rad/s].
    regions : list of SearchRegion
        Search region per speed.
    seeds : list of numpy.ndarray, optional
        Starting points per speed (continuation) [1/s].
    known : numpy.ndarray, optional
        Roots at the previous speed [1/s], for the axis-event seeds.
    max_rounds : int
        Rounds of fresh starting points before a speed is left incomplete.
    dense_fallback : bool
        Whether the recovery may use the dense formulation (time-invariant
        systems only).
    axis_events : bool
        Whether to start from where continued roots may have met on, or
        left, the real axis (:func:`axis_event_seeds`); needless when the
        seeds are zeros of a related system at the same speed.

    Returns
    -------
    ZeroSearch
    """
    p = len(speeds)
    sizes = np.array([r.size for r in regions])
    counts, reliable = zero_counts(system, regions, list(range(p)))
    regions = list(regions)
    for grow in (1.013, 1.031):
        # A root (almost) on the boundary keeps the phase from settling: move
        # the boundary a little outwards and count again.
        retry = [i for i in range(p) if not reliable[i]]
        if not retry:
            break
        moved = [grown_region(regions[i], grow) for i in retry]
        new_counts, new_reliable = zero_counts(system, moved, retry)
        for j, i in enumerate(retry):
            if new_reliable[j]:
                regions[i], counts[i], reliable[i] = moved[j], new_counts[j], True
    sizes = np.array([r.size for r in regions])
    crowded = [i for i in range(p) if counts[i] > MAX_REGION_ZEROS]
    if crowded:
        i = crowded[0]
        raise OptionError(
            f"the search region at {speeds[i] * 30 / np.pi:.6g} rpm holds {int(counts[i])} roots, more than the "
            f"{MAX_REGION_ZEROS} a search may follow: lower the frequency factor or the top speed (the region "
            "reaches whirl frequencies of frequency_factor x top speed), or mesh the rotor more coarsely"
        )
    found = [np.zeros(0, dtype=complex) for _ in range(p)]
    noisy = np.zeros(p, dtype=int)  # converged iterates rejected as unresolved, per speed
    rejected: list[list[complex]] = [[] for _ in range(p)]  # and where they stalled
    if seeds:
        newton_round(
            system, dict(enumerate(seeds)), found, counts, sizes, regions, noisy, CONTINUATION_ITERATIONS,
            rejected,
        )
        # Roots that met on (or left) the real axis since the anchor speed:
        # start from the axis near where continuation expected them.
        known = np.zeros(0, dtype=complex) if known is None else np.asarray(known, dtype=complex)
        events = {
            i: axis_event_seeds(np.concatenate([seeds[i], known]), sizes[i])
            for i in range(p)
            if axis_events and zeros_represented(found[i], sizes[i]) < counts[i]
        }
        newton_round(system, {i: e for i, e in events.items() if e.size}, found, counts, sizes, regions, noisy,
                     rejected=rejected)
    dense_recovery = dense_fallback and model.station_count <= DENSE_FALLBACK_STATIONS
    for round_index in range(max_rounds):
        # A speed where converged iterates keep failing the resolution test has a
        # determinant that is noise at the 1e-9 scale: more starting points only
        # find more noise, and the recovery (dense roots) decides there.
        short = [
            i for i in range(p)
            if zeros_represented(found[i], sizes[i]) < counts[i] and not (dense_recovery and noisy[i] >= NOISY_REJECTIONS)
        ]
        if not short:
            break
        fresh = {
            i: seed_points(regions[i], counts[i] - zeros_represented(found[i], sizes[i]), round_index, found[i])
            for i in short
        }
        newton_round(system, fresh, found, counts, sizes, regions, noisy, rejected=rejected)
        for i in short:
            # where iterates stalled on a multiple or nearly multiple zero
            if rejected[i] and zeros_represented(found[i], sizes[i]) < counts[i]:
                found[i] = multiple_zeros_near(system, found[i], rejected[i], i, regions[i])
                rejected[i] = []
    for i in range(p):
        if zeros_represented(found[i], sizes[i]) < counts[i] and found[i].size:
            found[i] = with_multiplicities(system, found[i], i, sizes[i])
    notes: list[list[str]] = [[] for _ in range(p)]
    for i in range(p):
        found[i] = distinct_zeros(system, found[i], i, sizes[i])
        if zeros_represented(found[i], sizes[i]) != counts[i]:
            found[i], notes[i] = recover_roots(
                model, system, speeds[i], i, regions[i], found[i], int(counts[i]), dense_fallback
            )
    return ZeroSearch(found, counts, reliable, regions, notes)
