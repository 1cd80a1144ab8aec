"""Conversion of the quantities written in a rotor file to SI floats.

A rotor file may give a quantity as a bare number, read in SI, or as a
string of a number and a unit (``"6.51 cm"``, ``"9983 lbf/in"``,
``"9200 rpm"``).  :func:`to_si` converts either to an SI float against the
dimension the field expects and refuses anything else with a
:class:`UnitError` that says what was expected and what was found.

Speeds are the exception: a bare speed is refused (``speed_to: 8000`` would
be 8000 rad/s = 76 394 rpm, almost never what is meant), except 0, which is
the same in every unit.  Command-line values ask for the same with
``require_unit=True`` for every dimensional kind.

There is exactly one pint registry, :func:`registry`.  It is created on first
use, so that importing this module (and ``asymrotor --help``) does not pay
for pint; bare numbers and unit-less numeric strings never touch it.

Angular speeds
--------------
pint treats the radian as dimensionless, so it would read ``1 Hz`` as
``1 rad/s``.  Here a speed given in hertz (or kHz, ...) is read as
revolutions per second, ``1 Hz = 2 pi rad/s``.  A speed in ``1/s`` without an
angle or a hertz unit is ambiguous and refused.

Rotordynamics conventions
-------------------------
``mil`` (and ``mils``) is a thousandth of an inch, 25.4 um, as in API 684
vibration amplitudes and clearances; pint's own ``mil`` is the angular mil
(pi/32000 rad), which is not available here (write ``mrad`` or ``deg``).
``lb`` is a pound of mass: ``"1000 lb/in"`` has the wrong dimension for a
stiffness, and the message suggests ``lbf/in``; a hyphen between units
(``"lbf-s/in"``) is not a product, and the message suggests ``lbf*s/in``.
"""

from __future__ import annotations

import json
import math
import numbers
import re
from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # pragma: no cover - typing only
    import pint

__all__ = [
    "KINDS",
    "SI_UNITS",
    "UNIT_REQUIRED",
    "UnitError",
    "registry",
    "to_si",
    "is_quantity_text",
    "quantity_json_schema",
    "kind_label",
    "describe_value",
]

#: Longest string :func:`to_si` will look at, in characters.
MAX_TEXT_LENGTH = 100


@dataclass(frozen=True)
class _Kind:
    """What a field of one physical kind expects.

    Parameters
    ----------
    label : str
        Noun phrase for messages, e.g. ``"a length"``.
    example : str
        A typical value with a unit, e.g. ``"6.51 cm"``.
    si_unit : str
        The SI unit a bare number is read in, as written for people.
    pint_unit : str
        The same unit as pint parses it.
    radian_powers : frozenset of int
        Allowed powers of the radian in the root units of a given value (pint
        treats the radian as dimensionless, so this is checked separately).
    needs_unit : bool
        A bare number other than 0 is refused: the value must carry a unit.
    """

    label: str
    example: str
    si_unit: str
    pint_unit: str
    radian_powers: frozenset[int] = frozenset({0})
    needs_unit: bool = False


