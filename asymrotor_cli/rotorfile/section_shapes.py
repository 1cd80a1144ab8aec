"""The section shapes of a rotor file (pydantic models, SI): circle, hollow, flats, keyway, slotted, explicit."""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal, Union

from pydantic import Field, model_validator
from pydantic.functional_validators import BeforeValidator

from asymrotor_cli.model.slotted_sections import (
    circle_with_slots,
    keyway_slots,
    two_pole_slots,
)
from asymrotor_cli.rotorfile.quantities import (
    Angle,
    FrozenModel,
    NonNegativeLength,
    PathError,
    PositiveArea,
    PositiveLength,
    PositiveRatio,
    PositiveSecondMoment,
)

__all__ = [
    "CircleShape",
    "HollowShape",
    "FlatsShape",
    "KeywayShape",
    "SlottedShape",
    "ExplicitShape",
    "SHAPE_TYPES",
    "Shape",
]


def _slot_count(value: Any) -> Any:
    if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= 64:
        raise ValueError(f"expected a whole number of slots from 1 to 64, got {value!r}")
    return value


SlotCount = Annotated[int, BeforeValidator(_slot_count)]


def _kappa_field() -> Any:
    return Field(
        None, description="Timoshenko shear coefficient kappa [-], overrides the shape's own"
    )


class CircleShape(FrozenModel):
    """A solid circular section."""

    type: Literal["circle"]
    diameter: PositiveLength = Field(description="diameter [m]")
    shear_coefficient: PositiveRatio | None = _kappa_field()


class HollowShape(FrozenModel):
    """A circular tube."""

    type: Literal["hollow"]
    outer_diameter: PositiveLength = Field(description="outer diameter [m]")
    inner_diameter: NonNegativeLength = Field(description="inner diameter, below the outer [m]")
    shear_coefficient: PositiveRatio | None = _kappa_field()

    @model_validator(mode="after")
    def _inner_below_outer(self) -> HollowShape:
        if self.inner_diameter >= self.outer_diameter:
            raise PathError(
                ("inner_diameter",),
                f"expected an inner diameter below the outer diameter ({self.outer_diameter:.6g} m), "
                f"got {self.inner_diameter:.6g} m",
            )
        return self


class FlatsShape(FrozenModel):
    """A circle with two parallel flats, optionally bored; principal axis 1 is normal to the flats."""

    type: Literal["flats"]
    major_diameter: PositiveLength = Field(description="diameter of the remaining circular arcs [m]")
    across_flats: PositiveLength = Field(
        description="distance between the flats, at most the major diameter [m]"
    )
    inner_diameter: NonNegativeLength = Field(0.0, description="diameter of a concentric bore, 0 if solid [m]")
    shear_coefficient: PositiveRatio | None = _kappa_field()

    @model_validator(mode="after")
    def _flats_inside_circle(self) -> FlatsShape:
        if self.across_flats > self.major_diameter:
            raise PathError(
                ("across_flats",),
                f"expected the distance across the flats to be at most the major diameter "
                f"({self.major_diameter:.6g} m), got {self.across_flats:.6g} m",
            )
        if self.inner_diameter >= self.across_flats:
            raise PathError(("inner_diameter",),
                            f"expected a bore narrower than the distance across the flats ({self.across_flats:.6g} m): "
                            f"a bore of {self.inner_diameter:.6g} m would be cut open by the flats")
        return self


def _bore_inside(inner: float, outer: float) -> None:
    if inner >= outer:
        raise PathError(("inner_diameter",),
                        f"expected a bore below the outer diameter ({outer:.6g} m), got {inner:.6g} m")


class KeywayShape(FrozenModel):
    """A circle with one keyway, or two opposite ones; principal axis 1 runs along the keyway."""

    type: Literal["keyway"]
    diameter: PositiveLength = Field(description="shaft diameter [m]")
    width: PositiveLength = Field(description="keyway width [m]")
    depth: PositiveLength = Field(description="keyway depth from the surface [m]")
    count: Literal[1, 2] = Field(1, description="1 keyway, or 2 opposite ones")
    inner_diameter: NonNegativeLength = Field(0.0, description="diameter of a concentric bore, 0 if solid [m]")
    shear_coefficient: PositiveRatio | None = _kappa_field()

    @model_validator(mode="after")
    def _keyway_fits(self) -> KeywayShape:
        _bore_inside(self.inner_diameter, self.diameter)
        _slots_fit(self.diameter, keyway_slots(self.width, self.depth, self.count), self.inner_diameter, "depth")
        return self


class SlottedShape(FrozenModel):
    """A two-pole slotted body: two winding zones of radial slots centred on principal axis 1 (the
    interpolar axis), the pole faces around axis 2 left whole."""

    type: Literal["slotted"]
    diameter: PositiveLength = Field(description="body diameter [m]")
    slot_width: PositiveLength = Field(description="width of each slot [m]")
    slot_depth: PositiveLength = Field(description="depth of each slot from the surface [m]")
    slots_per_zone: SlotCount = Field(description="slots in each of the two winding zones")
    slot_pitch: Angle = Field(description="angle between neighbouring slots of a zone [rad]")
    inner_diameter: NonNegativeLength = Field(0.0, description="diameter of a concentric bore, 0 if solid [m]")
    shear_coefficient: PositiveRatio | None = _kappa_field()

    @model_validator(mode="after")
    def _zones_fit(self) -> SlottedShape:
        _bore_inside(self.inner_diameter, self.diameter)
        if self.slots_per_zone > 1 and not 0 < self.slot_pitch * (self.slots_per_zone - 1) < math.pi:
            raise PathError(("slot_pitch",), "expected a positive slot pitch that keeps each winding zone within "
                                             f"half the circumference, got {math.degrees(self.slot_pitch):.6g} deg")
        slots = two_pole_slots(self.slot_width, self.slot_depth, self.slots_per_zone, self.slot_pitch)
        _slots_fit(self.diameter, slots, self.inner_diameter, "slot_width")
        return self


def _slots_fit(diameter: float, slots: Any, inner_diameter: float, field: str) -> None:
    """Refuse slots that do not fit the circle, overlap each other or reach the bore (at ``field``)."""
    try:
        circle_with_slots(diameter, slots, 0.3, inner_diameter)
    except ValueError as error:
        raise PathError((field,), f"expected slots that fit the section: {error}") from None


class ExplicitShape(FrozenModel):
    """A section given by its properties."""

    type: Literal["explicit"]
    area: PositiveArea = Field(description="area [m^2]")
    second_moment_xi: PositiveSecondMoment = Field(
        description="second moment governing deflection along principal axis 1 [m^4]"
    )
    second_moment_eta: PositiveSecondMoment = Field(
        description="second moment governing deflection along principal axis 2 [m^4]"
    )
    shear_coefficient: PositiveRatio | None = _kappa_field()


SHAPE_TYPES: tuple[str, ...] = ("circle", "hollow", "flats", "keyway", "slotted", "explicit")
Shape = Annotated[
    Union[CircleShape, HollowShape, FlatsShape, KeywayShape, SlottedShape, ExplicitShape],
    Field(discriminator="type"),
]
