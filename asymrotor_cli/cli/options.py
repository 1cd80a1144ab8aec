"""Options shared by the asymrotor commands, and their conversion to SI."""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from enum import Enum
from pathlib import Path
from typing import Annotated, Any, Optional

import typer

from asymrotor_cli.cli.common import RPM_PER_RAD_S
from asymrotor_cli.errors import OptionError
from asymrotor_cli.model.limits import MAX_SCAN_VALUES, MAX_SPEED_COUNT

__all__ = [
    "Method",
    "EigMethod",
    "RotorArg",
    "OutOpt",
    "FromRpmOpt",
    "ToRpmOpt",
    "NoPlotOpt",
    "PlotFormat",
    "FormatOpt",
    "QuietOpt",
    "JsonOpt",
    "check_speed_options",
    "check_out",
    "MethodOpt",
    "EigMethodOpt",
    "FactorOpt",
    "AcceptOpt",
    "JobsOpt",
    "speeds_from_options",
    "worker_count",
    "parse_quantity",
    "parameter_interval",
    "MinOperatingOpt",
    "MaxOperatingOpt",
    "operating_range",
    "MAX_SPEED_COUNT",
    "check_scan_count",
]


class Method(str, Enum):
    """Root-search method: transfer matrices, the dense reference formulation, or the Floquet reference."""

    tmm = "tmm"
    dense = "dense"
    floquet = "floquet"


class EigMethod(str, Enum):
    """Method of ``eig``: the two root searches, or the Floquet exponents of the dense model."""

    tmm = "tmm"
    dense = "dense"
    floquet = "floquet"


RotorArg = Annotated[Path, typer.Argument(help="Rotor file (YAML).", metavar="ROTOR", show_default=False)]


OutOpt = Annotated[
    Path, typer.Option("--out", help="Directory for output files (created if missing).")
]


FromRpmOpt = Annotated[
    Optional[float],
    typer.Option("--from-rpm", help="First speed [rpm]. Default: rotor file, else 0.", show_default=False),
]


ToRpmOpt = Annotated[
    Optional[float],
    typer.Option(
        "--to-rpm",
        help="Last speed [rpm]. Default: rotor file, else 1.5 x the second natural frequency at standstill.",
        show_default=False,
    ),
]


NoPlotOpt = Annotated[bool, typer.Option("--no-plot", help="Do not write plots.")]


class PlotFormat(str, Enum):
    """File format of the plots."""

    png = "png"
    svg = "svg"
    pdf = "pdf"


FormatOpt = Annotated[PlotFormat, typer.Option("--format", help="File format of the plots.")]


QuietOpt = Annotated[bool, typer.Option("--quiet", "-q", help="No progress bar and no summary.")]


JsonOpt = Annotated[bool, typer.Option("--json", help="Print the result as JSON on stdout.")]


def check_speed_options(from_rpm: float | None, to_rpm: float | None, count: int | None,
                        count_option: str = "--count", *,
                        other_rpm: Sequence[tuple[str, float | None]] = (),
                        one_rpm_message: bool = False) -> None:
    """Refuse a bad speed range before any file is read.

    Parameters
    ----------
    from_rpm, to_rpm : float or None
        The ``--from-rpm`` and ``--to-rpm`` options [rpm].
    count : int or None
        Number of speeds.
    count_option : str
        Name of the option that gave ``count``.
    other_rpm : sequence of (str, float or None)
        Further speed options [rpm], checked like the two ends, after them.
    one_rpm_message : bool
        Say "must be a non-negative number of rpm" for a speed that is
        negative or not finite (``response``), rather than "must be a finite
        number of rpm" and "must not be negative" apart (the other commands).

    Raises
    ------
    OptionError
        For a negative or non-finite speed, ``to_rpm`` not above ``from_rpm``,
        fewer than two speeds or more than :data:`MAX_SPEED_COUNT`.
    """
    for name, value in (("--from-rpm", from_rpm), ("--to-rpm", to_rpm), *other_rpm):
        if value is None:
            continue
        if one_rpm_message:
            if not (math.isfinite(value) and value >= 0):
                raise OptionError(f"{name} must be a non-negative number of rpm, got {value!r}")
            continue
        if not math.isfinite(value):
            raise OptionError(f"{name} must be a finite number of rpm, got {value!r}")
        if value < 0:
            raise OptionError(f"{name} must not be negative, got {value:g} rpm")
    if from_rpm is not None and to_rpm is not None and not to_rpm > from_rpm:
        raise OptionError(f"--to-rpm ({to_rpm:g}) must be above --from-rpm ({from_rpm:g})")
    if count is not None and count < 2:
        raise OptionError(f"{count_option} must be at least 2, got {count}")
    if count is not None and count > MAX_SPEED_COUNT:
        raise OptionError(
            f"{count_option} must be at most {MAX_SPEED_COUNT} (a finer grid adds nothing: "
            f"thresholds are located by root finding between grid speeds), got {count}"
        )


def check_scan_count(count: int, option: str) -> None:
    """Refuse a scan of fewer than 2 or more than :data:`~asymrotor_cli.model.limits.MAX_SCAN_VALUES` values."""
    if count < 2:
        raise OptionError(f"{option} must be at least 2, got {count}")
    if count > MAX_SCAN_VALUES:
        raise OptionError(
            f"{option} must be at most {MAX_SCAN_VALUES} (the crossings are located by root finding "
            f"between the values), got {count}"
        )


def check_out(out: Path, rotors: Sequence[Path] = ()) -> None:
    """Refuse an output directory that cannot be written, before any work.

    Parameters
    ----------
    out : Path
        The ``--out`` option; created if missing.
    rotors : sequence of Path
        The rotor files (their names go into output names and tables).

    Raises
    ------
    OptionError
        If it cannot be created or written.
    """
    from asymrotor_cli.outputs.atomic_files import check_writable_directory

    check_writable_directory(out, tuple(rotors))