_KINDS: dict[str, _Kind] = {
    "length": _Kind("a length", "6.51 cm", "m", "m"),
    "mass": _Kind("a mass", "4.94 kg", "kg", "kg"),
    "inertia": _Kind("a moment of inertia", "0.05 kg m^2", "kg m^2", "kg*m^2"),
    "area": _Kind("an area", "12.5 cm^2", "m^2", "m^2"),
    "second_moment": _Kind("a second moment of area", "1e-3 in^4", "m^4", "m^4"),
    "modulus": _Kind("a modulus", "200 GPa", "Pa", "Pa"),
    "pressure": _Kind("a pressure", "200 GPa", "Pa", "Pa"),
    "density": _Kind("a density", "7850 kg/m^3", "kg/m^3", "kg/m^3"),
    "stiffness": _Kind("a stiffness", "9983 lbf/in", "N/m", "N/m"),
    "damping": _Kind("a damping coefficient", "1.63 lbf s/in", "N s/m", "N*s/m"),
    "angular_stiffness": _Kind(
        "an angular stiffness", "1e5 N m/rad", "N m/rad", "N*m/rad", frozenset({-1, 0})
    ),
    "angular_damping": _Kind(
        "an angular damping coefficient",
        "10 N m s/rad",
        "N m s/rad",
        "N*m*s/rad",
        frozenset({-1, 0}),
    ),
    "speed": _Kind("an angular speed", "9200 rpm", "rad/s", "rad/s", frozenset({1}), needs_unit=True),
    "angle": _Kind("an angle", "30 deg", "rad", "rad", frozenset({1})),
    "unbalance": _Kind("an unbalance", "50 g mm", "kg m", "kg*m"),
    "acceleration": _Kind("an acceleration", "9.81 m/s^2", "m/s^2", "m/s^2"),
    "force": _Kind("a force", "2.5 kN", "N", "N"),
    "viscosity": _Kind("a dynamic viscosity", "0.02 Pa s", "Pa s", "Pa*s"),
    "dimensionless": _Kind("a plain number", "0.29", "1", "dimensionless"),
}

#: The quantity kinds :func:`to_si` understands.
KINDS: tuple[str, ...] = tuple(_KINDS)

#: The SI unit a bare number of each kind is read in.
SI_UNITS: dict[str, str] = {name: kind.si_unit for name, kind in _KINDS.items()}

#: The kinds whose values must carry a unit (a bare number other than 0 is refused).
UNIT_REQUIRED: frozenset[str] = frozenset(name for name, kind in _KINDS.items() if kind.needs_unit)

_NUMBER = r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?"
_UNIT_NAME = r"(?:[A-Za-z\u00b5\u03bc_][A-Za-z0-9\u00b5\u03bc_]*|%)"
_POWER = r"(?:\s*(?:\^|\*\*)\s*-?\d{1,2})?"
_FACTOR = rf"(?:{_UNIT_NAME}{_POWER})"
_UNIT = rf"(?:1\s*/\s*)?{_FACTOR}(?:(?:\s*[*/]\s*|\s+){_FACTOR})*"
_QUANTITY_RE = re.compile(rf"^\s*(?P<number>{_NUMBER})\s*(?P<unit>{_UNIT})?\s*$")
# The same syntax without named groups, for JSON Schema (ECMA-262 regex).
_QUANTITY_PATTERN = rf"^\s*{_NUMBER}\s*(?:{_UNIT})?\s*$"
# A number with a unit, or a zero without one (for kinds that need a unit).
_QUANTITY_WITH_UNIT_PATTERN = (
    rf"^\s*(?:{_NUMBER}(?![eE][+-]?\d)\s*{_UNIT}|[+-]?(?:0+(?:\.0*)?|\.0+)(?:[eE][+-]?\d+)?)\s*$"
)


class UnitError(ValueError):
    """A value that is not a quantity of the expected kind."""


@lru_cache(maxsize=1)
def registry() -> pint.UnitRegistry:
    """The one pint unit registry of asymrotor, created on first use.

    Besides pint's defaults it knows ``rev`` (revolution) and ``lbm`` (pound
    mass), and reads ``mil`` and ``mils`` as a thousandth of an inch (pint's
    ``thou``), not as pint's angular mil.  pint caches its parsed definition
    files in the user's cache folder (``cache_folder=":auto:"``); where that
    cannot be written the registry is built in memory, silently.

    Returns
    -------
    pint.UnitRegistry
    """
    import pint

    try:
        # pint's own cache of its parsed definitions (":auto:", the user's cache folder, XDG_CACHE_HOME
        # respected): 0.16 s -> 0.03 s per process
        units = pint.UnitRegistry(cache_folder=":auto:", preprocessors=[_mil_is_a_thou])
    except Exception:  # noqa: BLE001 - a cache must never stop the tool: no writable folder (HOME unset,
        # read-only), or a file another process is writing; build the registry in memory, silently
        units = pint.UnitRegistry(preprocessors=[_mil_is_a_thou])
    units.define("rev = revolution")
    units.define("lbm = pound")
    return units


