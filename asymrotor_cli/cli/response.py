"""The ``asymrotor response`` command.

``response`` computes the steady unbalance (1x) and gravity (0x sag, 2x)
response of a rotor file over a speed range (:mod:`asymrotor_cli.analyses.response`;
with anisotropic supports every whirl order of the periodic system), and
writes ``OUT/<stem>-response.csv`` and PNG plots.  ``asymrotor halfpower``
(:mod:`asymrotor_cli.cli.halfpower`) reads damping off its curves.

Exit status as for the other commands: 0 done; 1 a root search of the
stability check was not certified complete (without ``--accept-incomplete``);
2 bad input or options (one line on stderr, no output file); 130 interrupted.
Only typer and the standard library are imported at start-up.
"""

from __future__ import annotations

import csv
import io
import math
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Annotated, Any, Optional

import typer

from asymrotor_cli.cli.common import (
    RPM_PER_RAD_S,
    echo,
    number_text,
    one_line,
    progress_bar,
    read_rotor,
    report_incomplete,
    rotor_source,
    rpm_text,
    user_errors,
)
from asymrotor_cli.cli.options import (
    FormatOpt,
    FromRpmOpt,
    JsonOpt,
    Method,
    NoPlotOpt,
    OutOpt,
    PlotFormat,
    QuietOpt,
    RotorArg,
    ToRpmOpt,
    check_out,
    check_speed_options,
)
from asymrotor_cli.errors import OptionError

__all__ = ["register", "response", "parse_unbalance", "response_csv"]

#: What an uncertified root search means for ``response`` (the last warning).
INCOMPLETE_STABILITY_CHECK = ("the stability check could not be certified complete: a steady state may not "
                              "exist where steady_state is empty")


def register(app: typer.Typer) -> None:
    """Add the ``response`` command to the ``asymrotor`` app."""
    app.command("response")(response)


# --------------------------------------------------------------------------
# option parsing
# --------------------------------------------------------------------------


def parse_unbalance(text: str, model: Any) -> Any:
    """An unbalance from ``STATION:AMOUNT[:ANGLE]``, e.g. ``center:50 g mm:30 deg``.

    Parameters
    ----------
    text : str
        The option value.  AMOUNT is mass times eccentricity with a unit
        (``"50 g mm"``, ``"0.5 oz in"``) or a bare number in kg m; ANGLE is
        the position in the rotor from xi towards eta (``"30 deg"``, a bare
        number in rad, at most one turn), 0 when left out.
    model : RotorModel
        The rotor, for the station name.

    Returns
    -------
    Unbalance

    Raises
    ------
    OptionError
        For a bad syntax, an unknown station, a negative amount or a value
        of the wrong kind.
    """
    from asymrotor_cli.analyses.response import station_indices
    from asymrotor_cli.model.rotor import Unbalance
    from asymrotor_cli.rotorfile import units

    parts = [part.strip() for part in text.split(":")]
    if len(parts) not in (2, 3) or not all(parts):
        raise OptionError(
            f"--unbalance {text!r}: expected STATION:AMOUNT[:ANGLE], e.g. 'center:50 g mm:30 deg'"
        )
    (index,) = station_indices(model, [parts[0]])
    try:
        amount = units.to_si(parts[1], "unbalance")
        angle = _angle(parts[2] if len(parts) == 3 else "0")
    except units.UnitError as error:
        raise OptionError(f"--unbalance {text!r}: {error}") from None
    if amount < 0:
        raise OptionError(f"--unbalance {text!r}: the amount must not be negative (turn the angle by 180 deg)")
    return Unbalance(index, amount, angle)


def _angle(text: str) -> float:
    from asymrotor_cli.rotorfile import units

    value = units.to_si(text, "angle")
    bare = re.fullmatch(r"\s*[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?\s*", text) is not None
    if bare and abs(value) > 2.0 * math.pi * (1.0 + 1e-12):
        raise units.UnitError(
            f"a bare angle is read in rad and {text.strip()} rad is more than a full turn; "
            f"write '{text.strip()} deg' if degrees are meant"
        )
    return value


def _gravity(text: str, off: bool) -> float:
    from asymrotor_cli.rotorfile import units

    if off:
        return 0.0
    try:
        value = units.to_si(text, "acceleration")
    except units.UnitError as error:
        raise OptionError(f"--gravity {text!r}: {error}") from None
    if value < 0:
        raise OptionError(f"--gravity {text!r}: must not be negative (gravity acts along -y); "
                          "use --no-gravity to switch it off")
    return value


