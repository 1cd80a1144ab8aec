"""Steady forced response: closed forms, fixed-frame time integration, and the CLI.

References and tolerances
-------------------------
* Symmetric Jeffcott rotor (e.g. Genta, *Dynamics of Rotating Systems*, 2005,
  sec. 4.3): ``r_1 = a Omega^2 e^{i theta} / (k - m Omega^2 + i c Omega)``.
* Asymmetric Jeffcott rotor in rotor-fixed axes (Genta sec. 12.2): a constant
  deflection ``u`` solves ``(diag(k1, k2) - m Omega^2 I + c Omega Jrot) u = F``
  (Coriolis acts on velocities only and drops out; ``c Omega Jrot`` is the
  fixed damper seen from the rotating frame), and the synchronous response
  has no steady state where ``(k1 - m Omega^2)(k2 - m Omega^2) + c^2 Omega^2 < 0``.
* Gravity on the asymmetric Jeffcott rotor, in the fixed frame
  ``m r'' + c r' + kbar r + dk e^{2 i Omega t} conj(r) = -i m g``
  (``kbar = (k1 + k2)/2``, ``dk = (k1 - k2)/2``): with
  ``r = r0 + r2 e^{2 i Omega t}`` exactly, ``D = kbar - 4 m Omega^2 + 2 i c Omega``,
  ``r0 = -i m g / (kbar - dk^2 / conj(D))`` and ``r2 = -dk conj(r0) / D``.

These closed forms are matched to 1e-9 (round-off of the dense solves).  The
time integrations (``scipy.integrate.solve_ivp``, DOP853, rtol 1e-10) of the
fixed-frame equations with the rotating shaft stiffness
``K(t) = T(Omega t) K_shaft T(Omega t)^T`` run from rest until the slowest
transient has decayed by e^-25; the 0x, 1x and 2x Fourier components over one
further revolution match the steady solution to 1e-8 of the largest
component (measured: ~1e-11), and the other harmonics (backward 1x, 3x) are
below 1e-8 of it.
"""

from __future__ import annotations

import csv
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from builders import jeffcott
from scipy.integrate import solve_ivp
from typer.testing import CliRunner

from asymrotor_cli.analyses import response
from asymrotor_cli.cli import app
from asymrotor_cli.errors import OptionError
from asymrotor_cli.model.rotor import (
    Field,
    RotorModel,
    Station,
    Support,
    SupportCoefficients,
    Unbalance,
)
from asymrotor_cli.solvers import dense_assembly, dense_eigenproblem

G = 9.80665
RPM = 30.0 / math.pi
JROT = np.array([[0.0, -1.0], [1.0, 0.0]])
CLOSED_FORM_RTOL = 1e-9
INTEGRATION_RTOL = 1e-8


def support(name: str, station: int, **coefficients: float) -> Support:
    return Support(name, station, (), (SupportCoefficients(**coefficients),))


def symmetric_jeffcott(damping: float = 200.0) -> tuple[RotorModel, float]:
    model, k, k_again = jeffcott(mass=5.0, second_moments=(1e-8, 1e-8), disk_damping=damping)
    assert k == k_again
    return model, k


# --------------------------------------------------------------------------
# closed forms
# --------------------------------------------------------------------------


@pytest.mark.parametrize("speed", [50.0, 200.0, 0.98 * math.sqrt(2.9e5 / 5.0), 600.0, 1500.0])
def test_symmetric_jeffcott_classical_unbalance_response(speed):
    model, k = symmetric_jeffcott()
    mass, damping, amount, angle = 5.0, 200.0, 2e-4, 0.6
    point = response.response_at(model, speed, [Unbalance(1, amount, angle)], gravity=0.0)
    expected = amount * speed**2 * np.exp(1j * angle) / (k - mass * speed**2 + 1j * damping * speed)
    assert abs(point.synchronous[1] - expected) <= CLOSED_FORM_RTOL * abs(expected)
    assert abs(point.synchronous[1]) == pytest.approx(
        amount * speed**2 / abs(k - mass * speed**2 + 1j * damping * speed), rel=CLOSED_FORM_RTOL)
    # the bearings are nearly rigid: they hardly move
    assert abs(point.synchronous[0]) < 1e-3 * abs(point.synchronous[1])


