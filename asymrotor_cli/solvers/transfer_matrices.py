"""Station and field matrices of one piece of the transfer chain, and their scaling.

A field is a massless Timoshenko beam (:func:`field_matrix`); the chain holds
it in its own principal axes, where its matrix is real in circular components
and has a fixed pattern of nonzero entries by construction
(:func:`internal_field`: no entry is decided by rounding).  A station adds its
dynamic stiffness, ``alpha I + beta Jrot`` as polynomials in S
(:func:`station_gain_polynomials`, evaluated by :func:`gain_values`).  The
state is scaled to dimensionless form with a characteristic length and
bending stiffness (:func:`scaled_fields`, :func:`length_scale`), so that
displacements, slopes, moments and shears are of comparable size.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from asymrotor_cli.model.rotor import RotorModel

__all__ = [
    "JROT",
    "INTERNAL_BASIS",
    "field_matrix",
    "internal_field",
    "station_gain_polynomials",
    "scaled_station_polynomials",
    "physical_block",
    "gain_values",
    "scaled_fields",
    "length_scale",
]

#: Multiplication by i on a real 2-vector (xi, eta).
JROT = np.array([[0.0, -1.0], [1.0, 0.0]])
_I2 = np.eye(2)

#: Unitary change of basis per (xi, eta) pair to circular components
#: ``y+ = (xi + i eta)/sqrt 2``, ``y- = (xi - i eta)/sqrt 2``, in which every
#: station matrix ``alpha I + beta Jrot`` is diagonal ``(alpha + i beta, alpha - i beta)``.
_CIRCULAR = np.array([[1.0, 1.0j], [1.0, -1.0j]]) / np.sqrt(2.0)
#: Internal row order (u+, u-, w+, w-, V+, V-, M+, M-): a station adds a gain
#: times rows 0-3 to rows 4-7 in the same order (V from u, M from w).
_ROW_ORDER = np.array([0, 1, 2, 3, 6, 7, 4, 5])
#: Physical state (xi, eta, alpha, beta, M_xi, M_eta, V_xi, V_eta) to the
#: chain's internal components: ``y = INTERNAL_BASIS x`` (unitary).
INTERNAL_BASIS = np.kron(np.eye(4), _CIRCULAR)[_ROW_ORDER]


def field_matrix(length: float, compliance: np.ndarray, shear_compliance: float) -> np.ndarray:
    """Transfer matrix of a massless Timoshenko field (unscaled, SI).

    Parameters
    ----------
    length : float
        Field length l [m].
    compliance : numpy.ndarray
        Bending compliance ``1/(E I)`` in rotor-fixed axes, 2x2 [1/(N m^2)].
    shear_compliance : float
        ``1/(kappa G A)`` [1/N]; zero for an Euler-Bernoulli field.

    Returns
    -------
    numpy.ndarray
        8x8 matrix mapping ``(u, w, M, V)`` at the left end to the right end.
    """
    l = length
    c = compliance
    f = np.eye(8)
    f[0:2, 2:4] = l * _I2
    f[0:2, 4:6] = l**2 / 2.0 * c
    f[0:2, 6:8] = l**3 / 6.0 * c - l * shear_compliance * _I2
    f[2:4, 4:6] = l * c
    f[2:4, 6:8] = l**2 / 2.0 * c
    f[4:6, 6:8] = l * _I2
    return f


#: Physical pairs (u, w, M, V) in the internal order (u, w, V, M).
_PAIR_ORDER = (0, 1, 3, 2)


def internal_field(principal: np.ndarray) -> np.ndarray:
    """A field matrix in principal axes, in internal circular components.

    Parameters
    ----------
    principal : numpy.ndarray
        8x8 field matrix (scaled or not) in (xi, eta) components of the
        field's own principal axes, where every 2x2 block is diagonal
        (:func:`field_matrix` with a diagonal compliance).

    Returns
    -------
    numpy.ndarray
        Real 8x8 matrix in internal components (u+, u-, w+, w-, V+, V-, M+,
        M-).  A diagonal block ``diag(a, b)`` becomes ``[[m, h], [h, m]]``
        with ``m = (a + b)/2`` and ``h = (a - b)/2`` (``C diag(a, b) C^H``
        for the circular basis ``C``), written in closed form so that the
        entries outside ``transfer_kernel.FIELD_PATTERN`` are exactly zero
        whatever the BLAS.
    """
    out = np.zeros((8, 8))
    for i, row in enumerate(_PAIR_ORDER):
        for j, column in enumerate(_PAIR_ORDER):
            a, b = principal[2 * row, 2 * column], principal[2 * row + 1, 2 * column + 1]
            mean, half = 0.5 * (a + b), 0.5 * (a - b)
            out[2 * i : 2 * i + 2, 2 * j : 2 * j + 2] = ((mean, half), (half, mean))
    return out


def station_gain_polynomials(model: RotorModel, speeds: np.ndarray) -> np.ndarray:
    """Station dynamic stiffness as complex-number polynomials in S (unscaled, SI).

    In the rotating frame the translational dynamic stiffness, which maps the
    displacements ``u = (xi, eta)`` to the force the shaft must supply, is

        Dt = m (S^2 + 2 Omega S Jrot - Omega^2) + (k - kc Jrot)
             + (c - cc Jrot)(S + Omega Jrot)

    and the rotational one, mapping the slopes to the moment,

        Dr = Jt S^2 + Omega (2 Jt - Jp) S Jrot + Omega^2 (Jp - Jt)
             + (ka - kac Jrot) + (ca - cac Jrot)(S + Omega Jrot).

    Both have the form ``alpha I + beta Jrot`` (``Jrot`` is multiplication by
    i), with

        alpha_t = m S^2 + c S + (k - m Omega^2 + cc Omega)
        beta_t  = (2 m Omega - cc) S + (c Omega - kc)
        alpha_r = Jt S^2 + ca S + (ka + Omega^2 (Jp - Jt) + cac Omega)
        beta_r  = (Omega (2 Jt - Jp) - cac) S + (ca Omega - kac)

    Parameters
    ----------
    model : RotorModel
        The lumped rotor.
    speeds : numpy.ndarray
        Running speeds Omega [rad/s], shape (P,).

    Returns
    -------
    numpy.ndarray
        Real array of shape (P, N, 4, 3): (alpha_t, beta_t, alpha_r, beta_r)
        by station, as coefficients of S^0, S^1, S^2 [N/m, N s/m, kg for the
        translational ones; N m, N m s, kg m^2 for the rotational ones].
    """
    speeds = np.asarray(speeds, dtype=float).reshape(-1)
    m = model.masses
    jt, jp = model.transverse_inertias, model.polar_inertias
    out = np.zeros((speeds.size, model.station_count, 4, 3))
    if model.has_speed_dependent_supports():
        table = np.array([model.support_coefficients(float(om)) for om in speeds])  # (P, N, 8)
    else:
        constant = model.support_coefficients(float(speeds[0]) if speeds.size else 0.0)
        table = np.broadcast_to(constant, (speeds.size, model.station_count, 8))
    k, kc, c, cc, ka, kac, ca, cac = np.moveaxis(table, 2, 0)  # each (P, N)
    om = speeds[:, None]
    out[:, :, 0, 0] = k - m * om**2 + cc * om
    out[:, :, 0, 1] = c
    out[:, :, 0, 2] = m
    out[:, :, 1, 0] = c * om - kc
    out[:, :, 1, 1] = 2 * m * om - cc
    out[:, :, 2, 0] = ka + om**2 * (jp - jt) + cac * om
    out[:, :, 2, 1] = ca
    out[:, :, 2, 2] = jt
    out[:, :, 3, 0] = ca * om - kac
    out[:, :, 3, 1] = om * (2 * jt - jp) - cac
    return out


def scaled_station_polynomials(model: RotorModel, speeds: np.ndarray) -> np.ndarray:
    """:func:`station_gain_polynomials` in the chain's dimensionless units.

    ``V_scaled = V lc^2 / EIc`` and ``u = lc u_scaled``, so the translational
    gains scale by ``lc^3 / EIc``; ``M_scaled = M lc / EIc`` and the slopes are
    not scaled, so the rotational ones by ``lc / EIc`` (``lc``, ``EIc`` from
    :func:`scaled_fields`).  Shape (P, N, 4, 3), as there.
    """
    _, _, _, lc, eic = scaled_fields(model)
    polynomials = station_gain_polynomials(model, speeds)
    polynomials[:, :, 0:2] *= lc**3 / eic
    polynomials[:, :, 2:4] *= lc / eic
    return polynomials


def physical_block(plus: complex, minus: complex) -> np.ndarray:
    """The 2x2 (xi, eta) matrix ``alpha I + beta Jrot`` with circular gains ``alpha +- i beta``."""
    alpha, beta = 0.5 * (plus + minus), (plus - minus) / 2j
    return alpha * _I2 + beta * JROT


def gain_values(coefficients: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Gains ``c0 + c1 S + c2 S^2`` and their S-derivatives, shape (n, 4, 1, K).

    ``coefficients`` has shape (3, n, 4, 1) (one speed) or (3, n, 4, K).
    """
    c0, c1, c2 = coefficients
    value = c2 * s
    value += c1
    value *= s
    value += c0
    deriv = c2 * (2.0 * s)
    deriv += c1
    return value[:, :, None, :], deriv[:, :, None, :]


