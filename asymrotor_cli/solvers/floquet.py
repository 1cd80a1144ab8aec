"""Floquet analysis of the dense model: an independent reference for anisotropic supports.

A support that is anisotropic in the fixed frame makes the rotating-frame
equations of motion periodic in time.  This module builds them on the dense
model of :mod:`asymrotor_cli.solvers.dense_assembly` (DOFs (xi, eta, alpha,
beta) per station, frame turning with the shaft), integrates the first-order
system over one period to the monodromy matrix and reads stability off its
eigenvalues, the Floquet multipliers.

Equations
---------
A support with fixed-frame matrices ``Kf``, ``Cf`` acts on the rotating-frame
displacement ``u`` of its station through ``x = R(Omega t) u`` and
``x' = R (u' + Omega Jrot u)`` (``R`` the rotation, ``Jrot = [[0, -1], [1, 0]]``)::

    R^T Kf R u + R^T Cf R (u' + Omega Jrot u)

The isotropic part ``k I - kc Jrot`` of ``Kf`` (``c I - cc Jrot`` of ``Cf``)
commutes with ``R``; it gives exactly the time-invariant terms of
:func:`~asymrotor_cli.solvers.dense_assembly.station_matrices`, including the
skew stiffness ``Omega (c I - cc Jrot) Jrot``, and is taken from there
(through :func:`~asymrotor_cli.solvers.dense_reduction.reduce`, so massless
stations are handled exactly as in the dense eigenproblem).  The anisotropic
part ``P = [[d, s], [s, -d]]`` (``d = stiffness_anisotropy``,
``s = cross_stiffness_anisotropy``; ``k-`` of
:class:`~asymrotor_cli.model.rotor.SupportCoefficients`) is a scaled
reflection, ``P R(theta) = R(-theta) P``, so ``R^T P R = R(-2 Omega t) P``: it
turns at ``-2 Omega`` in the rotating frame and the equations have the period
``T = pi / Omega``.  Per support station the added terms are::

    K_a(t) = G(t) (P_k + Omega P_c Jrot),   C_a(t) = G(t) P_c,
    G(t) = R(-2 Omega t) = cos(2 Omega t) I - sin(2 Omega t) Jrot

Limit: the anisotropic terms are added to the retained second-order DOFs of
the reduction, so every station with an anisotropic support must have a
mass (:class:`~asymrotor_cli.errors.ModelError` otherwise).  Angular support
coefficients are isotropic.

Method
------
State ``x = (y, y', q_first)`` with ``y = sqrt(m) q_second`` as in
:mod:`asymrotor_cli.solvers.dense_eigenproblem`; ``x' = A(t) x`` with
``A(t) = A0 + cos(2 Omega t) A_c + sin(2 Omega t) A_s``.  The monodromy
matrix ``Phi(T)`` is the product of ``N`` matrix exponentials of the
sixth-order Magnus expansion on three Gauss-Legendre points per sub-step
(the commutator form with ``alpha_1..3`` of Blanes, Casas, Oteo and Ros,
"The Magnus expansion and some of its applications", Phys. Rep. 470 (2009),
section 4; its order is checked in tests/test_floquet.py).  It is exact for
a constant ``A`` at any ``N`` (then one exponential is raised to the power N).  ``N``
starts from ``T rho(A0) / 2`` (``rho`` the spectral radius) and is doubled
until ``Phi_N`` and ``Phi_2N`` agree to ``tolerance`` relative (Frobenius
norm); ``Phi_2N`` is returned, whose error is then about 1/64 of that.

Multipliers ``mu`` are the eigenvalues of ``Phi(T)``; characteristic exponents
``s = log(mu) / T`` on the principal branch, so ``-Omega < Im s <= Omega``:
``Im s`` is defined only modulo ``2 Omega`` (a rotating-frame root ``S`` of a
time-invariant model appears as ``S - 2 j i Omega`` for the integer j that
brings it into that strip).  Exponents of multipliers below rounding
(``|mu| < 1e-13 max |mu|``, strongly damped modes over one period) carry no
digits; a zero multiplier gives ``-inf``.  The verdict uses ``|mu|`` alone.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from asymrotor_cli.errors import ModelError
from asymrotor_cli.model.rotor import RotorModel
from asymrotor_cli.solvers.blas_threads import one_blas_thread
from asymrotor_cli.solvers.dense_assembly import DOFS, JROT
from asymrotor_cli.solvers.dense_eigenproblem import state_matrix
from asymrotor_cli.solvers.dense_reduction import Reduction, reduce
from asymrotor_cli.solvers.root_sets import STABILITY_RELATIVE

__all__ = ["FloquetResult", "PeriodicSystem", "periodic_system", "monodromy", "floquet_exponents"]

_GAUSS = (0.5 - math.sqrt(15.0) / 10.0, 0.5, 0.5 + math.sqrt(15.0) / 10.0)


@dataclass(frozen=True)
class FloquetResult:
    """Floquet multipliers and characteristic exponents at one running speed.

    Parameters
    ----------
    speed : float
        Running speed Omega [rad/s].
    period : float
        Period of the rotating-frame coefficients ``T = pi / Omega`` [s].
    multipliers : numpy.ndarray
        Eigenvalues mu of the monodromy matrix [-], complex, unsorted.
    exponents : numpy.ndarray
        Characteristic exponents ``log(mu) / T`` [1/s], principal branch
        (``-Omega < Im <= Omega``; the imaginary part, a rotating-frame
        frequency [rad/s], is defined modulo ``2 Omega``).
    max_real : float
        ``log(max |mu|) / T`` [1/s]: the growth rate of the least stable motion.
    unstable_count : int
        Number of exponents whose real part exceeds its stability tolerance
        ``max(1e-8 |s|, 1e-10 Omega + 4 monodromy_error / T)`` [1/s]: the
        criterion of :func:`asymrotor_cli.solvers.root_sets.stability_tolerance`,
        with a floor for the accuracy of the monodromy matrix, so that a
        neutral exponent (``|mu| = 1`` to rounding) is not counted unstable.
    steps : int
        Magnus sub-steps over the period.
    monodromy_error : float
        ``||Phi_N - Phi_2N|| / ||Phi_2N||`` (Frobenius), a bound of the
        returned ``Phi_2N``'s relative error of about 64 times [-].
    """

    speed: float
    period: float
    multipliers: np.ndarray
    exponents: np.ndarray
    max_real: float
    unstable_count: int
    steps: int
    monodromy_error: float

    @property
    def stable(self) -> bool:
        """Whether no exponent's real part exceeds its stability tolerance (see ``unstable_count``)."""
        return self.unstable_count == 0


