"""Characteristic exponents of a rotor on anisotropic supports by Hill's method.

The zeros of the harmonic chain's determinant
(:mod:`asymrotor_cli.solvers.hill_chain`) are found and counted in the search
region exactly as the roots of the time-invariant chain
(:func:`~asymrotor_cli.solvers.zero_search.search_zeros`).  They are not all
exponents: each exponent of the truncated system appears once per harmonic,
shifted by multiples of ``2 i Omega``, and the copies whose null vector sits
near the edge of the kept harmonics are wrong.  So:

* a zero is accepted only when its harmonic centre (the energy-weighted mean
  harmonic order of its null vector, :attr:`HarmonicModes.centres`) lies in
  ``[-1/2, 1/2]`` (to ``CENTRE_SLACK``), which picks one copy of each exponent,
  the one best represented by the kept harmonics;
* accepted zeros equal modulo ``2 i Omega`` are one exponent (inside a band of
  instability the exponents lock at ``Im S = Omega``, where the copies of
  centre ``-1/2`` and ``+1/2`` are conjugate);
* N starts at ``START_HARMONICS`` and is raised until the exponents no
  longer change (:func:`settled`: the counts, the least stable to
  ``HARMONIC_TOLERANCE``, every other to ``SETTLED_TOLERANCE``); the N used
  is reported, and a speed where N = ``MAX_HARMONICS`` is not enough is
  reported incomplete.

A rotor whose every field is round (equal principal second moments, as
given) is time-invariant in the fixed frame: a fixed-frame eigenvector
``e^{lambda t}`` is, in the rotating frame, ``u+`` in one harmonic and ``u-``
in the next, so N = 1 holds it exactly and no raising is needed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from asymrotor_cli.errors import OptionError
from asymrotor_cli.model.rotor import RotorModel
from asymrotor_cli.solvers.blas_threads import one_blas_thread
from asymrotor_cli.solvers.hill_chain import HarmonicModes, hill_system
from asymrotor_cli.solvers.root_sets import (
    Root,
    RootSet,
    SearchRegion,
    default_region,
    sorted_roots,
)
from asymrotor_cli.solvers.zero_counting import zeros_represented
from asymrotor_cli.solvers.zero_search import search_zeros

__all__ = [
    "START_HARMONICS",
    "MAX_HARMONICS",
    "HARMONIC_TOLERANCE",
    "SETTLED_TOLERANCE",
    "settled",
    "CENTRE_SLACK",
    "find_periodic_roots",
    "find_periodic_roots_series",
    "accepted_exponents",
    "exponent_count",
    "round_shaft",
]

#: Harmonics -N..N kept at first.
START_HARMONICS = 2
#: Largest N tried before the result is reported as not converged.
MAX_HARMONICS = 10
#: N is high enough when raising it by one moves the least stable exponent by
#: less than this times max(|S|, Omega) (and leaves the number of unstable
#: exponents unchanged): a tenth of the stability tolerance's 1e-8.  The
#: result at the larger N is returned, whose error is typically 100 times
#: smaller still (tests/test_hill.py, convergence table in docs/theory.md).
HARMONIC_TOLERANCE = 1e-9
#: ... and every other exponent by less than this.
SETTLED_TOLERANCE = 1e-6
#: Harmonic centres up to 1/2 + this are accepted (rounding of a centre that
#: is exactly 1/2 by symmetry).
CENTRE_SLACK = 1e-6


def round_shaft(model: RotorModel) -> bool:
    """Whether every field is round as given (equal principal second moments).

    Decided from the model's inputs, never from computed values.
    """
    return all(f.second_moment_xi == f.second_moment_eta for f in model.fields)


def _classify(s: complex, modes: HarmonicModes, index: int, speed: float) -> tuple[float, float, int]:
    """Principal fixed-frame whirl, forward share and principal harmonic of one root.

    Harmonic n of a root turns at ``omega'_n = Im S + 2 n Omega`` in the
    rotating frame; its components ``(xi + i eta)/2`` and ``conj(xi - i eta)/2``
    whirl in the fixed frame at ``Omega + omega'_n`` and ``Omega - omega'_n``.
    The principal frequency is that of the largest component; the forward
    share is the energy in components of non-negative frequency.
    """
    shapes = modes.shapes[index]  # (H, N, 4)
    xi, eta = shapes[:, :, 0], shapes[:, :, 1]
    plus = np.sum(np.abs(xi + 1j * eta) ** 2, axis=1)
    minus = np.sum(np.abs(xi - 1j * eta) ** 2, axis=1)
    rate = s.imag + 2.0 * modes.orders * speed
    frequencies = np.concatenate([speed + rate, speed - rate])
    energy = np.concatenate([plus, minus])
    total = float(energy.sum())
    largest = int(np.argmax(energy))
    order = int(modes.orders[largest % modes.orders.size])
    if total == 0.0:
        return float(frequencies[largest]), 1.0, order
    forward = float(energy[frequencies >= 0].sum()) / total
    return float(frequencies[largest]), forward, order


def accepted_exponents(zeros: np.ndarray, modes: HarmonicModes, speed: float) -> np.ndarray:
    """Indices of the zeros that are exponents: centre within 1/2, one per class modulo 2 i Omega.

    Parameters
    ----------
    zeros : numpy.ndarray
        Zeros of the harmonic determinant [1/s], upper half plane.
    modes : HarmonicModes
        Their harmonic amplitudes.
    speed : float
        Running speed Omega [rad/s].
    """
    centres = modes.centres
    candidates = np.flatnonzero(np.abs(centres) <= 0.5 + CENTRE_SLACK)
    candidates = candidates[np.argsort(np.abs(centres[candidates]), kind="stable")]
    kept: list[int] = []
    for i in candidates:
        duplicate = False
        for j in kept:
            for a, b in ((zeros[i], zeros[j]), (zeros[i], np.conj(zeros[j]))):
                shift = (a - b).imag / (2.0 * speed)
                k = round(shift)
                if k != 0 and abs(a - b - 2j * k * speed) <= 1e-7 * max(abs(a), speed):
                    duplicate = True
        if not duplicate:
            kept.append(int(i))
    return np.array(sorted(kept), dtype=int)


def exponent_count(values: np.ndarray, speed: float, tolerance: float = 1e-9) -> int:
    """Exponents (modulo 2 i Omega, conjugates counted) that upper-half-plane values stand for.

    A real value is one exponent; a value with ``Im S = Omega`` (modulo
    ``2 Omega``) is its own conjugate modulo ``2 i Omega``, one exponent; any
    other complex value stands for itself and its conjugate, two.
    """
    values = np.asarray(values, dtype=complex)
    scale = max(speed, 1.0)
    count = 0
    for s in values:
        offset = (s.imag - speed) / (2.0 * speed) if speed > 0 else math.nan
        locked = speed > 0 and abs(offset - round(offset)) * 2.0 * speed <= tolerance * max(abs(s), scale)
        real = abs(s.imag) <= tolerance * max(abs(s), scale)
        count += 1 if (real or locked) else 2
    return count


@dataclass(frozen=True)
class _Zeros:
    """Every zero of the harmonic determinant found at one speed, with its harmonic centre."""

    speed: float
    values: np.ndarray
    centres: np.ndarray

    def moved(self, speed: float, harmonics: int, region: SearchRegion) -> np.ndarray:
        """Starting points at another speed and N: each zero moved with its copy index.

        A zero of centre c is the copy ``S + 2 i k Omega`` (``k = -round(c)``) of an
        exponent S, so at a nearby speed it moves by about ``2 i k dOmega``; the
        copies that a larger N adds at its edges are added from the exponents
        (centre within 1/2).
        """
        k = -np.round(self.centres)
        seeds = [self.values + 2j * k * (speed - self.speed)]
        exponents = self.values[np.abs(self.centres) <= 0.5 + CENTRE_SLACK]
        edges = 2j * speed * np.array([-harmonics, harmonics], dtype=float)
        seeds.append((exponents[:, None] + edges[None, :]).ravel())
        out = np.concatenate(seeds)
        out = np.where(out.imag < 0, out.conj(), out)
        return out[np.abs(out.imag) <= region.max_imag]


def _copies(values: np.ndarray, speed: float, harmonics: int, region: SearchRegion) -> np.ndarray:
    """Exponents and their copies ``S + 2 i k Omega``, ``|k| <= N``, as starting points (upper half plane)."""
    shifts = 2j * speed * np.arange(-harmonics, harmonics + 1)
    copies = (np.asarray(values, dtype=complex)[:, None] + shifts[None, :]).ravel()
    copies = np.where(copies.imag < 0, copies.conj(), copies)
    return copies[np.abs(copies.imag) <= region.max_imag]


def _solve(model: RotorModel, speed: float, region: SearchRegion, harmonics: int,
           seeds: np.ndarray | None, max_rounds: int, same_speed: bool = False) -> tuple[RootSet, _Zeros]:
    """Accepted exponents at one speed with a fixed number of harmonics, and all zeros found.

    ``same_speed``: the seeds are this speed's zeros at another N, so no root
    can have met the real axis since (no axis-event starting points).
    """
    system = hill_system(model, speed, harmonics)
    search = search_zeros(
        system, model, [speed], [region], seeds=None if seeds is None or not seeds.size else [seeds],
        max_rounds=max_rounds, dense_fallback=False, axis_events=not same_speed,
    )
    zeros = search.zeros[0]
    region = search.regions[0]
    count, reliable = int(search.counts[0]), bool(search.reliable[0])
    rpm = speed * 30 / math.pi
    warnings = [f"at {rpm:.6g} rpm {note}" for note in search.notes[0]]
    found = zeros_represented(zeros, region.size)
    if not reliable:
        warnings.append(f"at {rpm:.6g} rpm the zero count on the search-region boundary did not converge")
    if found != count:
        warnings.append(
            f"at {rpm:.6g} rpm found {found} zeros of the harmonic determinant (N = {harmonics}) but the "
            f"argument principle counts {count} in the search region"
        )
    roots: list[Root] = []
    centres = np.zeros(0)
    if zeros.size:
        modes = system.harmonic_modes(zeros)
        centres = modes.centres
        for i in accepted_exponents(zeros, modes, speed):
            s = complex(zeros[i])
            whirl, fraction, order = _classify(s, modes, int(i), speed)
            share = float(modes.weights[i, order + harmonics])
            roots.append(Root(s, whirl, fraction, speed, harmonic_order=order, harmonic_share=share))
    result = RootSet(
        speed=speed, roots=sorted_roots(roots), region=region, method="hill",
        complete=reliable and found == count, zero_count=count, warnings=tuple(warnings), harmonics=harmonics,
    )
    return result, _Zeros(speed, zeros, centres)


def _exponent_gap(a: complex, b: complex, speed: float) -> float:
    """Distance between two exponents modulo ``2 i Omega`` (conjugates equal) [1/s]."""
    wrap = 2.0 * speed
    gaps = []
    for x in (a, a.conjugate()):
        d = b - x
        gaps.append(abs(complex(d.real, d.imag - wrap * round(d.imag / wrap))))
    return min(gaps)


def settled(coarse: RootSet, fine: RootSet) -> bool:
    """Whether raising N from ``coarse`` to ``fine`` left the exponents in place.

    The same number of exponents and of unstable exponents, the least stable
    one moved by at most ``HARMONIC_TOLERANCE`` and every other by at most
    ``SETTLED_TOLERANCE`` (relative to max(|S|, Omega); a copy near the edge of
    the harmonics that passed the centre test moves by order one).
    """
    speed = fine.speed
    a, b = coarse.values, fine.values
    if exponent_count(a, speed) != exponent_count(b, speed):
        return False
    unstable = [np.array([r.value for r in x.unstable]) for x in (coarse, fine)]
    if exponent_count(unstable[0], speed) != exponent_count(unstable[1], speed):
        return False
    for value in b:
        gap = min((_exponent_gap(x, value, speed) for x in a), default=math.inf)
        if gap > SETTLED_TOLERANCE * max(abs(value), speed):
            return False
    low, high = coarse.least_stable, fine.least_stable
    if low is None or high is None:
        return low is high
    return _exponent_gap(low.value, high.value, speed) <= HARMONIC_TOLERANCE * max(abs(high.value), speed)


@one_blas_thread
def find_periodic_roots(
    model: RotorModel,
    speed: float,
    *,
    region: SearchRegion | None = None,
    harmonics: int | None = None,
    previous: RootSet | None = None,
    frequency_factor: float | None = None,
    max_rounds: int = 8,
) -> RootSet:
    """The characteristic exponents of a rotor with anisotropic supports at one speed.

    Parameters
    ----------
    model : RotorModel
        The lumped rotor.
    speed : float
        Running speed Omega [rad/s], positive.
    region : SearchRegion, optional
        Where to search (default :func:`~asymrotor_cli.solvers.root_sets.default_region`).
    harmonics : int, optional
        Keep harmonics -N..N with this N; default: adaptive from
        ``START_HARMONICS`` (N = 1 for a round shaft, exact).
    previous : RootSet, optional
        Exponents at a nearby speed (starting points).
    frequency_factor : float, optional
        Overrides ``model.frequency_factor`` for the default region.
    max_rounds : int
        Search rounds with fresh starting points.

    Returns
    -------
    RootSet
        ``method == "hill"``; ``roots`` the accepted exponents (one per
        conjugate pair, upper half plane), each with its principal harmonic;
        ``zero_count`` the zeros of the harmonic determinant in the region
        (all copies); ``harmonics`` the N used.  ``complete`` is False when
        the search fell short of the count or N did not converge (with a
        warning).
    """
    if not speed > 0:
        raise OptionError(
            f"Hill's method needs a positive running speed (got {speed * 30 / math.pi:.6g} rpm): "
            "at standstill the anisotropic supports make no periodic terms; use a small positive speed"
        )
    if region is None:
        region = default_region(model, speed, frequency_factor)
    start = None if previous is None or not len(previous.roots) else previous.values
    return _adaptive(model, speed, region, harmonics, start, None, max_rounds)[0]


def _adaptive(model: RotorModel, speed: float, region: SearchRegion, harmonics: int | None,
              exponents: np.ndarray | None, zeros: _Zeros | None, max_rounds: int) -> tuple[RootSet, _Zeros]:
    """N fixed, 1 for a round shaft, or raised from START_HARMONICS until the exponents settle."""
    first = harmonics if harmonics is not None else (1 if round_shaft(model) else START_HARMONICS)
    if zeros is not None:
        seeds = zeros.moved(speed, first, region)
    elif exponents is not None:
        seeds = _copies(exponents, speed, first, region)
    else:
        seeds = None
    coarse, coarse_zeros = _solve(model, speed, region, first, seeds, max_rounds)
    if harmonics is not None or first == 1:
        return coarse, coarse_zeros
    for n in range(first + 1, MAX_HARMONICS + 1):
        fine, fine_zeros = _solve(model, speed, region, n, coarse_zeros.moved(speed, n, region), max_rounds,
                                  same_speed=True)
        if settled(coarse, fine):
            return fine, fine_zeros
        coarse, coarse_zeros = fine, fine_zeros
    rpm = speed * 30 / math.pi
    unsettled = replace(
        coarse, complete=False,
        warnings=(*coarse.warnings, f"at {rpm:.6g} rpm Hill's method did not converge in N up to {MAX_HARMONICS}"),
    )
    return unsettled, coarse_zeros


def find_periodic_roots_series(
    model: RotorModel,
    speeds: "np.ndarray | list[float]",
    *,
    regions: list[SearchRegion] | None = None,
    harmonics: int | None = None,
    previous: RootSet | None = None,
    frequency_factor: float | None = None,
    max_rounds: int = 8,
) -> tuple[RootSet, ...]:
    """:func:`find_periodic_roots` at a series of speeds, each starting from the last."""
    speeds = [float(s) for s in speeds]
    if regions is None:
        regions = [default_region(model, s, frequency_factor) for s in speeds]
    out = []
    zeros: _Zeros | None = None
    start = None if previous is None or not len(previous.roots) else previous.values
    for speed, region in zip(speeds, regions):
        found, zeros = _adaptive(model, speed, region, harmonics, start, zeros, max_rounds)
        out.append(found)
    return tuple(out)