def test_symmetric_jeffcott_phase_lags_through_the_critical():
    model, k = symmetric_jeffcott(damping=50.0)
    critical = math.sqrt(k / 5.0)
    result = response.forced_response(model, [0.3 * critical, critical, 3.0 * critical],
                                      unbalances=[Unbalance(1, 1e-4, 0.0)], stations=[1], method="dense")
    phases = result.synchronous_phase_deg[:, 0]
    assert phases[0] == pytest.approx(0.0, abs=1.0)      # high spot at the heavy spot
    assert phases[1] == pytest.approx(-90.0, abs=1e-6)   # in quadrature at the critical
    assert phases[2] == pytest.approx(-180.0, abs=1.0) or phases[2] == pytest.approx(180.0, abs=1.0)


def asymmetric_unbalance_closed_form(k1, k2, mass, damping, speed, amount, angle):
    force = amount * speed**2 * np.array([math.cos(angle), math.sin(angle)])
    matrix = np.diag([k1 - mass * speed**2, k2 - mass * speed**2]) + damping * speed * JROT
    xi, eta = np.linalg.solve(matrix, force)
    return complex(xi, eta)


@pytest.mark.parametrize("speed", [80.0, 250.0, 290.0, 305.0, 400.0, 1000.0])
def test_asymmetric_jeffcott_unbalance_closed_form(speed):
    mass, damping, amount, angle = 5.0, 150.0, 1e-4, 1.1
    model, k1, k2 = jeffcott(mass=mass, disk_damping=damping)
    point = response.response_at(model, speed, [Unbalance(1, amount, angle)], gravity=0.0)
    expected = asymmetric_unbalance_closed_form(k1, k2, mass, damping, speed, amount, angle)
    assert abs(point.synchronous[1] - expected) <= CLOSED_FORM_RTOL * abs(expected)


def gravity_closed_form(k1, k2, mass, damping, speed, g=G):
    mean, half_difference = 0.5 * (k1 + k2), 0.5 * (k1 - k2)
    d = mean - 4.0 * mass * speed**2 + 2j * damping * speed
    r0 = -1j * mass * g / (mean - half_difference**2 / np.conj(d))
    return r0, -half_difference * np.conj(r0) / d


@pytest.mark.parametrize("speed", [0.0, 60.0, 140.0, 147.0, 160.0, 500.0])
def test_asymmetric_jeffcott_gravity_sag_and_twice_per_revolution(speed):
    mass, damping = 5.0, 150.0
    model, k1, k2 = jeffcott(mass=mass, disk_damping=damping)
    point = response.response_at(model, speed, [], gravity=G)
    sag, twice = gravity_closed_form(k1, k2, mass, damping, speed)
    if speed == 0.0:  # at standstill the 2x part does not turn: the static deflection is the sum
        sag, twice = sag + twice, 0.0
    assert abs(point.sag[1] - sag) <= CLOSED_FORM_RTOL * abs(sag)
    assert abs(point.twice[1] - twice) <= CLOSED_FORM_RTOL * abs(sag)
    assert np.all(point.synchronous == 0)


def test_gravity_on_a_symmetric_shaft_is_a_pure_sag():
    model, k = symmetric_jeffcott()
    for speed in (0.0, 100.0, 250.0, 900.0):
        point = response.response_at(model, speed, [], gravity=G)
        assert point.sag[1] == pytest.approx(-1j * 5.0 * G / k, rel=CLOSED_FORM_RTOL)
        assert point.sag[1].real == 0.0          # no cross-coupling: round-off set to zero
        assert np.all(point.twice == 0.0)


