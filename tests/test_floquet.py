"""Tests of the Floquet reference for anisotropic supports, ``asymrotor_cli.solvers.floquet``.

References and tolerances:

1. Isotropic supports: the rotating-frame equations are time-invariant, so the
   characteristic exponents are the dense rotating-frame roots
   (``dense_eigen``), imaginary parts modulo ``2 Omega``: 1e-8 x max(|S|, Omega).
2. A round shaft (equal second moments) on anisotropic supports is
   time-invariant in the FIXED frame.  With ``r = R(Omega t) u`` a fixed-frame
   solution ``e^{lambda t}`` is a rotating-frame one ``R^T e^{lambda t}``,
   whose components carry ``e^{(lambda -+ i Omega) t}``; the Floquet exponents
   are the fixed-frame eigenvalues shifted by ``-i Omega`` (and, for the real
   system, their conjugates, i.e. ``+ i Omega`` of the conjugate), modulo
   ``2 i Omega`` (``e^{-i Omega T} = -1``: ``mu_rot = -e^{lambda T}``).
   The fixed-frame eigenproblem is assembled here (supports' full 2x2
   matrices, gyroscopic ``-Omega Jp Jrot`` on the slopes): 1e-8 as in 1.
3. Issue 14's closed form: a point mass m on an asymmetric shaft (principal
   stiffnesses k_xi, k_eta) with an isotropic stationary spring k_s and damper
   c at the mass.  The rotating-frame characteristic polynomial is
   ``(m s^2 + c s + a)(m s^2 + c s + b) + (2 m W s + c W)^2`` with
   ``a, b = k_xi, k_eta + k_s - m W^2``; its Hurwitz conditions reduce to the
   constant term (the others hold for every W when c > 0), so it is unstable
   exactly where ``(w_xi^2 - W^2)(w_eta^2 - W^2) + (c W / m)^2 < 0`` - the
   issue's form is right.  Band edges from max |mu| = 1 (brentq) against
   the roots of that quadratic in W^2: 1e-8 relative.
4. The same rotor with an anisotropic stationary spring (k_sx != k_sy) is
   periodic in both frames.  No closed form; the band edges are checked by
   convergence (tolerance 1e-10 -> 1e-12 and twice the starting sub-steps:
   < 1e-9 relative) and against an independent computation: the fixed-frame
   monodromy matrix of the 2-DOF equations
   ``m r'' + c r' + (R diag(k_xi, k_eta) R^T + K_s) r = 0`` by DOP853 at
   rtol 1e-12, whose multipliers are minus the rotating-frame ones.
5. The Magnus product's order: the error of max |mu| against that fixed-frame
   reference falls by 45-85 (2^6 = 64) per halving of the sub-step.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from builders import flexible_rotor, jeffcott
from periodic_references import (
    SPLIT,
    SPLIT_EDGES,
    exponent_mismatch,
    fixed_frame_eigenvalues,
    isotropic_spring_band,
    jeffcott_with_disk_spring,
    round_rotor,
)
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from asymrotor_cli.errors import ModelError
from asymrotor_cli.model.rotor import RotorModel, Support, SupportCoefficients
from asymrotor_cli.solvers.dense_eigenproblem import dense_eigen
from asymrotor_cli.solvers.floquet import floquet_exponents

MASS = 5.0  # kg, the Jeffcott builder's disk


def _band_edges(function, speeds: np.ndarray) -> list[float]:
    """Zeros of ``function`` located by brentq between the sign changes on ``speeds``."""
    values = np.array([function(w) for w in speeds])
    changes = np.flatnonzero(np.sign(values[1:]) != np.sign(values[:-1]))
    return [brentq(function, speeds[i], speeds[i + 1], xtol=1e-12, rtol=1e-14) for i in changes]


# ---------------------------------------------------------------- 1. isotropic supports


@pytest.mark.parametrize("speed", [150.0, 300.0, 520.0])
def test_isotropic_jeffcott_exponents_are_the_dense_roots(speed: float) -> None:
    model, _, _ = jeffcott(disk_damping=12.0)
    result = floquet_exponents(model, speed)
    reference, _ = dense_eigen(model, speed)
    assert result.exponents.size == reference.size == 4
    assert exponent_mismatch(result.exponents, reference, speed) < 1e-8
    assert result.max_real == pytest.approx(reference.real.max(), rel=1e-8)
    assert result.unstable_count == np.count_nonzero(reference.real > 0)


@pytest.mark.parametrize("speed", [200.0, 900.0])
def test_isotropic_flexible_rotor_exponents_are_the_dense_roots(speed: float) -> None:
    model = flexible_rotor(stations=8, cross_stiffness=2e6)
    result = floquet_exponents(model, speed)
    reference, _ = dense_eigen(model, speed)
    assert result.exponents.size == reference.size
    assert exponent_mismatch(result.exponents, reference, speed) < 1e-8
    assert result.max_real == pytest.approx(reference.real.max(), rel=1e-8, abs=1e-9)


# ---------------------------------------------------------------- 2. round shaft, fixed frame

@pytest.mark.parametrize("speed", [300.0, 1500.0])
def test_round_shaft_on_anisotropic_supports_matches_the_fixed_frame(speed: float) -> None:
    model = round_rotor()
    result = floquet_exponents(model, speed)
    reference = fixed_frame_eigenvalues(model, speed) - 1j * speed
    assert result.exponents.size == reference.size == 48
    assert exponent_mismatch(result.exponents, reference, speed) < 1e-8
    np.testing.assert_allclose(np.sort(np.abs(result.multipliers)),
                               np.sort(np.abs(np.exp(reference * result.period))), rtol=1e-9)


def test_anisotropic_supports_must_sit_on_a_mass() -> None:
    model, _, _ = jeffcott()
    bearing = SupportCoefficients.from_matrices([[2e12, 0.0], [0.0, 1e12]], np.zeros((2, 2)))
    model = RotorModel(model.stations, model.fields,
                       (Support("b1", 0, (), (bearing,), anisotropic=True), *model.supports[1:]))
    with pytest.raises(ModelError, match="support 'b1' is anisotropic.*station 'left'.*no mass"):
        floquet_exponents(model, 300.0)
    with pytest.raises(ModelError, match="positive running speed"):
        floquet_exponents(jeffcott_with_disk_spring(1e5, 1e5, 20.0), 0.0)


# ---------------------------------------------------------------- 3. issue 14's closed form


def test_isotropic_stationary_spring_band_is_the_closed_form() -> None:
    spring, damping = 1e5, 20.0
    model = jeffcott_with_disk_spring(spring, spring, damping)
    expected = isotropic_spring_band(spring, damping)

    def excess(speed: float) -> float:
        return float(np.abs(floquet_exponents(model, speed).multipliers).max() - 1.0)

    found = _band_edges(excess, np.linspace(250.0, 400.0, 16))
    assert len(found) == 2
    np.testing.assert_allclose(found, expected, rtol=1e-8)
    assert floquet_exponents(model, 0.5 * sum(expected)).unstable_count == 1


# ---------------------------------------------------------------- 4. anisotropic stationary spring

def _fixed_frame_max_multiplier(speed: float) -> float:
    """max |mu| of the fixed-frame 2-DOF equations over T = pi/Omega, DOP853 at rtol 1e-12."""
    _, k_xi, k_eta = jeffcott()
    spring = np.diag([SPLIT["ksx"], SPLIT["ksy"]])

    def rhs(time: float, flat: np.ndarray) -> np.ndarray:
        c, s = math.cos(speed * time), math.sin(speed * time)
        rotation = np.array([[c, -s], [s, c]])
        stiffness = rotation @ np.diag([k_xi, k_eta]) @ rotation.T + spring
        state = flat.reshape(4, 4)
        acceleration = -(stiffness @ state[:2] + SPLIT["damping"] * state[2:]) / MASS
        return np.vstack([state[2:], acceleration]).ravel()

    solution = solve_ivp(rhs, (0.0, math.pi / speed), np.eye(4).ravel(), method="DOP853",
                         rtol=1e-12, atol=1e-14)
    return float(np.abs(np.linalg.eigvals(solution.y[:, -1].reshape(4, 4))).max())


@pytest.mark.long
def test_anisotropic_stationary_spring_splits_the_band_into_three() -> None:
    model = jeffcott_with_disk_spring(**SPLIT)

    def excess(speed: float, **options) -> float:
        return float(np.abs(floquet_exponents(model, speed, **options).multipliers).max() - 1.0)

    grid = np.linspace(150.0, 600.0, 451)
    edges = _band_edges(excess, grid)
    assert len(edges) == 6  # three bands over 150-600 rad/s on a 1 rad/s grid
    # computed by this module and checked by the convergence and fixed-frame checks below
    # (which agreed to 7e-14 relative when these were recorded; a 0.1 rad/s scan of
    # 20-1500 rad/s found no other band)
    recorded = list(SPLIT_EDGES)
    np.testing.assert_allclose(edges, recorded, rtol=1e-9)
    for edge in edges:
        result = floquet_exponents(model, edge)
        tighter = brentq(lambda w: excess(w, tolerance=1e-12, steps=2 * result.steps),
                         edge * (1 - 1e-6), edge * (1 + 1e-6), xtol=1e-12, rtol=1e-14)
        assert abs(tighter - edge) < 1e-9 * edge
        # the independent fixed-frame edge lies within 1e-8 relative of the Floquet one
        below, above = (_fixed_frame_max_multiplier(edge * f) - 1.0 for f in (1 - 1e-8, 1 + 1e-8))
        assert below * above < 0.0
    for low, high in zip(edges[::2], edges[1::2]):
        middle = 0.5 * (low + high)
        result = floquet_exponents(model, middle)
        assert result.unstable_count >= 1
        assert np.abs(result.multipliers).max() == pytest.approx(_fixed_frame_max_multiplier(middle), rel=1e-9)


def test_the_magnus_product_converges_at_sixth_order() -> None:
    # reference: the fixed-frame DOP853 monodromy (rtol 1e-12); halving the
    # sub-step must divide the error of max |mu| by about 2^6 = 64
    model = jeffcott_with_disk_spring(**SPLIT)
    speed = 327.86  # rad/s, inside the middle band
    reference = _fixed_frame_max_multiplier(speed)
    errors = [abs(np.abs(floquet_exponents(model, speed, steps=n, tolerance=math.inf).multipliers).max()
                  - reference) for n in (4, 8, 16)]  # 8, 16, 32 sub-steps
    assert errors[-1] < 1e-11
    for coarse, fine in zip(errors, errors[1:]):
        assert 45.0 < coarse / fine < 85.0
