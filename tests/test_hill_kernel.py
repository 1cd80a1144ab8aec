"""The compiled harmonic chain (``solvers.hill_kernel``) against the numpy chain it replaces.

Reference: :meth:`asymrotor_cli.solvers.hill_chain.HillSystem.evaluate` with
``compiled=False``, the numpy implementation that ``tests/test_hill.py``
verifies against closed forms and the Floquet reference.  The two do the
same arithmetic in a different order (the numpy chain re-orthonormalises by
Householder QR, and for a whole chunk of trial values whenever one of them
has grown; the kernel by Gram-Schmidt twice, per trial value), so they agree
to rounding: ``Delta = det_scaled exp(log_scale)`` and ``Delta'/Delta`` to
1e-10 relative.  Measured worst gaps: 1e-13 (Delta) and 6e-14 (log-derivative)
on the anisotropic config3 rotor at N = 2 and 3.

Cases: the 109-station config3 rotor on anisotropic bearings (N = 2, 3),
seeded random rotors with principal axes turned anywhere and anisotropic
supports (turns before every field), systems at several speeds (the group
index of each trial value), a lone station (two end unknowns per harmonic),
N = 0, 1 and 4, and trial counts of 0, 1, around ``LANES`` and odd.
"""

from __future__ import annotations

import os
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from random_rotors import seeded_rotor

from asymrotor_cli.model.rotor import RotorModel, Station, Support, SupportCoefficients
from asymrotor_cli.rotorfile.loading import load_rotor
from asymrotor_cli.solvers import hill_kernel
from asymrotor_cli.solvers.hill_chain import hill_system

ROOT = Path(__file__).resolve().parents[1]
ISOTROPIC_BEARING = 'stiffness: "4.0716e+07 N/m", damping: "27944 N s/m"'
ANISOTROPIC_BEARING = (
    'stiffness_xx: "5.3e+07 N/m", stiffness_xy: "0 N/m", stiffness_yx: "0 N/m", stiffness_yy: "2.8e+07 N/m", '
    'damping_xx: "27944 N s/m", damping_xy: "0 N s/m", damping_yx: "0 N s/m", damping_yy: "27944 N s/m"'
)
SPEED = 942.5  # rad/s, 9000 rpm: just above config3's threshold

pytestmark = pytest.mark.skipif(not hill_kernel.available(), reason="numba not importable or disabled")


@pytest.fixture(scope="module")
def config3(tmp_path_factory: pytest.TempPathFactory) -> RotorModel:
    """The config3 rotor (109 stations) with both bearings anisotropic (53 and 28 MN/m)."""
    text = (ROOT / "rotors" / "config3.yaml").read_text()
    assert text.count(ISOTROPIC_BEARING) == 2
    path = tmp_path_factory.mktemp("hill_kernel") / "config3_anisotropic.yaml"
    path.write_text(text.replace(ISOTROPIC_BEARING, ANISOTROPIC_BEARING))
    model = load_rotor(path)
    assert model.station_count == 109 and all(s.anisotropic for s in model.supports)
    return model


def _anisotropic(seed: int, max_stations: int = 12) -> RotorModel:
    """A seeded random rotor, principal axes anywhere, its supports made anisotropic (as in tests/test_hill.py)."""
    base = seeded_rotor(seed, max_stations=max_stations)
    rng = np.random.default_rng(100 + seed)
    supports = []
    for support in base.supports:
        c = support.coefficients_at(0.0)
        c = replace(
            c,
            stiffness_anisotropy=c.stiffness * rng.uniform(-0.5, 0.5),
            cross_stiffness_anisotropy=c.stiffness * rng.uniform(-0.2, 0.2),
            damping_anisotropy=c.damping * rng.uniform(-0.5, 0.5),
            cross_damping_anisotropy=c.damping * rng.uniform(-0.2, 0.2),
        )
        supports.append(Support(support.name, support.station_index, (), (c,), anisotropic=True))
    return RotorModel(base.stations, base.fields, tuple(supports))


def _trial_values(count: int, size: float, seed: int) -> np.ndarray:
    generator = np.random.default_rng(seed)
    return size * ((generator.random(count) - 0.5) * 0.2 + 1j * generator.random(count))


def assert_chains_agree(
    model: RotorModel, speeds, harmonics: int, s: np.ndarray, group: np.ndarray | None = None, relative: float = 1e-10
) -> None:
    """Compiled and numpy harmonic chains give the same Delta and Delta'/Delta at ``s``, to ``relative``."""
    compiled = hill_system(model, speeds, harmonics, compiled=True)
    reference = hill_system(model, speeds, harmonics, compiled=False)
    assert compiled.compiled and not reference.compiled
    a, b = compiled.evaluate(s, group), reference.evaluate(s, group)
    assert a.det_scaled.shape == b.det_scaled.shape == (s.size,)
    np.testing.assert_array_equal(a.s, b.s)
    # Delta itself where it is representable, log |Delta| and arg Delta always
    delta_a, delta_b = a.det_scaled * np.exp(a.log_scale), b.det_scaled * np.exp(b.log_scale)
    finite = np.isfinite(delta_b) & (np.abs(delta_b) > 0)
    assert np.all(np.abs(delta_a[finite] - delta_b[finite]) <= relative * np.abs(delta_b[finite]))
    assert np.max(np.abs(a.log_abs - b.log_abs)) < relative
    assert np.max(np.abs(np.angle(np.exp(1j * (a.phase - b.phase))))) < relative
    gap = np.abs(a.log_derivative - b.log_derivative) / np.abs(b.log_derivative)
    assert np.max(gap) < relative, np.max(gap)


