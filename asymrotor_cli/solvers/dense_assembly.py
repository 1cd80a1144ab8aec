"""Dense reference formulation, assembly: the global rotating-frame matrices.

This is the second, independent formulation of the lumped model of
:mod:`asymrotor_cli.model.rotor`; the transfer-matrix solver
(:mod:`asymrotor_cli.solvers.transfer`, :mod:`asymrotor_cli.solvers.roots`) is
tested against it.  Nothing here is shared with the transfer-matrix code
except the model itself.  The reduction of these matrices is
:mod:`asymrotor_cli.solvers.dense_reduction`, their eigenvalues
:mod:`asymrotor_cli.solvers.dense_eigenproblem`.

Equations of motion
-------------------
Rotor-fixed axes (xi, eta) turn at the running speed Omega about +z; per station
four DOFs in the order (xi, eta, alpha, beta), global index ``4 i + j``.  With
``u = (xi, eta)``, ``w = (alpha, beta)`` and ``Jrot = [[0, -1], [1, 0]]``
(multiplication by i), each station obeys (``docs/dev/conventions.md``)::

    m (u'' + 2 Omega Jrot u' - Omega^2 u) + (k I - kc Jrot) u
        + (c I - cc Jrot)(u' + Omega Jrot u) = F_shaft
    Jt w'' + Omega (2 Jt - Jp) Jrot w' + Omega^2 (Jp - Jt) w + (ka I - kac Jrot) w
        + (ca I - cac Jrot)(w' + Omega Jrot w) = M_shaft

and the shaft loads are ``-K_shaft q`` with ``K_shaft`` assembled from massless
two-node Timoshenko beam elements.  Together: ``M q'' + C q' + K q = 0`` and
with ``q = q* e^{S t}`` the quadratic eigenproblem ``(S^2 M + S C + K) q* = 0``.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from asymrotor_cli.model.rotor import Field, RotorModel

__all__ = [
    "JROT",
    "DOFS",
    "beam_plane_stiffness",
    "field_stiffness",
    "shaft_stiffness",
    "system_matrices",
    "station_matrices",
]

#: Multiplication by i on a real 2-vector (xi, eta): (xi, eta) -> (-eta, xi).
JROT = np.array([[0.0, -1.0], [1.0, 0.0]])

DOFS = 4  # per station: xi, eta, alpha, beta


def beam_plane_stiffness(
    bending_stiffness: float, length: float, shear_compliance: float
) -> np.ndarray:
    """Stiffness of a massless Timoshenko beam bending in one plane.

    Parameters
    ----------
    bending_stiffness : float
        E I in the plane [N m^2].
    length : float
        Element length l [m].
    shear_compliance : float
        1 / (kappa G A) [1/N]; zero for an Euler-Bernoulli beam.

    Returns
    -------
    numpy.ndarray
        4x4 stiffness on (w0, psi0, w1, psi1) - deflection [m] and section
        rotation [rad], ``psi ~ dw/dz``, at both ends - with
        ``Phi = 12 E I / (kappa G A l^2)``::

            E I / (l^3 (1 + Phi)) [[ 12,  6l,        -12,  6l       ],
                                   [ 6l, (4+Phi)l^2, -6l, (2-Phi)l^2],
                                   [-12, -6l,         12, -6l       ],
                                   [ 6l, (2-Phi)l^2, -6l, (4+Phi)l^2]]
    """
    ei, l = bending_stiffness, length
    phi = 12.0 * ei * shear_compliance / l**2
    return (ei / (l**3 * (1.0 + phi))) * np.array(
        [
            [12.0, 6.0 * l, -12.0, 6.0 * l],
            [6.0 * l, (4.0 + phi) * l**2, -6.0 * l, (2.0 - phi) * l**2],
            [-12.0, -6.0 * l, 12.0, -6.0 * l],
            [6.0 * l, (2.0 - phi) * l**2, -6.0 * l, (4.0 + phi) * l**2],
        ]
    )


@lru_cache(maxsize=4096)
def field_stiffness(field: Field) -> np.ndarray:
    """Stiffness of one field in rotor-fixed axes.

    Parameters
    ----------
    field : Field
        The massless beam.

    Returns
    -------
    numpy.ndarray
        8x8 stiffness on (xi0, eta0, alpha0, beta0, xi1, eta1, alpha1, beta1)
        [N/m, N/rad, N m/m, N m/rad].  Built in principal axes (plane 1 with
        ``E * second_moment_xi``, plane 2 with ``E * second_moment_eta``) and
        turned into (xi, eta) by ``R = [[cos, -sin], [sin, cos]]`` of
        ``principal_angle``, applied alike to translations and rotations.
    """
    principal = np.zeros((8, 8))
    shear = field.shear_compliance
    for plane, second_moment in enumerate((field.second_moment_xi, field.second_moment_eta)):
        dofs = [plane, plane + 2, plane + 4, plane + 6]
        principal[np.ix_(dofs, dofs)] = beam_plane_stiffness(
            field.elastic_modulus * second_moment, field.length, shear
        )
    c, s = np.cos(field.principal_angle), np.sin(field.principal_angle)
    transform = np.kron(np.eye(4), np.array([[c, -s], [s, c]]))  # q = T p
    stiffness = transform @ principal @ transform.T
    stiffness.setflags(write=False)  # cached: one field, one matrix (a response rebuilds K at every speed)
    return stiffness


def shaft_stiffness(model: RotorModel) -> np.ndarray:
    """Global stiffness of the shaft alone (all fields), shape (4N, 4N) [SI]."""
    size = DOFS * model.station_count
    stiffness = np.zeros((size, size))
    for index, field in enumerate(model.fields):
        span = slice(DOFS * index, DOFS * index + 8)
        stiffness[span, span] += field_stiffness(field)
    return stiffness


def system_matrices(model: RotorModel, speed: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Global rotating-frame mass, damping and stiffness matrices.

    Parameters
    ----------
    model : RotorModel
        The lumped rotor.
    speed : float
        Running speed Omega [rad/s]; also selects speed-dependent support
        coefficients.

    Returns
    -------
    mass, damping, stiffness : numpy.ndarray
        Real (4N, 4N) matrices of ``M q'' + C q' + K q = 0`` in SI units, DOFs
        (xi, eta, alpha, beta) per station.  ``C`` holds Coriolis, gyroscopic and
        support damping; ``K`` shaft stiffness, centrifugal softening /
        gyroscopic stiffening, support stiffness and the skew stiffness
        ``Omega (c I - cc Jrot) Jrot`` of support damping seen from the rotating
        frame (the paper's ``Omega B''``).

    Raises
    ------
    ModelError
        If a speed-dependent support table does not cover ``speed``, or a
        support is anisotropic and ``speed`` is not 0 (then the
        rotating-frame matrices depend on time; :func:`station_matrices`
        gives their isotropic part).  At standstill the two frames coincide
        and anisotropic supports enter whole (see :func:`station_matrices`).
    """
    if speed != 0.0:
        model.require_isotropic_supports("the dense rotating-frame formulation")
    mass, damping, stiffness = station_matrices(model, speed)
    return mass, damping, shaft_stiffness(model) + stiffness


