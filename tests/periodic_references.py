"""Anisotropic-support rotors and their independent references, shared by the Floquet and Hill tests.

* :func:`jeffcott_with_disk_spring`: the asymmetric Jeffcott rotor of
  ``builders.jeffcott`` with a stationary spring and damper at the disk
  (issue 14's closed-form cases).
* :func:`series_jeffcott` and :func:`series_jeffcott_exponents`: the
  Jeffcott rotor on massless damped anisotropic bearings in series with the
  shaft (the paper's arrangement), with its exponents from the fixed-frame
  equations of the disk and the bearing points, integrated here.
* :func:`round_rotor`: six stations, round shaft, anisotropic cross-coupled
  bearings: time-invariant in the fixed frame.
* :func:`fixed_frame_matrices`: the fixed-frame equations of motion, assembled
  here independently of the product (shaft stiffness apart); constant for a
  round shaft, whose :func:`fixed_frame_eigenvalues` are then exact.
* :func:`exponent_mismatch`: the worst distance between two exponent lists,
  imaginary parts modulo ``2 Omega``, after the best one-to-one matching.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from builders import STEEL_E, flexible_rotor, jeffcott
from scipy.integrate import solve_ivp
from scipy.optimize import linear_sum_assignment

from asymrotor_cli.model.rotor import RotorModel, Support, SupportCoefficients
from asymrotor_cli.solvers.dense_assembly import JROT, shaft_stiffness

#: The anisotropic Jeffcott rotor as a rotor file: 5 kg at the middle of a 600 mm steel shaft; fill in
#: ``shape`` (of the whole shaft, section ``shaft``), ``supports`` (YAML list items) and ``analysis``.
JEFFCOTT_FILE = """\
name: aniso_jeffcott
materials:
  steel: {{elastic_modulus: "200 GPa", poisson_ratio: 0.3, density: "7850 kg/m^3"}}
stations:
  - {{name: left, z: 0}}
  - {{name: disk, z: "300 mm", mass: "5 kg"}}
  - {{name: right, z: "600 mm"}}
sections:
  - {{name: shaft, from: left, to: right, material: steel, shape: {shape}}}