_MIL = re.compile(r"(?<![A-Za-z0-9_\u00b5\u03bc])mils?(?![A-Za-z0-9_])")


def _mil_is_a_thou(text: str) -> str:
    """pint preprocessor: ``mil``/``mils`` as whole words become ``thou`` (0.001 in)."""
    return _MIL.sub("thou", text)


def to_si(value: Any, kind: str, *, require_unit: bool = False) -> float:
    """Convert a rotor-file value to an SI float of the given kind.

    Parameters
    ----------
    value : real number or str
        A bare number (int, float, numpy scalar; read in the SI unit of
        ``kind``) or a string of a number and a unit, e.g. ``"6.51 cm"``.
        Booleans are refused.  For a kind in :data:`UNIT_REQUIRED` (speeds)
        a bare number other than 0 is refused.
    kind : str
        One of :data:`KINDS`, e.g. ``"length"`` [m], ``"stiffness"`` [N/m],
        ``"speed"`` [rad/s, hertz read as revolutions per second].
    require_unit : bool
        Refuse a bare number other than 0 for every dimensional kind, not
        only for speeds (command-line values).

    Returns
    -------
    float
        The value in the SI unit of ``kind`` (see :data:`SI_UNITS`).

    Raises
    ------
    UnitError
        For a value of another type, a non-number, an unknown unit, a unit of
        the wrong dimension, a value that is not finite, or a bare number
        where a unit is required.
    KeyError
        For an unknown ``kind`` (a programming error).
    """
    spec = _KINDS[kind]
    needs_unit = spec.needs_unit or (require_unit and spec.si_unit != "1")
    if isinstance(value, bool) or not isinstance(value, (numbers.Real, str)):
        raise UnitError(_expected(spec, _describe(value), needs_unit))
    has_unit = False
    if isinstance(value, str):
        number, has_unit = _from_text(value, kind, needs_unit)
    else:
        try:
            number = float(value)
        except OverflowError:
            number = math.inf
    if not math.isfinite(number):
        raise UnitError(_expected(spec, f"{_describe(value)} (not a finite number)", needs_unit))
    if needs_unit and not has_unit and number != 0.0:
        raise UnitError(_expected(spec, f"{_describe(value)} ({_bare_problem(spec, value)})", True))
    return number


def _bare_problem(spec: _Kind, value: Any) -> str:
    """Why a bare number is refused, with the value written in two units."""
    text = value.strip() if isinstance(value, str) else (
        repr(float(value)) if isinstance(value, float) else str(value))
    example_unit = spec.example.split(" ", 1)[1]
    written = f'"{text} {example_unit}" or "{text} {spec.si_unit}"'
    if spec.needs_unit:
        return f"a bare number: a speed must carry its unit, e.g. {written}"
    return f"a bare number: give the unit, e.g. {written}"


def is_quantity_text(text: str) -> bool:
    """Whether a string looks like a number with an optional unit.

    Only the syntax is checked; the unit is not looked up.

    Parameters
    ----------
    text : str

    Returns
    -------
    bool
    """
    return len(text) <= MAX_TEXT_LENGTH and _QUANTITY_RE.match(text) is not None


def quantity_json_schema(kind: str) -> dict[str, Any]:
    """JSON Schema of a field of the given kind: a number or a unit string.

    Parameters
    ----------
    kind : str
        One of :data:`KINDS`.

    Returns
    -------
    dict
    """
    spec = _KINDS[kind]
    noun = spec.label[spec.label.index(" ") + 1:]
    if spec.needs_unit:
        return {
            "anyOf": [
                {"type": "number", "const": 0},
                {"type": "string", "pattern": _QUANTITY_WITH_UNIT_PATTERN, "maxLength": MAX_TEXT_LENGTH},
            ],
            "description": f'{noun}: a string with a unit, e.g. "{spec.example}" (a bare number must be 0)',
        }
    return {
        "anyOf": [
            {"type": "number"},
            {"type": "string", "pattern": _QUANTITY_PATTERN, "maxLength": MAX_TEXT_LENGTH},
        ],
        "description": f'{noun}: a number in {spec.si_unit} or a string with a unit, e.g. "{spec.example}"',
    }


