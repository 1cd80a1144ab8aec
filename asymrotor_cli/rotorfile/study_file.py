"""Reading a study file: validated, its base rotor read, every quantity in SI.

A problem is reported as for rotor files: one line with the study file, the
line, the field path and what was expected.  A parameter path that the base
rotor does not have, or a value of the wrong kind for the field it
addresses, is reported at the study file's line.
"""

from __future__ import annotations

import hashlib
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from asymrotor_cli.errors import AsymrotorError, OptionError, RotorFileError
from asymrotor_cli.rotorfile import safe_yaml, units
from asymrotor_cli.rotorfile.document import RotorDocument, read_rotor_document
from asymrotor_cli.rotorfile.field_paths import FieldPath, LineMap, format_path
from asymrotor_cli.rotorfile.parameters import (
    get_parameter,
    parameter_kind,
    set_parameter,
)
from asymrotor_cli.rotorfile.study_spec import (
    Distribution,
    StudyFileSpec,
    StudyParameter,
)
from asymrotor_cli.rotorfile.validation import validate_data

__all__ = [
    "SampledDistribution",
    "ResolvedParameter",
    "ResolvedAnalysis",
    "StudyDefinition",
    "read_study",
]

_BAND = re.compile(r"^\s*(?P<nominal>.+?)\s*(?:\+-|\+/-|±)\s*(?P<tolerance>.+?)\s*$")


@dataclass(frozen=True)
class SampledDistribution:
    """A distribution with its numbers in SI.

    Parameters
    ----------
    type : {"uniform", "log-uniform", "normal", "truncated-normal", "lognormal"}
        A tolerance band is given as the uniform or normal distribution it stands for.
    values : tuple of (str, float)
        Its numbers: low/high (uniform, log-uniform), mean/std, mean/std/low/high, median/sigma, in
        the SI unit of the parameter (sigma of a lognormal is a plain number).
    """

    type: str
    values: tuple[tuple[str, float], ...]

    def __getitem__(self, key: str) -> float:
        return dict(self.values)[key]


@dataclass(frozen=True)
class ResolvedParameter:
    """One varied parameter: its rotor-file paths, quantity kind and values or distribution (SI)."""

    name: str
    paths: tuple[str, ...]
    kind: str
    nominal: float
    distribution: SampledDistribution | None = None
    grid_values: tuple[float, ...] | None = None

    @property
    def si_unit(self) -> str:
        """The SI unit of the parameter's values, as written for people (e.g. ``"N s/m"``)."""
        return units.SI_UNITS[self.kind]


@dataclass(frozen=True)
class ResolvedAnalysis:
    """The analysis per case, SI: speeds [rad/s], a scanned parameter in its SI unit."""

    type: str
    speed_from: float | None = None
    speed_to: float | None = None
    speed_count: int | None = None
    running_speeds: tuple[float, ...] = ()
    scan_paths: tuple[str, ...] = ()
    scan_kind: str | None = None
    scan_from: float | None = None
    scan_to: float | None = None
    scan_count: int = 11


@dataclass(frozen=True)
class StudyDefinition:
    """A study file read, validated and resolved against its base rotor.

    Parameters
    ----------
    name : str
        The study's name (file stem by default); output files start with it.
    path : str
        The study file as given.
    sha256 : str
        SHA-256 of the study file's bytes.
    rotor : RotorDocument
        The base rotor file as read, with the study's fixed settings already
        written into its data.
    parameters : tuple of ResolvedParameter
    method : str
        Sampling method.
    cases : int or None
        Cases (monte-carlo, latin-hypercube) or the Sobol base count N.
    seed : int
    analysis : ResolvedAnalysis
    batch_size : int or None
    fixed : tuple of (str, value)
        The fixed settings as written.
    """

    name: str
    path: str
    sha256: str
    rotor: RotorDocument
    parameters: tuple[ResolvedParameter, ...]
    method: str
    cases: int | None
    seed: int
    analysis: ResolvedAnalysis
    batch_size: int | None
    fixed: tuple[tuple[str, Any], ...] = ()


class _Located:
    """Raises errors of the study file at the line of a field path."""

    def __init__(self, source: str, lines: LineMap) -> None:
        self.source = source
        self.lines = lines

    def error(self, path: FieldPath, message: str) -> RotorFileError:
        return RotorFileError(self.source, message, self.lines.line(path), format_path(path) or None)

    def si(self, value: Any, kind: str, path: FieldPath) -> float:
        try:
            return units.to_si(value, kind)
        except units.UnitError as error:
            raise self.error(path, str(error)) from None