supports:
{supports}
analysis: {analysis}
"""

BEARING_K = np.array([[6e7, 1e6], [-2e6, 4e7]])  # N/m
BEARING_C = np.array([[2e3, 100.0], [50.0, 3e3]])  # N s/m
#: The anisotropic stationary spring whose one band splits into three.
SPLIT = dict(ksx=2e5, ksy=2e4, damping=5.0)  # N/m, N/m, N s/m
#: Its band edges [rad/s] by the Floquet reference, checked there against a
#: fixed-frame DOP853 monodromy (tests/test_floquet.py).
SPLIT_EDGES = (283.329134396, 310.816778778, 316.827957698, 338.899628624, 346.163304610, 368.668670322)


def isotropic_spring_band(spring: float, damping: float, mass: float = 5.0) -> list[float]:
    """Issue 14's closed form: the band of the Jeffcott rotor with an isotropic spring and damper at the disk [rad/s].

    Unstable where ``(w_xi^2 - W^2)(w_eta^2 - W^2) + (c W / m)^2 < 0`` with ``w^2 = (k + k_s) / m``: the roots of
    that quadratic in W^2 (``mass`` is the builders' disk, 5 kg).
    """
    _, k_xi, k_eta = jeffcott()
    a, b, g = (k_xi + spring) / mass, (k_eta + spring) / mass, (damping / mass) ** 2
    root = math.sqrt((a + b - g) ** 2 - 4 * a * b)
    return [math.sqrt((a + b - g - root) / 2), math.sqrt((a + b - g + root) / 2)]


def jeffcott_with_disk_spring(ksx: float, ksy: float, damping: float, anisotropic: bool = True) -> RotorModel:
    """The Jeffcott rotor with a stationary spring ``diag(ksx, ksy)`` and damper at the disk."""
    model, _, _ = jeffcott()
    coefficients = SupportCoefficients.from_matrices([[ksx, 0.0], [0.0, ksy]], damping * np.eye(2))
    spring = Support("spring", 1, (), (coefficients,), anisotropic=anisotropic)
    return RotorModel(model.stations, model.fields, (*model.supports, spring))


#: The series bearings of :func:`series_jeffcott`, fixed frame [N/m], [N s/m]: as soft as the shaft.
SERIES_K = np.array([[4e5, 5e4], [-2e4, 2e5]])
SERIES_C = np.array([[300.0, 20.0], [10.0, 500.0]])


def series_jeffcott() -> RotorModel:
    """The asymmetric Jeffcott rotor of ``builders.jeffcott`` on two massless bearings ``SERIES_K``, ``SERIES_C``."""
    base, _, _ = jeffcott(bearing_stiffness=1.0)
    bearing = SupportCoefficients.from_matrices(SERIES_K, SERIES_C)
    supports = tuple(Support(s.name, s.station_index, (), (bearing,), anisotropic=True) for s in base.supports)
    return RotorModel(base.stations, base.fields, supports)


def series_jeffcott_exponents(speed: float) -> np.ndarray:
    """Rotating-frame exponents of :func:`series_jeffcott` from its fixed-frame equations [1/s].

    Symmetric motion (disk ``u``, both bearing points ``b``; the bearings carry half the shaft force each):
    ``m u'' + Ks(t) (u - b) = 0`` and ``Ks(t) (u - b) = 2 (Kb b + Cb b')`` with the pinned-pinned shaft
    ``Ks(t) = R(Omega t) diag(48 E I_xi / L^3, 48 E I_eta / L^3) R^T``: six states, monodromy over ``pi / Omega``
    by DOP853.  Antisymmetric motion of the bearing points turns the massless shaft about the disk without
    bending it: ``Kb b + Cb b' = 0``, two exponents of the constant ``-Cb^-1 Kb``.  Fixed-frame exponents
    ``lambda`` are rotating-frame ``lambda - i Omega`` (modulo ``2 i Omega``).
    """
    span, mass = 0.6, 5.0
    k_xi, k_eta = (48.0 * STEEL_E * i / span**3 for i in (7.85e-9, 1.15e-8))
    damping_inverse = np.linalg.inv(2.0 * SERIES_C)

    def state_matrix(t: float) -> np.ndarray:
        turn = np.array([[math.cos(speed * t), -math.sin(speed * t)], [math.sin(speed * t), math.cos(speed * t)]])
        shaft = turn @ np.diag([k_xi, k_eta]) @ turn.T
        a = np.zeros((6, 6))
        a[0:2, 2:4] = np.eye(2)
        a[2:4, 0:2], a[2:4, 4:6] = -shaft / mass, shaft / mass
        a[4:6, 0:2], a[4:6, 4:6] = damping_inverse @ shaft, -damping_inverse @ (shaft + 2.0 * SERIES_K)
        return a

    period = math.pi / speed
    end = solve_ivp(lambda t, y: (state_matrix(t) @ y.reshape(6, 6)).ravel(), (0.0, period), np.eye(6).ravel(),
                    method="DOP853", rtol=1e-12, atol=1e-14).y[:, -1].reshape(6, 6)
    symmetric = np.log(np.linalg.eigvals(end).astype(complex)) / period
    antisymmetric = np.linalg.eigvals(-np.linalg.solve(SERIES_C, SERIES_K))
    return np.concatenate([symmetric, antisymmetric]) - 1j * speed


def round_rotor(flat_ratio: float = 1.0) -> RotorModel:
    """Six stations, anisotropic cross-coupled bearings, every station with mass and a physical rotary inertia.

    The shaft is round (time-invariant in the fixed frame) unless ``flat_ratio`` < 1 weakens its middle part.
    """
    base = flexible_rotor(stations=6, flat_ratio=flat_ratio)
    length, diameter = base.fields[0].length, 0.05
    stations = tuple(
        replace(s, transverse_inertia=s.transverse_inertia + s.mass * (length**2 / 12 + diameter**2 / 16),
                polar_inertia=s.polar_inertia + s.mass * diameter**2 / 8)
        for s in base.stations
    )
    bearing = SupportCoefficients.from_matrices(BEARING_K, BEARING_C)
    supports = tuple(Support(s.name, s.station_index, (), (bearing,), anisotropic=True) for s in base.supports)
    return RotorModel(stations, base.fields, supports)


def fixed_frame_matrices(model: RotorModel, speed: float, time: float = 0.0) -> tuple[np.ndarray, ...]:
    """``M, C, K(t)`` of the fixed-frame equations ``M q'' + C q' + K(t) q = F(t)``, DOFs (x, y, alpha, beta).

    Assembled here: diagonal masses and inertias, the gyroscopic ``-Omega Jp Jrot`` on the slopes, the supports'
    fixed-frame 2x2 matrices, and the shaft stiffness of the rotor-fixed axes turned to the shaft's angle
    ``Omega t`` (every (x, y) and (alpha, beta) pair turns alike); constant for a round shaft.
    """
    size = 4 * model.station_count
    mass = np.diag(np.concatenate([[s.mass, s.mass, s.transverse_inertia, s.transverse_inertia]
                                   for s in model.stations]))
    angle = speed * time
    turn = np.kron(np.eye(2 * model.station_count), [[math.cos(angle), -math.sin(angle)],
                                                    [math.sin(angle), math.cos(angle)]])
    stiffness = turn @ shaft_stiffness(model) @ turn.T
    damping = np.zeros((size, size))
    for i, station in enumerate(model.stations):
        damping[4 * i + 2 : 4 * i + 4, 4 * i + 2 : 4 * i + 4] = -speed * station.polar_inertia * JROT
    for support in model.supports:
        coefficients, i = support.coefficients_at(speed), support.station_index
        stiffness[4 * i : 4 * i + 2, 4 * i : 4 * i + 2] += coefficients.stiffness_matrix
        damping[4 * i : 4 * i + 2, 4 * i : 4 * i + 2] += coefficients.damping_matrix
    return mass, damping, stiffness


def fixed_frame_eigenvalues(model: RotorModel, speed: float) -> np.ndarray:
    """Eigenvalues of the constant fixed-frame equations of a round-shaft rotor [1/s]."""
    mass, damping, stiffness = fixed_frame_matrices(model, speed)
    size = mass.shape[0]
    inverse = np.linalg.inv(mass)
    state = np.block([[np.zeros((size, size)), np.eye(size)], [-inverse @ stiffness, -inverse @ damping]])
    return np.linalg.eigvals(state)


def exponent_gaps(found: np.ndarray, reference: np.ndarray, speed: float) -> np.ndarray:
    """For each found exponent, the distance to the nearest reference one (or its conjugate),
    imaginary parts modulo ``2 Omega``, relative to max(|S|, Omega)."""
    pool = np.concatenate([reference, np.conj(reference)])
    difference = np.asarray(found)[:, None] - pool[None, :]
    wrapped = difference.imag - 2.0 * speed * np.round(difference.imag / (2.0 * speed))
    distance = np.min(np.hypot(difference.real, wrapped), axis=1)
    return distance / np.maximum(np.abs(found), speed)


def exponent_mismatch(exponents: np.ndarray, reference: np.ndarray, speed: float) -> float:
    """Largest |s - S| (imaginary part modulo 2 Omega) over the best matching, / max(|S|, Omega)."""
    difference = exponents[:, None] - reference[None, :]
    wrapped = difference.imag - 2.0 * speed * np.round(difference.imag / (2.0 * speed))
    distance = np.hypot(difference.real, wrapped)
    rows, columns = linear_sum_assignment(distance)
    scale = np.maximum(np.abs(reference[columns]), speed)
    return float(np.max(distance[rows, columns] / scale))
