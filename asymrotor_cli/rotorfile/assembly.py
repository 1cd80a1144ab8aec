"""Building the lumped SI rotor model from a validated rotor file.

:func:`build_model` turns a :class:`~asymrotor_cli.rotorfile.spec.RotorFileSpec`
(already in SI) into the frozen :class:`~asymrotor_cli.model.rotor.RotorModel`:

* every gap between neighbouring stations becomes one massless Timoshenko
  field, or several equal ones separated by massless stations named
  ``SECTION.1``, ``SECTION.2``, ... when ``analysis.max_field_length`` asks
  for a finer mesh;
* section properties come from :mod:`asymrotor_cli.model.sections` (or from the
  file for explicit shapes);
* with ``include_shaft_mass`` each field of length l, density rho, area A and
  principal second moments I_1, I_2 puts on each of its two end stations

  - mass ``m_h = rho A l / 2``,
  - transverse inertia ``rho I_d l / 2 + m_h (l / 2)^2 / 12`` with
    ``I_d = (I_1 + I_2) / 2`` (rotary inertia of the half-field plus its
    slender-rod inertia about its own centre),
  - polar inertia ``rho (I_1 + I_2) l / 2``;

  the lumped total is exactly ``rho A L`` per section, whatever the mesh.

The function is pure: no files, no printing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from asymrotor_cli.errors import RotorFileError
from asymrotor_cli.model import sections
from asymrotor_cli.model.journal_bearing import JournalBearing
from asymrotor_cli.model.limits import scale_problem
from asymrotor_cli.model.rotor import (
    COEFFICIENT_NAMES,
    Field,
    Reference,
    RotorModel,
    Station,
    Support,
    SupportCoefficients,
    Unbalance,
)
from asymrotor_cli.rotorfile.field_paths import LineMap, format_path
from asymrotor_cli.rotorfile.spec import Material, RotorFileSpec, Section, field_pieces
from asymrotor_cli.rotorfile.supports import Support as SupportSpec
from asymrotor_cli.rotorfile.validation import validate_data

__all__ = ["build_model", "model_from_data", "section_properties"]


@dataclass
class _Point:
    """A station being assembled (mutable while the shaft mass is lumped)."""

    name: str
    z: float
    mass: float = 0.0
    transverse_inertia: float = 0.0
    polar_inertia: float = 0.0

    def frozen(self) -> Station:
        return Station(self.name, self.z, self.mass, self.transverse_inertia, self.polar_inertia)


def build_model(spec: RotorFileSpec, source: str, lines: LineMap | None = None) -> RotorModel:
    """The lumped SI rotor model of a validated rotor file.

    Parameters
    ----------
    spec : RotorFileSpec
        Validated rotor file, quantities in SI.
    source : str
        Where the file came from; its stem names the rotor when the file
        gives no ``name``.
    lines : LineMap, optional
        The file's lines, for the line of an ill-posed value.

    Returns
    -------
    RotorModel
        Stations in order of z (given ones and any inserted by
        ``max_field_length``), fields between them, supports, unbalances,
        probes (as station indices), speeds in rad/s, reference values.
    """
    points, fields = _mesh(spec)
    _check_finite(points, fields, source)
    _check_scales(spec, points, fields, source, lines)
    index = {point.name: i for i, point in enumerate(points)}
    analysis = spec.analysis
    return RotorModel(
        stations=tuple(point.frozen() for point in points),
        fields=tuple(fields),
        supports=tuple(_support(support, index) for support in spec.supports),
        name=spec.name or Path(source).stem,
        speed_range=analysis.speed_range,
        speed_count=analysis.speed_count,
        frequency_factor=analysis.frequency_factor,
        unbalances=tuple(
            Unbalance(index[u.station], u.amount, u.angle) for u in spec.unbalances
        ),
        probes=tuple(index[name] for name in spec.probes),
        reference=Reference(
            predicted_threshold_speed=spec.reference.predicted_threshold_speed,
            observed_threshold_speed=spec.reference.observed_threshold_speed,
            stable=spec.reference.stable,
            source=spec.reference.source,
        ),
    )


def section_properties(section: Section, material: Material) -> sections.SectionProperties:
    """Area, principal second moments and shear coefficient of a section.

    Parameters
    ----------
    section : Section
        Validated section (SI).
    material : Material
        Its material, for Poisson's ratio in the shear coefficient.

    Returns
    -------
    sections.SectionProperties
        ``second_moment_1`` governs deflection along principal axis 1 (normal
        to the flats for a flats shape); the shear coefficient is the shape's
        override if given, and ``math.inf`` when ``shear`` is false.
    """
    shape = section.shape
    nu = material.poisson
    if shape.type == "circle":
        props = sections.solid_circle(shape.diameter, nu)
    elif shape.type == "hollow":
        props = sections.hollow_circle(shape.outer_diameter, shape.inner_diameter, nu)
    elif shape.type == "flats":
        props = sections.circle_with_flats(shape.major_diameter, shape.across_flats, nu, shape.inner_diameter)
    elif shape.type in ("keyway", "slotted"):
        # both layouts are symmetric about principal axis 1 (the keyway's centre line, the interpolar
        # axis), so it is principal by symmetry and the section's angle stands as given
        from asymrotor_cli.model import slotted_sections

        if shape.type == "keyway":
            slots = slotted_sections.keyway_slots(shape.width, shape.depth, shape.count)
        else:
            slots = slotted_sections.two_pole_slots(shape.slot_width, shape.slot_depth, shape.slots_per_zone,
                                                    shape.slot_pitch)
        # the shape's validator has checked that the slots fit (SlottedShape, KeywayShape)
        props = slotted_sections.circle_with_slots(shape.diameter, slots, nu, shape.inner_diameter).properties
    else:
        props = sections.SectionProperties(
            shape.area,
            shape.second_moment_xi,
            shape.second_moment_eta,
            shape.shear_coefficient if shape.shear_coefficient is not None else math.inf,
        )
    kappa = props.shear_coefficient if shape.shear_coefficient is None else shape.shear_coefficient
    if not section.shear:
        kappa = math.inf
    return sections.SectionProperties(props.area, props.second_moment_1, props.second_moment_2, kappa)




def _mesh(spec: RotorFileSpec) -> tuple[list[_Point], list[Field]]:
    """Stations (with inserted sub-stations) and the fields between them."""
    owners = spec.section_owners()
    limit = spec.analysis.max_field_length
    points = [_Point(s.name, s.z, s.mass, s.transverse_inertia, s.polar_inertia) for s in spec.stations]
    mesh: list[_Point] = [points[0]]
    fields: list[Field] = []
    inserted: dict[int, int] = {}
    for gap, owner in enumerate(owners):
        section = spec.sections[owner]
        material = spec.materials[section.material]
        props = section_properties(section, material)
        start, end = points[gap], points[gap + 1]
        pieces = field_pieces(end.z - start.z, limit)
        length = (end.z - start.z) / pieces
        for j in range(1, pieces + 1):
            if j < pieces:
                inserted[owner] = inserted.get(owner, 0) + 1
                mesh.append(_Point(f"{section.label}.{inserted[owner]}", start.z + j * length))
            else:
                mesh.append(end)
            fields.append(_field(section, material, props, length))
            if spec.include_shaft_mass:
                _lump(mesh[-2], mesh[-1], material.density, props, length)
    return mesh, fields


def _check_finite(points: list[_Point], fields: list[Field], source: str) -> None:
    """Refuse a model with non-finite numbers (only absurd inputs can produce one)."""
    values = [v for p in points for v in (p.mass, p.transverse_inertia, p.polar_inertia)]
    values += [v for f in fields for v in (f.area, f.second_moment_xi, f.second_moment_eta)]
    values += [f.elastic_modulus * min(f.second_moment_xi, f.second_moment_eta) for f in fields]
    if not all(math.isfinite(v) for v in values) or not all(
        f.second_moment_xi > 0 and f.second_moment_eta > 0 and f.area > 0 for f in fields
    ):
        raise RotorFileError(
            source,
            "the lumped model has non-finite or zero section properties or inertias; "
            "check the file for absurdly large or small numbers",
        )


def _check_scales(spec: RotorFileSpec, points: list[_Point], fields: list[Field], source: str,
                  lines: LineMap | None) -> None:
    """Refuse stiffnesses or masses so far apart that double precision cannot carry both."""
    owners = spec.section_owners()
    section_of = {spec.sections[o].label: o for o in owners}
    stiffnesses = []
    for field in fields:
        path = ("sections", section_of[field.name])  # a field is named by its section's label
        for plane, moment in (("xi", field.second_moment_xi), ("eta", field.second_moment_eta)):
            stiffnesses.append((field.elastic_modulus * moment / field.length**3, path,
                                f"section {field.name!r} (E I / l^3 in its {plane} plane, N/m)"))
    for k, support in enumerate(spec.supports):
        rows = [(("supports", k, "table", j), row) for j, row in enumerate(support.table or ())]
        for base, row in rows or [(("supports", k), support)]:
            for key in ("stiffness", "stiffness_xx", "stiffness_yy"):
                value = getattr(row, key, None)
                if isinstance(value, float) and value != 0.0:
                    stiffnesses.append((abs(value), (*base, key), f"support {support.name!r} {key} (N/m)"))
    given = {s.name: i for i, s in enumerate(spec.stations)}

    def mass_path(name: str) -> tuple:
        # a station inserted by max_field_length ("LABEL.k") holds only its section's lumped mass
        return ("stations", given[name], "mass") if name in given else ("sections", section_of[name.rsplit(".", 1)[0]])

    masses = [(p.mass, mass_path(p.name), f"station {p.name!r} mass (kg)") for p in points]
    problem = scale_problem(stiffnesses, masses)
    if problem is not None:
        path, message = problem
        raise RotorFileError(source, message, None if lines is None else lines.line(path), format_path(path))


def _field(
    section: Section, material: Material, props: sections.SectionProperties, length: float
) -> Field:
    return Field(
        length=length,
        elastic_modulus=material.elastic_modulus,
        shear_modulus=material.shear,
        area=props.area,
        second_moment_xi=props.second_moment_1,
        second_moment_eta=props.second_moment_2,
        shear_coefficient=props.shear_coefficient,
        principal_angle=section.angle,
        name=section.label,
    )


def _lump(
    left: _Point, right: _Point, density: float, props: sections.SectionProperties, length: float
) -> None:
    """Put half a field's mass and rotary inertia on each of its end stations."""
    half_length = length / 2.0
    half_mass = density * props.area * half_length
    mean_second_moment = (props.second_moment_1 + props.second_moment_2) / 2.0
    transverse = density * mean_second_moment * half_length + half_mass * half_length**2 / 12.0
    polar = density * (props.second_moment_1 + props.second_moment_2) * half_length
    for point in (left, right):
        point.mass += half_mass
        point.transverse_inertia += transverse
        point.polar_inertia += polar


