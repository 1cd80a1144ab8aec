"""The critical command: critical speeds with amplification factors and separation margins, and the map."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Annotated, Any

import typer

from asymrotor_cli.cli.common import (
    RPM_PER_RAD_S,
    echo,
    number_text,
    read_rotor,
    rotor_source,
    user_errors,
)
from asymrotor_cli.cli.options import (
    FormatOpt,
    FromRpmOpt,
    JsonOpt,
    MaxOperatingOpt,
    MinOperatingOpt,
    NoPlotOpt,
    OutOpt,
    PlotFormat,
    QuietOpt,
    RotorArg,
    ToRpmOpt,
    check_out,
    check_speed_options,
    operating_range,
)
from asymrotor_cli.errors import OptionError

__all__ = [
    "critical",
    "register",
]

def critical(
    rotor: RotorArg,
    from_rpm: FromRpmOpt = None,
    to_rpm: ToRpmOpt = None,
    min_operating_rpm: MinOperatingOpt = None,
    max_operating_rpm: MaxOperatingOpt = None,
    undamped_only: Annotated[bool, typer.Option(
        "--undamped-only", help="Only the undamped critical speeds and the map (no response peaks).")] = False,
    out: OutOpt = Path("."),
    json_: JsonOpt = False,
    no_plot: NoPlotOpt = False,
    plot_format: FormatOpt = PlotFormat.png,
    quiet: QuietOpt = False,
) -> None:
    """Critical speeds in the speed range: undamped (1x, and 2x for an asymmetric shaft), damped peaks,
    amplification factors and API 617 separation margins; and the undamped critical-speed map.

    Writes OUT/<stem>-critical-speeds.csv, OUT/<stem>-critical-map.csv and
    OUT/<stem>-critical-map.png.
    """
    with user_errors():
        check_speed_options(from_rpm, to_rpm, None)
        operating = operating_range(min_operating_rpm, max_operating_rpm)
        check_out(out, [rotor])
        document, rotor_model = read_rotor(rotor)
        from asymrotor_cli.analyses.critical_speeds import critical_speed_table
        from asymrotor_cli.analyses.speed_grids import default_speed_range
        from asymrotor_cli.analyses.undamped_criticals import critical_speed_map
        from asymrotor_cli.outputs import atomic_files, csv_tables

        start, stop = default_speed_range(rotor_model)
        start = start if from_rpm is None else from_rpm / RPM_PER_RAD_S
        stop = stop if to_rpm is None else to_rpm / RPM_PER_RAD_S
        if not stop > start:
            raise OptionError(f"the speed range must rise: from {start * RPM_PER_RAD_S:.6g} rpm to "
                              f"{stop * RPM_PER_RAD_S:.6g} rpm")
        table = critical_speed_table(rotor_model, (start, stop), operating_range=operating,
                                     damped=not undamped_only)
        critical_map = critical_speed_map(rotor_model, stop)
        source = rotor_source(document)
        stem = rotor.stem
        files: dict[Path, bytes | str] = {
            out / f"{stem}-critical-speeds.csv": csv_tables.critical_speeds_csv(table, source),
            out / f"{stem}-critical-map.csv": csv_tables.critical_map_csv(critical_map, source),
        }
        if not no_plot:
            from asymrotor_cli.outputs.critical_plots import critical_map_png

            files[out / f"{stem}-critical-map.{plot_format.value}"] = critical_map_png(
                critical_map, operating, title=f"{rotor_model.name or stem}: undamped critical-speed map",
                fmt=plot_format.value)
        written = atomic_files.write_files(files)
        if json_:
            from asymrotor_cli.outputs.json_records import (
                critical_speeds_record,
                to_json,
            )

            typer.echo(to_json(critical_speeds_record(table)), nl=False)
        else:
            echo(_summary(rotor, table, written), quiet)


def _cell(value: float | None, spec: str) -> str:
    return "-" if value is None else number_text(value, spec)


def _summary(rotor: Path, table: Any, written: Sequence[Path]) -> str:
    start, stop = (s * RPM_PER_RAD_S for s in table.speed_range)
    orders = " and ".join(f"{k}x" for k in table.orders)
    lines = [f"{rotor.name}: {len(table.rows)} undamped critical speed(s) ({orders}) from "
             f"{number_text(start, '.6g')} to {number_text(stop, '.6g')} rpm"]
    if table.rows:
        lines.append(f"  {'order':>5} {'undamped_rpm':>13} {'damped_rpm':>11} {'AF':>8} {'SM_req_%':>9}"
                     f" {'SM_%':>8} {'API 617':>8}  note")
    for row in table.rows:
        verdict = {True: "meets", False: "FAILS", None: "-"}[row.meets_margin]
        multiplicity = " (x2)" if row.undamped.multiplicity > 1 else ""
        lines.append(
            f"  {row.undamped.order:>4}x {number_text(row.undamped.speed_rpm, '.7g') + multiplicity:>13}"
            f" {_cell(None if row.peak_speed is None else row.peak_speed * RPM_PER_RAD_S, '.7g'):>11}"
            f" {_cell(row.amplification_factor, '.4g'):>8} {_cell(row.required_margin, '.3g'):>9}"
            f" {_cell(row.actual_margin, '.3g'):>8} {verdict:>8}  {row.note}"
        )
    lines.extend(f"  wrote {path}" for path in written)
    return "\n".join(lines)


def register(app: typer.Typer) -> None:
    """Add the ``critical`` command to the ``asymrotor`` app."""
    app.command()(critical)
