"""The rotor file format as frozen pydantic models, every quantity in SI."""

from __future__ import annotations

import math
import typing
from collections.abc import Mapping
from typing import Any

from pydantic import (
    Field,
    model_validator,
)

from asymrotor_cli.model.limits import MAX_STATIONS
from asymrotor_cli.rotorfile.quantities import (
    INERTIA_TOLERANCE,
    Angle,
    Count,
    Density,
    Flag,
    FrozenModel,
    Inertia,
    Length,
    Mass,
    Modulus,
    Name,
    PathError,
    PositiveLength,
    PositiveRatio,
    PositiveSpeed,
    Ratio,
    Speed,
    Unbalance_,
    bounded_text,
    rpm_text,
)
from asymrotor_cli.rotorfile.section_shapes import (
    SHAPE_TYPES,
    CircleShape,
    ExplicitShape,
    FlatsShape,
    HollowShape,
    KeywayShape,
    Shape,
    SlottedShape,
)
from asymrotor_cli.rotorfile.supports import Support

__all__ = [
    "Material",
    "Station",
    "CircleShape",
    "HollowShape",
    "FlatsShape",
    "ExplicitShape",
    "KeywayShape",
    "SlottedShape",
    "SHAPE_TYPES",
    "Shape",
    "Section",
    "Unbalance",
    "Analysis",
    "Reference",
    "RotorFileSpec",
    "field_pieces",
    "known_names",
    "rotor_file_schema",
]




# --------------------------------------------------------------------------
# The file format
# --------------------------------------------------------------------------


class Material(FrozenModel):
    """An isotropic elastic material.

    Give exactly one of ``poisson_ratio`` and ``shear_modulus``.
    """

    elastic_modulus: Modulus = Field(description="Young's modulus E [Pa]")
    poisson_ratio: Ratio | None = Field(
        None, description="Poisson's ratio nu, -1 < nu < 0.5 [-]; G = E / (2 (1 + nu))"
    )
    shear_modulus: Modulus | None = Field(None, description="shear modulus G [Pa], above E/3")
    density: Density = Field(description="mass density [kg/m^3]")

    @model_validator(mode="after")
    def _one_of_nu_and_g(self) -> Material:
        if (self.poisson_ratio is None) == (self.shear_modulus is None):
            raise PathError((), "give exactly one of poisson_ratio and shear_modulus")
        if not -1.0 < self.poisson * (1.0 + 1e-15) < 0.5:
            if self.shear_modulus is None:
                raise PathError(
                    ("poisson_ratio",),
                    f"expected a Poisson's ratio between -1 and 0.5, got {self.poisson_ratio:g}",
                )
            raise PathError(
                ("shear_modulus",),
                f"expected a shear modulus above E/3 = {self.elastic_modulus / 3:.6g} Pa "
                f"(Poisson's ratio below 0.5), got {self.shear_modulus:.6g} Pa",
            )
        return self

    @property
    def poisson(self) -> float:
        """Poisson's ratio, given or from E and G [-]."""
        if self.poisson_ratio is not None:
            return self.poisson_ratio
        return self.elastic_modulus / (2.0 * self.shear_modulus) - 1.0

    @property
    def shear(self) -> float:
        """Shear modulus G, given or ``E / (2 (1 + nu))`` [Pa]."""
        if self.shear_modulus is not None:
            return self.shear_modulus
        return self.elastic_modulus / (2.0 * (1.0 + self.poisson_ratio))


class Station(FrozenModel):
    """A point on the shaft with its concentrated (disk, coupling) inertia."""

    name: Name = Field(description="unique station name")
    z: Length = Field(description="axial position [m]; strictly increasing along the list")
    mass: Mass = Field(0.0, description="concentrated mass [kg]")
    transverse_inertia: Inertia = Field(0.0, description="transverse (diametral) inertia Jt [kg m^2]")
    polar_inertia: Inertia = Field(0.0, description="polar inertia Jp <= 2 Jt [kg m^2]")

    @model_validator(mode="after")
    def _rigid_body(self) -> Station:
        if self.polar_inertia > 2.0 * self.transverse_inertia * (1.0 + INERTIA_TOLERANCE):
            raise PathError(
                ("polar_inertia",),
                f"no body has a polar inertia ({self.polar_inertia:.6g} kg m^2) above twice its "
                f"transverse inertia (2 x {self.transverse_inertia:.6g} kg m^2): Jp <= Jt1 + Jt2; "
                "check that the two are not swapped",
            )
        return self