MethodOpt = Annotated[
    Method,
    typer.Option(
        "--method",
        help="Transfer-matrix roots (tmm; Hill's method on anisotropic supports), the dense reference "
        "formulation, or the Floquet exponents of the dense model (floquet: a slow reference, any supports).",
    ),
]
EigMethodOpt = Annotated[
    EigMethod,
    typer.Option(
        "--method",
        help="Transfer-matrix roots (tmm), the dense reference formulation, or the Floquet exponents of the "
        "dense model (floquet: any supports, anisotropic ones included).",
    ),
]


FactorOpt = Annotated[
    Optional[float],
    typer.Option(
        "--frequency-factor",
        help="Search roots with whirl frequency below this times the top speed. Default: rotor file, else 2.",
        show_default=False,
    ),
]


AcceptOpt = Annotated[
    bool,
    typer.Option(
        "--accept-incomplete",
        help="Exit 0 even if a root search could not be certified complete (still warns).",
    ),
]


JobsOpt = Annotated[
    Optional[int],
    typer.Option("--jobs", "-j", help="Worker processes for scans. Default: CPUs available, at most 4.", show_default=False),
]


def speeds_from_options(model: Any, from_rpm: float | None, to_rpm: float | None, count: int | None,
            scan: bool = False) -> Any:
    from asymrotor_cli.analyses.speed_grids import default_speed_grid, scan_speed_grid

    start = None if from_rpm is None else from_rpm / RPM_PER_RAD_S
    stop = None if to_rpm is None else to_rpm / RPM_PER_RAD_S
    if start is not None and stop is None and model.speed_range is not None:
        if start >= model.speed_range[1]:
            raise OptionError(
                f"--from-rpm ({from_rpm:g}) must be below the rotor file's top speed "
                f"({model.speed_range[1] * RPM_PER_RAD_S:.6g} rpm); give --to-rpm as well"
            )
    return (scan_speed_grid if scan else default_speed_grid)(model, start, stop, count)


def worker_count(jobs: int | None) -> int:
    from asymrotor_cli.analyses.scan_points import default_workers

    if jobs is None:
        return default_workers()
    if jobs < 1:
        raise OptionError(f"--jobs must be at least 1, got {jobs}")
    return jobs


def parse_quantity(text: str, kind: str, option: str) -> tuple[float, float, str]:
    """(SI value, SI value of one unit, unit text) of an option like ``"4.5 cm"``.

    A dimensional value must carry its unit (a bare number other than 0 is
    refused): ``--from 40`` could mean anything.
    """
    from asymrotor_cli.rotorfile import units

    try:
        value = units.to_si(text, kind, require_unit=True)
    except units.UnitError as error:
        raise OptionError(f"{option} {text!r}: {error}") from None
    match = re.match(r"^\s*[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?\s*(?P<unit>.*?)\s*$", text)
    unit = match["unit"] if match else ""
    scale = units.to_si(f"1 {unit}", kind) if unit else 1.0
    return value, scale, unit


def parameter_interval(data: Any, paths: Sequence[str], start: str, stop: str, option: str,
                       from_option: str, to_option: str) -> tuple[float, float, str, float]:
    """(SI from, SI to, unit, SI value of one unit) of an interval for parameter paths that move together.

    The paths must be one kind of quantity; the unit is that of ``start``,
    else of ``stop``, else the kind's SI unit.

    Raises
    ------
    OptionError
        For paths of different kinds, a value without its unit, or an empty interval.
    """
    from asymrotor_cli.rotorfile.parameters import parameter_kind
    from asymrotor_cli.rotorfile.units import SI_UNITS

    kinds = {path: parameter_kind(data, path) for path in paths}
    if len(set(kinds.values())) > 1:
        listed = ", ".join(f"{path} ({kind})" for path, kind in kinds.items())
        raise OptionError(f"{option} paths move together and must be the same kind of quantity, got {listed}")
    kind = next(iter(kinds.values()))
    low, scale, unit = parse_quantity(start, kind, from_option)
    high, _, unit_to = parse_quantity(stop, kind, to_option)
    if not unit and unit_to:
        unit, scale = unit_to, parse_quantity(f"1 {unit_to}", kind, to_option)[0]
    if low == high:
        raise OptionError(f"{from_option} and {to_option} give the same value ({start} = {stop})")
    return low, high, unit or SI_UNITS[kind], scale


MinOperatingOpt = Annotated[Optional[float], typer.Option(
    "--min-operating-rpm", help="Lowest operating speed [rpm], for the separation margins.", show_default=False)]
MaxOperatingOpt = Annotated[Optional[float], typer.Option(
    "--max-operating-rpm", help="Maximum continuous speed [rpm], for the separation margins.", show_default=False)]


def operating_range(low: float | None, high: float | None) -> tuple[float, float] | None:
    """The operating range [rad/s] from ``--min-operating-rpm`` and ``--max-operating-rpm``, or None."""
    if low is None and high is None:
        return None
    if low is None or high is None:
        raise OptionError("give both --min-operating-rpm and --max-operating-rpm, or neither")
    for name, value in (("--min-operating-rpm", low), ("--max-operating-rpm", high)):
        if not (math.isfinite(value) and value >= 0):
            raise OptionError(f"{name} must be a non-negative number of rpm, got {value!r}")
    if high < low:
        raise OptionError(f"--max-operating-rpm ({high:g}) must not be below --min-operating-rpm ({low:g})")
    return low / RPM_PER_RAD_S, high / RPM_PER_RAD_S