def kind_label(kind: str) -> str:
    """Noun phrase naming a kind in messages, e.g. ``"a length"``.

    Parameters
    ----------
    kind : str
        One of :data:`KINDS`.

    Returns
    -------
    str
    """
    return _KINDS[kind].label


def describe_value(value: Any) -> str:
    """A short, one-line, YAML-flavoured description of a value, for messages.

    Parameters
    ----------
    value : Any
        A value as read from YAML (str, int, float, bool, None, list, dict).

    Returns
    -------
    str
        E.g. ``"5 s"`` (quoted), ``-4.94``, ``true``, ``null (no value)``,
        ``a list``.
    """
    return _describe(value)


def _from_text(text: str, kind: str, needs_unit: bool) -> tuple[float, bool]:
    """(number in SI, whether a unit was given) of a quantity string."""
    spec = _KINDS[kind]
    match = _QUANTITY_RE.match(text) if len(text) <= MAX_TEXT_LENGTH else None
    if match is None:
        hint = _hyphen_hint(text, kind)
        problem = hint if hint else "not a number with a unit"
        raise UnitError(_expected(spec, f"{_describe(text)} ({problem})", needs_unit))
    number = float(match["number"])
    unit = match["unit"]
    if unit is None:
        return number, False
    return number * _si_factor(match["number"], unit, kind, text, needs_unit), True


def _si_factor(number: str, unit: str, kind: str, text: str, needs_unit: bool) -> float:
    """Factor from ``unit`` to the SI unit of ``kind``; ``number``, ``text`` for messages."""
    try:
        return _cached_si_factor(" ".join(unit.split()), kind)
    except _FactorProblem as problem:
        reason = str(problem)
        hint = _unit_hint(number, " ".join(unit.split()), kind)
        if hint:
            reason = f"{reason}: {hint}"
        raise UnitError(_expected(_KINDS[kind], f"{_describe(text)} ({reason})", needs_unit)) from None


# --------------------------------------------------------------------------
# hints for units that are easy to get wrong
# --------------------------------------------------------------------------

_POUND_MASS = re.compile(r"(?<![A-Za-z0-9_])(?:lbs?|pounds?)(?![A-Za-z0-9_])")
_HYPHEN = re.compile(r"(?<=[A-Za-z0-9_\u00b5\u03bc])-(?=[A-Za-z_\u00b5\u03bc])")


def _fits(unit: str, kind: str) -> bool:
    try:
        _cached_si_factor(unit, kind)
    except _FactorProblem:
        return False
    return True


def _unit_hint(number: str, unit: str, kind: str) -> str | None:
    """What to write instead of a unit that does not fit ``kind``, if it is a known slip."""
    if _POUND_MASS.search(unit):
        fixed = _POUND_MASS.sub("lbf", unit)
        if _fits(fixed, kind):
            return f'"lb" is a pound of mass; write "{number} {fixed}" (pound-force)'
    if kind == "angle" and _MIL.search(unit):
        return '"mil" is a thousandth of an inch (a length) here; write an angle in mrad or deg'
    return None