def test_twice_per_revolution_resonance_near_half_the_critical():
    mass, damping = 5.0, 20.0
    model, k1, k2 = jeffcott(mass=mass, disk_damping=damping)
    mean_critical = math.sqrt(0.5 * (k1 + k2) / mass)
    speeds = np.linspace(0.3, 0.7, 401) * mean_critical
    twice = [abs(response.response_at(model, s, [], G).twice[1]) for s in speeds]
    peak = speeds[int(np.argmax(twice))]
    assert peak == pytest.approx(0.5 * mean_critical, rel=0.02)
    assert max(twice) > 5 * twice[0]


def test_gravity_scales_with_g_and_the_load_turns_backwards():
    model, k1, k2 = jeffcott(mass=5.0, disk_damping=150.0)
    moon = response.response_at(model, 200.0, [], gravity=1.62)
    earth = response.response_at(model, 200.0, [], gravity=G)
    assert moon.sag[1] == pytest.approx(earth.sag[1] * 1.62 / G, rel=1e-12)
    load = response.gravity_load(model, G)
    for t in (0.0, 0.003, 0.011):
        rotor_frame = np.real(load * np.exp(-1j * 200.0 * t))[4:6]  # (xi, eta) of the disk
        c, s = math.cos(200.0 * t), math.sin(200.0 * t)
        fixed = np.array([[c, -s], [s, c]]) @ rotor_frame
        assert fixed == pytest.approx([0.0, -5.0 * G], abs=1e-12)


def test_unbalances_superpose_and_scale_with_speed_squared():
    model, *_ = jeffcott(mass=5.0, disk_damping=150.0)
    one, two = Unbalance(1, 1e-4, 0.2), Unbalance(1, 3e-4, 2.5)
    both = response.response_at(model, 400.0, [one, two], 0.0).synchronous
    apart = (response.response_at(model, 400.0, [one], 0.0).synchronous
             + response.response_at(model, 400.0, [two], 0.0).synchronous)
    assert both == pytest.approx(apart, rel=1e-12, abs=1e-20)
    load = response.unbalance_load(model, 300.0, [one])
    assert load[4:6] == pytest.approx(1e-4 * 300.0**2 * np.array([math.cos(0.2), math.sin(0.2)]))


def test_orbit_adds_sag_1x_and_2x():
    model, *_ = jeffcott(mass=5.0, disk_damping=150.0)
    point = response.response_at(model, 147.0, [Unbalance(1, 1e-5, 0.0)], G)
    path = response.orbit(point, 1, points=4)
    expected = [point.sag[1] + point.synchronous[1] * 1j**n + point.twice[1] * (-1) ** n for n in range(5)]
    assert path == pytest.approx(expected, rel=1e-12, abs=1e-20)


# --------------------------------------------------------------------------
# steady state and stability
# --------------------------------------------------------------------------


def test_no_steady_state_exactly_inside_the_jeffcott_band():
    mass, damping = 5.0, 60.0
    model, k1, k2 = jeffcott(mass=mass, disk_damping=damping)
    speeds = np.linspace(240.0, 340.0, 41)
    result = response.forced_response(model, speeds, unbalances=[Unbalance(1, 1e-4, 0.0)], stations=[1])
    determinant = (k1 - mass * speeds**2) * (k2 - mass * speeds**2) + damping**2 * speeds**2
    unstable = determinant < 0
    assert unstable.any() and not unstable.all()
    assert [flag is False for flag in result.steady] == list(unstable)
    assert np.all(np.isnan(result.synchronous_amplitude[unstable]))
    assert np.all(np.isfinite(result.synchronous_amplitude[~unstable]))
    (band,) = result.unstable_ranges
    # the ends of the band are where the static rotor-frame stiffness is singular
    for edge in (band.start, band.end):
        value = (k1 - mass * edge**2) * (k2 - mass * edge**2) + damping**2 * edge**2
        assert abs(value) < 1e-6 * k1 * k2
    assert np.all(result.max_real[unstable] > 0)