@dataclass(frozen=True)
class PeriodicSystem:
    """``x' = (A0 + cos(2 Omega t) A_c + sin(2 Omega t) A_s) x`` of the reduced model.

    ``constant``, ``cosine``, ``sine`` are the three real state matrices
    [1/s]; ``speed`` is Omega [rad/s]; ``n_second`` the number of
    second-order DOFs (the state is ``(y, y', q_first)``).
    """

    constant: np.ndarray
    cosine: np.ndarray
    sine: np.ndarray
    speed: float
    n_second: int

    def at(self, time: float) -> np.ndarray:
        """State matrix ``A(t)`` at ``time`` [s]."""
        phase = 2.0 * self.speed * time
        return self.constant + math.cos(phase) * self.cosine + math.sin(phase) * self.sine


def _retained_pair(model: RotorModel, reduction: Reduction, station: int, support: str) -> int:
    """Position of a station's (xi, eta) pair among the retained second-order DOFs."""
    if model.stations[station].mass <= 0.0:
        raise ModelError(
            f"support '{support}' is anisotropic and sits on station "
            f"'{model.stations[station].name}', which has no mass: the Floquet reference "
            "needs a mass at every station with an anisotropic support; lump some mass there "
            "or move the support"
        )
    row = reduction.expansion[DOFS * station]
    column = int(np.flatnonzero(row)[0])
    position = int(np.flatnonzero(reduction.second == column)[0])
    return position


def periodic_system(model: RotorModel, speed: float) -> PeriodicSystem:
    """The periodic first-order system of the reduced dense model.

    Parameters
    ----------
    model : RotorModel
        The lumped rotor; supports may be anisotropic.
    speed : float
        Running speed Omega [rad/s], positive.

    Returns
    -------
    PeriodicSystem
        Its constant part is the state matrix of the dense rotating-frame
        eigenproblem; the cosine and sine parts hold the anisotropic support terms.

    Raises
    ------
    ModelError
        If ``speed`` is not positive, an anisotropic support sits on a
        massless station, or the dense reduction fails.
    """
    omega = float(speed)
    if not omega > 0.0:
        raise ModelError(f"the Floquet analysis needs a positive running speed, got {omega!r} rad/s")
    reduction, (mass, damping, stiffness) = reduce(model, omega)
    n_second = reduction.second.size
    constant, weight = state_matrix((mass, damping, stiffness), n_second)
    cosine, sine = np.zeros_like(constant), np.zeros_like(constant)
    for support in model.supports:
        if not support.anisotropic:
            continue
        p_k, p_c = support.coefficients_at(omega).anisotropy_matrices()
        stiff, damp = p_k + omega * p_c @ JROT, p_c
        pair = _retained_pair(model, reduction, support.station_index, support.name)
        rows = slice(n_second + pair, n_second + pair + 2)
        w = np.outer(weight[pair : pair + 2], weight[pair : pair + 2])
        for part, turn in ((cosine, np.eye(2)), (sine, -JROT)):
            part[rows, pair : pair + 2] -= turn @ stiff * w
            part[rows, n_second + pair : n_second + pair + 2] -= turn @ damp * w
    return PeriodicSystem(constant, cosine, sine, omega, n_second)