def read_study(path: str | os.PathLike[str]) -> StudyDefinition:
    """Read, validate and resolve a study file.

    Parameters
    ----------
    path : str or path-like
        The study file (YAML).  Its ``rotor`` is read relative to the study
        file's folder.

    Returns
    -------
    StudyDefinition

    Raises
    ------
    RotorFileError
        For any problem with the study file or its base rotor file.
    """
    label = os.fspath(path)
    raw_bytes = safe_yaml.read_limited_bytes(Path(label), label)
    data, lines = safe_yaml.parse_yaml(safe_yaml.decode_text(raw_bytes, label), label)
    if not isinstance(data, dict):
        raise RotorFileError(label, "expected a mapping with rotor, parameters and sampling at the top level, "
                             f"got {units.describe_value(data)} (see docs/studies.md)", lines.line(()))
    spec: StudyFileSpec = validate_data(data, label, lines, StudyFileSpec)
    where = _Located(label, lines)
    rotor_path = Path(label).parent / spec.rotor
    try:
        rotor = read_rotor_document(rotor_path)
    except RotorFileError as error:
        if not rotor_path.is_file():
            raise where.error(("rotor",), f"cannot read the base rotor file {os.fspath(rotor_path)!r}: "
                              f"{error.message}") from None
        raise
    base = _fixed_data(rotor, spec, where)
    parameters = tuple(_parameter(base, p, k, where) for k, p in enumerate(spec.parameters))
    taken: dict[str, str] = {}
    for parameter in parameters:
        for each in parameter.paths:
            if each in taken:
                raise where.error(("parameters",), f'the path "{each}" is set by both "{taken[each]}" and "{parameter.name}"')
            taken[each] = parameter.name
    analysis = _analysis(base, spec, where, taken)
    document = RotorDocument(rotor.path, rotor.sha256, base, rotor.lines)
    return StudyDefinition(
        name=spec.name or Path(label).stem,
        path=label,
        sha256=hashlib.sha256(raw_bytes).hexdigest(),
        rotor=document,
        parameters=parameters,
        method=spec.sampling.method,
        cases=spec.sampling.cases,
        seed=spec.sampling.seed,
        analysis=analysis,
        batch_size=spec.batch_size,
        fixed=tuple(spec.fixed.items()),
    )


def _fixed_data(rotor: RotorDocument, spec: StudyFileSpec, where: _Located) -> dict[str, Any]:
    """The base rotor's data with the fixed settings written in, checked to build."""
    from asymrotor_cli.rotorfile.assembly import model_from_data

    data: dict[str, Any] = rotor.data
    for key, value in spec.fixed.items():
        try:
            data = set_parameter(data, key, value)
        except OptionError as error:
            raise where.error(("fixed", key), str(error)) from None
    if not spec.fixed:
        model_from_data(data, rotor.path)  # the base rotor's own problems, reported as for any rotor file
        return data
    try:
        model_from_data(data, rotor.path)
    except AsymrotorError as error:
        raise where.error(("fixed",), f"the base rotor with the fixed settings is not valid: {error}") from None
    return data


def _kind(base: Mapping[str, Any], paths: tuple[str, ...], field: FieldPath, where: _Located) -> tuple[str, float]:
    kinds: dict[str, str] = {}
    try:
        for each in paths:
            kinds[each] = parameter_kind(base, each)
        nominal = get_parameter(base, paths[0])  # the value the file gives the first path
    except OptionError as error:
        raise where.error(field, str(error)) from None
    if len(set(kinds.values())) > 1:
        listing = ", ".join(f"{p} ({units.kind_label(k)})" for p, k in kinds.items())
        raise where.error(field, f"paths moved together must hold the same kind of quantity, got {listing}")
    return next(iter(kinds.values())), nominal


def _parameter(base: Mapping[str, Any], parameter: StudyParameter, k: int, where: _Located) -> ResolvedParameter:
    at: FieldPath = ("parameters", k)
    field: FieldPath = (*at, "path" if parameter.path is not None else "paths")
    kind, nominal = _kind(base, parameter.rotor_paths, field, where)
    if parameter.distribution is not None:
        distribution = _distribution(parameter.distribution, kind, (*at, "distribution"), where)
        return ResolvedParameter(parameter.name, parameter.rotor_paths, kind, nominal, distribution=distribution)
    if parameter.grid is not None:
        import numpy as np

        grid = parameter.grid
        first = where.si(grid.from_, kind, (*at, "grid", "from"))
        last = where.si(grid.to, kind, (*at, "grid", "to"))
        if grid.count > 1 and first == last:
            raise where.error((*at, "grid", "to"), "from and to are the same value; use values for a single value")
        if grid.spacing == "log":
            if not (first > 0 and last > 0):
                raise where.error((*at, "grid", "from"), "log spacing needs positive from and to")
            values = np.geomspace(first, last, grid.count) if grid.count > 1 else np.array([first])
        else:
            values = np.linspace(first, last, grid.count) if grid.count > 1 else np.array([first])
        return ResolvedParameter(parameter.name, parameter.rotor_paths, kind, nominal,
                                 grid_values=tuple(float(v) for v in values))
    values = tuple(where.si(v, kind, (*at, "values", j)) for j, v in enumerate(parameter.values or ()))
    return ResolvedParameter(parameter.name, parameter.rotor_paths, kind, nominal, grid_values=values)


