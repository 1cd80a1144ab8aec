"""Rotor models built directly in Python for the physics tests (no YAML)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from asymrotor_cli.model.rotor import (
    Field,
    RotorModel,
    Station,
    Support,
    SupportCoefficients,
)

STEEL_E = 2.0e11  # Pa
STEEL_G = STEEL_E / (2 * 1.3)  # Pa
STEEL_RHO = 7850.0  # kg/m^3


def support(name: str, station: int, **coefficients: float) -> Support:
    """A constant-coefficient support."""
    return Support(name, station, (), (SupportCoefficients(**coefficients),))


def jeffcott(
    mass: float = 5.0,
    span: float = 0.6,
    second_moments: tuple[float, float] = (7.85e-9, 1.15e-8),
    bearing_stiffness: float = 1e12,
    disk_damping: float = 0.0,
) -> tuple[RotorModel, float, float]:
    """Asymmetric Jeffcott rotor: a point mass at mid-span of a massless shaft.

    Returns the model and the two principal stiffnesses at the mass [N/m]:
    ``1 / (1/(2 kb) + L^3 / (48 E I))`` (Euler-Bernoulli, shear off).
    """
    i1, i2 = second_moments
    half = Field(span / 2, STEEL_E, STEEL_G, 3e-4, i1, i2, math.inf)
    stations = (
        Station("left", 0.0, 0.0, 0.0, 0.0),
        Station("disk", span / 2, mass, 0.0, 0.0),
        Station("right", span, 0.0, 0.0, 0.0),
    )
    supports = [support("b1", 0, stiffness=bearing_stiffness), support("b2", 2, stiffness=bearing_stiffness)]
    if disk_damping:
        supports.append(support("dashpot", 1, damping=disk_damping))
    k1, k2 = (1.0 / (1.0 / (2 * bearing_stiffness) + span**3 / (48 * STEEL_E * i)) for i in (i1, i2))
    return RotorModel(stations, (half, half), tuple(supports)), k1, k2


def flexible_rotor(
    stations: int = 20,
    length: float = 1.0,
    diameter: float = 0.05,
    flat_ratio: float = 0.85,
    angles: tuple[float, ...] | None = None,
    bearing_stiffness: float = 5e7,
    bearing_damping: float = 2e3,
    cross_stiffness: float = 0.0,
    disks: tuple[tuple[float, float], ...] = ((0.5, 10.0),),
    shear: bool = True,
) -> RotorModel:
    """A uniform shaft with one weakened (asymmetric) middle part, disks and two bearings.

    The shaft's mass is lumped half to each end of every field; each disk
    (position as a fraction of length, mass) sits on the nearest station with
    the inertia of a 0.2 m diameter thin disk.
    """
    area = math.pi * diameter**2 / 4
    inertia = math.pi * diameter**4 / 64
    z = np.linspace(0.0, length, stations)
    l = z[1] - z[0]
    masses = np.full(stations, STEEL_RHO * area * l)
    masses[[0, -1]] /= 2
    jt = np.full(stations, 1e-7)
    jp = np.zeros(stations)
    for position, mass in disks:
        i = int(round(position * (stations - 1)))
        masses[i] += mass
        jt[i] += mass * 0.1**2 / 4
        jp[i] += mass * 0.1**2 / 2
    station_list = tuple(
        Station(f"s{i}", float(z[i]), float(masses[i]), float(jt[i]), float(jp[i])) for i in range(stations)
    )
    fields = []
    for i in range(stations - 1):
        middle = 0.3 <= (z[i] + l / 2) / length <= 0.7
        ratio = flat_ratio if middle else 1.0
        angle = 0.0 if angles is None else angles[i]
        fields.append(
            Field(l, STEEL_E, STEEL_G, area, inertia * ratio, inertia, 0.9 if shear else math.inf, angle)
        )
    ib, jb = int(round(0.1 * (stations - 1))), int(round(0.9 * (stations - 1)))
    supports = (
        support("b1", ib, stiffness=bearing_stiffness, damping=bearing_damping, cross_stiffness=cross_stiffness),
        support("b2", jb, stiffness=bearing_stiffness, damping=bearing_damping, cross_stiffness=cross_stiffness),
    )
    return RotorModel(station_list, tuple(fields), supports)


def pretend_incomplete(monkeypatch, warning: str, where=None) -> None:
    """Make every root search (or those at speeds where ``where(speed)`` is true) report itself incomplete.

    Both entry points of the root search are patched (single speeds and the
    batched speed series the analyses use), so no test can slip past one.
    The roots found are left as they are: only the certificate is withdrawn.
    """
    from asymrotor_cli.solvers import root_sets, roots

    real, real_series = roots.find_roots, roots.find_roots_series

    def mark(found):
        if where is not None and not where(found.speed):
            return found
        return root_sets.RootSet(found.speed, found.roots, found.region, found.method, False, found.zero_count, (warning,))

    monkeypatch.setattr(roots, "find_roots", lambda *a, **k: mark(real(*a, **k)))
    monkeypatch.setattr(roots, "find_roots_series", lambda *a, **k: tuple(mark(f) for f in real_series(*a, **k)))


def turned_flats_rotor(ratio: float) -> RotorModel:
    """21 stations; flats of stiffness ratio ``ratio`` at 20-45 % (axes at 0) and 55-80 % (axes at 90 deg)."""
    base = flexible_rotor(stations=21, bearing_damping=2000.0)
    fields = []
    for i, f in enumerate(base.fields):
        middle = 0.5 * (base.stations[i].axial_position + base.stations[i + 1].axial_position)
        weak = f.second_moment_eta * ratio
        if 0.2 <= middle <= 0.45:
            f = dataclasses.replace(f, second_moment_xi=weak, principal_angle=0.0)
        elif 0.55 <= middle <= 0.8:
            f = dataclasses.replace(f, second_moment_xi=weak, principal_angle=math.pi / 2)
        else:
            f = dataclasses.replace(f, second_moment_xi=f.second_moment_eta)
        fields.append(f)
    return dataclasses.replace(base, fields=tuple(fields))


def assert_refused(result, *fragments: str) -> str:
    """A CLI result refused before any work: exit 2, one ``asymrotor: error:`` line holding the fragments.

    Nothing on stdout and no traceback; returns the line.
    """
    assert result.exit_code == 2, (result.exit_code, result.stdout, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("asymrotor: error:"), result.stderr
    assert "Traceback" not in result.stderr and result.stdout == ""
    for fragment in fragments:
        assert fragment in lines[0], lines[0]
    return lines[0]
