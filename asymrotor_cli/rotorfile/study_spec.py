"""The study file format as frozen pydantic models (docs/studies.md).

A study file names a base rotor file, the rotor-file parameters to vary and
how (a distribution or a grid of values), how to sample them and which
analysis to run per case.  The quantities in it take the unit of the rotor
field they address, which is known only once the base rotor file is read,
so they are kept here as written (a number in SI or a string with a unit)
and converted by :mod:`asymrotor_cli.rotorfile.study_file`.
"""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal

from pydantic import BeforeValidator, Field, WithJsonSchema, model_validator

from asymrotor_cli.rotorfile import units
from asymrotor_cli.rotorfile.quantities import (
    FrozenModel,
    Name,
    PathError,
    bounded_text,
)

__all__ = [
    "MAX_CASES",
    "MAX_PARAMETERS",
    "DISTRIBUTION_TYPES",
    "SAMPLING_METHODS",
    "ANALYSIS_TYPES",
    "Distribution",
    "ValueGrid",
    "StudyParameter",
    "Sampling",
    "StudyAnalysis",
    "StudyFileSpec",
    "study_file_schema",
]

#: Most cases one study may have (a design larger than this is refused before any work).
MAX_CASES: int = 1_000_000
#: Most parameters one study may vary.
MAX_PARAMETERS: int = 32
#: Most values one grid axis may have.
MAX_GRID_VALUES: int = 1000
#: Most rotor-file paths one parameter, or the fixed settings, may hold.
MAX_PATHS: int = 64

DISTRIBUTION_TYPES: tuple[str, ...] = ("uniform", "log-uniform", "normal", "truncated-normal", "lognormal", "tolerance")
SAMPLING_METHODS: tuple[str, ...] = ("monte-carlo", "latin-hypercube", "sobol", "grid")
ANALYSIS_TYPES: tuple[str, ...] = ("threshold", "parameter-threshold", "peak-real")


def _value_validator(value: Any) -> float | str:
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise ValueError(f'expected a number or a quantity with a unit (e.g. "5.72 cm"), got {units.describe_value(value)}')
    if isinstance(value, str):
        if len(value) > units.MAX_TEXT_LENGTH:
            raise ValueError(f"expected a quantity of at most {units.MAX_TEXT_LENGTH} characters, got {len(value)}")
        return value
    if not math.isfinite(value):
        raise ValueError(f"expected a finite number, got {value}")
    return value


#: A quantity as written: a number in the SI unit of the field it goes to, or a string with a unit.
Value = Annotated[
    Any,
    BeforeValidator(_value_validator),
    WithJsonSchema({"type": ["number", "string"],
                    "description": 'a number in the SI unit of the addressed field, or a string with a unit, e.g. "5.72 cm"'}),
]


def _positive_count(limit: int) -> Any:
    def check(value: Any) -> int:
        if isinstance(value, int) and not isinstance(value, bool) and 1 <= value <= limit:
            return value
        raise ValueError(f"expected a whole number from 1 to {limit}, got {units.describe_value(value)}")

    return Annotated[int, BeforeValidator(check),
                     WithJsonSchema({"type": "integer", "minimum": 1, "maximum": limit})]


def _ratio_validator(value: Any) -> float:
    if isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value) and value > 0:
        return float(value)
    raise ValueError(f"expected a positive number, got {units.describe_value(value)}")


PositiveNumber = Annotated[float, BeforeValidator(_ratio_validator), WithJsonSchema({"type": "number", "exclusiveMinimum": 0})]
PathText = bounded_text(300)

# which keys each distribution needs (the rest must be absent)
_DISTRIBUTION_KEYS: dict[str, tuple[str, ...]] = {
    "uniform": ("low", "high"),
    "log-uniform": ("low", "high"),
    "normal": ("mean", "std"),
    "truncated-normal": ("mean", "std", "low", "high"),
    "lognormal": ("median", "sigma"),
    "tolerance": ("band",),
}
_OPTIONAL_KEYS: dict[str, tuple[str, ...]] = {"tolerance": ("shape",)}