# --------------------------------------------------------------------------
# response
# --------------------------------------------------------------------------


def response(
    rotor: RotorArg,
    from_rpm: FromRpmOpt = None,
    to_rpm: ToRpmOpt = None,
    count: Annotated[Optional[int], typer.Option(
        "--count", help="Number of speeds. Default: rotor file, else 101.", show_default=False)] = None,
    out: OutOpt = Path("."),
    unbalance: Annotated[Optional[list[str]], typer.Option(
        "--unbalance", metavar="STATION:AMOUNT[:ANGLE]",
        help="Unbalance, e.g. 'center:50 g mm:30 deg' (repeatable; replaces the rotor file's "
        "unbalances). AMOUNT: mass x eccentricity (bare number: kg m); ANGLE in the rotor from xi "
        "towards eta, default 0.", show_default=False)] = None,
    station: Annotated[Optional[list[str]], typer.Option(
        "--station", metavar="NAME", help="Station to report (repeatable). Default: the rotor file's probes, else "
        "every station of the file.", show_default=False)] = None,
    gravity: Annotated[str, typer.Option(
        "--gravity", help="Acceleration of gravity, along -y (bare number: m/s^2).")] = "9.80665 m/s^2",
    no_gravity: Annotated[bool, typer.Option("--no-gravity", help="Leave gravity out (no sag, no 2x).")] = False,
    orbit_rpm: Annotated[Optional[float], typer.Option(
        "--orbit-rpm", help="Speed of the orbit plot [rpm]. Default: the grid speed of the largest 2x "
        "response (else 1x) at the first reported station.", show_default=False)] = None,
    method: Annotated[Method, typer.Option(
        "--method", help="Root search of the stability check: transfer matrices (tmm) or dense.")] = Method.tmm,
    frequency_factor: Annotated[Optional[float], typer.Option(
        "--frequency-factor", help="Stability check: roots with whirl frequency below this times the "
        "top speed. Default: rotor file, else 2.", show_default=False)] = None,
    json_: JsonOpt = False,
    no_plot: NoPlotOpt = False,
    plot_format: FormatOpt = PlotFormat.png,
    quiet: QuietOpt = False,
    accept_incomplete: Annotated[bool, typer.Option(
        "--accept-incomplete", help="Exit 0 even if a root search could not be certified complete.")] = False,
) -> None:
    """Steady unbalance (1x) and gravity (sag, 2x) response against speed (Figs. 7, 8 and 9).

    Writes OUT/<stem>-response.csv (fixed-frame amplitudes [m] and phases
    [deg] at the chosen stations; empty where the rotor is unstable and has no
    steady state) and, unless --no-plot, OUT/<stem>-response.png (1x),
    OUT/<stem>-response-2x.png and OUT/<stem>-orbit.png.
    """
    with user_errors():
        check_speed_options(from_rpm, to_rpm, count, other_rpm=[("--orbit-rpm", orbit_rpm)],
                            one_rpm_message=True)
        acceleration = _gravity(gravity, no_gravity)
        check_out(out, [rotor])
        document, model = read_rotor(rotor)
        status = _run_response(rotor, document, model, from_rpm, to_rpm, count, out, unbalance, station,
                               acceleration, orbit_rpm, method.value, frequency_factor, no_plot, quiet,
                               accept_incomplete, plot_format.value, json_)
    if status:
        raise typer.Exit(status)