class Section(FrozenModel):
    """A uniform piece of shaft from one station to a later one."""

    name: Name | None = Field(None, description="unique section name; default FROM_to_TO")
    from_: Name = Field(alias="from", description="station where the section starts")
    to: Name = Field(description="station where the section ends (after 'from')")
    material: Name = Field(description="name of a material in 'materials'")
    angle: Angle = Field(0.0, description="angle from the xi axis to principal axis 1 [rad]")
    shape: Shape
    shear: Flag = Field(True, description="include shear deformation")

    @model_validator(mode="after")
    def _explicit_needs_kappa(self) -> Section:
        if self.shear and self.shape.type == "explicit" and self.shape.shear_coefficient is None:
            raise PathError(
                ("shape", "shear_coefficient"),
                "an explicit shape needs a shear_coefficient (or shear: false on the section)",
            )
        return self

    @property
    def label(self) -> str:
        """The section's name, or ``FROM_to_TO`` when it has none."""
        return self.name or f"{self.from_}_to_{self.to}"


class Unbalance(FrozenModel):
    """A concentrated unbalance at a station, fixed in the rotor."""

    station: Name = Field(description="station carrying the unbalance")
    amount: Unbalance_ = Field(description="mass times eccentricity [kg m]")
    angle: Angle = Field(0.0, description="angle from xi towards eta [rad]")


class Analysis(FrozenModel):
    """Defaults for analyses of this rotor."""

    speed_from: Speed | None = Field(None, description="start of the speed range, with a unit; default 0")
    speed_to: PositiveSpeed | None = Field(None, description="end of the speed range, with a unit (e.g. \"12000 rpm\")")
    speed_count: Count | None = Field(None, description="number of speeds in the range")
    frequency_factor: PositiveRatio = Field(
        2.0,
        description="search roots whose whirl frequency is below this times the top speed [-]",
    )
    max_field_length: PositiveLength | None = Field(
        None, description="split fields into equal sub-fields no longer than this [m]"
    )

    @model_validator(mode="after")
    def _range(self) -> Analysis:
        if self.speed_to is None:
            if self.speed_from is not None:
                raise PathError(("speed_to",), "missing: speed_from is given, so speed_to is needed")
            return self
        if self.speed_from is not None and not self.speed_to > self.speed_from:
            raise PathError(
                ("speed_to",),
                f"expected a speed above speed_from ({rpm_text(self.speed_from)}), got {rpm_text(self.speed_to)}",
            )
        return self

    @property
    def speed_range(self) -> tuple[float, float] | None:
        """(from, to) [rad/s], or None when no range is given."""
        if self.speed_to is None:
            return None
        return (self.speed_from or 0.0, self.speed_to)


class Reference(FrozenModel):
    """Reference values to compare results against."""

    predicted_threshold_speed: PositiveSpeed | None = Field(
        None, description="threshold speed predicted by the source, with a unit"
    )
    observed_threshold_speed: PositiveSpeed | None = Field(
        None, description="threshold speed observed in a test, with a unit"
    )
    stable: Flag | None = Field(None, description="the source's stability verdict")
    source: bounded_text(500) = Field("", description="where the values come from")


