"""Tests of Hill's method in the transfer chain (``solvers.hill_chain``, ``solvers.periodic_roots``).

References and tolerances:

1. Isotropic supports couple no harmonics: the harmonic determinant is the
   product of the time-invariant chain's at ``S + 2 i n Omega`` (log-derivative
   to 1e-12 relative), and the accepted exponents are the time-invariant roots
   (``find_roots``, 1e-10 relative).
2. A round shaft on anisotropic supports is time-invariant in the fixed frame:
   its exponents are the fixed-frame eigenvalues shifted by ``-i Omega``
   (``periodic_references.fixed_frame_eigenvalues``, assembled in the test
   helpers), which one harmonic either side holds exactly: N = 1, 1e-10.
3. Issue 14's closed form, the Jeffcott rotor with an isotropic stationary
   spring and damper: unstable exactly where
   ``(w_xi^2 - W^2)(w_eta^2 - W^2) + (c W / m)^2 < 0``; band edges to 1e-8,
   and the verdict 1e-4 (relative) either side of each edge.
4. The anisotropic stationary spring: the band splits into three, edges
   against the Floquet reference's (``SPLIT_EDGES``, themselves checked against
   a fixed-frame DOP853 monodromy in tests/test_floquet.py) to 1e-8.
5. Random rotors with anisotropic supports (seeded): every accepted exponent
   is a Floquet exponent (``floquet_exponents``; 1e-6 relative, the least
   stable 1e-8), and the largest real part and the number of unstable
   exponents agree.
6. Convergence in N: the error of the least stable exponent against Floquet
   falls with N (the table in docs/theory.md).
7. The paper's arrangement: the Jeffcott rotor on massless damped anisotropic
   bearings in series with the shaft (first-order bearing points, which the
   Floquet reference cannot take): the exponents of its fixed-frame equations,
   integrated by DOP853 in ``periodic_references.series_jeffcott_exponents``,
   to 1e-10 both ways, and the verdict 1e-4 either side of its band edges.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from builders import flexible_rotor
from periodic_references import (
    SPLIT,
    SPLIT_EDGES,
    exponent_gaps,
    fixed_frame_eigenvalues,
    isotropic_spring_band,
    jeffcott_with_disk_spring,
    round_rotor,
    series_jeffcott,
    series_jeffcott_exponents,
)
from random_rotors import seeded_rotor
from scipy.optimize import brentq

from asymrotor_cli.model.rotor import RotorModel, Support
from asymrotor_cli.solvers.dense_eigenproblem import dense_roots
from asymrotor_cli.solvers.floquet import floquet_exponents
from asymrotor_cli.solvers.hill_chain import hill_system
from asymrotor_cli.solvers.periodic_roots import (
    exponent_count,
    find_periodic_roots,
    find_periodic_roots_series,
)
from asymrotor_cli.solvers.root_sets import SearchRegion, default_region
from asymrotor_cli.solvers.roots import find_roots, find_roots_series
from asymrotor_cli.solvers.transfer import transfer_system


def _unstable_exponents(found) -> int:
    return exponent_count(np.array([r.value for r in found.unstable]), found.speed)


# ---------------------------------------------------------------- 1. isotropic supports


def test_the_harmonic_determinant_of_isotropic_supports_is_the_product_of_shifted_chains() -> None:
    model = flexible_rotor(stations=8, cross_stiffness=2e6)
    speed = 700.0
    chain = transfer_system(model, speed, compiled=False)
    trial = np.array([-3.0 + 200.0j, 10.0 + 1500.0j, -50.0 + 40.0j])
    for harmonics in (0, 2):
        hill = hill_system(model, speed, harmonics).evaluate(trial)
        shifted = [chain.evaluate(trial + 2j * n * speed) for n in range(-harmonics, harmonics + 1)]
        expected = sum(v.log_derivative for v in shifted)
        np.testing.assert_allclose(hill.log_derivative, expected, rtol=1e-12)
        log_det = np.log(hill.det_scaled) + hill.log_scale
        log_expected = sum(np.log(v.det_scaled) + v.log_scale for v in shifted)
        # equal up to a constant factor (the basis changes), which may turn the phase by 2 pi k
        difference = log_det - log_expected
        assert np.ptp(difference.real) < 1e-10
        assert np.allclose(np.exp(1j * (difference.imag - difference.imag[0])), 1.0, atol=1e-10)


@pytest.mark.parametrize("speed", [300.0, 900.0])
def test_isotropic_supports_give_the_time_invariant_roots(speed: float) -> None:
    model = flexible_rotor(stations=8, cross_stiffness=2e6)
    reference = find_roots(model, speed)
    found = find_periodic_roots(model, speed, region=reference.region, harmonics=2)
    assert found.complete and reference.complete
    assert exponent_count(found.values, speed) == exponent_count(reference.values, speed)
    assert np.max(exponent_gaps(found.values, reference.values, speed)) < 1e-10
    assert all(r.harmonic_order == 0 and r.harmonic_share > 1 - 1e-12 for r in found.roots)


def test_an_isotropic_rotor_keeps_the_time_invariant_solver() -> None:
    model = flexible_rotor(stations=8, cross_stiffness=2e6)
    [found] = find_roots_series(model, [500.0])
    assert found.method == "tmm" and found.harmonics is None


# ---------------------------------------------------------------- 2. round shaft


@pytest.mark.parametrize("speed", [300.0, 1500.0])
def test_a_round_shaft_on_anisotropic_supports_is_exact_with_one_harmonic(speed: float) -> None:
    model = round_rotor()
    found = find_periodic_roots(model, speed, region=SearchRegion.for_speed(speed, 2000.0, 4.0))
    assert found.harmonics == 1 and found.complete
    reference = fixed_frame_eigenvalues(model, speed) - 1j * speed
    assert found.roots
    assert np.max(exponent_gaps(found.values, reference, speed)) < 1e-10
    # none is missing: every exponent whose copies within 2 Omega all lie in the
    # region (so that the accepted one, whichever it is, does too) was found
    region = found.region
    sure = reference[(np.abs(reference.imag) + 2 * speed <= region.max_imag)
                     & (reference.real > region.min_real) & (reference.real < region.max_real)]
    assert sure.size >= 4
    assert np.max(exponent_gaps(sure, found.values, speed)) < 1e-10


# ---------------------------------------------------------------- 3. issue 14's closed form


def _edge(model: RotorModel, low: float, high: float) -> float:
    """Speed [rad/s] between low and high where the largest real part crosses zero."""
    return brentq(lambda w: find_periodic_roots(model, w).max_real, low, high, xtol=1e-12, rtol=1e-13)


def test_isotropic_stationary_spring_band_is_the_closed_form() -> None:
    spring, damping = 1e5, 20.0
    model = jeffcott_with_disk_spring(spring, spring, damping)
    expected = isotropic_spring_band(spring, damping)
    found = [_edge(model, 0.99 * expected[0], 1.01 * expected[0]), _edge(model, 0.99 * expected[1], 1.01 * expected[1])]
    np.testing.assert_allclose(found, expected, rtol=1e-8)
    # the verdict 1e-4 inside and outside each edge
    for edge, inward in zip(expected, (1.0, -1.0)):
        inside = find_periodic_roots(model, edge * (1 + inward * 1e-4))
        outside = find_periodic_roots(model, edge * (1 - inward * 1e-4))
        assert inside.complete and outside.complete
        assert _unstable_exponents(inside) == 1 and not outside.unstable


# ---------------------------------------------------------------- 4. the band splits into three


@pytest.mark.long
def test_an_anisotropic_stationary_spring_splits_the_band_into_three() -> None:
    model = jeffcott_with_disk_spring(**SPLIT)
    grid = np.linspace(271.0, 379.0, 55)  # 2 rad/s: the gaps between the bands are 6-7 rad/s wide
    excess = np.array([found.max_real for found in find_periodic_roots_series(model, grid)])
    changes = np.flatnonzero(np.sign(excess[1:]) != np.sign(excess[:-1]))
    edges = [_edge(model, grid[i], grid[i + 1]) for i in changes]
    assert len(edges) == 6
    np.testing.assert_allclose(edges, SPLIT_EDGES, rtol=1e-8)
    for low, high in zip(edges[::2], edges[1::2]):
        middle = find_periodic_roots(model, 0.5 * (low + high))
        reference = floquet_exponents(model, middle.speed)
        assert _unstable_exponents(middle) == reference.unstable_count >= 1
        assert middle.max_real == pytest.approx(reference.max_real, rel=1e-8)


def test_a_series_follows_the_bands_with_the_same_answers() -> None:
    model = jeffcott_with_disk_spring(**SPLIT)
    speeds = np.linspace(280.0, 370.0, 10)
    series = find_periodic_roots_series(model, speeds)
    for found in series:
        alone = find_periodic_roots(model, found.speed)
        assert found.complete and alone.complete
        assert np.max(exponent_gaps(found.values, alone.values, found.speed)) < 1e-9
        assert exponent_count(found.values, found.speed) == exponent_count(alone.values, found.speed)


# ---------------------------------------------------------------- 5. random rotors against Floquet


def _anisotropic(seed: int) -> tuple[RotorModel, float]:
    """A seeded random rotor (3-4 stations) with anisotropic supports, and a speed near its first mode."""
    base = seeded_rotor(seed, max_stations=4)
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
    iso = dense_roots(base, 1.0)
    first = float(np.min(np.abs(iso.imag[iso.imag > 1.0])))
    return RotorModel(base.stations, base.fields, tuple(supports)), first * float(rng.uniform(0.3, 1.5))


@pytest.mark.parametrize("seed", range(7))
def test_hill_agrees_with_floquet_on_random_rotors(seed: int) -> None:
    model, speed = _anisotropic(seed)
    region = SearchRegion.for_speed(speed, speed, 2.0)
    found = find_periodic_roots(model, speed, region=region)
    reference = floquet_exponents(model, speed)
    assert found.complete, found.warnings
    assert found.roots
    gaps = exponent_gaps(found.values, reference.exponents, speed)
    assert np.max(gaps) < 1e-6
    least = found.least_stable
    assert exponent_gaps(np.array([least.value]), reference.exponents, speed)[0] < 1e-8
    finite = reference.exponents[np.isfinite(reference.exponents)]
    dominant = finite[np.argmax(finite.real)]
    if exponent_gaps(np.array([dominant]), found.values, speed)[0] < 1e-8:
        # Floquet's least stable exponent is one of Hill's: the verdicts agree exactly
        assert found.max_real == pytest.approx(reference.max_real, rel=1e-8, abs=1e-8)
        assert _unstable_exponents(found) == reference.unstable_count
        AGREED.append(seed)
    else:
        # it whirls faster than the region holds: Hill's can only be less
        assert found.max_real < reference.max_real
        assert _unstable_exponents(found) <= reference.unstable_count


AGREED: list[int] = []


def test_most_random_cases_compared_the_least_stable_exponent() -> None:
    # runs after the parametrised cases (pytest keeps file order)
    assert len(AGREED) >= 5, AGREED


# ---------------------------------------------------------------- 6. convergence in N


def test_the_least_stable_exponent_converges_with_the_harmonics() -> None:
    model, speed = jeffcott_with_disk_spring(**SPLIT), 327.86
    reference = floquet_exponents(model, speed, tolerance=1e-12)
    errors = []
    for harmonics in (1, 2, 3, 4):
        found = find_periodic_roots(model, speed, harmonics=harmonics)
        errors.append(exponent_gaps(np.array([found.least_stable.value]), reference.exponents, speed)[0])
    # measured 1.0e-7, 2.2e-15, 9.3e-16, 1.3e-15: one harmonic either side is not
    # enough, two are exact to rounding (the adaptive choice stops at N = 3)
    assert errors[0] > 1e-8
    assert max(errors[1:]) < 1e-13
    assert find_periodic_roots(model, speed).harmonics == 3


# ---------------------------------------------------------------- 7. the analyses on Hill's method and on Floquet


@pytest.mark.long
def test_threshold_by_hill_and_by_floquet_find_the_same_three_bands() -> None:
    """The product's band ends (zero crossings of the margin, whose per-root tolerance 1e-8 |S| puts them
    up to 7e-7 relative inside the max-real edges SPLIT_EDGES) agree between the two methods to 1e-9."""
    from asymrotor_cli.analyses.stability import threshold

    model = jeffcott_with_disk_spring(**SPLIT)
    grid = np.linspace(270.0, 380.0, 12)
    by_hill = threshold(model, grid)
    by_floquet = threshold(model, grid, method="floquet")
    assert by_hill.complete and by_floquet.complete
    assert len(by_hill.unstable_ranges) == len(by_floquet.unstable_ranges) == 3
    ends = [(r.start, r.end) for r in by_hill.unstable_ranges]
    np.testing.assert_allclose(ends, [(r.start, r.end) for r in by_floquet.unstable_ranges], rtol=1e-9)
    np.testing.assert_allclose(np.ravel(ends), SPLIT_EDGES, rtol=1e-6)
    assert by_hill.sweep.root_sets[0].method == "hill" and by_floquet.sweep.root_sets[0].method == "floquet"


# ---------------------------------------------------------------- the paper's arrangement: bearings in series


def test_jeffcott_on_massless_damped_anisotropic_bearings_in_series_has_the_reference_exponents() -> None:
    """Reference: the fixed-frame equations of the disk and the bearing points (periodic_references)."""
    model = series_jeffcott()
    for speed in (200.0, 235.0, 300.0):  # 235 rad/s inside the band
        found = find_periodic_roots(model, speed)
        reference = series_jeffcott_exponents(speed)
        assert found.complete
        assert exponent_gaps(found.values, reference, speed).max() < 1e-10
        region = found.region
        inside = reference[(reference.real >= region.min_real) & (reference.real <= region.max_real)]
        assert exponent_gaps(inside, np.concatenate([found.values, found.values.conj()]), speed).max() < 1e-10
        assert found.max_real == pytest.approx(float(reference.real.max()), rel=1e-10, abs=1e-10)
    # the band edges of the reference, and Hill's verdict 1e-4 either side of each
    edges = [brentq(lambda w: float(series_jeffcott_exponents(w).real.max()), low, high, xtol=1e-10)
             for low, high in ((220.0, 230.0), (240.0, 250.0))]
    assert 225.0 < edges[0] < edges[1] < 245.0
    for edge, inward in zip(edges, (1, -1)):
        assert _unstable_exponents(find_periodic_roots(model, edge * (1 + inward * 1e-4))) == 1
        assert _unstable_exponents(find_periodic_roots(model, edge * (1 - inward * 1e-4))) == 0


# ---------------------------------------------------------------- standstill


def test_at_standstill_anisotropic_supports_are_solved_exactly_and_set_the_default_range() -> None:
    """Reference: the fixed-frame equations at zero speed (periodic_references), where nothing turns."""
    from asymrotor_cli.analyses.band_screen import candidate_bands
    from asymrotor_cli.analyses.speed_grids import (
        ANISOTROPIC_START_FRACTION,
        DEFAULT_TOP_SPEED_FACTOR,
        default_speed_grid,
    )

    model = round_rotor(flat_ratio=0.7)
    reference = fixed_frame_eigenvalues(model, 0.0)
    reference = reference[reference.imag > 0]
    found = find_roots(model, 0.0, region=default_region(model, 1000.0))
    assert found.method == "dense" and found.complete
    inside = reference[np.abs(reference.imag) <= found.region.max_imag]
    assert exponent_gaps(found.values, reference, 1.0).max() < 1e-9
    assert exponent_gaps(inside, found.values, 1.0).max() < 1e-9
    frequencies = np.sort(reference.imag)
    grid = default_speed_grid(model, count=5)
    # 1.5 x the second natural frequency at standstill, or 1.5 x the end of the highest band
    # the shaft's asymmetry may open (tests/test_band_screen.py) if that is higher
    bands = [b.end for b in candidate_bands(model) if b.possible]
    top = DEFAULT_TOP_SPEED_FACTOR * max(frequencies[1], *bands)
    assert top >= DEFAULT_TOP_SPEED_FACTOR * frequencies[1]
    np.testing.assert_allclose([grid[0], grid[-1]], [ANISOTROPIC_START_FRACTION * top, top], rtol=1e-9)
    # a series from standstill: exact there, Hill's method above
    series = find_roots_series(model, [0.0, grid[0]], regions=[default_region(model, grid[-1])] * 2)
    assert [s.method for s in series] == ["dense", "hill"] and all(s.complete for s in series)
