"""Steady forced response of the periodic system by harmonic balance (pure numerics).

With a support that is anisotropic in the fixed frame, the rotating-frame
equations of motion of an asymmetric shaft are periodic with the period
``pi / Omega`` (:mod:`asymrotor_cli.solvers.floquet` derives them)::

    M q'' + C q' + K q + sum_s E_s G(t) [(P_k + Omega P_c Jrot) u_s + P_c u_s'] = F(t)
    G(t) = R(-2 Omega t) = e^{2 i Omega t} G+ + e^{-2 i Omega t} G-,   G+- = (I +- i Jrot) / 2

``M, C, K`` the time-invariant matrices of the isotropic parts
(:func:`asymrotor_cli.solvers.dense_assembly.station_matrices` and the shaft),
``u_s`` the rotating-frame translation of support station ``s`` (``E_s``
places it), ``P_k = [[d, s], [s, -d]]`` and ``P_c`` the anisotropic parts of
its fixed-frame stiffness and damping.

Harmonic balance
----------------
A load ``F(t) = Re(F* e^{i w t})`` with ``w = m Omega`` (unbalance: a constant
rotor-fixed force, ``m = 0``; gravity: the weight turning backwards,
``m = -1``) has the steady response ``q(t) = Re sum_n Q_n e^{i w_n t}``,
``w_n = w + 2 n Omega``: ``G+`` lifts a harmonic by ``2 Omega`` and ``G-``
lowers it.  Balancing ``e^{i w_n t}``::

    D(w_n) Q_n + sum_s E_s G+ [P_k + Omega P_c Jrot + i w_{n-1} P_c] u_{s,n-1}
               + sum_s E_s G- [P_k + Omega P_c Jrot + i w_{n+1} P_c] u_{s,n+1} = F* delta_n0

with ``D(w) = K + i w C - w^2 M``: a block-tridiagonal system in ``n = -N..N``
(sparse; solved by SuperLU).  It is exact for an isotropic support (only
``n = 0``) and for a round shaft (only ``n = 0, -1``: the fixed-frame system is
time-invariant); otherwise ``N`` is raised from 1 until the fixed-frame
components change by at most :data:`TOLERANCE` of the largest.

Fixed frame
-----------
With ``X, Y`` the xi and eta entries of ``Q_n``, ``r = x + i y = (xi + i eta)
e^{i Omega t}`` receives ``(X + i Y)/2`` at the whirl order ``m + 2n + 1`` and
``conj(X - i Y)/2`` at the order ``1 - m - 2n``: the response is the whirl
spectrum ``r(t) = sum_k c_k e^{i k Omega t}`` (``k > 0`` forward, ``k < 0``
backward whirl at ``|k|`` times the running speed).  Unbalance gives the odd
orders (1x and 3x forward and backward, ...), gravity the even ones (0x sag,
2x and 4x, ...).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from asymrotor_cli.model.rotor import RotorModel
from asymrotor_cli.solvers.dense_assembly import DOFS, JROT

__all__ = [
    "TOLERANCE",
    "MAX_HARMONICS",
    "WhirlSpectrum",
    "harmonic_amplitudes",
    "load_spectrum",
    "combined_spectrum",
]

#: Convergence of the truncation: largest change of a fixed-frame component
#: between ``N`` and ``N + 1`` harmonics, relative to the largest component [-].
TOLERANCE: float = 1e-10
#: Largest number of harmonics ``N`` (``2 N + 1`` rotating-frame harmonics).
MAX_HARMONICS: int = 12

_RAISE = 0.5 * (np.eye(2) + 1j * JROT)  # G+
_LOWER = 0.5 * (np.eye(2) - 1j * JROT)  # G-


@dataclass(frozen=True)
class WhirlSpectrum:
    """Fixed-frame steady response as whirl harmonics at one speed.

    ``x + i y = sum_k coefficients[k] e^{i orders[k] Omega t}`` at every station [m].

    Parameters
    ----------
    speed : float
        Running speed Omega [rad/s].
    orders : numpy.ndarray
        Whirl orders k, integers, increasing (positive: forward, negative:
        backward, 0: static).
    coefficients : numpy.ndarray
        Complex amplitudes, shape (len(orders), N stations) [m].
    harmonics : int
        Rotating-frame harmonics ``N`` of the last solve (``2 N + 1`` in all).
    change : float
        Largest change of a coefficient at the last increase of ``N``,
        relative to the largest coefficient [-] (0 where the truncation is exact).
    converged : bool
        Whether ``change <= TOLERANCE`` was reached by :data:`MAX_HARMONICS`.
    """

    speed: float
    orders: np.ndarray
    coefficients: np.ndarray
    harmonics: int
    change: float
    converged: bool

    def component(self, order: int) -> np.ndarray:
        """The complex amplitude of one whirl order at every station [m]; zeros if absent."""
        where = np.flatnonzero(self.orders == order)
        if where.size == 0:
            return np.zeros(self.coefficients.shape[1], dtype=complex)
        return self.coefficients[int(where[0])].copy()


def _support_terms(model: RotorModel, speed: float) -> list[tuple[int, np.ndarray, np.ndarray]]:
    """``(station, P_k + Omega P_c Jrot, P_c)`` of every anisotropic support."""
    terms = []
    for support in model.supports:
        if not support.anisotropic:
            continue
        p_k, p_c = support.coefficients_at(speed).anisotropy_matrices()
        terms.append((support.station_index, p_k + speed * p_c @ JROT, p_c))
    return terms


def _time_invariant(model: RotorModel, speed: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    from asymrotor_cli.solvers.dense_assembly import shaft_stiffness, station_matrices

    mass, damping, stiffness = station_matrices(model, speed)
    return mass, damping, stiffness + shaft_stiffness(model)


def harmonic_amplitudes(
    model: RotorModel, speed: float, load: np.ndarray, frequency_order: int, harmonics: int
) -> np.ndarray:
    """Rotating-frame harmonics ``Q_n`` of the steady response to one load.

    Parameters
    ----------
    model : RotorModel
        The rotor; supports may be anisotropic.
    speed : float
        Running speed Omega [rad/s], positive.
    load : numpy.ndarray
        Complex amplitude ``F*`` of the rotating-frame load, shape (4N,)
        [N, N m]: ``F(t) = Re(F* e^{i m Omega t})``.
    frequency_order : int
        ``m`` (0: unbalance, -1: gravity).
    harmonics : int
        ``N`` >= 0.

    Returns
    -------
    numpy.ndarray
        Complex, shape (2 N + 1, 4 N_stations): row ``n + N`` is ``Q_n`` [m, rad];
        ``inf`` where the system is singular or a load sits on a DOF that
        nothing restrains.
    """
    import scipy.sparse
    import scipy.sparse.linalg

    mass, damping, stiffness = _time_invariant(model, speed)
    terms = _support_terms(model, speed)
    size = mass.shape[0]
    pattern = (mass != 0.0) | (damping != 0.0) | (stiffness != 0.0)
    restrained = pattern.any(axis=0) | pattern.any(axis=1)
    for station, _, _ in terms:
        restrained[DOFS * station : DOFS * station + 2] = True
    active = np.flatnonzero(restrained)
    count = 2 * harmonics + 1
    result = np.zeros((count, size), dtype=complex)
    result[harmonics, ~restrained & (load != 0)] = np.inf
    if active.size == 0:
        return result
    position = np.full(size, -1)
    position[active] = np.arange(active.size)
    reduced = [scipy.sparse.csr_matrix(a[np.ix_(active, active)]) for a in (mass, damping, stiffness)]
    frequencies = speed * (frequency_order + 2.0 * np.arange(-harmonics, harmonics + 1))
    blocks: list[list[object]] = [[None] * count for _ in range(count)]
    for row, w in enumerate(frequencies):
        blocks[row][row] = reduced[2] + 1j * w * reduced[1] - w * w * reduced[0]
    # row and column of each entry of the 2x2 support blocks, row-major, in the reduced DOFs
    translations = [position[DOFS * station : DOFS * station + 2] for station, _, _ in terms]
    rows = np.concatenate([np.repeat(pair, 2) for pair in translations] or [np.zeros(0, int)])
    columns = np.concatenate([np.tile(pair, 2) for pair in translations] or [np.zeros(0, int)])
    for row in range(count if terms else 0):
        for column, turn in ((row - 1, _RAISE), (row + 1, _LOWER)):
            if not 0 <= column < count:
                continue
            # harmonic `column` drives harmonic `row` through each anisotropic support (duplicates summed)
            values = np.concatenate([(turn @ (stiff + 1j * frequencies[column] * damp)).ravel()
                                     for _, stiff, damp in terms])
            blocks[row][column] = scipy.sparse.coo_matrix((values, (rows, columns)),
                                                          shape=(active.size, active.size)).tocsr()
    system = scipy.sparse.bmat(blocks, format="csc")
    rhs = np.zeros(count * active.size, dtype=complex)
    rhs[harmonics * active.size : (harmonics + 1) * active.size] = load[active]
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            solution = scipy.sparse.linalg.splu(system).solve(rhs)
    except RuntimeError:  # exactly singular: an undamped resonance hit exactly
        solution = np.full(rhs.shape, np.inf, dtype=complex)
    result[:, active] = solution.reshape(count, active.size)
    return result


def _fixed_frame(amplitudes: np.ndarray, frequency_order: int) -> tuple[np.ndarray, np.ndarray]:
    """Whirl orders and fixed-frame coefficients of rotating-frame harmonics (see module notes)."""
    harmonics = (amplitudes.shape[0] - 1) // 2
    xi, eta = amplitudes[:, 0::DOFS], amplitudes[:, 1::DOFS]
    n = np.arange(-harmonics, harmonics + 1)
    forward_orders = frequency_order + 2 * n + 1
    mirrored_orders = 1 - frequency_order - 2 * n
    orders = np.arange(min(forward_orders.min(), mirrored_orders.min()),
                       max(forward_orders.max(), mirrored_orders.max()) + 1)
    coefficients = np.zeros((orders.size, xi.shape[1]), dtype=complex)
    with np.errstate(invalid="ignore"):
        np.add.at(coefficients, forward_orders - orders[0], 0.5 * (xi + 1j * eta))
        np.add.at(coefficients, mirrored_orders - orders[0], 0.5 * np.conj(xi - 1j * eta))
    present = np.zeros(orders.size, dtype=bool)
    present[forward_orders - orders[0]] = True
    present[mirrored_orders - orders[0]] = True
    return orders[present], coefficients[present]


def _change(coarse: tuple[np.ndarray, np.ndarray], fine: tuple[np.ndarray, np.ndarray]) -> float:
    """Largest change of a coarse coefficient, relative to the largest fine one."""
    (coarse_orders, coarse_values), (fine_orders, fine_values) = coarse, fine
    matched = fine_values[np.searchsorted(fine_orders, coarse_orders)]
    scale = float(np.max(np.abs(fine_values))) if fine_values.size else 0.0
    if not np.isfinite(scale):
        return 0.0 if not np.isfinite(np.abs(coarse_values)).all() else np.inf
    if scale == 0.0:
        return 0.0
    return float(np.max(np.abs(matched - coarse_values))) / scale


def load_spectrum(
    model: RotorModel,
    speed: float,
    load: np.ndarray,
    frequency_order: int,
    tolerance: float = TOLERANCE,
    max_harmonics: int = MAX_HARMONICS,
) -> WhirlSpectrum:
    """Fixed-frame whirl spectrum of the steady response to one load, truncation converged.

    Parameters
    ----------
    model, speed, load, frequency_order
        As :func:`harmonic_amplitudes`.
    tolerance : float
        Convergence in ``N`` (see :data:`TOLERANCE`) [-].
    max_harmonics : int
        Largest ``N``.

    Returns
    -------
    WhirlSpectrum
        ``N = 0`` for isotropic supports and ``N = 1`` for a round shaft
        (both exact, ``change = 0``); else the first ``N`` whose spectrum
        moved by at most ``tolerance`` from ``N - 1``.
    """
    if not any(s.anisotropic for s in model.supports):
        harmonics, exact = 0, True
    else:
        from asymrotor_cli.solvers.periodic_roots import round_shaft

        exact, harmonics = round_shaft(model), 1
    previous = _fixed_frame(harmonic_amplitudes(model, speed, load, frequency_order, harmonics),
                            frequency_order)
    change = 0.0
    while not exact and harmonics < max_harmonics:
        harmonics += 1
        current = _fixed_frame(harmonic_amplitudes(model, speed, load, frequency_order, harmonics),
                               frequency_order)
        change, previous = _change(previous, current), current
        if change <= tolerance:
            break
    orders, coefficients = previous
    return WhirlSpectrum(float(speed), orders, coefficients, harmonics, change,
                         exact or change <= tolerance)


def combined_spectrum(first: WhirlSpectrum, second: WhirlSpectrum) -> WhirlSpectrum:
    """The sum of two spectra at the same speed (e.g. unbalance and gravity).

    ``harmonics`` and ``change`` are the larger of the two; converged if both are.
    """
    orders = np.union1d(first.orders, second.orders)
    coefficients = np.zeros((orders.size, first.coefficients.shape[1]), dtype=complex)
    for spectrum in (first, second):
        coefficients[np.searchsorted(orders, spectrum.orders)] += spectrum.coefficients
    return WhirlSpectrum(first.speed, orders, coefficients, max(first.harmonics, second.harmonics),
                         max(first.change, second.change), first.converged and second.converged)
