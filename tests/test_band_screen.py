"""The band screen that sets the default top speed, against closed forms and the dense formulation.

:mod:`asymrotor_cli.analyses.band_screen` estimates, at standstill, where
the shaft's asymmetry can open unstable bands.  References:

* **Jeffcott rotor** (point mass m on a massless shaft of principal
  stiffnesses k1 < k2 at the mass): the undamped band lies exactly between
  the critical speeds ``w_i = sqrt(k_i / m)``; first-order theory gives its
  half-width and growth rate ``mu = (k2 - k1) / 2 / (2 m w)`` with ``w^2 =
  (k1 + k2) / (2 m)``, equal to ``(w2 - w1) / 2`` up to the square of the
  relative asymmetry; a dashpot c at the mass decays at ``c / (2 m)``, and
  the band closes at ``c* = m (w2 - w1)`` (tests/test_verdicts.py derives it).
* **Turned flats** (a combination band between mode families 1 and 4, near
  ``(w_1 + w_4) / 2``): the default range covers the band that a dense
  sweep finds (tests/test_verdicts.py); here the screen names the pair.
* **Round shaft**: no band at all, whatever the supports.
"""

from __future__ import annotations

import math

import pytest
from builders import flexible_rotor, jeffcott, turned_flats_rotor

from asymrotor_cli.analyses import band_screen
from asymrotor_cli.analyses.band_screen import candidate_bands

MASS = 5.0


def _family(bands, first: int, second: int):
    (band,) = [b for b in bands if b.families == (first, second)]
    return band


def test_jeffcott_band_is_between_the_critical_speeds_with_the_first_order_growth_rate() -> None:
    model, k1, k2 = jeffcott(mass=MASS)
    (band,) = candidate_bands(model)
    w1, w2 = math.sqrt(k1 / MASS), math.sqrt(k2 / MASS)
    mean = math.sqrt((k1 + k2) / (2 * MASS))
    assert band.families == (1, 1)
    assert band.start == pytest.approx(w1, rel=1e-9) and band.end == pytest.approx(w2, rel=1e-9)
    assert band.growth_rate == pytest.approx((k2 - k1) / 2 / (2 * MASS * mean), rel=1e-9)
    asymmetry = (k2 - k1) / (k2 + k1)
    assert abs(band.growth_rate - (w2 - w1) / 2) <= 2 * asymmetry**2 * (w2 - w1) / 2
    assert band.damping_rate == 0.0 and band.possible


@pytest.mark.parametrize("fraction, possible", [(0.5, True), (5.0, True), (20.0, False)])
def test_jeffcott_damping_closes_the_band_in_the_screen_with_a_factor_ten_to_spare(fraction, possible) -> None:
    """Possible up to 1 / SCREEN_FACTOR = 10 times the closed-form threshold damping c* = m (w2 - w1)."""
    _, k1, k2 = jeffcott(mass=MASS)
    threshold_damping = MASS * (math.sqrt(k2 / MASS) - math.sqrt(k1 / MASS))
    model, _, _ = jeffcott(mass=MASS, disk_damping=fraction * threshold_damping)
    (band,) = candidate_bands(model)
    assert band.damping_rate == pytest.approx(fraction * threshold_damping / (2 * MASS), rel=1e-12)
    assert band.possible is possible
    assert band_screen.SCREEN_FACTOR == 0.1


def test_turned_flats_open_a_combination_band_and_no_critical_speed_band() -> None:
    bands = candidate_bands(turned_flats_rotor(0.9))
    # the halves' asymmetries, turned 90 degrees against each other, cancel in the
    # first family's own band and couple it to the fourth
    assert not _family(bands, 1, 1).possible
    combination = _family(bands, 1, 4)
    assert combination.possible
    # the dense formulation's band (tests/test_verdicts.py) runs from 16672 to 23921 rpm
    assert 16672 < combination.centre * 30 / math.pi < 23921


def test_a_round_shaft_opens_no_band() -> None:
    bands = candidate_bands(flexible_rotor(stations=15, flat_ratio=1.0, cross_stiffness=2e6))
    assert bands and not any(b.possible for b in bands)
    assert max(b.growth_rate / b.end for b in bands) < band_screen.COUPLING_FLOOR
