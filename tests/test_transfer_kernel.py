"""The compiled transfer chain against the numpy chain it replaces, and both against truth.

Reference: :meth:`asymrotor_cli.solvers.transfer.TransferSystem.evaluate` and
:meth:`~asymrotor_cli.solvers.transfer.TransferSystem.mode_shapes` with
``compiled=False``, the numpy implementation that the physics and property
tests verified against the dense formulation before the kernel existed.  The
two do the same arithmetic in a different order (and re-orthonormalise by
modified instead of classical Gram-Schmidt or Householder QR), so they agree
to rounding: ``log |Delta|`` and ``arg Delta`` to 1e-10, the logarithmic
derivative to a relative 1e-9, mode shapes at roots to 1e-9; on random rotors
of up to 40 stations with masses and stiffnesses spread over two to three
decades, 1e-9 and 1e-8.

Writing these tests found two weaknesses the two chains shared (session 3):

* a fixed normalisation stride of 24 stations let the columns of a long,
  strongly growing chain line up (40 random stations: ``log |Delta|`` wrong
  by order one); they are now also normalised as soon as a column has grown
  past ``GROWTH_LIMIT``;
* the derivative columns carried a component along ``Q`` that grows like the
  product of the normalisations' condition numbers, and ``Delta'/Delta`` lost
  everything to cancellation in the middle of such a rotor's spectrum (35
  stations, |S| from 2000 to 5000 rad/s: relative errors 25 to 3e6); it is now
  taken out at each normalisation (``column_normalisation.project_out``).

``test_log_derivative_is_accurate_in_a_long_strongly_growing_chain`` checks
both against central differences of the accurate ``log Delta``.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import random_rotors as rr
from builders import flexible_rotor
from hypothesis import HealthCheck, given, settings

from asymrotor_cli.rotorfile.loading import load_rotor
from asymrotor_cli.solvers import transfer_kernel
from asymrotor_cli.solvers.root_sets import SearchRegion
from asymrotor_cli.solvers.roots import find_roots
from asymrotor_cli.solvers.transfer import transfer_system

ROOT = Path(__file__).resolve().parents[1]
#: the bundled rotors on isotropic supports (the time-invariant chain); those on
#: anisotropic supports take Hill's chain (tests/test_hill_kernel.py)
BUNDLED = [p for p in sorted((ROOT / "rotors").glob("*.yaml")) if not load_rotor(p).has_anisotropic_supports()]

pytestmark = pytest.mark.skipif(not transfer_kernel.available(), reason="numba not importable or disabled")


def _determinant(values) -> np.ndarray:
    return values.det_scaled * np.exp(values.log_scale)


def assert_chains_agree(
    model, speeds, s: np.ndarray, group: np.ndarray | None = None, relative: float = 1e-10
) -> None:
    """Compiled and numpy chains give the same Delta and Delta'/Delta at ``s``.

    ``log |Delta|`` and ``arg Delta`` to ``relative``, the log-derivative to
    ten times that relative to its size.
    """
    compiled = transfer_system(model, speeds, compiled=True)
    reference = transfer_system(model, speeds, compiled=False)
    assert compiled.compiled and not reference.compiled
    a, b = compiled.evaluate(s, group), reference.evaluate(s, group)
    # log |Delta| and arg Delta compared, so that overflow of Delta itself cannot matter
    assert np.max(np.abs(a.log_abs - b.log_abs)) < relative
    assert np.max(np.abs(np.angle(np.exp(1j * (a.phase - b.phase))))) < relative
    gap = np.abs(a.log_derivative - b.log_derivative) / np.abs(b.log_derivative)
    assert np.max(gap) < 10 * relative, np.max(gap)


def _trial_values(count: int, size: float, seed: int) -> np.ndarray:
    generator = np.random.default_rng(seed)
    return size * ((generator.random(count) - 0.5) * 0.2 + 1j * generator.random(count))


@pytest.mark.parametrize("path", BUNDLED, ids=lambda p: p.stem)
def test_bundled_rotors_take_the_compiled_chain_and_agree_with_numpy(path: Path) -> None:
    model = load_rotor(path)
    speeds = np.array([300.0, 900.0, 1400.0])
    s = _trial_values(70, 3000.0, 1)
    group = np.arange(70) % 3
    assert_chains_agree(model, speeds, s, group)


@pytest.mark.parametrize("count", [1, transfer_kernel.LANES - 1, transfer_kernel.LANES, transfer_kernel.LANES + 1])
def test_every_lane_count_agrees(count: int) -> None:
    """Partly filled last blocks of lanes, one trial value, exactly full blocks."""
    model = flexible_rotor(stations=50)
    assert_chains_agree(model, 600.0, _trial_values(count, 2000.0, count))


@pytest.mark.parametrize("compiled", [True, False], ids=["compiled", "numpy"])
def test_no_trial_values_give_empty_results(compiled: bool) -> None:
    system = transfer_system(flexible_rotor(), 600.0, compiled=compiled)
    values = system.evaluate(np.zeros(0, dtype=complex))
    assert values.det_scaled.shape == (0,) and values.log_derivative.shape == (0,)
    assert system.mode_shapes(np.zeros(0, dtype=complex)).shape == (0, system.station_count, 4)


def test_mode_shapes_at_roots_agree() -> None:
    model = load_rotor(ROOT / "rotors" / "config3.yaml")
    speed = 950.0
    roots = find_roots(model, speed, region=SearchRegion.for_speed(speed, 1500.0, model.frequency_factor))
    assert roots.complete and roots.values.size
    compiled = transfer_system(model, speed).mode_shapes(roots.values)
    reference = transfer_system(model, speed, compiled=False).mode_shapes(roots.values)
    # each mode to unit largest translation; the null vector's phase is fixed by the SVD in both
    phase = np.sum(reference * compiled.conj(), axis=(1, 2))
    aligned = compiled * (phase / np.abs(phase))[:, None, None]
    assert np.max(np.abs(aligned - reference)) < 1e-9


def test_turned_principal_axes_take_the_compiled_chain_and_agree() -> None:
    """Axes at 30 and 90 degrees: turns between fields, the compiled chain, the numpy chain's values."""
    model = flexible_rotor(stations=8, angles=(0.0, 0.0, np.pi / 6, np.pi / 2, np.pi / 2, 0.0, 0.0))
    assert transfer_system(model, 300.0).compiled
    assert_chains_agree(model, np.array([0.0, 300.0]), _trial_values(40, 3000.0, 5), np.arange(40) % 2)