@pytest.mark.parametrize("harmonics", [2, 3])
def test_anisotropic_config3_agrees(config3: RotorModel, harmonics: int) -> None:
    """109 stations, normalisations along the way; trial S from the threshold region to 3000 rad/s."""
    s = np.concatenate([_trial_values(20, 3000.0, harmonics), [1e-3 + 100j, -2.0 + 520j, 0.5 + 1450j, -30 + 2900j]])
    assert_chains_agree(config3, SPEED, harmonics, s)


@pytest.mark.parametrize("seed", range(6))
def test_random_rotors_with_turned_axes_agree(seed: int) -> None:
    """Principal axes anywhere (a turn before every field) and anisotropic supports, N = 1..3."""
    model = _anisotropic(seed)
    angles = np.array([field.principal_angle for field in model.fields])
    assert angles.size >= 2 and np.all(np.diff(angles) != 0.0)  # every field turned against the previous one
    for harmonics in (1, 2, 3):
        assert_chains_agree(model, 500.0, harmonics, _trial_values(24, 4000.0, 10 + seed))


def test_several_speeds_in_one_system_agree(config3: RotorModel) -> None:
    """Each trial value at its own speed (group index), in mixed order."""
    speeds = np.array([300.0, 942.5, 1400.0])
    s = _trial_values(30, 2500.0, 3)
    group = np.random.default_rng(4).integers(0, 3, s.size)
    assert_chains_agree(config3, speeds, 2, s, group)
    model = _anisotropic(2)
    assert_chains_agree(model, speeds, 2, s, group)


def test_speeds_take_their_own_couplings() -> None:
    """A trial value evaluated in a several-speed system equals the one-speed system of its speed."""
    model = _anisotropic(1)
    speeds = np.array([200.0, 800.0])
    s = _trial_values(6, 2000.0, 5)
    both = hill_system(model, speeds, 2).evaluate(s, np.array([1, 0, 1, 1, 0, 0]))
    alone = [hill_system(model, speed, 2).evaluate(s) for speed in speeds]
    for k, p in enumerate([1, 0, 1, 1, 0, 0]):
        assert both.log_derivative[k] == pytest.approx(alone[p].log_derivative[k], rel=1e-12)


@pytest.mark.parametrize("count", [1, hill_kernel.LANES - 1, hill_kernel.LANES, hill_kernel.LANES + 1, 37])
def test_every_trial_count_agrees(count: int) -> None:
    model = _anisotropic(0)
    assert_chains_agree(model, 700.0, 2, _trial_values(count, 3000.0, count))


@pytest.mark.parametrize("harmonics", [0, 1, 4])
def test_other_harmonic_counts_agree(harmonics: int) -> None:
    assert_chains_agree(_anisotropic(3), 600.0, harmonics, _trial_values(10, 3000.0, 6))


@pytest.mark.parametrize("harmonics", [0, 1, 2])
def test_a_lone_station_keeps_two_unknowns_per_harmonic(harmonics: int) -> None:
    """No rotary inertia or angular support: the slopes drop out (boundary of order 2 (2N+1)).

    2 (2N+1) columns: the harmonics' blocks of ``LANES`` columns are partly filled.
    """
    assert (2 * (2 * harmonics + 1)) % hill_kernel.LANES
    coefficients = SupportCoefficients.from_matrices([[2e6, 0.0], [0.0, 1e6]], 50.0 * np.eye(2))
    support = Support("s", 0, (), (coefficients,), anisotropic=True)
    model = RotorModel((Station("disk", 0.0, 5.0, 0.0, 0.0),), (), (support,))
    assert hill_system(model, 300.0, harmonics).size == 2 * (2 * harmonics + 1)
    assert_chains_agree(model, 300.0, harmonics, np.array([300j, 10 + 700j, -5 + 2000j]))


@pytest.mark.parametrize("compiled", [True, False], ids=["compiled", "numpy"])
def test_no_trial_values_give_empty_results(compiled: bool) -> None:
    values = hill_system(_anisotropic(0), 600.0, 2, compiled=compiled).evaluate(np.zeros(0, dtype=complex))
    assert values.det_scaled.shape == (0,) and values.log_derivative.shape == (0,)


def test_compiled_flag_selects_the_numpy_chain() -> None:
    model = _anisotropic(0)
    assert hill_system(model, 600.0, 2).compiled
    assert not hill_system(model, 600.0, 2, compiled=False).compiled


def test_environment_variable_selects_the_numpy_chain() -> None:
    code = (
        "import sys; sys.path.insert(0, 'tests'); import warnings; warnings.simplefilter('ignore');"
        "from asymrotor_cli.solvers import hill_kernel; from asymrotor_cli.solvers.hill_chain import hill_system;"
        "from builders import flexible_rotor;"
        "print(hill_kernel.available(), hill_system(flexible_rotor(), 100.0, 2).compiled)"
    )
    environment = dict(os.environ, ASYMROTOR_KERNEL="numpy")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT,
                            env=environment, check=True)  # fmt: skip
    assert result.stdout.split() == ["False", "False"]
