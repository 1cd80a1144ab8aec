"""The forced response of the periodic system (anisotropic supports, asymmetric shaft) by harmonic balance.

What is proven, and against what:

1. Exact limits: with the anisotropic form given but isotropic values the harmonic balance is the
   time-invariant response of ``analyses.response`` (to 1e-12); a round shaft on anisotropic supports is
   time-invariant in the fixed frame, and there the 1x forward and backward whirl and the static sag solve
   a constant complex system (``periodic_references.fixed_frame_matrices``, assembled in the tests): to 1e-10,
   with N = 1 harmonics and nothing at other orders.
2. The periodic case against the time domain: the periodic steady state of the fixed-frame equations of
   motion (assembled in the tests; the shaft stiffness turns with the shaft) found by shooting with scipy's
   DOP853 over one revolution and Fourier-analysed, for the Jeffcott rotor on an anisotropic stationary spring
   (the 2x2 closed-form equations of its disk) and for a six-station gyroscopic rotor with a flat on
   anisotropic cross-coupled bearings: every whirl order to 1e-8 of the largest.
3. The truncation converges geometrically in N, and the reported N is the first whose step from N - 1 met the
   tolerance.
4. ``forced_response`` on an anisotropic rotor: no steady state inside the unstable bands, semi-major axes
   from the forward and backward circles, orbits from every order (the command's table:
   tests/test_anisotropic_supports.py).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from builders import flexible_rotor, jeffcott
from periodic_references import (
    fixed_frame_matrices,
    jeffcott_with_disk_spring,
    round_rotor,
)
from scipy.integrate import solve_ivp

from asymrotor_cli.analyses import harmonic_balance as hb
from asymrotor_cli.analyses.response import (
    STANDARD_GRAVITY,
    forced_response,
    gravity_load,
    gravity_response,
    orbit,
    response_at,
    unbalance_load,
    unbalance_response,
)
from asymrotor_cli.model.rotor import (
    RotorModel,
    Unbalance,
)

ORDERS = range(-5, 6)


def _spectra(model: RotorModel, speed: float, unbalances: list[Unbalance]) -> hb.WhirlSpectrum:
    forced = hb.load_spectrum(model, speed, unbalance_load(model, speed, unbalances).astype(complex), 0)
    weight = hb.load_spectrum(model, speed, gravity_load(model), -1)
    return hb.combined_spectrum(forced, weight)


def _forces(model: RotorModel, speed: float, unbalances: list[Unbalance]):
    """Fixed-frame load: the unbalances turning with the shaft and the weights along -y [N]."""
    def force(t: float) -> np.ndarray:
        f = np.zeros(4 * model.station_count)
        for u in unbalances:
            f[4 * u.station_index] += u.amount * speed**2 * math.cos(speed * t + u.angle)
            f[4 * u.station_index + 1] += u.amount * speed**2 * math.sin(speed * t + u.angle)
        f[1::4] -= model.masses * STANDARD_GRAVITY
        return f
    return force


def shooting_spectrum(mass, damping, stiffness_at, force_at, speed, stations, samples=64):
    """Whirl spectrum of the periodic steady state of ``M q'' + C q' + K(t) q = F(t)`` by shooting.

    The monodromy matrix and the particular solution over one revolution ``T = 2 pi / Omega`` by DOP853,
    ``x(0) = (I - Phi)^-1 x_p(T)``, then the orbit sampled at ``samples`` points and Fourier-analysed:
    ``c_k = mean(r(t_j) e^{-i k Omega t_j})`` with ``r = x + i y`` of each station.
    """
    n = mass.shape[0]
    inverse = 1.0 / np.diag(mass)

    def state_matrix(t: float) -> np.ndarray:
        a = np.zeros((2 * n, 2 * n))
        a[:n, n:] = np.eye(n)
        a[n:, :n] = -inverse[:, None] * stiffness_at(t)
        a[n:, n:] = -inverse[:, None] * damping
        return a

    def load(t: float) -> np.ndarray:
        return np.concatenate([np.zeros(n), inverse * force_at(t)])

    def stacked(t: float, y: np.ndarray) -> np.ndarray:
        columns = state_matrix(t) @ y.reshape(2 * n, 2 * n + 1)
        columns[:, -1] += load(t)
        return columns.ravel()

    period = 2.0 * math.pi / speed
    start = np.hstack([np.eye(2 * n), np.zeros((2 * n, 1))]).ravel()
    end = solve_ivp(stacked, (0.0, period), start, method="DOP853", rtol=1e-10, atol=1e-12).y[:, -1]
    end = end.reshape(2 * n, 2 * n + 1)
    initial = np.linalg.solve(np.eye(2 * n) - end[:, :-1], end[:, -1])
    times = np.arange(samples) * period / samples
    path = solve_ivp(lambda t, x: state_matrix(t) @ x + load(t), (0.0, period), initial, method="DOP853",
                     rtol=1e-10, atol=1e-12 * np.max(np.abs(initial)), t_eval=times).y
    r = path[0:n:4][stations] + 1j * path[1:n:4][stations]
    return {k: np.mean(r * np.exp(-1j * k * speed * times), axis=1) for k in ORDERS}


def _largest_error(spectrum: hb.WhirlSpectrum, reference: dict, stations) -> float:
    scale = np.abs(spectrum.coefficients[:, stations]).max()
    return max(float(np.abs(spectrum.component(k)[stations] - reference[k]).max()) for k in ORDERS) / scale


# ---------------------------------------------------------------- 1. exact limits


def test_isotropic_values_in_the_anisotropic_form_give_the_time_invariant_response() -> None:
    model = flexible_rotor(stations=12, flat_ratio=0.7)
    given = RotorModel(model.stations, model.fields,
                       tuple(replace(s, anisotropic=True) for s in model.supports))
    speed, unbalances = 400.0, [Unbalance(5, 2e-4, 0.7)]
    spectrum = _spectra(given, speed, unbalances)
    synchronous = unbalance_response(model, speed, unbalances)
    sag, twice = gravity_response(model, speed)
    scale = max(np.abs(sag).max(), np.abs(synchronous).max())
    for order, expected in ((1, synchronous), (0, sag), (2, twice)):
        assert np.abs(spectrum.component(order) - expected).max() <= 1e-12 * scale
    others = [k for k in spectrum.orders if k not in (0, 1, 2)]
    assert others and max(np.abs(spectrum.component(k)).max() for k in others) <= 1e-14 * scale
    assert spectrum.converged and spectrum.change <= 1e-14


@pytest.mark.parametrize("speed", [300.0, 1500.0])
def test_round_shaft_on_anisotropic_supports_is_the_fixed_frame_solution(speed: float) -> None:
    model = round_rotor()
    unbalances = [Unbalance(2, 3e-4, 0.4), Unbalance(4, 1e-4, -1.1)]
    spectrum = _spectra(model, speed, unbalances)
    assert spectrum.harmonics == 1 and spectrum.converged and spectrum.change == 0.0
    mass, damping, stiffness = fixed_frame_matrices(model, speed)
    # unbalance a Omega^2 (cos(Omega t + theta), sin(Omega t + theta)) = Re(a Omega^2 e^{i theta} (1, -i) e^{i Omega t})
    load = np.zeros(mass.shape[0], dtype=complex)
    for u in unbalances:
        load[4 * u.station_index : 4 * u.station_index + 2] += u.amount * speed**2 * np.exp(1j * u.angle) * np.array([1, -1j])
    amplitude = np.linalg.solve(stiffness - speed**2 * mass + 1j * speed * damping, load)
    x, y = amplitude[0::4], amplitude[1::4]
    sag = np.linalg.solve(stiffness, np.where(np.arange(mass.shape[0]) % 4 == 1, 1.0, 0.0)
                          * -np.repeat(model.masses, 4) * STANDARD_GRAVITY)
    expected = {1: (x + 1j * y) / 2, -1: np.conj(x - 1j * y) / 2, 0: sag[0::4] + 1j * sag[1::4]}
    scale = np.abs(spectrum.coefficients).max()
    for order in ORDERS:
        reference = expected.get(order, 0.0)
        assert np.abs(spectrum.component(order) - reference).max() <= 1e-10 * scale, order
    assert np.abs(expected[-1]).max() > 1e-2 * np.abs(expected[1]).max()  # the backward whirl is real


# ---------------------------------------------------------------- 2. against the time domain


@pytest.mark.parametrize("speed", [200.0, 313.0, 450.0])
def test_jeffcott_on_an_anisotropic_spring_matches_the_time_domain(speed: float) -> None:
    # 313 rad/s lies between the first two of the three bands (tests/periodic_references.SPLIT_EDGES)
    ksx, ksy, c = 2e5, 2e4, 5.0
    model = jeffcott_with_disk_spring(ksx, ksy, c)
    _, k_xi, k_eta = jeffcott()
    unbalances = [Unbalance(1, 1e-4, 0.3)]
    spectrum = _spectra(model, speed, unbalances)

    def stiffness_at(t: float) -> np.ndarray:  # the disk's 2x2: shaft turning with it, spring fixed
        turn = np.array([[math.cos(speed * t), -math.sin(speed * t)], [math.sin(speed * t), math.cos(speed * t)]])
        return turn @ np.diag([k_xi, k_eta]) @ turn.T + np.diag([ksx, ksy])

    def force_at(t: float) -> np.ndarray:
        full = _forces(model, speed, unbalances)(t)
        return np.array([full[4], full[5]])

    disk_mass = model.stations[1].mass
    reference = shooting_spectrum(disk_mass * np.eye(2), c * np.eye(2), stiffness_at, force_at, speed, [0])
    assert _largest_error(spectrum, reference, [1]) <= 1e-8
    # the periodic system's signature: backward 1x and forward 3x from unbalance, 4x from gravity
    for order in (-1, 3, 4):
        assert np.abs(spectrum.component(order)[1]) > 1e-6 * np.abs(spectrum.coefficients[:, 1]).max()


def test_gyroscopic_rotor_with_a_flat_on_anisotropic_bearings_matches_the_time_domain() -> None:
    model, speed = round_rotor(flat_ratio=0.7), 900.0
    unbalances = [Unbalance(2, 1e-4, 0.3)]
    spectrum = _spectra(model, speed, unbalances)
    mass, damping, _ = fixed_frame_matrices(model, speed)
    reference = shooting_spectrum(mass, damping, lambda t: fixed_frame_matrices(model, speed, t)[2],
                                  _forces(model, speed, unbalances), speed, list(range(model.station_count)))
    assert _largest_error(spectrum, reference, list(range(model.station_count))) <= 1e-8
    assert spectrum.harmonics >= 3


# ---------------------------------------------------------------- 3. truncation


def test_truncation_converges_geometrically_and_stops_at_the_first_settled_n() -> None:
    model, speed = round_rotor(flat_ratio=0.5), 600.0
    load = unbalance_load(model, speed, [Unbalance(2, 1e-4)]).astype(complex)
    spectrum = hb.load_spectrum(model, speed, load, 0)
    assert spectrum.converged and spectrum.change <= hb.TOLERANCE
    finest = hb.load_spectrum(model, speed, load, 0, tolerance=0.0, max_harmonics=spectrum.harmonics + 3)
    changes = []
    for n in range(1, spectrum.harmonics + 1):
        coarse = hb.load_spectrum(model, speed, load, 0, tolerance=0.0, max_harmonics=n)
        scale = np.abs(finest.coefficients).max()
        changes.append(max(float(np.abs(coarse.component(k) - finest.component(k)).max())
                           for k in coarse.orders) / scale)
    above_rounding = [c for c in changes if c > 1e-13]
    assert all(b < 0.3 * a for a, b in zip(above_rounding, above_rounding[1:])), changes
    # N is the first whose step from N - 1 met the tolerance: N - 2 had not settled
    assert spectrum.harmonics >= 3 and changes[-3] > hb.TOLERANCE
    capped = hb.load_spectrum(model, speed, load, 0, max_harmonics=2)
    assert not capped.converged and capped.harmonics == 2 and capped.change > hb.TOLERANCE


# ---------------------------------------------------------------- 4. the analysis and the command


def _disk_spring_rotor() -> RotorModel:
    return jeffcott_with_disk_spring(2e5, 2e4, 5.0)


@pytest.mark.long
def test_forced_response_has_no_steady_state_in_the_bands_and_sums_every_order() -> None:
    model = _disk_spring_rotor()
    speeds = np.array([200.0, 300.0, 313.0, 330.0, 450.0])  # 300 and 330 inside bands 1 and 2
    result = forced_response(model, speeds, unbalances=[Unbalance(1, 1e-4)], stations=[1])
    assert result.steady == (True, False, True, False, True)
    assert np.isnan(result.components[[1, 3]]).all() and result.harmonics[1] is None
    for k in (0, 2, 4):
        point = response_at(model, float(speeds[k]), [Unbalance(1, 1e-4)])
        for order in (1, 2, 3):
            major = abs(point.component(order)[1]) + abs(point.component(-order)[1])
            assert result.whirl_amplitude(order)[k, 0] == pytest.approx(major, rel=1e-12)
        assert result.harmonics[k] == point.spectrum.harmonics
        path = orbit(point, 1, 720)
        angle = np.linspace(0.0, 2 * np.pi, 721)
        direct = sum(point.spectrum.component(order)[1] * np.exp(1j * order * angle) for order in range(-9, 10))
        assert np.abs(path - direct).max() <= 1e-12 * np.abs(path).max()
    assert result.whirl_orders() == (1, 2, 3, 4)


@pytest.fixture(autouse=True)
def _single_thread(monkeypatch) -> None:
    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "1")


def test_at_standstill_the_sag_is_the_static_solution_with_the_whole_support_matrices() -> None:
    """Reference: the fixed-frame static equations ``K q = F`` (periodic_references), nothing turning."""
    model = round_rotor(flat_ratio=0.7)
    point = response_at(model, 0.0, [Unbalance(2, 1e-4)])
    assert np.all(point.synchronous == 0) and np.all(point.twice == 0)
    assert point.spectrum.harmonics == 0 and list(point.spectrum.orders) == [0, 1, 2]
    np.testing.assert_array_equal(point.spectrum.component(0), point.sag)
    _, _, stiffness = fixed_frame_matrices(model, 0.0)
    load = np.where(np.arange(stiffness.shape[0]) % 4 == 1, 1.0, 0.0) * -np.repeat(model.masses, 4) * STANDARD_GRAVITY
    static = np.linalg.solve(stiffness, load)
    expected = static[0::4] + 1j * static[1::4]
    assert np.abs(point.sag - expected).max() <= 1e-10 * np.abs(expected).max()
    assert np.abs(expected.real).max() > 1e-3 * np.abs(expected).max()  # the cross-coupled bearings push it sideways
