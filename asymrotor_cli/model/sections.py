"""Cross-section properties of shaft sections: area, principal second moments, shear coefficient.

Three shapes are supported, all in SI units:

* :func:`solid_circle` - a full circle;
* :func:`hollow_circle` - a circular tube;
* :func:`circle_with_flats` - a circle of diameter D with two parallel flats a
  distance h apart (the asymmetric section of Smalley, Tessarzik and Badgley).

Conventions
-----------
Principal axis 1 is the axis of the smaller second moment; for the flattened
circle it is normal to the flats.  ``second_moment_1`` is the integral of
``x1**2 dA`` and therefore governs bending deflection *along* axis 1 (it is the
model's ``Field.second_moment_xi`` when the principal angle is zero);
``second_moment_2`` is the integral of ``x2**2 dA``.

Shear coefficients follow G. R. Cowper, "The shear coefficient in Timoshenko's
beam theory", Journal of Applied Mechanics 33 (1966) 335-340, Table 1:

* solid circle: ``kappa = 6 (1 + nu) / (7 + 6 nu)``;
* hollow circle, ``m = inner / outer``:
  ``kappa = 6 (1 + nu) (1 + m^2)^2 / ((7 + 6 nu) (1 + m^2)^2 + (20 + 12 nu) m^2)``.

Cowper gives no value for the flattened circle; :func:`circle_with_flats` uses
the solid-circle value.  That is an approximation, and an adequate one: for the
slender shafts this tool is meant for, shear deformation contributes a
deflection of relative size ``Phi = 12 E I / (kappa G A l^2)``, a few percent at
most, so an error of a few percent in ``kappa`` (the flats remove little of the
material that carries shear) changes the deflection by a part in a thousand or
less.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = [
    "SectionProperties",
    "solid_circle",
    "hollow_circle",
    "circle_with_flats",
    "cowper_solid_circle",
    "cowper_hollow_circle",
]


@dataclass(frozen=True)
class SectionProperties:
    """Geometric properties of a shaft cross-section.

    Parameters
    ----------
    area : float
        Cross-section area A [m^2].
    second_moment_1 : float
        Second moment of area about the centroid, integral of ``x1**2 dA``;
        governs bending deflection along principal axis 1 [m^4].
    second_moment_2 : float
        Integral of ``x2**2 dA``; governs deflection along principal axis 2 [m^4].
    shear_coefficient : float
        Timoshenko shear coefficient kappa [-]; shear stiffness is ``kappa G A``.
    """

    area: float
    second_moment_1: float
    second_moment_2: float
    shear_coefficient: float

    @property
    def polar_moment(self) -> float:
        """Polar second moment ``second_moment_1 + second_moment_2`` [m^4]."""
        return self.second_moment_1 + self.second_moment_2


def _as_float(name: str, value: float) -> float:
    """``value`` as a float, or ValueError naming the argument if it is not a finite number."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {value!r}") from None
    if isinstance(value, bool) or not math.isfinite(number):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    return number


def _positive(name: str, value: float) -> float:
    """``value`` as a float; ValueError unless it is finite and greater than zero [m]."""
    number = _as_float(name, value)
    if number <= 0.0:
        raise ValueError(f"{name} must be a length greater than zero, got {value!r}")
    return number


def _poisson_ratio(value: float) -> float:
    """``value`` as a float; ValueError unless -1 < value < 0.5 (isotropic solids)."""
    number = _as_float("poisson_ratio", value)
    if not -1.0 < number < 0.5:
        raise ValueError(f"poisson_ratio must lie strictly between -1 and 0.5, got {value!r}")
    return number


def cowper_solid_circle(poisson_ratio: float) -> float:
    """Cowper's shear coefficient of a solid circle.

    Parameters
    ----------
    poisson_ratio : float
        Poisson's ratio nu [-].

    Returns
    -------
    float
        ``6 (1 + nu) / (7 + 6 nu)`` [-] (Cowper 1966, Table 1).
    """
    nu = _poisson_ratio(poisson_ratio)
    return 6.0 * (1.0 + nu) / (7.0 + 6.0 * nu)


