"""Field types of the rotor-file models: quantities with units, names, flags, counts."""

from __future__ import annotations

import math
import re
import typing
from dataclasses import dataclass
from typing import Annotated, Any

from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    PlainSerializer,
    WithJsonSchema,
)

from asymrotor_cli.model.limits import MAX_SPEED_COUNT
from asymrotor_cli.rotorfile import units
from asymrotor_cli.rotorfile.field_paths import FieldPath

__all__ = [
    "rpm_text",
    "SI_MAGNITUDE_RANGE",
    "INERTIA_TOLERANCE",
    "QuantityInfo",
    "Angle",
    "Length",
    "PositiveLength",
    "NonNegativeLength",
    "Mass",
    "Inertia",
    "PositiveArea",
    "PositiveSecondMoment",
    "Modulus",
    "Density",
    "Stiffness",
    "Damping",
    "AngularStiffness",
    "AngularDamping",
    "Speed",
    "PositiveSpeed",
    "Unbalance_",
    "Ratio",
    "PositiveRatio",
    "PositiveForce",
    "PositiveViscosity",
    "Name",
    "bounded_text",
    "Flag",
    "Count",
    "PathError",
    "FrozenModel",
]


#: Smallest and largest magnitude of a non-zero quantity in SI.  Far outside
#: anything physical, and narrow enough that products such as E I or rho A l
#: of a few such numbers stay finite in double precision.
SI_MAGNITUDE_RANGE = (1e-30, 1e30)
#: Relative tolerance on the rigid-body bound Jp <= 2 Jt.
INERTIA_TOLERANCE = 1e-6


_NAME_RE = re.compile(r"^[A-Za-z_][A-Za-z0-9_\-]{0,63}$")


# --------------------------------------------------------------------------
# Field types
# --------------------------------------------------------------------------


@dataclass(frozen=True)
class QuantityInfo:
    """Marks a model field as a quantity of a kind (for parameter paths)."""

    kind: str


def _sane_si(value: Any, kind: str) -> float:
    """``units.to_si`` plus the magnitude guard :data:`SI_MAGNITUDE_RANGE`."""
    number = units.to_si(value, kind)
    low, high = SI_MAGNITUDE_RANGE
    if number != 0.0 and not low <= abs(number) <= high:
        raise ValueError(
            f"expected {units.kind_label(kind)} of magnitude {low:g} to {high:g} "
            f"{units.SI_UNITS[kind]} (or zero), got {units.describe_value(value)}"
        )
    return number


def _quantity_validator(kind: str, bound: str | None) -> typing.Callable[[Any], float]:
    def convert(value: Any) -> float:
        number = _sane_si(value, kind)
        if bound == "positive" and not number > 0.0:
            raise ValueError(_bound_message(kind, "> 0", value))
        if bound == "nonnegative" and not number >= 0.0:
            raise ValueError(_bound_message(kind, ">= 0", value))
        return number

    return convert


def _bound_message(kind: str, bound: str, value: Any) -> str:
    return f"expected {units.kind_label(kind)} {bound}, got {units.describe_value(value)}"


def _quantity(kind: str, bound: str | None = None) -> Any:
    """Annotated float type of a rotor-file quantity (a number in SI or a unit string)."""
    schema = units.quantity_json_schema(kind)
    if bound == "positive":
        schema["description"] += "; greater than zero"
    elif bound == "nonnegative":
        schema["description"] += "; zero or more"
    extra: tuple[Any, ...] = ()
    if kind in units.UNIT_REQUIRED:
        # a dumped spec stays a valid rotor file: the value with its SI unit, exactly
        extra = (PlainSerializer(_with_si_unit(kind), return_type=str),)
    return Annotated[
        float,
        BeforeValidator(_quantity_validator(kind, bound)),
        WithJsonSchema(schema),
        *extra,
        QuantityInfo(kind),
    ]


def _with_si_unit(kind: str) -> typing.Callable[[float], str]:
    unit = units.SI_UNITS[kind]

    def text(value: float) -> str:
        return f"{value!r} {unit}"

    return text


