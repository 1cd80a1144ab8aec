"""Dense reference formulation, solution: eigenvalues and mode shapes of the reduced problem.

The retained DOFs (:mod:`asymrotor_cli.solvers.dense_reduction`) are written
as a first-order system of size ``2 n_second + n_first`` - the degree of
``det(S^2 M + S C + K)`` - and solved with a standard dense eigensolver.  No
infinite or spurious eigenvalues ever arise, so none need to be filtered by a
tolerance, which a generalized (QZ) solve of the companion pencil would
require.  The second-order DOFs are mass-normalised.  Each eigenvalue can be
polished with Newton steps on the original quadratic problem (two-sided
Rayleigh functional with inverse-iteration vectors).
"""

from __future__ import annotations

import warnings

import numpy as np
import scipy.linalg

from asymrotor_cli.model.rotor import RotorModel
from asymrotor_cli.solvers.blas_threads import one_blas_thread
from asymrotor_cli.solvers.dense_reduction import Reduction, reduce

__all__ = ["dense_eigen", "dense_roots", "state_matrix"]


def state_matrix(reduced: tuple[np.ndarray, ...], n_second: int) -> tuple[np.ndarray, np.ndarray]:
    """First-order matrix ``A`` (``x' = A x``) and the mass-normalising factors.

    The state is ``x = (y, y', q_first)`` with ``q_second = y / sqrt(m)``::

        A = [[ 0,               I,            0                     ],
             [-W K22 W,        -W C22 W,     -W K21                 ],
             [-C11^-1 K12 W,    0,           -C11^-1 K11            ]]

    ``C12 = C21 = 0`` because ``C`` is block diagonal in DOF pairs.
    """
    mass, damping, stiffness = reduced
    s, f = slice(0, n_second), slice(n_second, mass.shape[0])
    n_first = mass.shape[0] - n_second
    weight = 1.0 / np.sqrt(np.diag(mass)[s])
    scale = np.outer(weight, weight)
    size = 2 * n_second + n_first
    state = np.zeros((size, size))
    state[:n_second, n_second : 2 * n_second] = np.eye(n_second)
    state[n_second : 2 * n_second, :n_second] = -stiffness[s, s] * scale
    state[n_second : 2 * n_second, n_second : 2 * n_second] = -damping[s, s] * scale
    state[n_second : 2 * n_second, 2 * n_second :] = -weight[:, None] * stiffness[s, f]
    if n_first:
        damping_first = damping[f, f]
        state[2 * n_second :, :n_second] = -np.linalg.solve(damping_first, stiffness[f, s]) * weight
        state[2 * n_second :, 2 * n_second :] = -np.linalg.solve(damping_first, stiffness[f, f])
    return state, weight


def _polish(
    reduced: tuple[np.ndarray, ...], value: complex, vector: np.ndarray, steps: int
) -> complex:
    """Newton steps on ``P(S) = S^2 M + S C + K`` from an eigenpair estimate.

    Each step takes right and left vectors by one inverse iteration at the
    current estimate (from the dense eigenvector, resp. a fixed generic vector)
    and applies the two-sided Rayleigh-functional correction
    ``dS = -y^H P(S) x / (y^H P'(S) x)``, in real arithmetic for a real root.
    A step that is not finite, or that takes the estimate further than 1e-6 of
    its size from the dense value (which is far more accurate than that, so the
    step is heading for a neighbouring root), ends the polishing.
    """
    mass, damping, stiffness = reduced
    real = value.imag == 0.0
    estimate: complex | float = value.real if real else value
    start = estimate
    if real:
        vector = vector.real
    left_start = np.random.default_rng(12345).standard_normal(mass.shape[0])
    for _ in range(steps):
        matrix = estimate * estimate * mass + estimate * damping + stiffness
        derivative = 2.0 * estimate * mass + damping
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore", scipy.linalg.LinAlgWarning)
            lu = scipy.linalg.lu_factor(matrix, check_finite=False)
            right = scipy.linalg.lu_solve(lu, vector, check_finite=False)
            left = scipy.linalg.lu_solve(lu, left_start, trans=2, check_finite=False)
            right = right / np.linalg.norm(right)
            left = left / np.linalg.norm(left)
            step = -np.vdot(left, matrix @ right) / np.vdot(left, derivative @ right)
        candidate = estimate + (step.real if real else step)
        if not np.isfinite(candidate) or abs(candidate - start) > 1e-6 * abs(start):
            break
        estimate, vector = candidate, right
        if abs(step) <= 1e-16 * abs(estimate):
            break
    return complex(estimate)


def _retained_vectors(vectors: np.ndarray, weight: np.ndarray, n_second: int) -> np.ndarray:
    """Displacement parts of state eigenvectors in the retained, scaled DOFs."""
    return np.concatenate([vectors[:n_second] * weight[:, None], vectors[2 * n_second :]])


def _displacements(reduction: Reduction, retained: np.ndarray) -> np.ndarray:
    """SI displacement parts (4N, n) from retained ones, unit norm, largest entry real."""
    full = np.zeros((reduction.unit.size, retained.shape[1]), dtype=complex)
    full[np.concatenate([reduction.second, reduction.first])] = retained
    if reduction.algebraic.size:
        full[reduction.algebraic] = reduction.condensation @ retained
    full = reduction.expansion @ (full * reduction.unit[:, None])
    columns = np.arange(full.shape[1])
    peaks = full[np.argmax(np.abs(full), axis=0), columns]
    peaks[peaks == 0.0] = 1.0
    full *= (np.abs(peaks) / peaks)[None, :]
    norms = np.linalg.norm(full, axis=0)
    norms[norms == 0.0] = 1.0
    return full / norms