class RotorFileSpec(FrozenModel):
    """A validated rotor file, every quantity in SI."""

    name: bounded_text(200) | None = Field(None, description="rotor name; default the file name's stem")
    description: bounded_text(20_000) = Field("", description="free text")
    include_shaft_mass: Flag = Field(
        True, description="lump the shaft's own mass and rotary inertia onto the stations"
    )
    materials: dict[Name, Material] = Field(default_factory=dict, description="materials by name")
    stations: tuple[Station, ...] = Field(
        min_length=1, max_length=MAX_STATIONS, description=f"stations along the shaft (at most {MAX_STATIONS})"
    )
    sections: tuple[Section, ...] = Field((), description="shaft sections covering every gap once")
    supports: tuple[Support, ...] = Field((), description="supports to ground")
    unbalances: tuple[Unbalance, ...] = Field((), description="unbalances for forced response")
    probes: tuple[Name, ...] = Field((), description="stations where responses are reported")
    analysis: Analysis = Field(default_factory=Analysis)
    reference: Reference = Field(default_factory=Reference)
    templates: Any = Field(
        None, description="free-form place for YAML anchors to reuse with aliases; ignored"
    )

    @model_validator(mode="after")
    def _consistent(self) -> RotorFileSpec:
        _check_stations(self.stations)
        index = {station.name: i for i, station in enumerate(self.stations)}
        self.section_owners(index)
        _check_supports(self, index)
        _check_unbalances_and_probes(self, index)
        _check_refinement(self)
        return self

    def station_index(self) -> dict[str, int]:
        """Station name -> position in ``stations``."""
        return {station.name: i for i, station in enumerate(self.stations)}

    def section_owners(self, index: Mapping[str, int] | None = None) -> tuple[int, ...]:
        """For each gap between stations i and i+1, the index of its section.

        Raises
        ------
        ValueError
            (a path error) if the sections do not cover every gap exactly once.
        """
        index = self.station_index() if index is None else index
        owners: list[int | None] = [None] * (len(self.stations) - 1)
        labels: dict[str, int] = {}
        for k, section in enumerate(self.sections):
            _check_section_references(self, k, section, index, labels)
            for gap in range(index[section.from_], index[section.to]):
                if owners[gap] is not None:
                    raise PathError(
                        ("sections", k),
                        f'overlaps section "{self.sections[owners[gap]].label}" between stations '
                        f'"{self.stations[gap].name}" and "{self.stations[gap + 1].name}"',
                    )
                owners[gap] = k
        for gap, owner in enumerate(owners):
            if owner is None:
                raise PathError(
                    ("sections",),
                    f'no section covers the gap between stations "{self.stations[gap].name}" and '
                    f'"{self.stations[gap + 1].name}"; every gap needs exactly one section',
                )
        return tuple(typing.cast(int, owner) for owner in owners)


def field_pieces(length: float, max_field_length: float | None) -> int:
    """Number of equal sub-fields a field is split into.

    Parameters
    ----------
    length : float
        Field length [m].
    max_field_length : float or None
        Longest allowed sub-field [m]; None for no splitting.

    Returns
    -------
    int
        ``ceil(length / max_field_length)``, at least 1, tolerant of rounding
        (a 4 cm field with a 2 cm limit gives 2, not 3).
    """
    if max_field_length is None:
        return 1
    return max(1, math.ceil(length / max_field_length * (1.0 - 1e-12)))


def _check_stations(stations: tuple[Station, ...]) -> None:
    seen: dict[str, int] = {}
    for i, station in enumerate(stations):
        if station.name in seen:
            raise PathError(
                ("stations", i, "name"),
                f'station name "{station.name}" is already used by stations[{seen[station.name]}]',
            )
        seen[station.name] = i
        if i and not station.z > stations[i - 1].z:
            before = stations[i - 1]
            relation = "coincides with" if station.z == before.z else "lies before"
            raise PathError(
                ("stations", i, "z"),
                f"expected stations in strictly increasing z: z = {station.z:.6g} m {relation} "
                f'the previous station "{before.name}" (z = {before.z:.6g} m)',
            )


def known_names(what: str, names: typing.Iterable[str]) -> str:
    listed = list(names)
    shown = ", ".join(listed[:12]) + (", ..." if len(listed) > 12 else "")
    return f"{what} are: {shown}" if listed else f"there are no {what}"


def _no_station(name: str, index: Mapping[str, int]) -> str:
    return f'no station is named "{name}"; {known_names("stations", index)}'