def _run_response(rotor: Path, document: Any, model: Any, from_rpm: float | None, to_rpm: float | None,
                  count: int | None, out: Path, unbalance: Sequence[str] | None,
                  station: Sequence[str] | None, gravity: float, orbit_rpm: float | None, method: str,
                  frequency_factor: float | None, no_plot: bool, quiet: bool, accept: bool,
                  plot_format: str = "png", json_: bool = False) -> int:
    from asymrotor_cli.analyses import response as resp
    from asymrotor_cli.analyses.speed_grids import default_speed_grid
    from asymrotor_cli.outputs.atomic_files import write_files

    unbalances = None if not unbalance else tuple(parse_unbalance(text, model) for text in unbalance)
    stations = resp.station_indices(model, station) if station else resp.default_stations(model)
    if not stations:
        raise OptionError(f"{rotor}: no station to report; name one with --station")
    speeds = default_speed_grid(
        model,
        None if from_rpm is None else from_rpm / RPM_PER_RAD_S,
        None if to_rpm is None else to_rpm / RPM_PER_RAD_S,
        count,
    )
    # a refresh thread is safe here: forced_response forks no worker processes
    with progress_bar(f"response {rotor.name}", quiet, auto_refresh=True) as progress:
        result = resp.forced_response(model, speeds, unbalances=unbalances, gravity=gravity,
                                      stations=stations, method=method,
                                      frequency_factor=frequency_factor, progress=progress)
    source = rotor_source(document)
    origin = "command line" if unbalance else "rotor file"
    files: dict[Path, bytes | str] = {
        out / f"{rotor.stem}-response.csv": response_csv(result, source, origin,
                                                         [s.name for s in model.stations]),
    }
    orbit_speed = None
    if not no_plot:
        orbit_speed = _orbit_speed(result, orbit_rpm)
        files.update(_response_plots(rotor, out, model, result, orbit_speed, gravity, method,
                                     frequency_factor, plot_format))
    written = write_files(files)
    if json_:
        from asymrotor_cli.outputs.json_records import response_record, to_json

        typer.echo(to_json(response_record(str(rotor), result)), nl=False)
    else:
        echo(_response_summary(rotor, result, origin, orbit_speed, written), quiet)
    return report_incomplete(result.complete, result.warnings, accept, INCOMPLETE_STABILITY_CHECK)


def _orbit_speed(result: Any, orbit_rpm: float | None) -> float | None:
    """Speed of the orbit plot [rad/s]: the option, else the largest 2x (else 1x) response."""
    import numpy as np

    if orbit_rpm is not None:
        return orbit_rpm / RPM_PER_RAD_S
    for amplitudes in (result.twice_amplitude[:, 0], result.synchronous_amplitude[:, 0]):
        finite = np.where(np.isfinite(amplitudes), amplitudes, -1.0)
        if finite.max() > 0.0:
            return float(result.speeds[int(np.argmax(finite))])
    steady = [s for s, flag in zip(result.speeds, result.steady) if flag is not False]
    return float(steady[0]) if steady else None


def _response_plots(rotor: Path, directory: Path, model: Any, result: Any, orbit_speed: float | None,
                    gravity: float, method: str, frequency_factor: float | None,
                    plot_format: str = "png") -> dict[Path, bytes]:
    from asymrotor_cli.analyses.response import response_at
    from asymrotor_cli.outputs import response_plots

    name = model.name or rotor.stem
    out = {
        f"response.{plot_format}": response_plots.amplitude_png(result, f"{name}: unbalance response (1x)",
                                                                plot_format),
        f"response-2x.{plot_format}": response_plots.twice_png(result, f"{name}: gravity response (2x)",
                                                               plot_format),
    }
    if orbit_speed is not None:
        _check_orbit_speed(model, result, orbit_speed, method, frequency_factor)
        point = response_at(model, orbit_speed, result.unbalances, gravity)
        out[f"orbit.{plot_format}"] = response_plots.orbit_png(
            point, result.stations, result.station_names,
            f"{name}: orbits at {rpm_text(orbit_speed)} "
            f"({'sag + 1x + 2x' if point.spectrum is None else 'every whirl order'}; dot: Ωt = 0)",
            fmt=plot_format)
    return {directory / f"{rotor.stem}-{suffix}": data for suffix, data in out.items()}


def _check_orbit_speed(model: Any, result: Any, speed: float, method: str,
                       frequency_factor: float | None) -> None:
    """Refuse an orbit speed without steady state."""
    from asymrotor_cli.analyses.root_evaluation import eig_roots

    for speed_range in result.unstable_ranges:
        if speed_range.start <= speed <= speed_range.end:
            raise OptionError(
                f"--orbit-rpm {speed * RPM_PER_RAD_S:g}: no steady state there, the rotor is unstable "
                f"from {rpm_text(speed_range.start)} to {rpm_text(speed_range.end)}"
            )
    roots = eig_roots(model, speed, method=method, frequency_factor=frequency_factor)
    tolerance = 1e-7 * max(speed, float(result.speeds[-1]), 1.0)
    if roots.max_real > tolerance:
        raise OptionError(
            f"--orbit-rpm {speed * RPM_PER_RAD_S:g}: no steady state there, the rotor is unstable "
            f"(a root has real part {roots.max_real:.4g} 1/s)"
        )