class Distribution(FrozenModel):
    """The distribution of one sampled parameter.

    ``uniform`` (low, high); ``log-uniform`` (low, high, both positive:
    uniform in the logarithm, for quantities known to a factor, such as
    bearing coefficients); ``normal`` (mean, std); ``truncated-normal``
    (mean, std, low, high); ``lognormal`` (median, sigma: the standard
    deviation of the logarithm, a plain number); ``tolerance`` (band:
    ``"5.72 cm +- 0.05 mm"``, uniform over the band, or with
    ``shape: normal`` normal with the band at three standard deviations).
    """

    type: Literal["uniform", "log-uniform", "normal", "truncated-normal", "lognormal", "tolerance"] = Field(
        description="uniform, log-uniform, normal, truncated-normal, lognormal or tolerance")
    low: Value | None = Field(None, description="lower bound (uniform, log-uniform, truncated-normal)")
    high: Value | None = Field(None, description="upper bound (uniform, log-uniform, truncated-normal)")
    mean: Value | None = Field(None, description="mean (normal, truncated-normal: of the untruncated normal)")
    std: Value | None = Field(None, description="standard deviation (normal, truncated-normal), same kind as the mean")
    median: Value | None = Field(None, description="median (lognormal), positive")
    sigma: PositiveNumber | None = Field(None, description="standard deviation of the natural logarithm (lognormal) [-]")
    band: PathText | None = Field(None, description='nominal +- tolerance, e.g. "5.72 cm +- 0.05 mm" (tolerance)')
    shape: Literal["uniform", "normal"] | None = Field(
        None, description="tolerance only: uniform over the band (default) or normal with the band at 3 standard deviations")

    @model_validator(mode="after")
    def _keys(self) -> Distribution:
        needed = _DISTRIBUTION_KEYS[self.type]
        allowed = needed + _OPTIONAL_KEYS.get(self.type, ())
        for key in needed:
            if getattr(self, key) is None:
                raise PathError((key,), f'missing required key "{key}": a {self.type} distribution needs '
                                + ", ".join(needed))
        for key in ("low", "high", "mean", "std", "median", "sigma", "band", "shape"):
            if key not in allowed and getattr(self, key) is not None:
                raise PathError((key,), f'a {self.type} distribution takes no "{key}"; it takes '
                                + ", ".join(allowed))
        return self


class ValueGrid(FrozenModel):
    """Evenly spaced values of one grid parameter, ends included."""

    from_: Value = Field(alias="from", description="first value")
    to: Value = Field(description="last value")
    count: _positive_count(MAX_GRID_VALUES) = Field(description="number of values")  # type: ignore[valid-type]
    spacing: Literal["linear", "log"] = Field("linear", description="linear or log (geometric) spacing")


class StudyParameter(FrozenModel):
    """One varied quantity: one or more rotor-file paths that take the same value."""

    name: Name = Field(description="column name of the parameter in the tables")
    path: PathText | None = Field(None, description="the rotor-file parameter path, e.g. supports.bearing_left.damping")
    paths: tuple[PathText, ...] | None = Field(
        None, description="several rotor-file paths moved together (they take the same value)")
    distribution: Distribution | None = Field(None, description="for monte-carlo, latin-hypercube and sobol sampling")
    grid: ValueGrid | None = Field(None, description="for grid sampling: evenly spaced values")
    values: tuple[Value, ...] | None = Field(None, description="for grid sampling: the values, as listed")

    @model_validator(mode="after")
    def _one_of_each(self) -> StudyParameter:
        if (self.path is None) == (self.paths is None):
            raise PathError(("path",), "give exactly one of path (one rotor-file path) and paths (a list moved together)")
        if self.paths is not None and not 1 <= len(self.paths) <= MAX_PATHS:
            raise PathError(("paths",), f"expected 1 to {MAX_PATHS} paths, got {len(self.paths)}")
        given = [key for key in ("distribution", "grid", "values") if getattr(self, key) is not None]
        if len(given) != 1:
            raise PathError(("distribution",), "give exactly one of distribution, grid and values, got "
                            + (", ".join(given) if given else "none"))
        if self.values is not None and not 1 <= len(self.values) <= MAX_GRID_VALUES:
            raise PathError(("values",), f"expected 1 to {MAX_GRID_VALUES} values, got {len(self.values)}")
        return self

    @property
    def rotor_paths(self) -> tuple[str, ...]:
        """The rotor-file paths this parameter sets."""
        return (self.path,) if self.path is not None else tuple(dict.fromkeys(self.paths or ()))


