"""Multiple and nearly multiple roots are found and certified, not left "incomplete".

Issue 19: round (axisymmetric) rotors came back stability UNKNOWN in 16 of
40 random cases, because at a critical speed the forward root meets its
conjugate on the real axis (a double root) and the search found one copy
where the argument principle counts two; a free-free rotor, whose rigid-body
modes make S = 0 an eight-fold zero at standstill, fared no better.  The
references are the dense formulation (an independent eigen-solver) and the
closed form of rigid-body motion: a free rotor's rigid-body modes are
neutral, S = 0 in the fixed frame, S = +-i Omega in the rotating frame.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import random_rotors as rr
from builders import flexible_rotor
from scipy.optimize import minimize_scalar

from asymrotor_cli.analyses.speed_grids import (
    RPM_PER_RAD_S,
    default_speed_grid,
    default_speed_range,
)
from asymrotor_cli.analyses.stability import threshold
from asymrotor_cli.model.rotor import Field, RotorModel, Station
from asymrotor_cli.solvers.dense_eigenproblem import dense_eigen
from asymrotor_cli.solvers.root_sets import SearchRegion
from asymrotor_cli.solvers.roots import find_roots


def _round_rotor() -> RotorModel:
    return flexible_rotor(stations=12, flat_ratio=1.0, bearing_damping=800.0)


def _critical_speed(model: RotorModel, low: float, high: float) -> float:
    """Where the forward root's rotating-frame frequency passes zero (dense eigenvalues) [rad/s]."""
    nearest = minimize_scalar(lambda w: float(np.min(np.abs(dense_eigen(model, w)[0].imag))),
                              bounds=(low, high), method="bounded", options={"xatol": 1e-10})
    return float(nearest.x)


def test_the_double_root_of_a_round_rotor_at_its_critical_speed_is_found_twice() -> None:
    model = _round_rotor()
    critical = _critical_speed(model, 559.0, 560.0)
    found = find_roots(model, critical)
    assert found.complete, found.warnings
    dense = dense_eigen(model, critical)[0]
    pair = dense[np.abs(dense.imag) < 1e-3]
    assert pair.size == 2  # the forward root and its conjugate, within 1e-6 of each other
    near = found.values[np.abs(found.values.imag) < 1e-3]
    assert near.size == 2  # both copies, not one
    for value in near:
        assert abs(value - pair.real.mean()) <= 1e-8 * found.region.size


@pytest.mark.long
def test_random_round_rotors_get_certified_verdicts() -> None:
    """The issue's experiment: 40 random axisymmetric rotors over their default ranges (9 UNKNOWN before)."""
    unknown = []
    for seed in range(40):
        model = rr.seeded_rotor(seed, symmetric_shaft=True)
        result = threshold(model, default_speed_grid(model))
        if not result.complete:
            unknown.append((seed, result.warnings[:2]))
    assert not unknown


def _free_free() -> RotorModel:
    """Two end disks on an asymmetric shaft, no supports at all: four rigid-body motions."""
    e, g, d = 2.0e11, 2.0e11 / 2.6, 0.05
    area, moment = math.pi * d**2 / 4, math.pi * d**4 / 64
    stations = (Station("a", 0.0, 5.0, 0.02, 0.03), Station("b", 0.5, 10.0, 0.0, 0.0),
                Station("c", 1.0, 5.0, 0.02, 0.03))
    fields = tuple(Field(0.5, e, g, area, 0.8 * moment, moment, math.inf) for _ in range(2))
    return RotorModel(stations, fields, ())