def _angle_validator(value: Any) -> float:
    if isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value):
        if abs(value) > 2.0 * math.pi * (1.0 + 1e-12):
            raise ValueError(
                f'expected an angle (e.g. "30 deg" or a number in rad), got {value}: a bare '
                f'number is read in rad and {value} rad is more than a full turn; write "{value} deg" '
                "if degrees are meant"
            )
    return _sane_si(value, "angle")


_ANGLE_SCHEMA = units.quantity_json_schema("angle")
Angle = Annotated[
    float, BeforeValidator(_angle_validator), WithJsonSchema(_ANGLE_SCHEMA), QuantityInfo("angle")
]
Length = _quantity("length")
PositiveLength = _quantity("length", "positive")
NonNegativeLength = _quantity("length", "nonnegative")
Mass = _quantity("mass", "nonnegative")
Inertia = _quantity("inertia", "nonnegative")
PositiveArea = _quantity("area", "positive")
PositiveSecondMoment = _quantity("second_moment", "positive")
Modulus = _quantity("modulus", "positive")
Density = _quantity("density", "positive")
Stiffness = _quantity("stiffness")
Damping = _quantity("damping")
AngularStiffness = _quantity("angular_stiffness")
AngularDamping = _quantity("angular_damping")
Speed = _quantity("speed", "nonnegative")
PositiveSpeed = _quantity("speed", "positive")
Unbalance_ = _quantity("unbalance", "nonnegative")
Ratio = _quantity("dimensionless")
PositiveRatio = _quantity("dimensionless", "positive")
PositiveForce = _quantity("force", "positive")
PositiveViscosity = _quantity("viscosity", "positive")


def _name_validator(value: Any) -> str:
    if isinstance(value, str) and _NAME_RE.match(value):
        return value
    hint = ""
    if isinstance(value, bool):
        hint = " (YAML reads yes/no/on/off/true/false as booleans: quote the name)"
    elif isinstance(value, (int, float)):
        hint = " (a name must start with a letter or _)"
    raise ValueError(
        'expected a name (up to 64 letters, digits, "_" or "-", starting with a letter or "_"), '
        f"got {units.describe_value(value)}{hint}"
    )


Name = Annotated[
    str,
    BeforeValidator(_name_validator),
    WithJsonSchema({"type": "string", "pattern": _NAME_RE.pattern}),
]


def _text_validator(limit: int) -> typing.Callable[[Any], str]:
    def check(value: Any) -> str:
        if not isinstance(value, str):
            raise ValueError(f"expected text, got {units.describe_value(value)}")
        if len(value) > limit:
            raise ValueError(f"expected text of at most {limit} characters, got {len(value)}")
        return value

    return check


def bounded_text(limit: int) -> Any:
    return Annotated[
        str,
        BeforeValidator(_text_validator(limit)),
        WithJsonSchema({"type": "string", "maxLength": limit}),
    ]


def _flag_validator(value: Any) -> bool:
    if isinstance(value, bool):
        return value
    raise ValueError(f"expected true or false, got {units.describe_value(value)}")


Flag = Annotated[bool, BeforeValidator(_flag_validator), WithJsonSchema({"type": "boolean"})]


def _count_validator(value: Any) -> int:
    if isinstance(value, int) and not isinstance(value, bool) and 2 <= value <= MAX_SPEED_COUNT:
        return value
    raise ValueError(
        f"expected a whole number from 2 to {MAX_SPEED_COUNT}, got {units.describe_value(value)}"
    )


Count = Annotated[
    int,
    BeforeValidator(_count_validator),
    WithJsonSchema({"type": "integer", "minimum": 2, "maximum": MAX_SPEED_COUNT}),
]


class PathError(ValueError):
    """A validation problem at a path relative to the model that raised it."""

    def __init__(self, path: FieldPath, message: str) -> None:
        super().__init__(message)
        self.path = path


class FrozenModel(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


def rpm_text(speed: float) -> str:
    """A speed [rad/s] as rpm text for messages, e.g. ``"9200 rpm"``."""
    return f"{speed * 30.0 / math.pi:.6g} rpm"
