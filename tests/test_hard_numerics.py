"""Hard numerics: the transfer-matrix roots against the dense formulation where it is difficult.

Every case compares ``find_roots(method="tmm")`` with the dense reference
(:func:`asymrotor_cli.solvers.dense_eigenproblem.dense_roots`, polished) inside a search region
whose boundary keeps clear of every root, to a relative 1e-8
(``|S_tmm - S_dense| / max(|S|, 1 rad/s)``, one-to-one pairing with
multiplicities), or says why not:

* zero damping (roots on the imaginary axis or real pairs);
* bearings 10 to 1e4 times stiffer than the shaft;
* tiny station masses (1e-6 kg) next to heavy ones (500 kg);
* many stations: dense at :data:`DENSE_STATIONS` = 400 stations (the largest
  that runs in about 20 s here; 500 stations are 2000 DOFs and take 36 s),
  and 500 stations by transfer matrices alone against the exact frequencies
  of the lumped pinned-pinned shaft;
* speeds near zero (1e-300 to 1e-3 rad/s), where the forward and backward
  roots of a symmetric rotor are split by 2 Omega;
* a parameter exactly at a threshold: the undamped Jeffcott rotor at exactly
  sqrt(k1/m) and sqrt(k2/m), where two roots meet at S = 0;
* colliding roots: a symmetric rotor at zero speed, where every root is
  double (the solver lists a multiple root as often as the winding number
  on a small circle around it says).

Near the top of a lumped spectrum (the "wide" seeded cases) the determinant
is rounding noise at the 1e-9 scale: there a root Newton accepts after an
erratic or stagnating history must turn the phase like a simple zero on a
circle of relative radius 1e-9 (``newton.resolved_simple_zeros``), and the
recovery replaces what the determinant cannot resolve by the dense values
when those account for the zero count.  The tests below check that such sets
are then accurate to 1e-6, get the sign of every real part, and that an
incomplete set holds only genuine roots.  ``docs/reliability.md`` has the table of
results.  The certification tests at the end check that a deliberately
incomplete search is reported as such.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np
import pytest
import random_rotors as rr
from builders import STEEL_E, STEEL_G, STEEL_RHO, flexible_rotor, jeffcott, support

from asymrotor_cli.model.rotor import Field, RotorModel, Station
from asymrotor_cli.solvers.dense_eigenproblem import dense_roots
from asymrotor_cli.solvers.root_sets import RootSet, SearchRegion
from asymrotor_cli.solvers.roots import find_roots

RELATIVE = 1e-8
REGION = SearchRegion(max_imag=2500.0, min_real=-2500.0, max_real=2500.0)
#: Largest rotor compared with dense matrices: 400 stations (1600 DOFs) take about 18 s for the
#: dense eigenvalues here, 500 stations about 36 s; the transfer matrices take 0.1 s.
DENSE_STATIONS = 400

#: Shaft bending stiffness of ``flexible_rotor()`` at mid-span, 48 E I / L^3 [N/m].
SHAFT_STIFFNESS = 48 * STEEL_E * math.pi * 0.05**4 / 64 / 1.0**3


def dense_in(model: RotorModel, speed: float, region: SearchRegion) -> np.ndarray:
    values = dense_roots(model, speed, max_imag=region.max_imag, min_real=region.min_real)
    return rr.in_region(values, region)


def compare(model: RotorModel, speed: float, region: SearchRegion = REGION, **options) -> tuple[RootSet, float]:
    """TMM roots, certified complete and equal to the dense roots; returns them and the worst gap."""
    found = find_roots(model, speed, region=region, **options)
    expected = dense_in(model, speed, region)
    assert rr.boundary_distance(region, expected) > 1e-3 * region.size, "a root sits on the region boundary"
    assert found.complete, found.warnings
    gap = rr.match_roots(found.values, expected)
    assert gap < RELATIVE, (gap, found.values, expected)
    return found, gap


def assert_incomplete_or_right(model: RotorModel, speed: float, region: SearchRegion) -> RootSet:
    """The safety net: either complete and right, or reported incomplete with a warning."""
    found = find_roots(model, speed, region=region)
    expected = dense_in(model, speed, region)
    if found.complete:
        assert rr.match_roots(found.values, expected) < RELATIVE
    else:
        assert found.warnings and any("argument principle" in w for w in found.warnings), found.warnings
    return found


# --------------------------------------------------------------------------
# zero damping


@pytest.mark.parametrize("speed", [0.0, 300.0, 700.0])
@pytest.mark.parametrize("cross_stiffness", [0.0, 2e6])
def test_zero_damping(speed: float, cross_stiffness: float) -> None:
    model = flexible_rotor(stations=25, bearing_damping=0.0, cross_stiffness=cross_stiffness)
    found, _ = compare(model, speed)
    if cross_stiffness == 0.0:
        # conservative (gyroscopic) system: roots on the imaginary axis or in real pairs +-lambda
        on_axis = np.abs(found.values.real) <= 1e-9 * np.abs(found.values)
        real_pair = np.abs(found.values.imag) <= 1e-9 * np.abs(found.values)
        assert np.all(on_axis | real_pair), found.values


def test_zero_damping_jeffcott_is_neutral_outside_the_band() -> None:
    model, k1, k2 = jeffcott()
    w1, w2 = math.sqrt(k1 / 5.0), math.sqrt(k2 / 5.0)
    region = SearchRegion(2.9 * w2, -2.9 * w2, 2.9 * w2)
    for speed in (0.5 * w1, 0.99 * w1, 1.01 * w2, 2.0 * w2):
        found, _ = compare(model, speed, region)
        assert abs(found.max_real) <= 1e-9 * w2, (speed, found.values)


# --------------------------------------------------------------------------
# stiff bearings


def stiff_case(ratio: float, speed: float) -> tuple[RotorModel, SearchRegion]:
    model = flexible_rotor(stations=25, bearing_stiffness=ratio * SHAFT_STIFFNESS)
    return model, rr.clean_region(rr.all_roots(model, speed), 6000.0)


@pytest.mark.parametrize("ratio", [10.0, 100.0, 300.0])
@pytest.mark.parametrize("speed", [0.0, 300.0, 700.0])
def test_bearings_much_stiffer_than_the_shaft(ratio: float, speed: float) -> None:
    model, region = stiff_case(ratio, speed)
    compare(model, speed, region)


def test_bearings_1e3_times_stiffer_than_the_shaft_at_rest() -> None:
    model, region = stiff_case(1e3, 0.0)
    compare(model, 0.0, region)


@pytest.mark.parametrize("ratio, speed", [(1e3, 700.0), (3e3, 300.0), (1e4, 0.0), (1e4, 300.0)])
def test_bearings_1e4_times_stiffer_than_the_shaft(ratio: float, speed: float) -> None:
    model, region = stiff_case(ratio, speed)
    compare(model, speed, region)


@pytest.mark.parametrize("ratio", [1e3, 3e3, 1e4, 1e5])
@pytest.mark.parametrize("speed", [0.0, 700.0])
def test_stiff_bearings_are_never_answered_wrongly(ratio: float, speed: float) -> None:
    model, region = stiff_case(ratio, speed)
    assert_incomplete_or_right(model, speed, region)


# --------------------------------------------------------------------------
# tiny masses next to heavy ones


def tiny_and_heavy(stations: int = 21) -> RotorModel:
    """Every other station 1e-6 kg (Jt 1e-12 kg m^2), every fourth 500 kg with big inertias."""
    model = flexible_rotor(stations=stations)
    st = list(model.stations)
    for i in range(1, stations - 1, 2):
        st[i] = replace(st[i], mass=1e-6, transverse_inertia=1e-12, polar_inertia=0.0)
    for i in range(2, stations - 1, 4):
        st[i] = replace(st[i], mass=500.0, transverse_inertia=5.0, polar_inertia=8.0)
    return replace(model, stations=tuple(st))


@pytest.mark.parametrize("speed", [0.0, 200.0, 600.0])
def test_tiny_masses_next_to_heavy_ones(speed: float) -> None:
    found, _ = compare(tiny_and_heavy(), speed)
    assert len(found.roots) >= 10


# --------------------------------------------------------------------------
# many stations


@pytest.mark.long
def test_many_stations_against_dense() -> None:
    model = flexible_rotor(stations=DENSE_STATIONS, cross_stiffness=2e6)
    start = time.perf_counter()
    found, gap = compare(model, 480.0)
    assert len(found.roots) >= 3
    assert time.perf_counter() - start < 300.0


def pinned_pinned_shaft(stations: int, length: float = 1.2, diameter: float = 0.04) -> RotorModel:
    """Uniform Euler-Bernoulli shaft, mass lumped at the stations, pinned (1e12 E I / L^3) at both ends."""
    area = math.pi * diameter**2 / 4
    inertia = math.pi * diameter**4 / 64
    spacing = length / (stations - 1)
    masses = np.full(stations, STEEL_RHO * area * spacing)
    masses[[0, -1]] /= 2
    st = tuple(Station(f"s{i}", i * spacing, float(masses[i]), 0.0, 0.0) for i in range(stations))
    fields = tuple(Field(spacing, STEEL_E, STEEL_G, area, inertia, inertia, math.inf) for _ in range(stations - 1))
    pin = 1e12 * STEEL_E * inertia / length**3
    return RotorModel(st, fields, (support("p0", 0, stiffness=pin), support("p1", stations - 1, stiffness=pin)))


def lumped_pinned_frequencies(stations: int, modes: int, length: float = 1.2, diameter: float = 0.04) -> np.ndarray:
    """Exact frequencies of the lumped pinned-pinned shaft (discrete dispersion relation).

    With spacing h and theta = n pi h / L: omega_n^2 = 12 E I (1 - cos theta)^2 / (rho A h^4 (2 + cos theta))
    (see ``test_dense.test_pinned_shaft_matches_the_discrete_dispersion_relation``); it tends to the
    Euler-Bernoulli (n pi / L)^2 sqrt(E I / (rho A)) as 1/N^4.
    """
    area = math.pi * diameter**2 / 4
    inertia = math.pi * diameter**4 / 64
    spacing = length / (stations - 1)
    theta = np.arange(1, modes + 1) * math.pi / (stations - 1)
    return np.sqrt(12 * STEEL_E * inertia * (1 - np.cos(theta)) ** 2
                   / (STEEL_RHO * area * spacing**4 * (2 + np.cos(theta))))


def test_500_stations_by_transfer_matrices_against_the_exact_lumped_frequencies() -> None:
    stations, modes = 500, 4
    exact = lumped_pinned_frequencies(stations, modes + 1)
    length, diameter = 1.2, 0.04
    beam = [(n * math.pi / length) ** 2 * math.sqrt(STEEL_E * (math.pi * diameter**4 / 64)
                                                    / (STEEL_RHO * math.pi * diameter**2 / 4)) for n in (1, 2)]
    top = 0.5 * (exact[modes - 1] + exact[modes])
    region = SearchRegion(top, -top, top)
    found = find_roots(pinned_pinned_shaft(stations), 0.0, region=region)
    assert found.complete, found.warnings
    # each frequency twice (two planes, double roots at zero speed)
    frequencies = np.sort(found.values.imag)
    assert frequencies.size == 2 * modes
    np.testing.assert_allclose(frequencies[0::2], exact[:modes], rtol=1e-8)
    np.testing.assert_allclose(frequencies[1::2], exact[:modes], rtol=1e-8)
    assert np.all(np.abs(found.values.real) < 1e-8 * exact[0])
    # and the lumped model is the Euler-Bernoulli beam to O(1/N^4)
    np.testing.assert_allclose(exact[:2], beam, rtol=1e-9)


# --------------------------------------------------------------------------
# speeds near zero


@pytest.mark.parametrize("speed", [1e-300, 1e-12, 1e-6, 1e-3, 0.1])
def test_speeds_near_zero_asymmetric(speed: float) -> None:
    compare(flexible_rotor(stations=15, cross_stiffness=2e6), speed)


@pytest.mark.parametrize("speed", [1e-300, 1e-12, 3e-4, 1e-3, 0.1])
@pytest.mark.parametrize("damping", [0.0, 2e3])
def test_speeds_near_zero_symmetric(speed: float, damping: float) -> None:
    compare(flexible_rotor(stations=15, flat_ratio=1.0, bearing_damping=damping), speed)


@pytest.mark.parametrize("speed", [1e-5, 1e-4])
def test_speeds_near_zero_symmetric_split_roots(speed: float) -> None:
    compare(flexible_rotor(stations=15, flat_ratio=1.0), speed)


# --------------------------------------------------------------------------
# a parameter exactly at a threshold


def band_edge(edge: int) -> tuple[RotorModel, float, SearchRegion]:
    model, k1, k2 = jeffcott()
    speed = math.sqrt((k1, k2)[edge] / 5.0)
    return model, speed, SearchRegion(2.9 * speed, -2.9 * speed, 2.9 * speed)


def near_zero(values: np.ndarray, scale: float) -> np.ndarray:
    return values[np.abs(values) < scale]


def zeros_represented(values: np.ndarray) -> int:
    return int(sum(1 if v.imag == 0 else 2 for v in values))


@pytest.mark.parametrize("edge", [0, 1])
def test_jeffcott_exactly_at_a_band_edge_is_never_answered_wrongly(edge: int) -> None:
    """At Omega = sqrt(k/m) two roots meet at S = 0; nothing may read as unstable there.

    A double root moves by about sqrt(rounding) x Omega under any
    perturbation; dense puts the pair within 1e-8 Omega of S = 0 (as +-i
    delta or +-delta).  The other roots must agree to 1e-8; the roots near
    zero, when found, lie within 1e-4 Omega of it and below the analyses'
    "unstable" tolerance (1e-7 x top speed).
    """
    model, speed, region = band_edge(edge)
    found = find_roots(model, speed, region=region)
    expected = dense_in(model, speed, region)
    assert found.zero_count == 4
    assert zeros_represented(near_zero(expected, 1e-7 * speed)) == 2
    assert rr.match_roots(expected[np.abs(expected) >= 1e-4 * speed],
                          found.values[np.abs(found.values) >= 1e-4 * speed]) < RELATIVE
    assert found.max_real < 1e-7 * speed
    if found.complete:
        assert zeros_represented(near_zero(found.values, 1e-4 * speed)) == 2
    else:
        assert any("argument principle counts 4" in w for w in found.warnings)




def test_jeffcott_exactly_at_the_lower_band_edge() -> None:
    model, speed, region = band_edge(0)
    found = find_roots(model, speed, region=region)
    assert found.complete, found.warnings
    assert zeros_represented(near_zero(found.values, 1e-7 * speed)) == 2


def test_jeffcott_exactly_at_the_upper_band_edge() -> None:
    model, speed, region = band_edge(1)
    found = find_roots(model, speed, region=region)
    assert found.complete, found.warnings
    assert zeros_represented(near_zero(found.values, 1e-7 * speed)) == 2


# --------------------------------------------------------------------------
# colliding roots


@pytest.mark.parametrize("damping", [0.0, 2e3])
@pytest.mark.parametrize("stations", [6, 25])
def test_symmetric_rotor_at_zero_speed_has_only_double_roots(stations: int, damping: float) -> None:
    model = flexible_rotor(stations=stations, flat_ratio=1.0, bearing_damping=damping)
    region = rr.clean_region(rr.all_roots(model, 0.0), 6000.0)
    found, _ = compare(model, 0.0, region)
    # by frequency: undamped, every real part is zero to rounding, and an order by
    # real part first would interleave the pairs by the sign of that rounding
    values = found.values[np.lexsort((found.values.real, found.values.imag))]
    assert values.size % 2 == 0 and values.size >= 4
    # listed twice each: the multiplicity from the small-circle winding number
    np.testing.assert_allclose(values[0::2], values[1::2], rtol=1e-12)
    assert found.zero_count == 2 * values.size
    if damping == 0.0:
        # undamped, at rest: M and K symmetric positive definite, so every root is
        # purely imaginary (S = +-i omega).  Newton stalls about sqrt(rounding) from a
        # double root (before issue 12: Re S = +3.6e-5 1/s, 6e-8 |S|, under OpenBLAS's
        # Haswell kernels); the contour moments give it to rounding.
        assert np.max(np.abs(values.real)) <= 1e-12 * np.max(np.abs(values)), values


def test_colliding_roots_separate_continuously_with_speed() -> None:
    """Just above zero speed the double roots split by 2 Omega, and both halves are found."""
    model = flexible_rotor(stations=15, flat_ratio=1.0)
    at_rest = find_roots(model, 0.0, region=REGION)
    moving, _ = compare(model, 0.5, previous=at_rest)
    assert len(moving.roots) == len(at_rest.roots)


# --------------------------------------------------------------------------
# the dense reference itself


def short_stiff_field_rotor() -> RotorModel:
    """A 3-station overhung rotor found by the split-field property test (hypothesis).

    Field 0 is 40 mm of a 73 mm shaft, field 1 40 mm of a 20 mm shaft; one
    support at the middle station.  Splitting field 0 at 10 % leaves a 4 mm
    field whose bending stiffness (~1e13 N/m) dwarfs everything else.
    """
    stations = (
        Station("s0", 0.0, 22.61825814693086, 0.34065623122434174, 0.0),
        Station("s1", 0.04002197265625, 0.2, 0.00031859505795070583, 0.0006371901159014117),
        Station("s2", 0.08002197265625, 0.2, 0.0001231334093611362, 0.0001386665505644957),
    )
    fields = (
        Field(0.04002197265625, 186110142455.958, 71580824021.52231, 0.004205098141088376,
              5.628626090648422e-07, 1.4071565226621054e-06, math.inf, -2.7465873112369303),
        Field(0.04, 276073481878.67865, 106182108414.8764, 0.0003141592653589793,
              3.141592653589793e-09, 7.853981633974483e-09, math.inf, -0.08768915925715899),
    )
    supports = (support("b0", 1, stiffness=1e6, cross_stiffness=39179.12640493746,
                        angular_stiffness=282.3832347938681, angular_cross_stiffness=-56.47664695877362),)
    return RotorModel(stations, fields, supports)


def test_dense_roots_do_not_change_when_a_short_stiff_field_is_split() -> None:
    model = short_stiff_field_rotor()
    speed = 51.02217475447936
    region = rr.clean_region(rr.all_roots(model, speed), 54.0)
    split = rr.split_field(model, 0, 0.1)
    assert rr.match_roots(dense_in(split, speed, region), dense_in(model, speed, region)) < RELATIVE


def test_transfer_roots_do_not_change_when_a_short_stiff_field_is_split() -> None:
    model = short_stiff_field_rotor()
    speed = 51.02217475447936
    region = rr.clean_region(rr.all_roots(model, speed), 54.0)
    expected = dense_in(model, speed, region)
    found = find_roots(rr.split_field(model, 0, 0.1), speed, region=region)
    assert found.complete
    assert rr.match_roots(found.values, expected) < 1e-10


# --------------------------------------------------------------------------
# random rotors that are hard for the search


@pytest.mark.parametrize("seed", [82, 197, 249, 287])
def test_search_is_complete_on_random_rotors_with_one_low_root(seed: int) -> None:
    model, speed, region = rr.seeded_case(seed)
    compare(model, speed, region)


@pytest.mark.parametrize("seed", [82, 197, 249, 287, 67, 68])
def test_hard_random_rotors_are_never_answered_wrongly(seed: int) -> None:
    model, speed, region = rr.seeded_case(seed)
    assert_incomplete_or_right(model, speed, region)


@pytest.mark.parametrize("seed", [124, 136])
def test_incomplete_sets_hold_only_genuine_roots(seed: int) -> None:
    """Near the top of the lumped spectrum Newton can settle in rounding noise (seed 124 once
    gave S = 13514 + 122607j, an unstable root that does not exist; seed 136 Re S = +18.3 for a
    neutral root): every value kept must be a dense root to 1e-6."""
    model, speed, region = rr.seeded_case(seed, reach="wide")
    found = find_roots(model, speed, region=region, max_rounds=3)
    expected = dense_in(model, speed, region)
    for value in found.values:
        assert np.min(np.abs(expected - value)) <= 1e-6 * abs(value), value


@pytest.mark.parametrize("seed", [2, 134])
def test_complete_sets_near_the_top_of_the_spectrum_are_accurate(seed: int) -> None:
    """A complete set near the top of the spectrum holds the dense roots to 1e-8 (seed 134 once
    held -1.053 + 102532.196j for -0.992 + 102533.150j, accepted where Newton stagnated)."""
    model, speed, region = rr.seeded_case(seed, reach="wide")
    compare(model, speed, region)


def false_certificate_rotor() -> tuple[RotorModel, float, SearchRegion]:
    """An 11-station rotor on one support found by the wide-region property test (hypothesis).

    At 2.84 rad/s its lightly damped root -0.000886 + 9018.77j is missed while
    -0.16927 + 9633.94j is listed twice (8e-5 apart); the count agrees, so the set
    is reported complete.
    """
    stations = (
        Station('s0', 0.0, 1.3210136802095016, 3.302534200523754e-05,
                2.523537809591835e-115),
        Station('s1', 0.04, 1.6457534780063199, 4.1143836950158e-05,
                3.618724152723012e-298),
        Station('s2', 0.08, 1.0624401202395644, 6.824106967954043e-05,
                0.000119401662916457),
        Station('s3', 0.3723140168031237, 3.817005654921221, 0.010759535403896266,
                0.014229260209845964),
        Station('s4', 0.5023140168031237, 0.2, 5.000000000034013e-06,
                4.965052696091913e-06),
        Station('s5', 0.5423140168031237, 9.62042581684335, 0.04071826376314529,
                0.004186152206025765),
        Station('s6', 0.8574948084278113, 26.81756675233608, 0.0016517377147807668,
                0.0008825909798929919),
        Station('s7', 1.08160763678356, 0.28240372476839887, 7.060093124012526e-06,
                1.5709228649e-313),
        Station('s8', 1.453816736655113, 31.784200024199585, 0.0051281846251850435,
                1.0256369250370087e-11),
        Station('s9', 1.5111568300737421, 22.538782581523332, 0.006360528058735343,
                0.0006797178291744179),
        Station('s10', 1.6887663750310833, 0.2000000000000001, 0.0008443118276378523,
                1.6886236552757045e-15),
    )
    fields = (
        Field(0.04, 127969570451.19296, 49219065558.15114, 0.00031415926554747485,
              7.85398164339926e-09, 4.4293304270086e-09, 0.6190529873753675, 1.6666364310744892),
        Field(0.04, 165165275960.65308, 63525106138.71272, 0.0025175993998947177,
              5.043864241205548e-07, 2.3226717131856095e-07, math.inf, -2.2143638552171185),
        Field(0.2923140168031237, 121649533360.32016, 46788282061.6616, 0.0018293143693027059,
              2.3994261119411693e-07, 2.662973394970181e-07, 0.7372966277584068, -3.14159259075794),
        Field(0.13, 100000000000.0, 38461538461.53846, 0.0016565646525352896,
              2.161180195230432e-07, 2.183770105342629e-07, math.inf, -3.141592653589793),
        Field(0.04, 187122830487.94232, 71970319418.43935, 0.0014296443843201873,
              9.143559117448353e-08, 1.626470464974804e-07, 0.6937372109014937, -3.141592653589793),
        Field(0.3151807916246876, 163071414607.24353, 62719774848.93982, 0.0028093127678554017,
              2.5335743555481436e-07, 6.280443629934947e-07, math.inf, 0.3503073830298087),
        Field(0.22411282835574875, 100012207031.25, 38466233473.55769, 0.001624919190198863,
              2.1011336174181225e-07, 8.404543779291176e-08, math.inf, 1.7379038594988505),
        Field(0.3722090998715529, 100000000000.0, 38461538461.53846, 0.0025287565599581233,
              5.088668745949872e-07, 2.975904624456876e-07, math.inf, 2.6134735164231944),
        Field(0.05734009341862917, 100000000000.0, 38461538461.53846, 0.004521352456453255,
              1.6267726508174738e-06, 6.507090603269896e-07, 0.5, -0.6283185307179585),
        Field(0.17760954495734121, 160400315966.94937, 61692429218.05745, 0.0015849151967784253,
              1.1331132127540926e-07, 1.9989512151653924e-07, 0.6695198236828923, -1.5707963267948966),
    )
    supports = (support('b0', 9, stiffness=1181331.5160886934, cross_stiffness=40099.38586915908,
                        damping=2607.0496625675114, cross_damping=-719.4101834314138,
                        angular_stiffness=118.13315160886934, angular_cross_stiffness=-12.251856245961003,
                        angular_damping=1.3e-322),)
    return RotorModel(stations, fields, supports), 2.842041811628224, SearchRegion(15370.531337297038, -15370.531337297038, 15370.531337297038)




def test_a_duplicated_root_does_not_stand_in_for_a_missing_one() -> None:
    model, speed, region = false_certificate_rotor()
    found = find_roots(model, speed, region=region)
    expected = dense_in(model, speed, region)
    assert not found.complete or rr.match_roots(found.values, expected) < 1e-5


@pytest.mark.parametrize("seed", [306, 323, 723])
def test_complete_sets_get_the_sign_of_every_real_part(seed: int) -> None:
    """Seed 306 once gave a complete set with the neutral roots 25955.83j and 59971.78j as
    0.278 + 25955.51j and 1.665 + 59966.56j (a false instability), seed 723 127095.39j as
    -0.963 + 127095.23j (false damping), seed 323 39810.01j as 0.054 + 39809.94j.  Reference:
    the dense formulation; every real part within 1e-6 |S|."""
    model, speed, region = rr.seeded_case(seed, reach="wide")
    found = find_roots(model, speed, region=region)
    expected = dense_in(model, speed, region)
    assert found.complete
    floor = rr.spectrum_floor(model, speed)
    assert rr.match_roots(found.values, expected, floor) < 1e-6
    for value in expected:
        nearest = found.values[np.argmin(np.abs(found.values - value))]
        assert abs(nearest.real - value.real) <= 1e-6 * abs(value), (value, nearest)


# --------------------------------------------------------------------------
# certification


@pytest.mark.parametrize("flat_ratio", [1.0, 0.9])
def test_a_thin_region_is_never_certified_wrongly(flat_ratio: float) -> None:
    model = flexible_rotor(stations=12, flat_ratio=flat_ratio, bearing_damping=0.0)
    region = SearchRegion(6000.0, -10.0, 10.0)
    found = find_roots(model, 0.0, region=region)
    expected = dense_in(model, 0.0, region)
    assert rr.boundary_distance(region, expected) >= 9.0  # every root 10 rad/s inside
    assert not found.complete or len(found.roots) == expected.size, (found.values, expected)


def test_iterates_next_to_each_other_are_not_taken_for_roots() -> None:
    """The split-field false certificate (``hard_cases.split_field_false_certificate``).

    Reference: the dense roots of the unsplit rotor (the split changes no root).
    Continued from the unsplit rotor's roots, the split rotor's set must be
    complete with the dense roots to 1e-8, as a fresh search is.
    """
    import hard_cases

    draw = hard_cases.split_field_false_certificate()
    model, speed, region = draw["case"]
    other = rr.split_field(model, draw["index"] % len(model.fields), draw["fraction"])
    expected = dense_in(model, speed, region)
    original = find_roots(model, speed, region=region)
    for found in (find_roots(other, speed, region=region, previous=original), find_roots(other, speed, region=region)):
        assert found.complete, found.warnings
        assert rr.match_roots(found.values, expected) < RELATIVE


def test_zeros_close_to_a_long_edge_are_counted() -> None:
    """The thin-region false certificate (``hard_cases.thin_region_aliased_zeros``).

    Reference: the dense roots in the region.  Two zeros 0.11 and 0.43 1/s
    from the long edges of a region 0.54 1/s wide turned the phase by 2 pi
    within the first step along each edge; the count was 0 and the empty set
    "complete".  Steps along the edges are now at most twice the short side.
    """
    import hard_cases

    model, speed, region = hard_cases.thin_region_aliased_zeros()
    expected = dense_in(model, speed, region)
    assert expected.size == 2 and np.max(expected.real) > 0
    found = find_roots(model, speed, region=region)
    assert found.complete and found.zero_count == 4
    assert rr.match_roots(found.values, expected) < RELATIVE


def test_a_deliberately_incomplete_search_is_reported() -> None:
    """No search rounds and no starting points: nothing is found, and the result says so."""
    model = flexible_rotor(stations=12)
    found = find_roots(model, 300.0, region=REGION, max_rounds=0, dense_fallback=False)
    full = find_roots(model, 300.0, region=REGION)
    assert full.complete and len(full.roots) >= 2
    assert found.complete is False
    assert found.roots == ()
    assert found.zero_count == full.zero_count
    text = " ".join(found.warnings)
    assert f"found 0 zeros but the argument principle counts {full.zero_count}" in text
    assert "rpm" in text  # the speed is named


def test_a_search_missing_some_roots_is_reported() -> None:
    """Starting from part of the roots and no further rounds: the shortfall is counted."""
    model = flexible_rotor(stations=12)
    full = find_roots(model, 300.0, region=REGION)
    part = RootSet(full.speed, full.roots[:1], full.region, full.method)
    found = find_roots(model, 300.0, region=REGION, previous=part, max_rounds=0, dense_fallback=False)
    assert found.complete is False
    assert 0 < len(found.roots) < len(full.roots)
    assert any("argument principle counts" in w for w in found.warnings)


def test_a_region_cut_through_a_root_is_not_certified() -> None:
    """A root exactly on the boundary: incomplete, or complete and consistent with where the root is.

    The boundary is put at the imaginary part of a transfer-matrix root, so
    which side the root is on is a question of the last bit: the dense value
    of this one lies 3e-13 rad/s (6e-16 relative) above.  A complete result
    is acceptable only if every root strictly inside (by more than 1e-9 of
    the region's size) is found, and every root found is a dense root and
    no farther outside than that (the boundary root itself may come out on
    either side by an ulp: it did, 1.1e-13 above, in session 3).
    """
    model = flexible_rotor(stations=12)
    roots = find_roots(model, 0.0, region=REGION).values
    target = roots[np.argmax(roots.imag > 100.0)]
    region = SearchRegion(max_imag=float(target.imag), min_real=-2500.0, max_real=2500.0)
    found = find_roots(model, 0.0, region=region)
    if found.complete:
        margin = 1e-9 * region.size
        dense = dense_in(model, 0.0, SearchRegion(region.max_imag + margin, region.min_real, region.max_real))
        inside = dense[dense.imag < region.max_imag - margin]
        for value in inside:
            assert np.min(np.abs(found.values - value)) < 1e-6 * abs(value), (value, found.values)
        for value in found.values:
            assert np.min(np.abs(dense - value)) < 1e-6 * abs(value), (value, dense)
            assert value.imag <= region.max_imag + margin
    else:
        assert found.warnings