def _check_section_references(
    spec: RotorFileSpec, k: int, section: Section, index: Mapping[str, int], labels: dict[str, int]
) -> None:
    for key, name in (("from", section.from_), ("to", section.to)):
        if name not in index:
            raise PathError(("sections", k, key), _no_station(name, index))
    if not index[section.to] > index[section.from_]:
        raise PathError(
            ("sections", k, "to"),
            f'expected a station after "{section.from_}" (z = '
            f"{spec.stations[index[section.from_]].z:.6g} m), got \"{section.to}\" (z = "
            f"{spec.stations[index[section.to]].z:.6g} m)",
        )
    if section.material not in spec.materials:
        raise PathError(
            ("sections", k, "material"),
            f'no material is named "{section.material}"; {known_names("materials", spec.materials)}',
        )
    if section.label in labels:
        raise PathError(
            ("sections", k, "name"),
            f'section name "{section.label}" is already used by sections[{labels[section.label]}]',
        )
    labels[section.label] = k


def _check_supports(spec: RotorFileSpec, index: Mapping[str, int]) -> None:
    labels: dict[str, int] = {}
    for k, support in enumerate(spec.supports):
        if support.station not in index:
            raise PathError(("supports", k, "station"), _no_station(support.station, index))
        if support.label in labels:
            raise PathError(
                ("supports", k, "name"),
                f'support name "{support.label}" is already used by supports[{labels[support.label]}]'
                "; give each support its own name",
            )
        labels[support.label] = k
        _check_table_covers_range(spec, k, support)
        if support.journal_bearing is not None and not (spec.analysis.speed_from or 0.0) > 0.0:
            raise PathError(
                ("analysis", "speed_from"),
                f'support "{support.label}" is a journal bearing, which carries no load at standstill: '
                "expected analysis.speed_from above 0 rpm",
            )


def _check_table_covers_range(spec: RotorFileSpec, k: int, support: Support) -> None:
    speeds = spec.analysis.speed_range
    if support.table is None or speeds is None:
        return
    low, high = support.table[0].speed, support.table[-1].speed
    tolerance = 1e-9 * max(high, 1.0)
    if speeds[0] < low - tolerance or speeds[1] > high + tolerance:
        raise PathError(
            ("supports", k, "table"),
            f"the table covers {rpm_text(low)} to {rpm_text(high)}, but the analysis speed range is "
            f"{rpm_text(speeds[0])} to {rpm_text(speeds[1])}; extend the table",
        )


def _check_unbalances_and_probes(spec: RotorFileSpec, index: Mapping[str, int]) -> None:
    for k, unbalance in enumerate(spec.unbalances):
        if unbalance.station not in index:
            raise PathError(("unbalances", k, "station"), _no_station(unbalance.station, index))
    seen: set[str] = set()
    for k, probe in enumerate(spec.probes):
        if probe not in index:
            raise PathError(("probes", k), _no_station(probe, index))
        if probe in seen:
            raise PathError(("probes", k), f'station "{probe}" is listed twice')
        seen.add(probe)


def _check_refinement(spec: RotorFileSpec) -> None:
    limit = spec.analysis.max_field_length
    if limit is None:
        return
    total = 1 + sum(
        field_pieces(b.z - a.z, limit) for a, b in zip(spec.stations, spec.stations[1:])
    )
    if total > MAX_STATIONS:
        raise PathError(
            ("analysis", "max_field_length"),
            f"splitting the fields to at most {limit:.6g} m would make {total} stations; "
            f"at most {MAX_STATIONS} are allowed",
        )


def rotor_file_schema() -> dict[str, Any]:
    """JSON Schema (draft 2020-12) of the rotor file format, for editors.

    Returns
    -------
    dict
    """
    schema = RotorFileSpec.model_json_schema(by_alias=True, mode="validation")
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": "asymrotor rotor file",
        "description": (
            "A flexible rotor with asymmetric shaft sections. Quantities are numbers in SI "
            'or strings with a unit, e.g. "6.51 cm"; speeds must carry a unit, e.g. "9200 rpm". '
            "See docs/rotor-file.md."
        ),
        **{key: value for key, value in schema.items() if key not in ("title", "description")},
    }
