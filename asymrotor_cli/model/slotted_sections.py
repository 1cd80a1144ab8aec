"""Circular sections with rectangular slots cut from the surface: keyways and two-pole slotted bodies.

A slot is the part of the circle of radius ``R`` that lies beyond a chord at
distance ``c = R - depth`` from the centre, within ``width / 2`` of the
slot's centre line: in the slot's own axes (``u`` along its centre line,
outwards, ``v`` across it) the region ``{u >= c, |v| <= w/2, u^2 + v^2 <= R^2}``.
Its area and moments have closed forms (integrating strips across the slot):

* ``A_s  = int_{-a}^{a} (sqrt(R^2 - v^2) - c) dv``
* ``Q_u  = int int u = a (R^2 - c^2) - a^3 / 3``
* ``I_uu = int int u^2 = int_{-a}^{a} ((R^2 - v^2)^(3/2) - c^3) / 3 dv``
* ``I_vv = int int v^2 = int_{-a}^{a} v^2 (sqrt(R^2 - v^2) - c) dv``

with ``a = w / 2`` and the antiderivatives of ``sqrt(R^2 - v^2)``,
``(R^2 - v^2)^(3/2)`` and ``v^2 sqrt(R^2 - v^2)``.  Each slot is turned to its
angle, subtracted from the (possibly bored) circle, and the second moments are
taken about the centroid of what remains (one keyway moves it off the axis),
whose principal axes and values follow from the 2x2 tensor.  Principal axis 1
is the axis of the smaller second moment, as for the flats
(:mod:`asymrotor_cli.model.sections`): for one or two keyways it runs along
the keyway's centre line; for a two-pole body it is the interpolar axis,
through the middle of the winding zones.

The shear coefficient is Cowper's value for the solid (or hollow) circle: an
approximation of the kind the flats use (the slots remove little of the
material that carries shear).  The centroid's offset of a single keyway is
not modelled as an unbalance.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from asymrotor_cli.model.sections import (
    SectionProperties,
    cowper_hollow_circle,
    cowper_solid_circle,
)

__all__ = [
    "Slot",
    "SlottedSection",
    "slot_integrals",
    "circle_with_slots",
    "keyway_slots",
    "two_pole_slots",
]


@dataclass(frozen=True)
class Slot:
    """A rectangular slot cut radially from the surface of a circle.

    Parameters
    ----------
    angle : float
        Angle of the slot's centre line from the section's reference axis 1 [rad].
    width : float
        Width across the slot [m].
    depth : float
        Depth from the surface along the centre line [m].
    """

    angle: float
    width: float
    depth: float


@dataclass(frozen=True)
class SlottedSection:
    """Properties of a slotted section: its principal values and where its principal axis 1 lies.

    Parameters
    ----------
    properties : SectionProperties
        Area, principal second moments about the centroid (``second_moment_1 <=
        second_moment_2``) and shear coefficient.
    principal_angle : float
        Angle from the reference axis 1 to principal axis 1, in (-pi/2, pi/2] [rad].
    centroid : tuple of float
        Offset of the centroid from the circle's centre, along the reference axes [m].
    """

    properties: SectionProperties
    principal_angle: float
    centroid: tuple[float, float]


def _primitive_sqrt(v: float, r: float) -> float:
    """Antiderivative of ``sqrt(r^2 - v^2)``."""
    return 0.5 * (v * math.sqrt(max(r * r - v * v, 0.0)) + r * r * math.asin(max(-1.0, min(1.0, v / r))))


def _primitive_cube(v: float, r: float) -> float:
    """Antiderivative of ``(r^2 - v^2)^(3/2)``."""
    root = math.sqrt(max(r * r - v * v, 0.0))
    return v * (5.0 * r * r - 2.0 * v * v) * root / 8.0 + 3.0 * r**4 / 8.0 * math.asin(max(-1.0, min(1.0, v / r)))


def _primitive_square_sqrt(v: float, r: float) -> float:
    """Antiderivative of ``v^2 sqrt(r^2 - v^2)``."""
    root = math.sqrt(max(r * r - v * v, 0.0))
    return v * (2.0 * v * v - r * r) * root / 8.0 + r**4 / 8.0 * math.asin(max(-1.0, min(1.0, v / r)))


def slot_integrals(radius: float, width: float, depth: float) -> tuple[float, float, float, float]:
    """``(A_s, Q_u, I_uu, I_vv)`` of one slot in its own axes (see the module docstring) [SI].

    Raises
    ------
    ValueError
        If the slot is not a proper slot of the circle: width or depth not
        positive, deeper than the radius, or so wide that its bottom corners
        lie outside the circle.
    """
    if not (width > 0 and depth > 0):
        raise ValueError(f"a slot needs a positive width and depth, got width {width!r} m, depth {depth!r} m")
    bottom = radius - depth
    half = width / 2.0
    if bottom < 0:
        raise ValueError(f"a slot of depth {depth:.6g} m is deeper than the radius {radius:.6g} m")
    if half * half + bottom * bottom >= radius * radius:
        raise ValueError(
            f"a slot {width:.6g} m wide and {depth:.6g} m deep has its bottom corners outside the circle of "
            f"diameter {2 * radius:.6g} m"
        )
    area = _primitive_sqrt(half, radius) - _primitive_sqrt(-half, radius) - width * bottom
    first = half * (radius * radius - bottom * bottom) - half**3 / 3.0
    along = (_primitive_cube(half, radius) - _primitive_cube(-half, radius) - width * bottom**3) / 3.0
    across = (_primitive_square_sqrt(half, radius) - _primitive_square_sqrt(-half, radius)
              - bottom * 2.0 * half**3 / 3.0)
    return area, first, along, across


def keyway_slots(width: float, depth: float, count: int = 1) -> tuple[Slot, ...]:
    """One keyway along reference axis 1, or two opposite ones (``count`` 1 or 2)."""
    if count not in (1, 2):
        raise ValueError(f"a shaft has 1 or 2 keyways here, got {count!r}")
    return tuple(Slot(k * math.pi, width, depth) for k in range(count))


def two_pole_slots(width: float, depth: float, slots_per_zone: int, pitch: float) -> tuple[Slot, ...]:
    """The slots of a two-pole body: two winding zones of ``slots_per_zone`` slots at ``pitch`` [rad],
    centred on reference axis 1 (the interpolar axis) at 0 and pi; the pole faces around axis 2 unslotted."""
    if slots_per_zone < 1:
        raise ValueError(f"a winding zone needs at least one slot, got {slots_per_zone!r}")
    offsets = [(k - (slots_per_zone - 1) / 2.0) * pitch for k in range(slots_per_zone)]
    return tuple(Slot(centre + offset, width, depth) for centre in (0.0, math.pi) for offset in offsets)


def _half_angle(slot: Slot, radius: float) -> float:
    """Angular half-extent of a slot about its centre line [rad]: at its bottom corners, where it is widest.

    A slot's walls run parallel to its centre line, so every point of it lies
    within ``atan((w/2) / c)`` of the centre line, ``c = R - depth``.
    """
    return math.atan2(slot.width / 2.0, radius - slot.depth)


def _check_apart(slots: Sequence[Slot], radius: float) -> None:
    """Refuse slots whose angular extents overlap (the extents are exact bounds: apart, they cannot touch)."""
    ordered = sorted(slots, key=lambda s: s.angle % (2 * math.pi))
    for k, slot in enumerate(ordered):
        following = ordered[(k + 1) % len(ordered)]
        if following is slot:
            continue
        gap = (following.angle - slot.angle) % (2 * math.pi) or 2 * math.pi
        if _half_angle(slot, radius) + _half_angle(following, radius) >= gap:
            raise ValueError(f"slots at {math.degrees(slot.angle):.6g} deg and {math.degrees(following.angle):.6g} "
                             "deg overlap: spread them further apart or make them narrower")


def circle_with_slots(diameter: float, slots: Sequence[Slot], poisson_ratio: float,
                      inner_diameter: float = 0.0) -> SlottedSection:
    """Exact properties of a circle (bored or not) with radial rectangular slots cut from its surface.

    Parameters
    ----------
    diameter : float
        Outer diameter D [m].
    slots : sequence of Slot
        The slots; they must not overlap nor reach the bore.
    poisson_ratio : float
        Poisson's ratio, for the shear coefficient [-].
    inner_diameter : float
        Bore diameter, 0 for a solid shaft [m].

    Returns
    -------
    SlottedSection
    """
    if not (math.isfinite(diameter) and diameter > 0):
        raise ValueError(f"diameter must be a positive length, got {diameter!r} m")
    if not (0 <= inner_diameter < diameter):
        raise ValueError(f"inner_diameter must be at least 0 and below the diameter, got {inner_diameter!r} m")
    radius, bore = diameter / 2.0, inner_diameter / 2.0
    if not slots:
        raise ValueError("a slotted section needs at least one slot")
    _check_apart(slots, radius)
    area = math.pi * (radius**2 - bore**2)
    first = np.zeros(2)
    tensor = np.eye(2) * math.pi * (radius**4 - bore**4) / 4.0
    for slot in slots:
        if radius - slot.depth <= bore:
            raise ValueError(f"a slot {slot.depth:.6g} m deep reaches the bore of diameter {inner_diameter:.6g} m")
        a_s, q_u, i_uu, i_vv = slot_integrals(radius, slot.width, slot.depth)
        c, s = math.cos(slot.angle), math.sin(slot.angle)
        area -= a_s
        first -= q_u * np.array([c, s])
        tensor -= np.array([[i_uu * c * c + i_vv * s * s, (i_uu - i_vv) * c * s],
                            [(i_uu - i_vv) * c * s, i_uu * s * s + i_vv * c * c]])
    centroid = first / area
    tensor = tensor - area * np.outer(centroid, centroid)
    # principal axes: axis 2 (the larger moment) at 0.5 atan2(2 Jxy, Jxx - Jyy); axis 1 normal to it
    major = 0.5 * math.atan2(2.0 * tensor[0, 1], tensor[0, 0] - tensor[1, 1])
    angle = major + math.pi / 2.0
    angle = math.atan2(math.sin(angle), math.cos(angle))
    if angle <= -math.pi / 2.0:
        angle += math.pi
    elif angle > math.pi / 2.0:
        angle -= math.pi
    mean = 0.5 * (tensor[0, 0] + tensor[1, 1])
    half_difference = math.hypot(0.5 * (tensor[0, 0] - tensor[1, 1]), tensor[0, 1])
    kappa = cowper_hollow_circle(bore / radius, poisson_ratio) if bore > 0 else cowper_solid_circle(poisson_ratio)
    properties = SectionProperties(float(area), float(mean - half_difference), float(mean + half_difference), kappa)
    return SlottedSection(properties, angle, (float(centroid[0]), float(centroid[1])))
