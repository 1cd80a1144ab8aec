"""The ``asymrotor halfpower`` command.

Reads an amplitude-against-speed curve (a CSV such as the table of
``asymrotor response``) and prints the damping read from its half-power
points (:mod:`asymrotor_cli.analyses.halfpower`).  Exit status 0 done, 2 bad
input (one line on stderr).  Only typer and the standard library are
imported at start-up.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Annotated, Any, Optional

import typer

from asymrotor_cli.cli.common import number_text, user_errors
from asymrotor_cli.cli.options import JsonOpt
from asymrotor_cli.errors import OptionError

__all__ = ["register", "halfpower", "read_curve"]

SPEED_COLUMNS = ("speed_rpm", "frequency_hz")
#: Largest curve file ``halfpower`` reads [bytes].
MAX_CURVE_BYTES = 50_000_000


def register(app: typer.Typer) -> None:
    """Add the ``halfpower`` command to the ``asymrotor`` app."""
    app.command("halfpower")(halfpower)



def read_curve(path: Path, column: str | None = None) -> tuple[str, str, list[float], list[float]]:
    """An amplitude-against-speed curve from a CSV file.

    Lines starting with ``#`` and blank lines are skipped; the first other
    line names the columns.  The speed column is the first one named
    ``speed_rpm`` or ``frequency_hz``; the amplitude column is ``column``, or
    the first column that is not a speed column.  An empty amplitude cell
    (or ``nan``) is a point without a value.

    Parameters
    ----------
    path : Path
        The CSV file.
    column : str or None
        Amplitude column.

    Returns
    -------
    tuple
        ``(speed column, amplitude column, speeds, amplitudes)``, speeds in
        the column's unit, amplitudes NaN where empty.

    Raises
    ------
    CurveError
        If the file cannot be read or lacks the columns, or a cell is not a
        number.
    """
    from asymrotor_cli.analyses.halfpower import CurveError

    rows = _csv_rows(path)
    header = rows[0]
    speed_column = next((name for name in header if name in SPEED_COLUMNS), None)
    if speed_column is None:
        raise CurveError(f"{path}: no speed_rpm or frequency_hz column (columns: {', '.join(header)})")
    if column is None:
        column = next((name for name in header if name not in SPEED_COLUMNS), None)
        if column is None:
            raise CurveError(f"{path}: no amplitude column besides {speed_column}")
    elif column not in header:
        raise CurveError(f"{path}: no column {column!r} (columns: {', '.join(header)})")
    elif column == speed_column:
        raise CurveError(f"{path}: --column {column} is the speed column; name an amplitude column")
    speeds, amplitudes = [], []
    si, ai = header.index(speed_column), header.index(column)
    for line, row in rows[1:]:
        speeds.append(_number(path, line, speed_column, row[si] if si < len(row) else "", required=True))
        amplitudes.append(_number(path, line, column, row[ai] if ai < len(row) else "", required=False))
    return speed_column, column, speeds, amplitudes


def _csv_rows(path: Path) -> list[Any]:
    """Header (list of names) then (line number, cells) of a CSV file."""
    from asymrotor_cli.analyses.halfpower import CurveError

    try:
        if path.is_dir():
            raise CurveError(f"{path}: is a directory, not a CSV file")
        with path.open("rb") as handle:
            raw = handle.read(MAX_CURVE_BYTES + 1)
        if len(raw) > MAX_CURVE_BYTES:
            raise CurveError(f"{path}: larger than {MAX_CURVE_BYTES} bytes")
        text = raw.decode("utf-8-sig")
    except OSError as error:
        raise CurveError(f"{path}: cannot read the file ({error.strerror or type(error).__name__})") from None
    except UnicodeDecodeError:
        raise CurveError(f"{path}: not a UTF-8 text file") from None
    numbered = [(n, line) for n, line in enumerate(text.splitlines(), start=1)
                if line.strip() and not line.lstrip().startswith("#")]
    if not numbered:
        raise CurveError(f"{path}: no header line with column names")
    try:
        parsed = list(csv.reader([line for _, line in numbered]))
    except csv.Error as error:
        raise CurveError(f"{path}: not a CSV table ({error})") from None
    header = [name.strip() for name in parsed[0]]
    return [header, *((n, [cell.strip() for cell in cells]) for (n, _), cells in zip(numbered[1:], parsed[1:]))]


def _number(path: Path, line: int, column: str, cell: str, required: bool) -> float:
    from asymrotor_cli.analyses.halfpower import CurveError

    if cell == "" or cell.lower() == "nan":
        if required:
            raise CurveError(f"{path}:{line}: no value in column {column}")
        return math.nan
    try:
        return float(cell)
    except ValueError:
        raise CurveError(f"{path}:{line}: column {column}: {cell!r} is not a number") from None


def halfpower(
    curve: Annotated[Path, typer.Argument(help="CSV curve with a speed_rpm or frequency_hz column.",
                                          metavar="CURVE", show_default=False)],
    column: Annotated[Optional[str], typer.Option(
        "--column", help="Amplitude column. Default: the first column other than the speed.",
        show_default=False)] = None,
    order: Annotated[int, typer.Option(
        "--order", help="Response frequency as a multiple of the speed column (2 for a 2x curve).")] = 1,
    json_: JsonOpt = False,
) -> None:
    """Resonance frequency, damping ratio, log decrement and real part from half-power points (eq. 26).

    zeta = (f+ - f-) / (2 f_n), delta = 2 pi zeta, lambda = -delta f_n
    (f_n in Hz), with f-, f+ where the amplitude is peak / sqrt 2.
    """
    with user_errors():
        if order < 1:
            raise OptionError(f"--order must be a positive integer, got {order}")
        from asymrotor_cli.analyses.halfpower import half_power

        speed_column, amplitude_column, speeds, amplitudes = read_curve(curve, column)
        per_hz = 1.0 / 60.0 if speed_column == "speed_rpm" else 1.0
        frequencies = [s * per_hz * order for s in speeds]
        result = half_power(frequencies, amplitudes)
    if json_:
        record = {
            "resonance_hz": result.resonance_hz,
            "damping_ratio": result.damping_ratio,
            "log_decrement": result.log_decrement,
            "real_part_per_s": result.real_part_per_s,
            "half_power_hz": list(result.half_power_hz),
        }
        typer.echo(json.dumps(record, indent=2, allow_nan=False))
        return
    f_minus, f_plus = result.half_power_hz
    speed_note = (f" ({number_text(result.resonance_hz * 60.0 / order, '.6g')} rpm)"
                  if speed_column == "speed_rpm" else "")
    typer.echo("\n".join([
        f"{curve.name}: {amplitude_column} against {speed_column}"
        + (f" (response at {order}x the speed)" if order != 1 else "") + f", {len(speeds)} points",
        f"resonance {number_text(result.resonance_hz, '.6g')} Hz{speed_note}, peak amplitude {number_text(result.peak_amplitude, '.6g')}",
        f"half-power points {number_text(f_minus, '.6g')} Hz and {number_text(f_plus, '.6g')} Hz "
        f"(amplitude peak / sqrt 2 = {number_text(result.peak_amplitude / math.sqrt(2.0), '.6g')})",
        f"damping ratio {number_text(result.damping_ratio)}, log decrement {number_text(result.log_decrement)}, "
        f"real part {number_text(result.real_part_per_s)} 1/s",
    ]))