def _polish_all(
    reduced: tuple[np.ndarray, ...], values: np.ndarray, retained: np.ndarray, steps: int
) -> np.ndarray:
    """Polish every eigenvalue with Im >= 0 and mirror it onto its conjugate partner.

    LAPACK returns the eigenvalues of a real matrix with each conjugate pair
    adjacent, positive imaginary part first; that is what pairs them here.
    """
    polished = values.copy()
    j = 0
    while j < values.size:
        value = _polish(reduced, values[j], retained[:, j], steps)
        if values[j].imag == 0.0:
            polished[j] = value
            j += 1
            continue
        upper = value if value.imag >= 0.0 else value.conjugate()
        polished[j], polished[j + 1] = upper, upper.conjugate()
        j += 2
    return polished


def dense_eigen(
    model: RotorModel, speed: float, polish: int = 0
) -> tuple[np.ndarray, np.ndarray]:
    """All finite rotating-frame eigenvalues and mode shapes of the lumped rotor.

    Parameters
    ----------
    model : RotorModel
        The lumped rotor.
    speed : float
        Running speed Omega [rad/s].
    polish : int, optional
        Newton steps on the quadratic problem per eigenvalue (0 keeps the dense
        eigenvalues as they are).  Each step costs one LU factorisation of the
        retained problem per eigenvalue.

    Returns
    -------
    values : numpy.ndarray
        Complex eigenvalues S = lambda + i omega' [1/s], shape (n,), with
        ``n = 2 * (DOFs with inertia) + (massless DOFs with damping)``;
        conjugate pairs both included, exactly conjugate; sorted by imaginary
        then real part.
    vectors : numpy.ndarray
        Complex displacement parts ``q*`` (xi, eta, alpha, beta per station;
        m and rad), shape (4N, n), each of unit Euclidean norm with its largest
        entry real and positive.

    Raises
    ------
    ModelError
        If a support table does not cover ``speed``, or massless undamped DOFs
        are left unrestrained.
    """
    values, retained, reduction, reduced = _eigen_retained(model, speed)
    if polish > 0:
        values = _polish_all(reduced, values, retained, polish)
    order = np.lexsort((values.real, values.imag))
    return values[order], _displacements(reduction, retained[:, order])


def _eigen_retained(
    model: RotorModel, speed: float
) -> tuple[np.ndarray, np.ndarray, Reduction, tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Dense eigenvalues with their retained, scaled displacement vectors.

    Returns the eigenvalues in LAPACK order (conjugate pairs adjacent, the one
    with positive imaginary part first), the vectors, the reduction and the
    retained ``(M, C, K)``.
    """
    if speed != 0.0:  # at standstill the reduction takes anisotropic supports whole
        model.require_isotropic_supports("the dense rotating-frame formulation")
    reduction, reduced = reduce(model, speed)
    n_second = reduction.second.size
    state, weight = state_matrix(reduced, n_second)
    if state.shape[0] == 0:
        return np.zeros(0, dtype=complex), np.zeros((0, 0), dtype=complex), reduction, reduced
    values, vectors = scipy.linalg.eig(state)
    return values, _retained_vectors(vectors, weight, n_second), reduction, reduced


def _in_region(
    values: np.ndarray, max_imag: float | None, min_real: float | None, slack: float = 0.0
) -> np.ndarray:
    """Mask of ``values`` inside the search region, widened by ``slack * |S|``."""
    keep = np.ones(values.shape, dtype=bool)
    margin = slack * np.abs(values)
    if max_imag is not None:
        keep &= np.abs(values.imag) <= max_imag + margin
    if min_real is not None:
        keep &= values.real >= min_real - margin
    return keep


@one_blas_thread
def dense_roots(
    model: RotorModel,
    speed: float,
    max_imag: float | None = None,
    min_real: float | None = None,
    polish: int = 1,
) -> np.ndarray:
    """Rotating-frame roots with Im S >= 0, optionally restricted to a region.

    Parameters
    ----------
    model : RotorModel
        The lumped rotor.
    speed : float
        Running speed Omega [rad/s].
    max_imag : float or None
        Keep only roots with ``|Im S| <= max_imag`` [rad/s].
    min_real : float or None
        Keep only roots with ``Re S >= min_real`` [1/s].
    polish : int, optional
        Newton steps per kept root on the quadratic problem (see
        :func:`dense_eigen`); only the kept roots are polished, so the cost
        stays small when the region is.  One step takes the dense estimate
        (typically 1e-12 relative) to the conditioning limit (about 1e-14).

    Returns
    -------
    numpy.ndarray
        Complex roots S [1/s]: each conjugate pair once (the member with
        Im S > 0), each real root once; sorted by imaginary then real part.

    Raises
    ------
    ModelError
        As :func:`dense_eigen`.
    """
    values, retained, _, reduced = _eigen_retained(model, speed)
    upper = values.imag >= 0.0
    values, retained = values[upper], retained[:, upper]
    # Polish the roots near the region's edge too, then apply the exact region.
    near = _in_region(values, max_imag, min_real, slack=1e-6)
    roots = np.array(
        [
            _polish(reduced, value, vector, polish) if polish > 0 else value
            for value, vector in zip(values[near], retained[:, near].T)
        ],
        dtype=complex,
    ).reshape(-1)
    roots = np.where(roots.imag < 0.0, roots.conjugate(), roots)
    roots = roots[_in_region(roots, max_imag, min_real)]
    return roots[np.lexsort((roots.real, roots.imag))]