def _magnus_step(system: PeriodicSystem, start: float, step: float) -> np.ndarray:
    """``exp(Omega_6)`` over ``[start, start + step]``: sixth-order Magnus, three Gauss points."""
    a1, a2, a3 = (system.at(start + c * step) for c in _GAUSS)
    alpha1 = step * a2
    alpha2 = (math.sqrt(15.0) * step / 3.0) * (a3 - a1)
    alpha3 = (10.0 * step / 3.0) * (a3 - 2.0 * a2 + a1)

    def bracket(x: np.ndarray, y: np.ndarray) -> np.ndarray:
        return x @ y - y @ x

    c1 = bracket(alpha1, alpha2)
    c2 = -bracket(alpha1, 2.0 * alpha3 + c1) / 60.0
    exponent = alpha1 + alpha3 / 12.0 + bracket(-20.0 * alpha1 - alpha3 + c1, alpha2 + c2) / 240.0
    return scipy.linalg.expm(exponent)


def _product(system: PeriodicSystem, period: float, steps: int) -> np.ndarray:
    """``Phi(T)`` as the ordered product of ``steps`` Magnus exponentials."""
    step = period / steps
    phi = np.eye(system.constant.shape[0])
    if not (system.cosine.any() or system.sine.any()):
        # time-invariant: every factor is the same exponential
        factor = scipy.linalg.expm(step * system.constant)
        return np.linalg.matrix_power(factor, steps)
    for index in range(steps):
        phi = _magnus_step(system, index * step, step) @ phi
    return phi


def monodromy(
    model: RotorModel, speed: float, steps: int | None = None, tolerance: float = 1e-10
) -> tuple[np.ndarray, int, float]:
    """The monodromy matrix ``Phi(T)`` of the rotating-frame state over ``T = pi / Omega``.

    Parameters
    ----------
    model : RotorModel
        The lumped rotor.
    speed : float
        Running speed Omega [rad/s], positive.
    steps : int or None
        Starting number of sub-steps (default ``max(8, T rho(A0) / 2)``).
    tolerance : float
        Relative Frobenius difference between ``N`` and ``2 N`` sub-steps
        at which the doubling stops [-].

    Returns
    -------
    phi : numpy.ndarray
        ``Phi(T)`` from ``2 N`` sub-steps, in the state ``(y, y', q_first)`` [-].
    steps : int
        ``2 N``.
    error : float
        The relative difference of the last doubling [-].

    Raises
    ------
    ModelError
        As :func:`periodic_system`.
    """
    system = periodic_system(model, speed)
    period = math.pi / system.speed
    if system.constant.shape[0] == 0:
        return np.zeros((0, 0)), 0, 0.0
    if steps is None:
        radius = float(np.max(np.abs(np.linalg.eigvals(system.constant))))
        steps = max(8, math.ceil(period * radius / 2.0))
    coarse = _product(system, period, steps)
    for _ in range(12):
        steps *= 2
        fine = _product(system, period, steps)
        error = float(np.linalg.norm(fine - coarse) / max(np.linalg.norm(fine), 1e-300))
        if error <= tolerance:
            break
        coarse = fine
    return fine, steps, error


@one_blas_thread
def floquet_exponents(
    model: RotorModel, speed: float, steps: int | None = None, tolerance: float = 1e-10
) -> FloquetResult:
    """Floquet multipliers and characteristic exponents of the dense model at one speed.

    Parameters
    ----------
    model : RotorModel
        The lumped rotor; supports may be anisotropic (then every station
        carrying one needs a mass).
    speed : float
        Running speed Omega [rad/s], positive.
    steps, tolerance
        As :func:`monodromy`.

    Returns
    -------
    FloquetResult
        ``2 n_second + n_first`` multipliers and exponents, as many as the
        dense eigenproblem has roots (with conjugates).

    Raises
    ------
    ModelError
        As :func:`periodic_system`.
    """
    phi, used, error = monodromy(model, speed, steps, tolerance)
    period = math.pi / float(speed)
    multipliers = np.linalg.eigvals(phi) if phi.size else np.zeros(0, dtype=complex)
    moduli = np.abs(multipliers)
    with np.errstate(divide="ignore"):
        exponents = np.log(multipliers.astype(complex)) / period
        max_real = float(np.log(moduli.max()) / period) if moduli.size else -math.inf
    return FloquetResult(
        speed=float(speed),
        period=period,
        multipliers=multipliers,
        exponents=exponents,
        max_real=max_real,
        unstable_count=_unstable_count(exponents, float(speed), period, error),
        steps=used,
        monodromy_error=error,
    )


def _unstable_count(exponents: np.ndarray, speed: float, period: float, error: float) -> int:
    """Exponents above their stability tolerance (see :class:`FloquetResult`)."""
    finite = exponents[np.isfinite(exponents.real)]
    floor = 1e-10 * speed + 4.0 * error / period
    tolerances = np.maximum(STABILITY_RELATIVE * np.abs(finite), floor)
    return int(np.count_nonzero(finite.real > tolerances))