def station_matrices(
    model: RotorModel, speed: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The station terms of :func:`system_matrices` alone: (4N, 4N), block diagonal, no shaft.

    Supports enter by their isotropic parts, except at standstill: there the
    rotor frame does not turn, the anisotropic parts ``P = [[d, s], [s, -d]]``
    are the constant fixed-frame matrices they are, and the supports enter
    whole (at any other speed they turn at ``-2 Omega`` in the rotor frame:
    :mod:`asymrotor_cli.solvers.floquet`, :mod:`asymrotor_cli.solvers.hill_chain`).
    """
    omega = float(speed)
    size = DOFS * model.station_count
    mass = np.zeros((size, size))
    damping = np.zeros((size, size))
    stiffness = np.zeros((size, size))
    coefficients = model.support_coefficients(omega)
    identity = np.eye(2)
    for index, station in enumerate(model.stations):
        k, kc, c, cc, ka, kac, ca, cac = coefficients[index]
        m, jt, jp = station.mass, station.transverse_inertia, station.polar_inertia
        translation = slice(DOFS * index, DOFS * index + 2)
        rotation = slice(DOFS * index + 2, DOFS * index + 4)
        support_damping = c * identity - cc * JROT
        angular_damping = ca * identity - cac * JROT
        mass[translation, translation] = m * identity
        mass[rotation, rotation] = jt * identity
        damping[translation, translation] = 2.0 * m * omega * JROT + support_damping
        damping[rotation, rotation] = omega * (2.0 * jt - jp) * JROT + angular_damping
        stiffness[translation, translation] = (
            -m * omega**2 * identity + (k * identity - kc * JROT) + omega * support_damping @ JROT
        )
        stiffness[rotation, rotation] = (
            omega**2 * (jp - jt) * identity
            + (ka * identity - kac * JROT)
            + omega * angular_damping @ JROT
        )
    if omega == 0.0:
        for support in model.supports:
            anisotropic_stiffness, anisotropic_damping = support.coefficients_at(0.0).anisotropy_matrices()
            translation = slice(DOFS * support.station_index, DOFS * support.station_index + 2)
            stiffness[translation, translation] += anisotropic_stiffness
            damping[translation, translation] += anisotropic_damping
    return mass, damping, stiffness