def _hyphen_hint(text: str, kind: str) -> str | None:
    """The suggestion for ``"1.63 lbf-s/in"``: a hyphen between units is no product."""
    if len(text) > MAX_TEXT_LENGTH:
        return None
    match = re.match(rf"^\s*(?P<number>{_NUMBER})\s*(?P<unit>.*?)\s*$", text)
    if match is None or not _HYPHEN.search(match["unit"]):
        return None
    unit = _HYPHEN.sub("*", match["unit"])
    if not _QUANTITY_RE.match(f"{match['number']} {unit}"):
        return None
    reading = 'a "-" between units is not a product'
    unit = " ".join(unit.split())
    if _fits(unit, kind):
        return f'{reading}; write "{match["number"]} {unit}"'
    hint = _unit_hint(match["number"], unit, kind)
    if hint and hint.startswith('"lb"'):
        return f"{reading}, and {hint}"
    return f'{reading}; write "*" or a space between units'


class _FactorProblem(Exception):
    """Why a unit does not fit a kind (completed into a UnitError message)."""


@lru_cache(maxsize=512)
def _cached_si_factor(unit: str, kind: str) -> float:
    spec = _KINDS[kind]
    units = registry()
    try:
        quantity = units.parse_expression(unit)
    except Exception as error:  # pint raises many types for text it cannot read
        undefined = getattr(error, "unit_names", None) or getattr(error, "args", [None])
        name = undefined[0] if undefined else unit
        if type(error).__name__ == "UndefinedUnitError":
            raise _FactorProblem(f'unknown unit "{name}"') from None
        raise _FactorProblem(f'cannot read the unit "{unit}"') from None
    if not hasattr(quantity, "dimensionality"):
        raise _FactorProblem(f'cannot read the unit "{unit}"')
    target = units.parse_expression(spec.pint_unit)
    if quantity.dimensionality != target.dimensionality:
        raise _FactorProblem(f"dimension {_dimension_text(quantity)}")
    radians = dict(quantity.to_root_units().unit_items()).get("radian", 0)
    if kind == "speed" and radians == 0:
        return _hertz_factor(quantity)
    if radians not in spec.radian_powers:
        raise _FactorProblem(_radian_problem(spec, radians))
    factor = float(quantity.to(spec.pint_unit).magnitude)
    if not math.isfinite(factor) or factor == 0.0:
        raise _FactorProblem(f'cannot use the unit "{unit}"')
    return factor


def _hertz_factor(quantity: pint.Quantity) -> float:
    """SI factor of a speed in hertz-like units, read as revolutions per second."""
    names = [name for name, _ in quantity.unit_items()]
    if not names or not all(name.endswith("hertz") for name in names):
        raise _FactorProblem("a speed needs an angle per time: write rad/s, rev/s, rpm or Hz")
    return float(quantity.to("1/s").magnitude) * 2.0 * math.pi


def _radian_problem(spec: _Kind, radians: float) -> str:
    if 1 in spec.radian_powers and radians == 0:
        return "a number without an angle unit"
    return "the angle units do not fit"


def _dimension_text(quantity: pint.Quantity) -> str:
    text = str(quantity.dimensionality)
    return "dimensionless" if text == "dimensionless" else text


def _expected(spec: _Kind, got: str, needs_unit: bool = False) -> str:
    if spec.si_unit == "1":
        return f'expected {spec.label} (e.g. {spec.example}), got {got}'
    if needs_unit or spec.needs_unit:
        return f'expected {spec.label} with a unit (e.g. "{spec.example}"), got {got}'
    return (
        f'expected {spec.label} (e.g. "{spec.example}" or a number in {spec.si_unit}), '
        f"got {got}"
    )


def _describe(value: Any) -> str:
    """A short YAML-flavoured description of a value, for messages."""
    if value is None:
        return "null (no value)"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        shown = value if len(value) <= 40 else value[:37] + "..."
        return json.dumps(shown, ensure_ascii=False)
    if isinstance(value, int):
        return str(value) if abs(value) < 10**30 else "a huge integer"
    if isinstance(value, float):
        return repr(value).replace("inf", ".inf").replace("nan", ".nan")
    if isinstance(value, (list, tuple)):
        return "a list"
    if isinstance(value, dict):
        return "a mapping"
    return f"a {type(value).__name__}"