class Sampling(FrozenModel):
    """How the parameters are sampled."""

    method: Literal["monte-carlo", "latin-hypercube", "sobol", "grid"] = Field(
        description="monte-carlo, latin-hypercube, sobol (Saltelli's scheme, for sensitivity indices) or grid")
    cases: _positive_count(MAX_CASES) | None = Field(  # type: ignore[valid-type]
        None, description="number of cases (monte-carlo, latin-hypercube); for sobol the base sample count N, "
        "a power of 2, giving N (D + 2) cases for D parameters; not for grid")
    seed: Annotated[int, Field(ge=0, le=2**63 - 1)] = Field(0, description="seed of the random streams")

    @model_validator(mode="after")
    def _cases(self) -> Sampling:
        if self.method == "grid":
            if self.cases is not None:
                raise PathError(("cases",), "a grid has as many cases as the product of its axes' value counts; "
                                "leave cases out")
        elif self.cases is None:
            raise PathError(("cases",), f'missing required key "cases" (the number of {self.method} cases)')
        elif self.method == "sobol" and self.cases & (self.cases - 1):
            raise PathError(("cases",), f"sobol sampling needs a power of 2 for cases (the base sample count N), "
                            f"got {self.cases}")
        return self


class StudyAnalysis(FrozenModel):
    """What is computed for each case."""

    type: Literal["threshold", "parameter-threshold", "peak-real"] = Field(
        "threshold", description="threshold (over a speed range), parameter-threshold (the value of a further "
        "parameter where the peak real part reaches zero) or peak-real (largest real part at given speeds)")
    speed_from: Value | None = Field(None, description="start of the speed range (default: the rotor file's)")
    speed_to: Value | None = Field(None, description="end of the speed range (default: the rotor file's)")
    speed_count: _positive_count(2001) | None = Field(None, description="number of grid speeds (default: the rotor file's)")  # type: ignore[valid-type]
    running_speeds: tuple[Value, ...] = Field(
        (), description="speeds at which the probability of instability is reported (threshold, peak-real)")
    paths: tuple[PathText, ...] | None = Field(
        None, description="parameter-threshold: the rotor-file paths of the scanned parameter, moved together")
    from_: Value | None = Field(None, alias="from", description="parameter-threshold: first value of the scanned parameter")
    to: Value | None = Field(None, description="parameter-threshold: last value of the scanned parameter")
    count: _positive_count(201) | None = Field(None, description="parameter-threshold: number of values on the curve (default 11)")  # type: ignore[valid-type]

    @model_validator(mode="after")
    def _keys(self) -> StudyAnalysis:
        scan = ("paths", "from_", "to", "count")
        if self.type == "parameter-threshold":
            for key in ("paths", "from_", "to"):
                if getattr(self, key) is None:
                    raise PathError((key.rstrip("_"),), f'missing required key "{key.rstrip("_")}" of a parameter-threshold analysis')
            if not 1 <= len(self.paths or ()) <= MAX_PATHS:
                raise PathError(("paths",), f"expected 1 to {MAX_PATHS} paths")
            if self.running_speeds:
                raise PathError(("running_speeds",), "a parameter-threshold analysis takes no running_speeds")
        else:
            for key in scan:
                if getattr(self, key) is not None:
                    raise PathError((key.rstrip("_"),), f'a {self.type} analysis takes no "{key.rstrip("_")}"')
        if self.type == "peak-real" and not self.running_speeds:
            raise PathError(("running_speeds",), "a peak-real analysis needs running_speeds (the speeds to evaluate)")
        if (self.speed_from is None) != (self.speed_to is None):
            raise PathError(("speed_to" if self.speed_to is None else "speed_from",),
                            "give both speed_from and speed_to, or neither")
        if len(self.running_speeds) > 100:
            raise PathError(("running_speeds",), f"at most 100 running speeds, got {len(self.running_speeds)}")
        return self