# --------------------------------------------------------------------------
# the response table
# --------------------------------------------------------------------------


def response_columns(station_names: Sequence[str], orders: Sequence[int] | None = None) -> list[str]:
    """Columns of the response table, in order.

    ``orders`` None: isotropic supports (1x and 2x forward circles).  Else
    the whirl orders of a periodic system, each with its semi-major axis,
    forward and backward circles and their phases, and a ``harmonics`` column.
    """
    columns = ["speed_rpm"]
    for name in station_names:
        if orders is None:
            columns += [f"{name}_1x_amplitude_m", f"{name}_1x_phase_deg", f"{name}_2x_amplitude_m",
                        f"{name}_2x_phase_deg"]
        else:
            for k in orders:
                columns += [f"{name}_{k}x_major_m", f"{name}_{k}x_forward_m", f"{name}_{k}x_forward_phase_deg",
                            f"{name}_{k}x_backward_m", f"{name}_{k}x_backward_phase_deg"]
        columns += [f"{name}_sag_x_m", f"{name}_sag_y_m"]
    return columns + ([] if orders is None else ["harmonics"]) + ["steady_state", "max_real_per_s"]


def _unbalance_text(model_names: Sequence[str], unbalances: Sequence[Any]) -> str:
    if not unbalances:
        return "none"
    from asymrotor_cli.outputs.formatting import format_float

    return "; ".join(
        f"{model_names[u.station_index]} {format_float(u.amount)} kg m at "
        f"{format_float(math.degrees(u.angle))} deg" for u in unbalances
    )


def _cell(value: Any) -> str:
    from asymrotor_cli.outputs.formatting import format_float

    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    value = float(value)
    return "" if math.isnan(value) else format_float(value)


def response_csv(result: Any, source: Any, origin: str = "rotor file",
                 station_names: Sequence[str] | None = None) -> str:
    """The response table: one row per speed, six columns per station.

    Parameters
    ----------
    result : ResponseResult
        The response.
    source : RotorSource
        The rotor file.
    origin : str
        Where the unbalances came from (for the header).
    station_names : sequence of str, optional
        Names of every model station (to name the unbalanced stations);
        default: the reported ones where they match.

    Returns
    -------
    str
        CSV text with a ``#`` header, ``\\n`` line ends.
    """
    from asymrotor_cli import __version__
    from asymrotor_cli.outputs.formatting import format_float

    names = list(station_names) if station_names is not None else _names_for(result)
    rpm = result.speeds_rpm
    ranges = "; ".join(f"{format_float(r.start_rpm)} to {format_float(r.end_rpm)} rpm"
                       for r in result.unstable_ranges) or "none found"
    periodic = result.components is not None
    header = [
        f"asymrotor {__version__} response",
        f"rotor: {source.file_name} sha256: {source.sha256}",
        f"method: {result.method} (stability check)",
        f"speeds: {format_float(rpm[0])} to {format_float(rpm[-1])} rpm, {len(rpm)} speeds",
        f"unbalances ({origin}): {_unbalance_text(names, result.unbalances)}",
        f"gravity: {format_float(result.gravity)} m/s^2 along -y" + (" (off)" if result.gravity == 0 else ""),
        *(_PERIODIC_HEADER if periodic else _HEADER),
        "steady_state: false inside an unstable range (no steady state: amplitudes left empty); "
        "empty where the root search was incomplete",
        f"no steady state (unstable): {ranges}",
        *(f"warning: {w}" for w in result.warnings[:20]),
    ]
    buffer = io.StringIO()
    for line in header:
        buffer.write(f"# {one_line(line)}\n")
    writer = csv.writer(buffer, lineterminator="\n")
    orders = result.whirl_orders() if periodic else None
    writer.writerow(response_columns(result.station_names, orders))
    per_station = _periodic_cells(result, orders) if periodic else _isotropic_cells(result)
    for k in range(len(rpm)):
        row: list[Any] = [rpm[k]]
        for j in range(len(result.stations)):
            row += [values[k, j] for values in per_station]
            row += [result.sag[k, j].real, result.sag[k, j].imag]
        if periodic:
            row.append(result.harmonics[k])
        row += [result.steady[k], result.max_real[k]]
        writer.writerow([_cell(v) for v in row])
    return buffer.getvalue()


