"""Keyways, two-pole slotted bodies and bored flats: exact section properties against numerical integration.

The closed forms (asymrotor_cli/model/slotted_sections.py, sections.circle_with_flats with a bore) are
checked against scipy's dblquad over each region (the disk in Cartesian strips, each slot in its own
turned axes), to 1e-10, as the flats are in tests/test_geometry.py; and as rotor-file shapes.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import dblquad
from typer.testing import CliRunner

from asymrotor_cli.cli import app
from asymrotor_cli.model.sections import circle_with_flats, solid_circle
from asymrotor_cli.model.slotted_sections import (
    Slot,
    circle_with_slots,
    keyway_slots,
    slot_integrals,
    two_pole_slots,
)

NU = 0.3
#: dblquad reaches 1e-13 on these smooth regions but warns near the slots' corners; the asserts judge it
pytestmark = pytest.mark.filterwarnings("ignore::scipy.integrate.IntegrationWarning")


def _quad(integrand, a, b, low, high) -> float:
    return dblquad(integrand, a, b, low, high, epsabs=0.0, epsrel=1e-13)[0]


def disk_moments(radius: float) -> np.ndarray:
    """(A, Qx, Qy, Jxx, Jxy, Jyy) of a disk by strips."""
    chord = lambda x: math.sqrt(max(radius * radius - x * x, 0.0))  # noqa: E731
    functions = (lambda y, x: 1.0, lambda y, x: x, lambda y, x: y, lambda y, x: x * x, lambda y, x: x * y,
                 lambda y, x: y * y)
    return np.array([_quad(f, -radius, radius, lambda x: -chord(x), chord) for f in functions])


def slot_moments(radius: float, slot: Slot) -> np.ndarray:
    """The same moments of one slot, integrated in its own axes (u outwards, v across) turned to its angle."""
    c, s = math.cos(slot.angle), math.sin(slot.angle)
    bottom, half = radius - slot.depth, slot.width / 2

    def at(f):
        return _quad(lambda u, v: f(u * c - v * s, u * s + v * c), -half, half, lambda v: bottom,
                     lambda v: math.sqrt(radius * radius - v * v))

    return np.array([at(lambda x, y: 1.0), at(lambda x, y: x), at(lambda x, y: y), at(lambda x, y: x * x),
                     at(lambda x, y: x * y), at(lambda x, y: y * y)])


def integrated(diameter: float, slots, inner: float = 0.0) -> tuple[float, float, float, np.ndarray]:
    """Area, principal second moments (small, large) and centroid of the slotted (bored) circle, by quadrature."""
    total = disk_moments(diameter / 2)
    if inner > 0:
        total = total - disk_moments(inner / 2)
    for slot in slots:
        total = total - slot_moments(diameter / 2, slot)
    area, qx, qy, jxx, jxy, jyy = total
    g = np.array([qx, qy]) / area
    tensor = np.array([[jxx, jxy], [jxy, jyy]]) - area * np.outer(g, g)
    small, large = np.linalg.eigvalsh(tensor)
    return area, small, large, g


@pytest.mark.parametrize("width, depth", [(0.014, 0.0055), (0.02, 0.01), (0.03, 0.004), (0.001, 0.0005)])
def test_slot_integrals_are_the_quadrature(width, depth):
    radius = 0.05
    area, first, along, across = slot_integrals(radius, width, depth)
    expected = slot_moments(radius, Slot(0.0, width, depth))
    assert area == pytest.approx(expected[0], rel=1e-12)
    assert first == pytest.approx(expected[1], rel=1e-12)
    assert along == pytest.approx(expected[3], rel=1e-12)
    assert across == pytest.approx(expected[5], rel=1e-9)  # a thin slot's v^2 moment cancels: 2e-11 measured


@pytest.mark.parametrize(
    "diameter, slots, inner",
    [
        (0.1, keyway_slots(0.014, 0.0055, 1), 0.0),  # one keyway: the centroid moves off the axis
        (0.1, keyway_slots(0.014, 0.0055, 2), 0.0),
        (0.06, keyway_slots(0.016, 0.006, 2), 0.02),  # bored
        (1.0, two_pole_slots(0.04, 0.15, 8, math.radians(7.5)), 0.0),  # a two-pole generator body
        (0.06, two_pole_slots(0.004, 0.01, 4, math.radians(12.0)), 0.01),
        (0.1, (Slot(0.3, 0.01, 0.01), Slot(2.0, 0.02, 0.005)), 0.0),  # no symmetry: turned principal axes
    ],
    ids=["one-keyway", "two-keyways", "bored-keyways", "generator", "bored-slotted", "asymmetric"],
)
def test_slotted_circles_are_the_quadrature(diameter, slots, inner):
    section = circle_with_slots(diameter, slots, NU, inner)
    area, small, large, centroid = integrated(diameter, slots, inner)
    props = section.properties
    assert props.area == pytest.approx(area, rel=1e-10)
    assert props.second_moment_1 == pytest.approx(small, rel=1e-10)
    assert props.second_moment_2 == pytest.approx(large, rel=1e-10)
    assert np.allclose(section.centroid, centroid, atol=1e-12 * diameter)
    assert props.second_moment_1 < props.second_moment_2


def test_principal_axis_1_runs_along_keyways_and_between_the_poles():
    """Keyways at 0 (and 180 deg) and the winding zones centred on 0 and 180 deg: axis 1 at angle 0; a
    keyway turned by 30 deg turns axis 1 by 30 deg."""
    assert circle_with_slots(0.1, keyway_slots(0.014, 0.0055, 1), NU).principal_angle == pytest.approx(0, abs=1e-12)
    assert circle_with_slots(1.0, two_pole_slots(0.04, 0.15, 8, 0.13), NU).principal_angle == pytest.approx(
        0, abs=1e-12)
    turned = circle_with_slots(0.1, (Slot(math.radians(30), 0.014, 0.0055),), NU)
    assert turned.principal_angle == pytest.approx(math.radians(30), rel=1e-12)


def test_a_vanishing_keyway_leaves_the_solid_circle():
    section = circle_with_slots(0.1, keyway_slots(1e-6, 1e-7, 2), NU).properties
    circle = solid_circle(0.1, NU)
    assert section.area == pytest.approx(circle.area, rel=1e-10)
    assert section.second_moment_2 == pytest.approx(circle.second_moment_2, rel=1e-10)


def test_overlapping_slots_and_slots_into_the_bore_are_refused():
    with pytest.raises(ValueError, match="overlap"):
        circle_with_slots(0.06, two_pole_slots(0.03, 0.01, 4, math.radians(12.0)), NU)
    with pytest.raises(ValueError, match="bore"):
        circle_with_slots(0.06, keyway_slots(0.01, 0.02, 1), NU, 0.03)
    with pytest.raises(ValueError, match="corners"):
        slot_integrals(0.05, 0.099, 0.0001)
    with pytest.raises(ValueError, match="two separate pieces"):
        circle_with_flats(0.0572, 0.0448, NU, 0.05)


def test_slots_apart_are_accepted_even_when_close():
    """The overlap test is the slots' exact angular extent atan((w/2) / (R - depth)): slots 60 deg apart
    whose extents (2 x 27.7 deg) leave a gap are accepted (a chord test at sin(30 deg) refused them);
    opposite keyways never overlap, however wide."""
    radius, bottom, half = 0.05, 0.04, 0.021
    slots = (Slot(0.0, 2 * half, radius - bottom), Slot(math.radians(60), 2 * half, radius - bottom))
    assert 2 * math.degrees(math.atan2(half, bottom)) < 60
    section = circle_with_slots(2 * radius, slots, NU)
    area, small, large, _ = integrated(2 * radius, slots)
    assert section.properties.area == pytest.approx(area, rel=1e-10)
    circle_with_slots(0.1, keyway_slots(0.09, 0.03, 2), NU)  # c = 0.02 < w/2: still apart


@pytest.mark.parametrize("major, across, inner", [(0.0572, 0.0448, 0.02), (0.0572, 0.0448, 0.0447),
                                                  (0.1, 0.05, 0.001)])
def test_bored_flats_are_the_quadrature(major, across, inner):
    """Flats with a bore (narrower than the distance across the flats, which a wider one would cut open)."""
    section = circle_with_flats(major, across, NU, inner)
    outer, bore, half = major / 2, inner / 2, across / 2

    def integrate(f):
        total = 0.0
        for radius, sign in ((outer, 1.0), (bore, -1.0)):
            limit = min(half, radius)
            chord = lambda x, r=radius: math.sqrt(max(r * r - x * x, 0.0))  # noqa: E731
            total += sign * _quad(f, -limit, limit, lambda x, c=chord: -c(x), chord)
        return total

    assert section.area == pytest.approx(integrate(lambda y, x: 1.0), rel=1e-10)
    assert section.second_moment_1 == pytest.approx(integrate(lambda y, x: x * x), rel=1e-10)
    assert section.second_moment_2 == pytest.approx(integrate(lambda y, x: y * y), rel=1e-10)


ROTOR = """\
name: shapes
include_shaft_mass: true
materials:
  steel: {{elastic_modulus: 200 GPa, poisson_ratio: 0.3, density: 7850 kg/m^3}}