def _support(support: SupportSpec, index: dict[str, int]) -> Support:
    """Model support from a validated file support (constant or tabled)."""
    if support.table is None:
        rows, speeds = (support,), ()
    else:
        rows, speeds = support.table, tuple(row.speed for row in support.table)
    if support.journal_bearing is not None:
        bearing = support.journal_bearing
        journal = JournalBearing(bearing.load, bearing.diameter, bearing.length, bearing.clearance, bearing.viscosity)
        return Support(support.label, index[support.station], (), (), anisotropic=True, coefficient_model=journal)
    table = tuple(_coefficients(row, support.anisotropic) for row in rows)
    return Support(support.label, index[support.station], speeds, table, anisotropic=support.anisotropic)


def _coefficients(row: Any, anisotropic: bool) -> SupportCoefficients:
    """Model coefficients of one file row (a constant support or a table row)."""
    if not anisotropic:
        return SupportCoefficients(**{name: getattr(row, name) for name in COEFFICIENT_NAMES})
    stiffness = [[row.stiffness_xx, row.stiffness_xy], [row.stiffness_yx, row.stiffness_yy]]
    damping = [[row.damping_xx, row.damping_xy], [row.damping_yx, row.damping_yy]]
    angular = {name: getattr(row, name) for name in COEFFICIENT_NAMES if name.startswith("angular_")}
    return SupportCoefficients.from_matrices(stiffness, damping, **angular)


def model_from_data(raw: dict[str, Any], source: str) -> RotorModel:
    """Validate and lump in-memory rotor-file data (e.g. after :func:`~asymrotor_cli.rotorfile.parameters.set_parameter`).

    Parameters
    ----------
    raw : dict
        Plain data of a rotor file.
    source : str
        Label of the data in messages; its stem is the default rotor name.

    Returns
    -------
    RotorModel

    Raises
    ------
    RotorFileError
        For any problem with the data (no line numbers).
    """
    return build_model(validate_data(raw, source), source)