def _distribution(given: Distribution, kind: str, at: FieldPath, where: _Located) -> SampledDistribution:
    def si(key: str) -> float:
        return where.si(getattr(given, key), kind, (*at, key))

    kind_name = units.kind_label(kind)
    if given.type in ("uniform", "log-uniform"):
        low, high = si("low"), si("high")
        if not high > low:
            raise where.error((*at, "high"), f"expected high above low ({low:.6g} {units.SI_UNITS[kind]}), got {high:.6g}")
        if given.type == "log-uniform" and not low > 0:
            raise where.error((*at, "low"), f"a log-uniform distribution needs a positive low, got {given.low!r}")
        return SampledDistribution(given.type, (("low", low), ("high", high)))
    if given.type in ("normal", "truncated-normal"):
        mean, std = si("mean"), si("std")
        if not std > 0:
            raise where.error((*at, "std"), f"expected a positive standard deviation ({kind_name}), got {given.std!r}")
        if given.type == "normal":
            return SampledDistribution("normal", (("mean", mean), ("std", std)))
        low, high = si("low"), si("high")
        if not high > low:
            raise where.error((*at, "high"), f"expected high above low ({low:.6g} {units.SI_UNITS[kind]}), got {high:.6g}")
        return SampledDistribution("truncated-normal", (("mean", mean), ("std", std), ("low", low), ("high", high)))
    if given.type == "lognormal":
        median = si("median")
        if not median > 0:
            raise where.error((*at, "median"), f"expected a positive median, got {given.median!r}")
        return SampledDistribution("lognormal", (("median", median), ("sigma", float(given.sigma or 0.0))))
    match = _BAND.match(given.band or "")
    if match is None:
        raise where.error((*at, "band"), f'expected "nominal +- tolerance", e.g. "5.72 cm +- 0.05 mm", got {given.band!r}')
    nominal = where.si(match["nominal"], kind, (*at, "band"))
    tolerance = where.si(match["tolerance"], kind, (*at, "band"))
    if not tolerance > 0:
        raise where.error((*at, "band"), f"expected a positive tolerance, got {match['tolerance']!r}")
    if given.shape == "normal":
        return SampledDistribution("normal", (("mean", nominal), ("std", tolerance / 3.0)))
    return SampledDistribution("uniform", (("low", nominal - tolerance), ("high", nominal + tolerance)))


def _analysis(base: Mapping[str, Any], spec: StudyFileSpec, where: _Located, taken: Mapping[str, str]) -> ResolvedAnalysis:
    given = spec.analysis
    at: FieldPath = ("analysis",)
    speeds = {key: None if getattr(given, key) is None else where.si(getattr(given, key), "speed", (*at, key))
              for key in ("speed_from", "speed_to")}
    if speeds["speed_to"] is not None and not speeds["speed_to"] > (speeds["speed_from"] or 0.0):
        raise where.error((*at, "speed_to"), "expected speed_to above speed_from")
    if speeds["speed_from"] is not None and speeds["speed_from"] < 0:
        raise where.error((*at, "speed_from"), "expected a speed of 0 rpm or more")
    running = tuple(where.si(v, "speed", (*at, "running_speeds", j)) for j, v in enumerate(given.running_speeds))
    for j, speed in enumerate(running):
        if speed < 0:
            raise where.error((*at, "running_speeds", j), "expected a speed of 0 rpm or more")
    common = dict(type=given.type, speed_from=speeds["speed_from"], speed_to=speeds["speed_to"],
                  speed_count=given.speed_count, running_speeds=running)
    if given.type != "parameter-threshold":
        return ResolvedAnalysis(**common)  # type: ignore[arg-type]
    paths = tuple(dict.fromkeys(given.paths or ()))
    kind, _ = _kind(base, paths, (*at, "paths"), where)
    for each in paths:
        if each in taken:
            raise where.error((*at, "paths"), f'the path "{each}" is also the study parameter "{taken[each]}"')
    first = where.si(given.from_, kind, (*at, "from"))
    last = where.si(given.to, kind, (*at, "to"))
    if first == last:
        raise where.error((*at, "to"), "from and to are the same value")
    return ResolvedAnalysis(**common, scan_paths=paths, scan_kind=kind, scan_from=first,  # type: ignore[arg-type]
                            scan_to=last, scan_count=given.count or 11)