@pytest.mark.parametrize("path", BUNDLED, ids=lambda p: p.stem)
def test_internal_fields_fit_the_pattern_by_construction(path: Path) -> None:
    """Off-pattern entries are exactly zero whatever the BLAS (issue 12: FMA kernels left 5e-17 there)."""
    system = transfer_system(load_rotor(path), 100.0)
    assert transfer_kernel.fits_pattern(system._fields_internal)
    assert system._fields_internal.dtype == np.float64


@settings(max_examples=60, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(rr.rotors(aligned_axes=True, max_stations=40))
def test_random_aligned_rotors_agree(model) -> None:
    speeds = np.array([0.0, 400.0])
    s = _trial_values(40, 5000.0, 7)
    assert_chains_agree(model, speeds, s, np.arange(40) % 2, relative=1e-9)


@settings(max_examples=40, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(rr.rotors(max_stations=30))
def test_random_rotors_with_turned_axes_agree(model) -> None:
    """Principal angles anywhere: the compiled chain with its turns against the numpy chain."""
    speeds = np.array([0.0, 400.0])
    s = _trial_values(40, 5000.0, 11)
    assert_chains_agree(model, speeds, s, np.arange(40) % 2, relative=1e-9)


def test_environment_variable_selects_the_numpy_chain() -> None:
    code = (
        "from asymrotor_cli.solvers import transfer_kernel; from asymrotor_cli.solvers.transfer import transfer_system;"
        "import sys; sys.path.insert(0, 'tests'); from builders import flexible_rotor;"
        "print(transfer_kernel.available(), transfer_system(flexible_rotor(), 100.0).compiled)"
    )
    environment = dict(os.environ, ASYMROTOR_KERNEL="numpy")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT,
                            env=environment, check=True)
    assert result.stdout.split() == ["False", "False"]


@pytest.mark.parametrize("compiled", [True, False], ids=["compiled", "numpy"])
def test_log_derivative_is_accurate_in_a_long_strongly_growing_chain(compiled: bool) -> None:
    """Delta'/Delta = d log Delta / dS by central differences, to 1e-7, up to |S| = 5000 rad/s.

    The rotor is the 35-station random rotor (seed 0, axes aligned) whose
    spectrum runs from 3.4 to 2.9e5 rad/s; before ``project_out`` the
    analytic value was wrong by factors of 25 (|S| = 2000) to 3e6 (5000).
    The differences use h = 1e-6 |S|, far from any root (the truncation error
    is then below 1e-9).
    """
    model = rr.seeded_rotor(0, max_stations=40, aligned_axes=True)
    assert model.station_count == 35
    system = transfer_system(model, 0.0, compiled=compiled)
    assert system.compiled == compiled
    for magnitude in (10.0, 300.0, 1000.0, 2000.0, 3000.0, 5000.0):
        s = np.array([magnitude * (0.03 + 1j)])
        h = 1e-6 * magnitude
        plus, minus = system.evaluate(s + h), system.evaluate(s - h)
        difference = (plus.log_abs - minus.log_abs + 1j * np.angle(np.exp(1j * (plus.phase - minus.phase)))) / (2 * h)
        analytic = system.evaluate(s).log_derivative
        assert abs(analytic[0] - difference[0]) < 1e-7 * abs(difference[0]), (magnitude, analytic, difference)


@pytest.mark.parametrize("compiled", [True, False], ids=["compiled", "numpy"])
def test_a_nan_trial_value_leaves_the_others_unchanged(compiled: bool) -> None:
    """A NaN among the trial values must not switch off the growth-triggered normalisation for its batch.

    Found by review (session 3): ``max(growth) > limit`` is False when one
    lane's growth is NaN, and the other lanes of its block lost up to 266 in
    ``log |Delta|``.
    """
    model = rr.seeded_rotor(0, max_stations=40, aligned_axes=True)  # grows fast: see the test above
    system = transfer_system(model, 0.0, compiled=compiled)
    s = _trial_values(40, 5000.0, 3)
    clean = system.evaluate(s)
    spoiled = s.copy()
    spoiled[0] = complex(np.nan, np.nan)
    with np.errstate(all="ignore"):
        mixed = system.evaluate(spoiled)
    assert np.max(np.abs(mixed.log_abs[1:] - clean.log_abs[1:])) < 1e-10


def test_speed_indices_outside_the_system_are_refused() -> None:
    """The compiled chain reads its coefficients by index: a bad index must raise, not read memory."""
    model = flexible_rotor()
    multi = transfer_system(model, np.array([100.0, 200.0]))
    with pytest.raises(IndexError, match="speed index"):
        multi.evaluate(np.array([500j, 600j]), group=np.array([0, 2]))
    single = transfer_system(model, 100.0)  # one speed: the index is not needed and is ignored
    values = single.evaluate(np.array([500j]), group=np.array([1]))
    assert values.log_abs[0] == pytest.approx(single.evaluate(np.array([500j])).log_abs[0], abs=1e-12)