def cowper_hollow_circle(diameter_ratio: float, poisson_ratio: float) -> float:
    """Cowper's shear coefficient of a hollow circle.

    Parameters
    ----------
    diameter_ratio : float
        Inner over outer diameter m, ``0 <= m < 1`` [-].
    poisson_ratio : float
        Poisson's ratio nu [-].

    Returns
    -------
    float
        ``6 (1 + nu) (1 + m^2)^2 / ((7 + 6 nu)(1 + m^2)^2 + (20 + 12 nu) m^2)``
        [-] (Cowper 1966, Table 1); equals :func:`cowper_solid_circle` at m = 0.
    """
    nu = _poisson_ratio(poisson_ratio)
    ratio = _as_float("diameter_ratio", diameter_ratio)
    if not 0.0 <= ratio < 1.0:
        raise ValueError(f"inner/outer diameter ratio must lie in [0, 1), got {diameter_ratio!r}")
    m2 = ratio**2
    square = (1.0 + m2) ** 2
    return 6.0 * (1.0 + nu) * square / ((7.0 + 6.0 * nu) * square + (20.0 + 12.0 * nu) * m2)


def solid_circle(diameter: float, poisson_ratio: float) -> SectionProperties:
    """Section properties of a solid circle.

    Parameters
    ----------
    diameter : float
        Diameter D [m].
    poisson_ratio : float
        Poisson's ratio of the material [-], for the shear coefficient.

    Returns
    -------
    SectionProperties
        ``A = pi D^2 / 4``, ``I_1 = I_2 = pi D^4 / 64``, Cowper's kappa.
    """
    diameter = _positive("diameter", diameter)
    second_moment = math.pi * diameter**4 / 64.0
    return SectionProperties(
        area=math.pi * diameter**2 / 4.0,
        second_moment_1=second_moment,
        second_moment_2=second_moment,
        shear_coefficient=cowper_solid_circle(poisson_ratio),
    )


def hollow_circle(
    outer_diameter: float, inner_diameter: float, poisson_ratio: float
) -> SectionProperties:
    """Section properties of a circular tube.

    Parameters
    ----------
    outer_diameter : float
        Outer diameter D [m].
    inner_diameter : float
        Inner diameter d, ``0 <= d < D`` [m]; zero gives the solid circle.
    poisson_ratio : float
        Poisson's ratio of the material [-], for the shear coefficient.

    Returns
    -------
    SectionProperties
        ``A = pi (D^2 - d^2) / 4``, ``I_1 = I_2 = pi (D^4 - d^4) / 64``,
        Cowper's kappa for the tube.
    """
    outer = _positive("outer_diameter", outer_diameter)
    inner = _as_float("inner_diameter", inner_diameter)
    if inner < 0.0:
        raise ValueError(f"inner_diameter must be zero or more, got {inner_diameter!r}")
    if inner >= outer:
        raise ValueError(
            f"inner_diameter ({inner_diameter!r} m) must be smaller than "
            f"outer_diameter ({outer_diameter!r} m)"
        )
    # (D^2 - d^2) and (D^4 - d^4) factored to keep thin walls accurate.
    difference = (outer - inner) * (outer + inner)
    second_moment = math.pi * difference * (outer**2 + inner**2) / 64.0
    return SectionProperties(
        area=math.pi * difference / 4.0,
        second_moment_1=second_moment,
        second_moment_2=second_moment,
        shear_coefficient=cowper_hollow_circle(inner / outer, poisson_ratio),
    )


