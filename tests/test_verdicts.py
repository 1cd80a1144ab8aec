"""Verdicts near the stability boundary: narrow unstable bands are found, never a false "stable".

Issue 12: when the unstable band was narrower than the speed grid, ``threshold``
and ``sweep`` said stable while printing a positive real part.  Four kinds of
rotor did it; each is built here from its physics and shown unstable with its
band located, and just on the other side of its boundary stable.  The
references are independent of the transfer-matrix search:

* **Jeffcott rotor with stationary damping** (a point mass m on a massless
  shaft of principal stiffnesses k1 < k2, a dashpot c from the mass to
  ground).  In the rotating frame, with ``a_i = k_i - m W^2``,

      (m S^2 + c S + a1)(m S^2 + c S + a2) + W^2 (2 m S + c)^2 = 0,

  a quartic in S whose roots give the peak real part.  S = 0 is a root where
  ``(m W^2 - k1)(k2 - m W^2) = c^2 W^2``, i.e. the band ends are the roots u = W^2
  of ``m^2 u^2 - (m (k1 + k2) - c^2) u + k1 k2 = 0``; they merge, and the band
  vanishes, at the threshold damping ``c* = m (w2 - w1)`` (``w_i^2 = k_i/m``),
  at ``W = sqrt(w1 w2)``.  The Bones-Hannam rotor of the paper's Appendix A is
  the same system with ``k_i`` the shaft in series with its two bearings.
* **Flats just above their stabilising diameter** (bundled config2): the band
  is where a real root passes through S = 0, i.e. where the rotating-frame
  static stiffness matrix ``K(W)`` of the dense formulation is singular: its
  ends are sign changes of ``det K(W)``, and the stabilising diameter is where
  two of them merge.
* **Flats with principal axes turned 90 degrees** (a combination band through
  complex roots near ``(w_a + w_b)/2``): the dense formulation's roots on a
  fine sweep, refined by bounded maximisation; the boundary by bisection on
  the flats' stiffness ratio.

Band ends are compared to 0.02 rpm: :data:`asymrotor_cli.analyses.speed_grids.SPEED_XTOL`
(0.01 rpm) plus the roots' agreement between formulations (1e-8 relative).
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from builders import flexible_rotor, jeffcott, turned_flats_rotor
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq, minimize_scalar

from asymrotor_cli.analyses.speed_grids import RPM_PER_RAD_S, speed_grid
from asymrotor_cli.analyses.stability import sweep, threshold
from asymrotor_cli.model.rotor import RotorModel, Support
from asymrotor_cli.rotorfile.assembly import model_from_data
from asymrotor_cli.rotorfile.document import read_rotor_document
from asymrotor_cli.rotorfile.parameters import set_parameter
from asymrotor_cli.solvers.dense_assembly import system_matrices
from asymrotor_cli.solvers.dense_eigenproblem import dense_eigen, dense_roots

ROOT = Path(__file__).resolve().parents[1]
#: Band ends agree with the references to this [rpm].
END_RPM = 0.02


# --------------------------------------------------------------------------
# the Jeffcott rotor's closed forms


def jeffcott_band(m: float, k1: float, k2: float, c: float) -> tuple[float, float] | None:
    """Speeds [rad/s] between which the Jeffcott rotor is unstable, or None."""
    b = m * (k1 + k2) - c * c
    disc = b * b - 4.0 * m * m * k1 * k2
    if disc <= 0.0 or b <= 0.0:
        return None
    root = math.sqrt(disc)
    return math.sqrt((b - root) / (2 * m * m)), math.sqrt((b + root) / (2 * m * m))


def jeffcott_roots(m: float, k1: float, k2: float, c: float, speed: float) -> np.ndarray:
    """Roots of the rotating-frame characteristic quartic at one speed [1/s]."""
    a1, a2 = k1 - m * speed**2, k2 - m * speed**2
    return np.roots([
        m * m,
        2 * m * c,
        c * c + m * (a1 + a2) + 4 * m * m * speed**2,
        c * (a1 + a2) + 4 * m * c * speed**2,
        a1 * a2 + (speed * c) ** 2,
    ])


def jeffcott_peak(m: float, k1: float, k2: float, c: float) -> float:
    """Largest real part over all speeds [1/s]: maximised around ``sqrt(w1 w2)``."""
    w1, w2 = math.sqrt(k1 / m), math.sqrt(k2 / m)
    found = minimize_scalar(
        lambda w: -np.max(jeffcott_roots(m, k1, k2, c, w).real),
        bounds=(w1, w2), method="bounded", options={"xatol": 1e-9 * w2},
    )
    return -float(found.fun)


def by_frequency(values: np.ndarray) -> np.ndarray:
    """Roots in order of their imaginary part (frequency), then real part."""
    return values[np.lexsort((values.real, values.imag))]


def test_the_closed_forms_are_the_dense_formulation() -> None:
    """The quartic's roots are the dense formulation's, and S = 0 is a root at the band ends."""
    model, k1, k2 = jeffcott(disk_damping=200.0)
    for speed in (250.0, 290.0, 330.0):
        quartic = jeffcott_roots(5.0, k1, k2, 200.0, speed)
        # ordered by frequency: the two real parts are both -c/2m, equal to rounding,
        # so an order by real part first would differ between BLAS kernels
        quartic = by_frequency(quartic[quartic.imag >= 0])
        dense = by_frequency(np.asarray(dense_roots(model, speed)))
        np.testing.assert_allclose(dense, quartic, rtol=1e-9, atol=1e-9 * np.max(np.abs(quartic)))
    band = jeffcott_band(5.0, k1, k2, 200.0)
    assert band is not None
    for end in band:
        assert np.min(np.abs(jeffcott_roots(5.0, k1, k2, 200.0, end))) < 1e-6


def _jeffcott_case(relative: float, mass: float = 5.0, bearing_stiffness: float = 1e12,
                   second_moments: tuple[float, float] = (7.85e-9, 1.15e-8)):
    """A Jeffcott rotor with damping ``(1 + relative) c*`` and its closed forms."""
    _, k1, k2 = jeffcott(mass=mass, bearing_stiffness=bearing_stiffness, second_moments=second_moments)
    critical = mass * (math.sqrt(k2 / mass) - math.sqrt(k1 / mass))
    c = critical * (1.0 + relative)
    model, _, _ = jeffcott(mass=mass, bearing_stiffness=bearing_stiffness, second_moments=second_moments,
                           disk_damping=c)
    return model, k1, k2, c


def _assert_band_located(result, band: tuple[float, float]) -> None:
    assert result.stable is False
    assert len(result.unstable_ranges) == 1, result.unstable_ranges
    found = result.unstable_ranges[0]
    assert abs(found.start_rpm - band[0] * RPM_PER_RAD_S) < END_RPM
    assert abs(found.end_rpm - band[1] * RPM_PER_RAD_S) < END_RPM
    assert found.start_located and found.end_located


@pytest.mark.parametrize("method", ["tmm", "dense"])
@pytest.mark.parametrize("count", [5, 11, 101])
@pytest.mark.parametrize("relative", [-2e-4, -1e-4])
def test_jeffcott_just_below_its_threshold_damping_is_unstable(relative: float, count: int, method: str) -> None:
    """Bands of 10 rpm (2e-4) and 7 rpm (1e-4) against grids of 1.5, 15 and 150 rpm ... 750 rpm spacing."""
    model, k1, k2, c = _jeffcott_case(relative)
    band = jeffcott_band(5.0, k1, k2, c)
    assert band is not None and band[1] - band[0] < 0.02 * band[0]
    grid = speed_grid(0.5 * math.sqrt(k1 / 5.0), 1.5 * math.sqrt(k2 / 5.0), count)
    result = threshold(model, grid, method=method)
    _assert_band_located(result, band)
    assert result.peak_real == pytest.approx(jeffcott_peak(5.0, k1, k2, c), rel=1e-6)
    assert result.complete


@pytest.mark.parametrize("count", [5, 101])
def test_jeffcott_just_above_its_threshold_damping_is_stable(count: int) -> None:
    model, k1, k2, c = _jeffcott_case(1e-4)
    assert jeffcott_band(5.0, k1, k2, c) is None
    grid = speed_grid(0.5 * math.sqrt(k1 / 5.0), 1.5 * math.sqrt(k2 / 5.0), count)
    result = threshold(model, grid)
    assert result.stable is True and not result.unstable_ranges
    assert result.peak_real < 0


@pytest.mark.parametrize("relative", [-1e-4, 1e-4])
def test_sweep_gives_the_same_verdict(relative: float) -> None:
    """``sweep`` (ends interpolated between the speeds searched) judges as ``threshold`` does."""
    model, k1, k2, c = _jeffcott_case(relative)
    band = jeffcott_band(5.0, k1, k2, c)
    swept = sweep(model, speed_grid(0.5 * math.sqrt(k1 / 5.0), 1.5 * math.sqrt(k2 / 5.0), 21))
    if band is None:
        assert swept.stable is True
    else:
        assert swept.stable is False
        (found,) = swept.unstable_ranges
        # interpolated ends: inside the band's neighbourhood, not to 0.01 rpm
        assert band[0] - 1.0 <= found.start <= found.end <= band[1] + 1.0


@pytest.mark.long
@settings(max_examples=40, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(
    mass=st.floats(1.0, 40.0),
    stiffer=st.floats(1.02, 2.5),
    bearing=st.sampled_from([1e12, 3e6, 3e7, 3e8]),
    exponent=st.floats(-4.0, -1.0),
    below=st.booleans(),
    count=st.integers(5, 61),
    window=st.tuples(st.floats(0.2, 0.95), st.floats(1.05, 2.0)),
)
def test_random_jeffcott_rotors_near_their_boundary(mass, stiffer, bearing, exponent, below, count, window) -> None:
    """Random rotors at 1e-4 to 1e-1 relative distance from their threshold damping, random grids.

    The verdict must be the closed form's; an unstable band is located to
    0.02 rpm; the dense formulation confirms the closed-form peak.
    """
    relative = (-1.0 if below else 1.0) * 10.0**exponent
    second = (7.85e-9, 7.85e-9 * stiffer)
    model, k1, k2, c = _jeffcott_case(relative, mass, bearing, second)
    band = jeffcott_band(mass, k1, k2, c)
    w1, w2 = math.sqrt(k1 / mass), math.sqrt(k2 / mass)
    result = threshold(model, speed_grid(window[0] * w1, window[1] * w2, count))
    assert result.complete, result.warnings
    if band is None:
        assert result.stable is True, (relative, result.peak_real)
    else:
        _assert_band_located(result, band)
        peak_speed = math.sqrt(w1 * w2)
        dense_peak = float(np.max(np.asarray(dense_roots(model, peak_speed)).real))
        closed_peak = float(np.max(jeffcott_roots(mass, k1, k2, c, peak_speed).real))
        assert dense_peak == pytest.approx(closed_peak, rel=1e-6, abs=1e-9 * w2)


# --------------------------------------------------------------------------
# Bones and Hannam (the paper's Appendix A)


def test_bones_hannam_just_below_its_threshold_damping_is_unstable() -> None:
    """0.02 % below B* (the closed form from the model's own stiffnesses): the 24 rpm band is found."""
    document = read_rotor_document(ROOT / "rotors" / "bones_hannam.yaml")
    model = model_from_data(document.data, "bones_hannam")
    mass = model.stations[1].mass
    field = model.fields[0]
    span = sum(f.length for f in model.fields)
    bearing = model.supports[0].table[0].stiffness
    k1, k2 = (1.0 / (1.0 / (2.0 * bearing) + span**3 / (48.0 * field.elastic_modulus * i))
              for i in (field.second_moment_xi, field.second_moment_eta))
    critical = mass * (math.sqrt(k2 / mass) - math.sqrt(k1 / mass))
    assert critical / 175.12683524647636 == pytest.approx(1.6349, rel=1e-4)  # lbf s/in, the paper's 1.63
    for relative, unstable in ((-2e-4, True), (2e-4, False)):
        damping = critical * (1.0 + relative)
        changed = model_from_data(set_parameter(document.data, "supports.dashpot.damping", damping), "bh")
        result = threshold(changed, speed_grid(7000 / RPM_PER_RAD_S, 11000 / RPM_PER_RAD_S, 81))
        band = jeffcott_band(mass, k1, k2, damping)
        if unstable:
            assert band is not None
            _assert_band_located(result, band)
        else:
            assert band is None and result.stable is True


# --------------------------------------------------------------------------
# flats just above their stabilising diameter (config2)


def _config2(diameter: float) -> RotorModel:
    document = read_rotor_document(ROOT / "rotors" / "config2.yaml")
    raw = set_parameter(document.data, "analysis.max_field_length", "4 cm")  # 35 stations: cheap dense
    for index in (2, 4):
        raw = set_parameter(raw, f"sections[{index}].shape.major_diameter", diameter)
    return model_from_data(raw, "config2")


def _static_margin(model: RotorModel, speed: float) -> float:
    """The eigenvalue of the rotating-frame stiffness K(W) nearest zero, signed as det K [N/m].

    S = 0 is a root exactly where K(W) is singular; the value is continuous in
    W and changes sign there (det K is the product of the real eigenvalues'
    signs times positive factors).
    """
    _, _, stiffness = system_matrices(model, speed)
    eigen = np.linalg.eigvals(stiffness)
    real = eigen[eigen.imag == 0.0].real
    return float(np.prod(np.sign(real)) * np.min(np.abs(eigen)))


def _static_minimum(model: RotorModel, low: float, high: float) -> tuple[float, float]:
    """(smallest value, speed) of :func:`_static_margin` over [low, high]: a grid, then bounded minimisation."""
    speeds = np.linspace(low, high, 41)
    values = [_static_margin(model, s) for s in speeds]
    k = int(np.argmin(values))
    found = minimize_scalar(lambda s: _static_margin(model, s), method="bounded",
                            bounds=(speeds[max(k - 1, 0)], speeds[min(k + 1, 40)]), options={"xatol": 1e-9 * high})
    return float(found.fun), float(found.x)


@pytest.mark.long
def test_flats_just_above_their_stabilising_diameter_are_unstable() -> None:
    """config2 (35 stations): the stabilising diameter where det K(W) first touches zero, then 0.02 mm either side."""
    window = (7000 / RPM_PER_RAD_S, 9000 / RPM_PER_RAD_S)  # between the flats' two first critical speeds

    def deepest(diameter: float) -> float:
        return _static_minimum(_config2(diameter), *window)[0]

    lo, hi = 0.0480, 0.0486  # stable, unstable (the paper's Fig. 6: 4.80 cm)
    assert deepest(lo) > 0 > deepest(hi)
    critical = brentq(deepest, lo, hi, xtol=1e-9)
    grid = speed_grid(6000 / RPM_PER_RAD_S, 14000 / RPM_PER_RAD_S, 41)  # 200 rpm apart
    above = _config2(critical + 2e-5)
    value, centre = _static_minimum(above, *window)
    assert value < 0
    band = (
        brentq(lambda s: _static_margin(above, s), centre - 20.0, centre, xtol=1e-10 * centre),
        brentq(lambda s: _static_margin(above, s), centre, centre + 20.0, xtol=1e-10 * centre),
    )
    assert (band[1] - band[0]) * RPM_PER_RAD_S < 60.0
    result = threshold(above, grid)
    _assert_band_located(result, band)
    below = threshold(_config2(critical - 2e-5), grid)
    assert below.stable is True and below.peak_real < 0


# --------------------------------------------------------------------------
# principal axes turned 90 degrees: a combination band through complex roots


def _largest_real(model: RotorModel, speed: float) -> float:
    """Largest real part of the dense formulation's eigenvalues at a speed [1/s] (no polishing)."""
    return float(np.max(dense_eigen(model, speed)[0].real))


def _dense_peak(model: RotorModel, low: float, high: float, count: int = 7) -> tuple[float, float]:
    """(largest real part, speed) over [low, high] by the dense eigenvalues: a grid, then bounded maximisation."""
    speeds = np.linspace(low, high, count)
    values = [_largest_real(model, s) for s in speeds]
    k = int(np.argmax(values))
    found = minimize_scalar(lambda s: -_largest_real(model, s), method="bounded",
                            bounds=(speeds[max(k - 1, 0)], speeds[min(k + 1, count - 1)]),
                            options={"xatol": 1e-7 * high})
    return -float(found.fun), float(found.x)


@pytest.mark.long
def test_turned_flats_just_inside_their_combination_band_are_unstable() -> None:
    """The band through complex roots near 22 750 rpm, 1e-4 relative inside and outside its boundary ratio."""
    window = (22600 / RPM_PER_RAD_S, 22900 / RPM_PER_RAD_S)

    def peak(ratio: float) -> float:
        return _dense_peak(turned_flats_rotor(ratio), *window)[0]

    critical = brentq(peak, 0.955, 0.965, xtol=1e-8)  # unstable below, stable above
    grid = speed_grid(10000 / RPM_PER_RAD_S, 30000 / RPM_PER_RAD_S, 101)  # 200 rpm apart
    inside = turned_flats_rotor(critical * (1 - 1e-4))
    peak, peak_speed = _dense_peak(inside, *window)
    assert peak > 0
    result = threshold(inside, grid)
    assert result.stable is False
    (found,) = result.unstable_ranges
    assert found.start_rpm < peak_speed * RPM_PER_RAD_S < found.end_rpm
    # the band's ends: where the dense peak's root crosses zero on either side of the peak
    start = brentq(lambda s: _largest_real(inside, s), found.start - 2.0, peak_speed, xtol=1e-9 * peak_speed)
    end = brentq(lambda s: _largest_real(inside, s), peak_speed, found.end + 2.0, xtol=1e-9 * peak_speed)
    assert abs(found.start - start) * RPM_PER_RAD_S < END_RPM
    assert abs(found.end - end) * RPM_PER_RAD_S < END_RPM
    assert result.peak_real == pytest.approx(peak, rel=1e-5)
    outside = threshold(turned_flats_rotor(critical * (1 + 1e-4)), grid)
    assert outside.stable is True


def test_the_default_speed_range_covers_a_combination_band_above_the_first_critical_speeds() -> None:
    """Issue 19: turned flats were called stable from 0 to 8099 rpm, unstable from 16672 to 23921 rpm.

    Without a speed range in the file the top speed was 1.5 x the second
    natural frequency at standstill, below this rotor's combination band of
    mode families 1 and 4 (merged with that of 1 and 2).  The default now reaches past every band the
    screen counts possible (tests/test_band_screen.py); the band's ends are
    where the dense formulation's largest real part crosses zero.
    """
    from asymrotor_cli.analyses.speed_grids import (
        default_range_basis,
        default_speed_grid,
    )

    model = turned_flats_rotor(0.9)
    old_top = 1.5 * np.sort(np.abs(dense_roots(model, 0.0).imag))[1]
    grid = default_speed_grid(model)
    result = threshold(model, grid)
    assert result.stable is False and result.complete
    (found,) = result.unstable_ranges
    assert old_top < found.start and found.end < grid[-1]
    # two humps (the combination bands of families 1 + 2 and 1 + 4 merged): the dense
    # maximum near the one the threshold located
    peak, peak_speed = _dense_peak(model, result.peak_speed - 20.0, result.peak_speed + 20.0, count=9)
    start = brentq(lambda s: _largest_real(model, s), found.start - 5.0, peak_speed, xtol=1e-9 * peak_speed)
    end = brentq(lambda s: _largest_real(model, s), peak_speed, found.end + 5.0, xtol=1e-9 * peak_speed)
    assert abs(found.start - start) * RPM_PER_RAD_S < END_RPM
    assert abs(found.end - end) * RPM_PER_RAD_S < END_RPM
    assert result.peak_real == pytest.approx(peak, rel=1e-5)
    assert "combination band of mode families 1 and 4" in default_range_basis(model)


# --------------------------------------------------------------------------
# the tolerance is the roots', not the analysis range's


def test_the_threshold_does_not_move_with_the_top_of_the_speed_range() -> None:
    """A cross-coupled whirl threshold is where the real part crosses zero, whatever --to-rpm.

    Bearings whose cross-coupled stiffness grows with speed (0 to 2e7 N/m over
    0 to 4000 rad/s, as a fluid film's does) make the forward mode unstable
    near 854 rpm.  Before issue 12 the tolerance was 1e-7 times the top speed,
    and the threshold moved from 854.57 to 856.16 rpm as the range was
    extended from 3000 to 30 000 rpm; now it stays within 0.001 rpm.
    """
    base = flexible_rotor(stations=12, flat_ratio=1.0, bearing_damping=800.0)
    supports = tuple(
        Support(s.name, s.station_index, (0.0, 4000.0),
                (s.table[0], dataclasses.replace(s.table[0], cross_stiffness=2e7)))
        for s in base.supports
    )
    model = dataclasses.replace(base, supports=supports)
    thresholds = []
    for top in (3000.0, 6000.0, 30000.0):
        result = threshold(model, speed_grid(0.0, top / RPM_PER_RAD_S, 61))
        assert result.stable is False and result.threshold_located
        thresholds.append(result.threshold_speed_rpm)
    assert 800.0 < thresholds[0] < 900.0
    assert max(thresholds) - min(thresholds) < END_RPM, thresholds