_HEADER = (
    "fixed frame: x + i y = (sag_x + i sag_y) + A1 exp(i (Omega t + phase1)) + A2 exp(i (2 Omega t + phase2)),"
    " t = 0 when the rotor axis xi lies along x",
    "amplitudes: radius of the circular forward whirl (zero-to-peak) [m]; phases [deg]: angle from "
    "the rotor's xi axis in the sense of rotation (1x: the high spot in the rotor)",
)
_PERIODIC_HEADER = (
    "fixed frame: x + i y = (sag_x + i sag_y) + sum over k of [F_k exp(i (k Omega t + phaseF_k)) + "
    "B_k exp(-i (k Omega t - phaseB_k))], t = 0 when the rotor axis xi lies along x",
    "anisotropic supports: harmonic balance of the periodic system (unbalance: odd k, gravity: even k); "
    "F_k, B_k: radii of the forward and backward circles (zero-to-peak) [m]; major = F_k + B_k, the "
    "semi-major axis of the k x orbit (an ellipse); phases [deg] as above, from the rotor's xi axis at t = 0",
    "harmonics: rotating-frame harmonics N of the harmonic balance (2 N + 1 in all), raised until the "
    "amplitudes changed by less than 1e-10 of the largest",
)


def _isotropic_cells(result: Any) -> list[Any]:
    return [result.synchronous_amplitude, result.synchronous_phase_deg, result.twice_amplitude,
            result.twice_phase_deg]


def _periodic_cells(result: Any, orders: Sequence[int]) -> list[Any]:
    from asymrotor_cli.analyses.response_results import phase_deg

    cells: list[Any] = []
    for k in orders:
        forward, backward = result.component(k), result.component(-k)
        cells += [result.whirl_amplitude(k), abs(forward), phase_deg(forward), abs(backward), phase_deg(backward)]
    return cells


def _names_for(result: Any) -> dict[int, str]:
    """Station index -> name for the stations a result knows."""
    known = dict(zip(result.stations, result.station_names))
    for u in result.unbalances:
        known.setdefault(u.station_index, f"station {u.station_index}")
    return known


def _response_summary(rotor: Path, result: Any, origin: str, orbit_speed: float | None,
                      written: Sequence[Path]) -> str:
    import numpy as np

    rpm = result.speeds_rpm
    lines = [
        f"{rotor.name}: steady response at {len(result.stations)} station(s), "
        f"{number_text(rpm[0], '.6g')} to {number_text(rpm[-1], '.6g')} rpm ({len(rpm)} speeds); "
        f"{len(result.unbalances)} unbalance(s) ({origin}); gravity "
        + (f"{number_text(result.gravity, '.6g')} m/s^2" if result.gravity else "off")
    ]
    for r in result.unstable_ranges:
        lines.append(f"  no steady state (unstable) from {number_text(r.start_rpm, '.6g')} to {number_text(r.end_rpm, '.6g')} rpm")
    orders = result.whirl_orders()
    for j, name in enumerate(result.station_names):
        parts = []
        for order in orders:
            label, amplitudes = f"{order}x", result.whirl_amplitude(order)[:, j]
            finite = np.where(np.isnan(amplitudes), -1.0, amplitudes)
            k = int(np.argmax(finite))
            if finite[k] > 0:
                parts.append(f"{label} peak {number_text(finite[k])} m at {number_text(rpm[k], '.6g')} rpm")
        sag = result.sag[:, j]
        sag = sag[~np.isnan(sag)]
        if sag.size and np.all(np.isfinite(sag)):
            parts.append(f"sag {number_text(float(np.abs(sag).mean()))} m")
        lines.append(f"  {name}: " + ("; ".join(parts) if parts else "no response"))
    used = [n for n in result.harmonics if n is not None]
    if used:
        lines.append(f"  harmonic balance of the periodic system: N = {min(used)} to {max(used)} harmonics; "
                     f"whirl orders reported: {', '.join(f'{k}x' for k in orders)} (forward and backward)")
    if orbit_speed is not None:
        lines.append(f"  orbit plot at {rpm_text(orbit_speed)}")
    lines.extend(f"  wrote {path}" for path in written)
    return "\n".join(lines)