stations:
  - {{name: left, z: 0 m}}
  - {{name: middle, z: 0.5 m, mass: 20 kg}}
  - {{name: right, z: 1 m}}
sections:
  - {{name: keyed, from: left, to: middle, material: steel,
     shape: {{type: keyway, diameter: 6 cm, width: 1.6 cm, depth: 0.6 cm, count: 2}}}}
  - {{name: body, from: middle, to: right, material: steel,
     shape: {{type: slotted, diameter: 6 cm, slot_width: {width}, slot_depth: 1 cm, slots_per_zone: 4,
             slot_pitch: 12 deg, inner_diameter: 1 cm}}}}
supports:
  - {{name: b1, station: left, stiffness: 1e8 N/m}}
  - {{name: b2, station: right, stiffness: 1e8 N/m}}
"""


def test_rotor_file_shapes(tmp_path):
    """The keyway and slotted shapes in a rotor file give the fields these properties; overlapping slots are
    refused with the file, line and field path."""
    import json

    path = tmp_path / "shapes.yaml"
    path.write_text(ROTOR.format(width="0.4 cm"))
    done = CliRunner().invoke(app, ["model", str(path), "--json"])
    assert done.exit_code == 0, done.stderr
    fields = json.loads(done.stdout)["fields"]
    keyed = circle_with_slots(0.06, keyway_slots(0.016, 0.006, 2), NU).properties
    body = circle_with_slots(0.06, two_pole_slots(0.004, 0.01, 4, math.radians(12)), NU, 0.01).properties
    assert fields[0]["I_xi_m4"] == pytest.approx(keyed.second_moment_1, rel=1e-12)
    assert fields[0]["I_eta_m4"] == pytest.approx(keyed.second_moment_2, rel=1e-12)
    assert fields[-1]["I_xi_m4"] == pytest.approx(body.second_moment_1, rel=1e-12)
    assert fields[-1]["area_m2"] == pytest.approx(body.area, rel=1e-12)
    path.write_text(ROTOR.format(width="3 cm"))
    bad = CliRunner().invoke(app, ["model", str(path)])
    assert bad.exit_code == 2
    assert f"{path}:" in bad.stderr and "sections[1].shape.slot_width" in bad.stderr and "overlap" in bad.stderr