@pytest.mark.parametrize("rpm", [0.0, 1000.0, 20000.0])
def test_a_free_free_rotor_has_neutral_rigid_body_roots_and_a_certified_search(rpm: float) -> None:
    model = _free_free()
    speed = rpm / RPM_PER_RAD_S
    region = SearchRegion.for_speed(speed, default_speed_range(model)[1], 2.0)
    found = find_roots(model, speed, region=region)
    assert found.complete, found.warnings
    # Rigid-body motion in the fixed frame: translation x = a + b t (a double zero S = 0 for
    # each of the complex coordinates z and its conjugate) and tilt, Jt s^2 = i Jp Omega s
    # (a double zero at standstill, a single one and the nutation s = i Jp Omega / Jt when
    # turning).  In the rotating frame S = s - i Omega: at standstill eight real zeros at 0,
    # when turning three at i Omega (listed in the upper half plane; their conjugates at -i Omega).
    rigid = found.values[np.abs(found.values - 1j * speed) <= 1e-9 * region.size]
    assert rigid.size == (8 if speed == 0 else 3)
    assert np.all(np.abs(rigid.real) < 1e-9 * region.size)
    flexible = found.values[np.abs(found.values - 1j * speed) > 1e-9 * region.size]
    expected = dense_eigen(model, speed)[0]
    expected = expected[(expected.imag >= 0) & (np.abs(expected - 1j * speed) > 1e-6 * region.size)
                        & region_mask(expected, region)]
    assert rr.match_roots(flexible, expected) < 1e-8


def region_mask(values: np.ndarray, region: SearchRegion) -> np.ndarray:
    return np.array([region.contains(complex(v)) for v in values], dtype=bool)


def test_a_free_free_rotor_gets_its_default_range_from_its_flexible_modes() -> None:
    """Rigid-body modes (rounding noise around 0) used to set a top speed of 0.0003 rpm."""
    model = _free_free()
    frequencies = np.sort(np.abs(dense_eigen(model, 0.0)[0].imag))
    flexible = frequencies[frequencies > 1e-3 * frequencies.max()]
    top = default_speed_range(model)[1]
    assert top >= 1.5 * flexible[1]


FREE_FREE_YAML = """\
name: free-free
materials:
  steel: {elastic_modulus: 200 GPa, poisson_ratio: 0.3, density: 7850 kg/m^3}
stations:
  - {name: a, z: 0 m, mass: 5 kg, transverse_inertia: 0.02 kg m^2, polar_inertia: 0.03 kg m^2}
  - {name: b, z: 0.5 m, mass: 10 kg}
  - {name: c, z: 1 m, mass: 5 kg, transverse_inertia: 0.02 kg m^2, polar_inertia: 0.03 kg m^2}
sections:
  - {name: s1, from: a, to: b, material: steel, shape: {type: flats, major_diameter: 5 cm, across_flats: 4 cm}}
  - {name: s2, from: b, to: c, material: steel, shape: {type: circle, diameter: 5 cm}}
supports: []
"""


def test_threshold_says_a_free_rotor_is_stable_below_its_first_band_and_its_rigid_body_modes_are_neutral(tmp_path):
    """Issue 19: a free-free rotor was called UNSTABLE at 2e-5 1/s from its rigid-body modes.

    Undamped and unsupported, its flexible roots are neutral below the first
    critical-speed band (dense formulation: every eigenvalue on the axis to
    1e-9); its four rigid-body modes are neutral too, and the summary says so.
    """
    from typer.testing import CliRunner

    from asymrotor_cli.cli.app import app

    rotor = tmp_path / "free.yaml"
    rotor.write_text(FREE_FREE_YAML)
    result = CliRunner().invoke(app, ["threshold", str(rotor), "--to-rpm", "300", "--out", str(tmp_path)])
    assert result.exit_code == 0, result.stderr
    assert "stable from 0 rpm to 300 rpm" in result.stdout
    assert "4 rigid-body mode(s)" in result.stdout and "neutral, not unstable" in result.stdout
    from asymrotor_cli.rotorfile.loading import load_rotor

    model = load_rotor(rotor)
    for rpm in (100.0, 300.0):
        values = dense_eigen(model, rpm / RPM_PER_RAD_S)[0]
        assert np.max(np.abs(values.real)) < 1e-6 * np.max(np.abs(values))