@lru_cache(maxsize=16)
def scaled_fields(model: RotorModel) -> tuple[np.ndarray, np.ndarray, np.ndarray, float, float]:
    """Scaled field matrices of a model (independent of S and speed).

    Returns the internal real matrices in each field's principal axes
    (N-1, 8, 8), the principal angles (N-1,) [rad], the physical matrices in
    rotor-fixed axes (N-1, 8, 8), the length scale [m] and the bending
    stiffness scale [N m^2].
    """
    lengths = np.array([f.length for f in model.fields])
    length_scale = float(np.mean(lengths)) if len(lengths) else 1.0
    if model.fields:
        bending = [
            f.elastic_modulus * math.sqrt(f.second_moment_xi * f.second_moment_eta) for f in model.fields
        ]
        stiffness_scale = float(np.median(bending))
    else:
        stiffness_scale = 1.0
    p = _scaling(length_scale, stiffness_scale)
    p_inv = 1.0 / p
    internal, physical = [], []
    for f in model.fields:
        principal = np.diag([1.0 / (f.elastic_modulus * f.second_moment_xi), 1.0 / (f.elastic_modulus * f.second_moment_eta)])
        scaled = (p[:, None] * field_matrix(f.length, principal, f.shear_compliance)) * p_inv[None, :]
        internal.append(internal_field(scaled))
        physical.append((p[:, None] * field_matrix(f.length, f.compliance, f.shear_compliance)) * p_inv[None, :])
    angles = np.array([f.principal_angle for f in model.fields], dtype=float)
    return (
        np.array(internal).reshape(-1, 8, 8),
        angles,
        np.array(physical).reshape(-1, 8, 8),
        length_scale,
        stiffness_scale,
    )


def _scaling(length_scale: float, stiffness_scale: float) -> np.ndarray:
    """Diagonal of P: scaled state = P * physical state."""
    lc, eic = length_scale, stiffness_scale
    return np.array([1 / lc, 1 / lc, 1.0, 1.0, lc / eic, lc / eic, lc**2 / eic, lc**2 / eic])


def length_scale(model: RotorModel) -> float:
    """The characteristic length that scales the chain's translations [m]."""
    return scaled_fields(model)[3]