class StudyFileSpec(FrozenModel):
    """A study: a base rotor, the parameters varied, the sampling and the analysis per case."""

    rotor: PathText = Field(description="the base rotor file, relative to the study file")
    name: Name | None = Field(None, description="the study's name (default: the study file's stem)")
    description: bounded_text(2000) | None = Field(None, description="free text")  # type: ignore[valid-type]
    fixed: dict[PathText, Value] = Field(
        default_factory=dict, description="rotor-file paths set on the base rotor for every case, e.g. a mesh")
    parameters: tuple[StudyParameter, ...] = Field(description="the varied parameters")
    sampling: Sampling = Field(description="how the parameters are sampled")
    analysis: StudyAnalysis = Field(default_factory=StudyAnalysis, description="what is computed per case")
    batch_size: _positive_count(1000) | None = Field(  # type: ignore[valid-type]
        None, description="cases per task (default: sized to the study and the workers, at most 16)")

    @model_validator(mode="after")
    def _sizes(self) -> StudyFileSpec:
        if not 1 <= len(self.parameters) <= MAX_PARAMETERS:
            raise PathError(("parameters",), f"expected 1 to {MAX_PARAMETERS} parameters, got {len(self.parameters)}")
        if len(self.fixed) > MAX_PATHS:
            raise PathError(("fixed",), f"at most {MAX_PATHS} fixed paths, got {len(self.fixed)}")
        seen: dict[str, int] = {}
        for k, parameter in enumerate(self.parameters):
            if parameter.name in seen:
                raise PathError(("parameters", k, "name"), f'parameter name "{parameter.name}" is used twice')
            seen[parameter.name] = k
            sampled = parameter.distribution is not None
            if self.sampling.method == "grid" and sampled:
                raise PathError(("parameters", k, "distribution"),
                                "grid sampling takes a grid or values for every parameter, not a distribution")
            if self.sampling.method != "grid" and not sampled:
                raise PathError(("parameters", k, "grid" if parameter.grid is not None else "values"),
                                f"{self.sampling.method} sampling takes a distribution for every parameter")
        if self.sampling.method == "grid":
            total = math.prod(_axis_count(p) for p in self.parameters)
            if total > MAX_CASES:
                raise PathError(("parameters",), f"the grid has {total} cases; at most {MAX_CASES} are allowed")
        elif self.sampling.method == "sobol":
            total = (self.sampling.cases or 0) * (len(self.parameters) + 2)
            if total > MAX_CASES:
                raise PathError(("sampling", "cases"), f"N (D + 2) = {total} cases; at most {MAX_CASES} are allowed")
        return self


def _axis_count(parameter: StudyParameter) -> int:
    if parameter.grid is not None:
        return parameter.grid.count
    return len(parameter.values or ())


def study_file_schema() -> dict[str, Any]:
    """JSON Schema (draft 2020-12) of the study file format, for editors.

    Returns
    -------
    dict
    """
    schema = StudyFileSpec.model_json_schema(by_alias=True, mode="validation")
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": "asymrotor study file",
        "description": (
            "A study of one rotor file: parameters with distributions or grids, the sampling and the "
            "analysis per case. Quantities take the unit of the rotor field they address. See docs/studies.md."
        ),
        **{key: value for key, value in schema.items() if key not in ("title", "description")},
    }