def test_default_and_named_stations():
    model, *_ = jeffcott()
    assert response.default_stations(model) == (0, 1, 2)
    assert response.station_indices(model, ["disk", "left"]) == (1, 0)
    with pytest.raises(OptionError, match="unknown station 'dsk'"):
        response.station_indices(model, ["dsk"])
    with pytest.raises(OptionError, match="given twice"):
        response.station_indices(model, ["disk", "disk"])
    probed = RotorModel(model.stations, model.fields, model.supports, probes=(2, 1))
    assert response.default_stations(probed) == (2, 1)


def test_numerics_do_not_import_matplotlib():
    code = ("import sys\nimport asymrotor_cli.analyses.response, asymrotor_cli.analyses.halfpower, asymrotor_cli.outputs.response_plots\n"
            "print('matplotlib' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


# --------------------------------------------------------------------------
# time integration of the fixed-frame equations
# --------------------------------------------------------------------------


def harmonics(positions, speed: float, start: float) -> dict[int, np.ndarray]:
    """Fourier components over one revolution from ``start``: ``x + i y = sum_n c_n e^{i n Omega t}``.

    ``positions(times)`` returns x and y of every station, each (stations, times).
    """
    times = start + np.arange(256) * (2.0 * math.pi / speed) / 256
    x, y = positions(times)
    r = x + 1j * y
    return {n: np.mean(r * np.exp(-1j * n * speed * times), axis=-1) for n in (-1, 0, 1, 2, 3)}


def settle_time(speed: float, slowest_decay: float) -> float:
    period = 2.0 * math.pi / speed
    return period * math.ceil(25.0 / slowest_decay / period)


def compare_with_integration(h, point, stations) -> None:
    scale = max(np.abs(point.sag[stations]).max(), np.abs(point.synchronous[stations]).max(),
                np.abs(point.twice[stations]).max())
    assert np.abs(h[0] - point.sag[stations]).max() <= INTEGRATION_RTOL * scale
    assert np.abs(h[1] - point.synchronous[stations]).max() <= INTEGRATION_RTOL * scale
    assert np.abs(h[2] - point.twice[stations]).max() <= INTEGRATION_RTOL * scale
    assert np.abs(h[-1]).max() <= INTEGRATION_RTOL * scale
    assert np.abs(h[3]).max() <= INTEGRATION_RTOL * scale


@pytest.mark.parametrize("speed", [120.0, 147.0, 200.0, 450.0])
def test_jeffcott_time_integration_with_rotating_stiffness(speed):
    """m r'' + c r' + R(Omega t) diag(k1, k2) R^T r = unbalance + weight, from rest."""
    mass, damping, amount, angle = 5.0, 300.0, 2e-4, 0.7
    model, k1, k2 = jeffcott(mass=mass, disk_damping=damping)

    def rhs(t, state):
        c, s = math.cos(speed * t), math.sin(speed * t)
        rotation = np.array([[c, -s], [s, c]])
        stiffness = rotation @ np.diag([k1, k2]) @ rotation.T
        force = amount * speed**2 * np.array([math.cos(speed * t + angle), math.sin(speed * t + angle)])
        force[1] -= mass * G
        acceleration = (force - damping * state[2:] - stiffness @ state[:2]) / mass
        return np.concatenate([state[2:], acceleration])

    start = settle_time(speed, damping / (2 * mass))
    solution = solve_ivp(rhs, (0.0, start + 2 * math.pi / speed), np.zeros(4), method="DOP853",
                         rtol=1e-11, atol=1e-15, dense_output=True)
    assert solution.success
    h = harmonics(lambda t: (solution.sol(t)[0:1], solution.sol(t)[1:2]), speed, start)
    point = response.response_at(model, speed, [Unbalance(1, amount, angle)], G)
    compare_with_integration(h, point, [1])
    assert abs(point.twice[1]) > 0.01 * abs(point.sag[1])  # the 2x part is really tested


def three_mass_rotor() -> RotorModel:
    """Asymmetric shaft (principal axes at 0.4 rad) with inertia everywhere, cross-coupled damped bearings."""
    e = 2e11
    fields = tuple(Field(0.3, e, e / 2.6, 1e-3, 2e-8, 3e-8, 0.85, 0.4, name) for name in ("a", "b"))
    stations = (Station("left", 0.0, 2.0, 0.005, 0.008), Station("center", 0.3, 8.0, 0.05, 0.09),
                Station("right", 0.6, 2.0, 0.005, 0.008))
    bearing = dict(stiffness=5e6, cross_stiffness=1e5, damping=400.0, cross_damping=50.0, angular_damping=2.0)
    supports = (support("bl", 0, **bearing), support("dc", 1, damping=400.0, angular_damping=2.0),
                support("br", 2, **bearing))
    return RotorModel(stations, fields, supports)


def fixed_frame_rhs(model: RotorModel, speed: float, unbalances, g: float):
    """Fixed-frame equations (conventions.md): m r'' = F, Jt phi'' - i Omega Jp phi' = M.

    Supports act in the fixed frame; the shaft stiffness turns with the rotor,
    ``T(Omega t) K_shaft T(Omega t)^T``.
    """
    n = 4 * model.station_count
    shaft = dense_assembly.shaft_stiffness(model)
    mass, damping, stiffness = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
    for i, (station, c) in enumerate(zip(model.stations, model.support_coefficients(speed))):
        k, kc, d, dc, ka, kac, da, dac = c
        t, r = slice(4 * i, 4 * i + 2), slice(4 * i + 2, 4 * i + 4)
        mass[t, t] = station.mass * np.eye(2)
        mass[r, r] = station.transverse_inertia * np.eye(2)
        damping[t, t] = d * np.eye(2) - dc * JROT
        damping[r, r] = da * np.eye(2) - dac * JROT - speed * station.polar_inertia * JROT
        stiffness[t, t] = k * np.eye(2) - kc * JROT
        stiffness[r, r] = ka * np.eye(2) - kac * JROT
    inverse_mass = 1.0 / np.diag(mass)

    def rhs(t, state):
        q, v = state[:n], state[n:]
        c, s = math.cos(speed * t), math.sin(speed * t)
        turn = np.kron(np.eye(2 * model.station_count), np.array([[c, -s], [s, c]]))
        force = np.zeros(n)
        for u in unbalances:
            force[4 * u.station_index] += u.amount * speed**2 * math.cos(speed * t + u.angle)
            force[4 * u.station_index + 1] += u.amount * speed**2 * math.sin(speed * t + u.angle)
        force[1::4] -= model.masses * g
        acceleration = inverse_mass * (force - damping @ v - stiffness @ q - turn @ (shaft @ (turn.T @ q)))
        return np.concatenate([v, acceleration])

    return rhs


@pytest.mark.long
@pytest.mark.parametrize("speed", [150.0, 600.0])
def test_three_mass_rotor_time_integration(speed):
    """Gyroscopics, cross-coupled bearings, turned principal axes, two unbalances, gravity."""
    model = three_mass_rotor()
    unbalances = [Unbalance(1, 3e-4, 0.5), Unbalance(2, 1e-4, -1.0)]
    slowest = -dense_eigenproblem.dense_roots(model, speed).real.max()
    assert slowest > 0
    start = settle_time(speed, slowest)
    n = 4 * model.station_count
    solution = solve_ivp(fixed_frame_rhs(model, speed, unbalances, G), (0.0, start + 2 * math.pi / speed),
                         np.zeros(2 * n), method="DOP853", rtol=1e-10, atol=1e-14, dense_output=True)
    assert solution.success
    h = harmonics(lambda t: (solution.sol(t)[0:n:4], solution.sol(t)[1:n:4]), speed, start)
    point = response.response_at(model, speed, unbalances, G)
    compare_with_integration(h, point, [0, 1, 2])
    assert np.abs(point.twice).max() > 0.01 * np.abs(point.sag).max()


# --------------------------------------------------------------------------
# command line
# --------------------------------------------------------------------------

JEFFCOTT_YAML = """\
name: jeffcott
include_shaft_mass: false
materials:
  steel: {elastic_modulus: 200 GPa, poisson_ratio: 0.3, density: 7850 kg/m^3}
stations:
  - {name: left, z: 0 m}
  - {name: disk, z: 0.3 m, mass: 5 kg}
  - {name: right, z: 0.6 m}
sections:
  - {name: shaft, from: left, to: right, material: steel, shear: false,
     shape: {type: explicit, area: 3 cm^2, second_moment_xi: 7.85e-9, second_moment_eta: 1.15e-8}}
supports:
  - {name: bl, station: left, stiffness: 1e12 N/m}
  - {name: br, station: right, stiffness: 1e12 N/m}
  - {name: dashpot, station: disk, damping: DAMPING N*s/m}
unbalances: [{station: disk, amount: 100 g mm, angle: 30 deg}]
probes: [disk]
analysis: {speed_from: 2000 rpm, speed_to: 3400 rpm, speed_count: 15}
"""


@pytest.fixture()
def runner() -> CliRunner:
    return CliRunner()


@pytest.fixture()
def rotor(tmp_path: Path) -> Path:
    path = tmp_path / "jeffcott.yaml"
    path.write_text(JEFFCOTT_YAML.replace("DAMPING", "60"))
    return path


def read_table(path: Path) -> tuple[list[str], list[str], list[dict[str, str]]]:
    lines = path.read_text().splitlines()
    header = [line for line in lines if line.startswith("#")]
    body = [line for line in lines if not line.startswith("#")]
    return header, body[0].split(","), list(csv.DictReader(body))


def assert_one_line_error(result, *fragments: str) -> None:
    assert result.exit_code == 2, (result.exit_code, result.stdout, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("asymrotor: error:"), result.stderr
    for fragment in fragments:
        assert fragment in lines[0], lines[0]


def run(runner: CliRunner, *args) -> object:
    return runner.invoke(app, [str(a) for a in args])


def test_response_writes_table_and_plots(runner, rotor, tmp_path):
    out = tmp_path / "out"
    result = run(runner, "response", rotor, "--out", out)
    assert result.exit_code == 0, result.stderr
    assert sorted(p.name for p in out.iterdir()) == [
        "jeffcott-orbit.png", "jeffcott-response-2x.png", "jeffcott-response.csv", "jeffcott-response.png"]
    header, columns, rows = read_table(out / "jeffcott-response.csv")
    assert header[0] == f"# asymrotor {__import__('asymrotor_cli').__version__} response"
    assert "sha256:" in header[1] and "jeffcott.yaml" in header[1]
    assert any("disk 0.0001 kg m at 30 deg" in line for line in header)
    assert columns == ["speed_rpm", "disk_1x_amplitude_m", "disk_1x_phase_deg", "disk_2x_amplitude_m",
                       "disk_2x_phase_deg", "disk_sag_x_m", "disk_sag_y_m", "steady_state", "max_real_per_s"]
    assert len(rows) == 15 and float(rows[0]["speed_rpm"]) == 2000.0
    unsteady = [r for r in rows if r["steady_state"] == "false"]
    assert unsteady, "the 60 N s/m Jeffcott rotor is unstable between its critical speeds"
    assert all(r["disk_1x_amplitude_m"] == "" and r["disk_2x_amplitude_m"] == "" for r in unsteady)
    assert all(float(r["max_real_per_s"]) > 0 for r in unsteady)
    steady = [r for r in rows if r["steady_state"] == "true"]
    model, k1, k2 = jeffcott(mass=5.0, second_moments=(7.85e-9, 1.15e-8), span=0.6)
    for r in steady:
        speed = float(r["speed_rpm"]) / RPM
        expected = asymmetric_unbalance_closed_form(k1, k2, 5.0, 60.0, speed, 1e-4, math.radians(30))
        assert float(r["disk_1x_amplitude_m"]) == pytest.approx(abs(expected), rel=1e-8)
        assert float(r["disk_1x_phase_deg"]) == pytest.approx(math.degrees(np.angle(expected)), abs=1e-7)
        sag, twice = gravity_closed_form(k1, k2, 5.0, 60.0, speed)
        assert float(r["disk_2x_amplitude_m"]) == pytest.approx(abs(twice), rel=1e-8)
        assert float(r["disk_sag_y_m"]) == pytest.approx(sag.imag, rel=1e-8)
    assert "no steady state (unstable) from" in result.stdout
    assert "wrote" in result.stdout


def test_response_is_byte_identical_across_runs(runner, rotor, tmp_path):
    first, second = tmp_path / "a", tmp_path / "b"
    for out in (first, second):
        assert run(runner, "response", rotor, "--out", out, "--quiet", "--count", 5).exit_code == 0
    for name in ("jeffcott-response.csv", "jeffcott-response.png", "jeffcott-response-2x.png",
                 "jeffcott-orbit.png"):
        assert (first / name).read_bytes() == (second / name).read_bytes(), name


def test_response_options(runner, rotor, tmp_path):
    out = tmp_path / "out"
    result = run(runner, "response", rotor, "--out", out, "--no-plot", "--quiet", "--from-rpm", 500,
                 "--to-rpm", 1500, "--count", 3, "--station", "left", "--station", "disk",
                 "--unbalance", "disk:2 g cm:90deg", "--unbalance", "left:1e-5", "--no-gravity")
    assert result.exit_code == 0, result.stderr
    assert result.stdout == ""
    assert [p.name for p in out.iterdir()] == ["jeffcott-response.csv"]
    header, columns, rows = read_table(out / "jeffcott-response.csv")
    assert columns[1] == "left_1x_amplitude_m" and columns[7] == "disk_1x_amplitude_m"
    assert any("(command line): disk 2e-05 kg m at 90 deg; left 1e-05 kg m at 0 deg" in line for line in header)
    assert [r["speed_rpm"] for r in rows] == ["500", "1000", "1500"]
    assert all(r["disk_2x_amplitude_m"] == "0" and r["disk_sag_y_m"] == "0" for r in rows)
    assert all(r["disk_2x_phase_deg"] == "" for r in rows)


def test_response_gravity_option(runner, rotor, tmp_path):
    rows = {}
    for g in ("9.80665", "1.62 m/s^2"):
        out = tmp_path / g.replace(" ", "").replace("/", "_")
        assert run(runner, "response", rotor, "--out", out, "--no-plot", "-q", "--count", 2,
                   "--gravity", g).exit_code == 0
        rows[g] = read_table(out / "jeffcott-response.csv")[2]
    assert float(rows["1.62 m/s^2"][0]["disk_sag_y_m"]) == pytest.approx(
        float(rows["9.80665"][0]["disk_sag_y_m"]) * 1.62 / 9.80665, rel=1e-10)


@pytest.mark.parametrize(
    ("args", "fragments"),
    [
        (["--unbalance", "disk"], ["STATION:AMOUNT[:ANGLE]"]),
        (["--unbalance", "dsk:1 g mm"], ["unknown station 'dsk'"]),
        (["--unbalance", "disk:5 kg"], ["--unbalance", "expected an unbalance"]),
        (["--unbalance", "disk:1 g mm:90"], ["more than a full turn"]),
        (["--unbalance", "disk:-1 g mm"], ["must not be negative"]),
        (["--station", "nowhere"], ["unknown station 'nowhere'"]),
        (["--gravity", "9.81 m/s"], ["--gravity", "expected an acceleration"]),
        (["--gravity", "-9.81"], ["must not be negative"]),
        (["--count", 1], ["--count must be at least 2"]),
        (["--from-rpm", 3000, "--to-rpm", 1000], ["--to-rpm (1000) must be above --from-rpm (3000)"]),
        (["--orbit-rpm", -5], ["--orbit-rpm must be a non-negative number"]),
        (["--orbit-rpm", 2750], ["--orbit-rpm 2750: no steady state there"]),
        (["--method", "magic"], ["--method"]),
    ],
)
def test_response_bad_options_exit_2_one_line_no_files(runner, rotor, tmp_path, args, fragments):
    out = tmp_path / "out"
    result = run(runner, "response", rotor, "--out", out, *args)
    assert_one_line_error(result, *fragments)
    assert not out.exists()


def test_response_bad_rotor_file_and_interrupt_leave_no_files(runner, rotor, tmp_path, monkeypatch):
    out = tmp_path / "out"
    assert_one_line_error(run(runner, "response", tmp_path / "missing.yaml", "--out", out), "missing.yaml")
    assert not out.exists()
    from asymrotor_cli.outputs import response_plots

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(response_plots, "orbit_png", interrupted)
    result = run(runner, "response", rotor, "--out", out, "--count", 3)
    assert result.exit_code == 130 and "interrupted" in result.stderr
    assert not out.exists()


def test_response_orbit_at_a_chosen_speed(runner, rotor, tmp_path):
    out = tmp_path / "out"
    result = run(runner, "response", rotor, "--out", out, "--count", 3, "--orbit-rpm", 1400)
    assert result.exit_code == 0, result.stderr
    assert "orbit plot at 1400 rpm" in result.stdout
    assert (out / "jeffcott-orbit.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_response_incomplete_root_search_leaves_steady_state_unknown(runner, rotor, tmp_path, monkeypatch):
    from asymrotor_cli.solvers import root_sets, roots

    def uncertified(found):
        return root_sets.RootSet(found.speed, found.roots, found.region, found.method, False,
                             found.zero_count, ("found 2 zeros but the argument principle counts 3",))

    single, series = roots.find_roots, getattr(roots, "find_roots_series", None)
    monkeypatch.setattr(roots, "find_roots", lambda *a, **k: uncertified(single(*a, **k)))
    if series is not None:
        monkeypatch.setattr(roots, "find_roots_series", lambda *a, **k: [uncertified(f) for f in series(*a, **k)])
    out = tmp_path / "out"
    result = run(runner, "response", rotor, "--out", out, "--no-plot", "--from-rpm", 500, "--to-rpm", 1000,
                 "--count", 2)
    assert result.exit_code == 1
    assert "could not be certified complete" in result.stderr
    _, _, rows = read_table(out / "jeffcott-response.csv")
    assert all(r["steady_state"] == "" and r["disk_1x_amplitude_m"] != "" for r in rows)
    accepted = run(runner, "response", rotor, "--out", out, "--no-plot", "--from-rpm", 500, "--to-rpm", 1000,
                   "--count", 2, "--accept-incomplete")
    assert accepted.exit_code == 0


def test_response_without_unbalance_reports_gravity_only(runner, tmp_path):
    rotor = tmp_path / "plain.yaml"
    rotor.write_text(JEFFCOTT_YAML.replace("DAMPING", "300").replace(
        "unbalances: [{station: disk, amount: 100 g mm, angle: 30 deg}]\nprobes: [disk]\n", ""))
    out = tmp_path / "out"
    result = run(runner, "response", rotor, "--out", out, "--count", 3)
    assert result.exit_code == 0, result.stderr
    _, columns, rows = read_table(out / "plain-response.csv")
    assert columns[1] == "left_1x_amplitude_m" and "right_sag_y_m" in columns  # every station
    assert all(r["disk_1x_amplitude_m"] == "0" and r["disk_1x_phase_deg"] == "" for r in rows)
    assert all(float(r["disk_2x_amplitude_m"]) > 0 for r in rows)
    assert "0 unbalance(s) (rotor file)" in result.stdout