def _x_minus_sin(x: float) -> float:
    """``x - sin(x)`` without cancellation for small ``x`` (Taylor series below 1)."""
    if abs(x) >= 1.0:
        return x - math.sin(x)
    term, total, k = x, 0.0, 1
    while True:
        term *= -x * x / ((2 * k) * (2 * k + 1))
        total -= term
        if abs(term) <= 1e-17 * abs(total):
            return total
        k += 1


def circle_with_flats(
    major_diameter: float, across_flats: float, poisson_ratio: float, inner_diameter: float = 0.0
) -> SectionProperties:
    """Exact section properties of a circle with two parallel flats.

    The section is ``{|x1| <= h/2, x1^2 + x2^2 <= R^2}`` with ``R = D/2``: axis 1
    is normal to the flats, so ``second_moment_1 <= second_moment_2``.  With the
    half-angle ``theta = asin(h / D)`` subtended by a flat's end (measured from
    axis 2), integrating circular strips parallel to the flats gives

    * ``A   = R^2 (2 theta + sin 2 theta)``
    * ``I_1 = R^4 (4 theta - sin 4 theta) / 8``
    * ``I_2 = R^4 (theta / 2 + sin(2 theta) / 3 + sin(4 theta) / 24)``

    which reduce to ``pi R^2`` and ``pi R^4 / 4`` at ``h = D``.  ``4 theta - sin
    4 theta`` is evaluated by its series for small angles, so thin slices
    (small ``h / D``) keep full relative accuracy.

    Parameters
    ----------
    major_diameter : float
        Diameter D of the remaining circular arcs [m].
    across_flats : float
        Distance h between the flats, ``0 < h <= D`` [m].
    poisson_ratio : float
        Poisson's ratio of the material [-].
    inner_diameter : float
        Diameter d of a concentric bore, ``0 <= d < h`` [m] (a wider bore
        would be cut open by the flats, leaving two pieces that are not one
        beam section).

    Returns
    -------
    SectionProperties
        Exact area and second moments; the shear coefficient is Cowper's
        solid-circle value, or his hollow-circle value for ``d / D`` when bored
        (an approximation, see the module docstring).
    """
    major_diameter = _positive("major_diameter", major_diameter)
    across_flats = _positive("across_flats", across_flats)
    if across_flats > major_diameter:
        raise ValueError(
            f"across_flats ({across_flats!r} m) must not exceed major_diameter "
            f"({major_diameter!r} m): the flats cannot be wider apart than the circle"
        )
    inner_diameter = _as_float("inner_diameter", inner_diameter)
    if not 0.0 <= inner_diameter < across_flats:
        raise ValueError(f"inner_diameter ({inner_diameter!r} m) must be at least 0 and below the distance "
                         f"across the flats ({across_flats!r} m): flats cut into a wider bore, leaving two "
                         "separate pieces")
    if inner_diameter > 0.0:
        outer = circle_with_flats(major_diameter, across_flats, poisson_ratio)
        bore = solid_circle(inner_diameter, poisson_ratio)
        return SectionProperties(
            outer.area - bore.area,
            outer.second_moment_1 - bore.second_moment_1,
            outer.second_moment_2 - bore.second_moment_2,
            cowper_hollow_circle(inner_diameter / major_diameter, poisson_ratio),
        )
    radius = major_diameter / 2.0
    # atan2 with the factored cosine stays accurate as h -> D, where asin is steep.
    cosine = math.sqrt((major_diameter - across_flats) * (major_diameter + across_flats))
    theta = math.atan2(across_flats, cosine)
    r2, r4 = radius**2, radius**4
    return SectionProperties(
        area=r2 * (2.0 * theta + math.sin(2.0 * theta)),
        second_moment_1=r4 * _x_minus_sin(4.0 * theta) / 8.0,
        second_moment_2=r4
        * (theta / 2.0 + math.sin(2.0 * theta) / 3.0 + math.sin(4.0 * theta) / 24.0),
        shear_coefficient=cowper_solid_circle(poisson_ratio),
    )
