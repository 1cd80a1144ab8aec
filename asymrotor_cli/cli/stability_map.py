"""The map command: the peak real part on a grid of two rotor-file parameters, with the stability boundary."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Annotated, Any, Optional

import typer

from asymrotor_cli.cli.common import (
    echo,
    number_text,
    progress_bar,
    read_rotor,
    report_incomplete,
    rotor_source,
    user_errors,
)
from asymrotor_cli.cli.options import (
    AcceptOpt,
    FactorOpt,
    FormatOpt,
    FromRpmOpt,
    JobsOpt,
    JsonOpt,
    NoPlotOpt,
    OutOpt,
    PlotFormat,
    QuietOpt,
    RotorArg,
    ToRpmOpt,
    check_out,
    check_scan_count,
    check_speed_options,
    parameter_interval,
    speeds_from_options,
    worker_count,
)
from asymrotor_cli.errors import OptionError

__all__ = [
    "stability_map",
    "register",
]

def stability_map(
    rotor: RotorArg,
    x: Annotated[list[str], typer.Option("--x", help="Parameter path of the x axis (give it again to move several together).", show_default=False, metavar="PATH")],
    x_from: Annotated[str, typer.Option("--x-from", help="Start of the x axis, with unit, e.g. '0.5 lbf s/in'.", show_default=False)],
    x_to: Annotated[str, typer.Option("--x-to", help="End of the x axis, with unit.", show_default=False)],
    y: Annotated[list[str], typer.Option("--y", help="Parameter path of the y axis (give it again to move several together).", show_default=False, metavar="PATH")],
    y_from: Annotated[str, typer.Option("--y-from", help="Start of the y axis, with unit.", show_default=False)],
    y_to: Annotated[str, typer.Option("--y-to", help="End of the y axis, with unit.", show_default=False)],
    x_count: Annotated[int, typer.Option("--x-count", help="Values on the x axis.")] = 9,
    y_count: Annotated[int, typer.Option("--y-count", help="Values on the y axis.")] = 9,
    from_rpm: FromRpmOpt = None,
    to_rpm: ToRpmOpt = None,
    count: Annotated[Optional[int], typer.Option("--count", help="Number of grid speeds. Default: rotor file (at most 41).", show_default=False)] = None,
    out: OutOpt = Path("."),
    frequency_factor: FactorOpt = None,
    jobs: JobsOpt = None,
    json_: JsonOpt = False,
    no_plot: NoPlotOpt = False,
    plot_format: FormatOpt = PlotFormat.png,
    quiet: QuietOpt = False,
    accept_incomplete: AcceptOpt = False,
) -> None:
    """Stability map: the peak real part over the speed range on a grid of two rotor-file parameters.

    Each axis moves one or more parameter paths together (both bearings'
    damping, say).  Writes OUT/<stem>-map.csv and OUT/<stem>-map.png (heat
    map with the stability boundary).
    """
    with user_errors():
        check_speed_options(from_rpm, to_rpm, count)
        check_scan_count(x_count, "--x-count")
        check_scan_count(y_count, "--y-count")
        if x_count * y_count > 2500:
            raise OptionError(f"--x-count x --y-count must be at most 2500 points, got {x_count * y_count}")
        workers = worker_count(jobs)
        shared = sorted(set(x) & set(y))
        if shared:
            raise OptionError(f"a parameter path cannot be on both axes: {', '.join(shared)}")
        check_out(out, [rotor])
        document, rotor_model = read_rotor(rotor)
        x_low, x_high, x_unit, x_scale = parameter_interval(document.data, x, x_from, x_to, "--x", "--x-from",
                                                            "--x-to")
        y_low, y_high, y_unit, y_scale = parameter_interval(document.data, y, y_from, y_to, "--y", "--y-from",
                                                            "--y-to")
        speeds = speeds_from_options(rotor_model, from_rpm, to_rpm, count, scan=True)
        from asymrotor_cli.analyses import stability_map as maps
        from asymrotor_cli.outputs import atomic_files, csv_tables

        with progress_bar(f"map of {rotor.name}", quiet) as progress:
            result = maps.stability_map(document.data, document.path, x, (x_low, x_high), y, (y_low, y_high),
                                        speeds, x_count=x_count, y_count=y_count,
                                        frequency_factor=frequency_factor, workers=workers, progress=progress)
        units = ((x_unit, x_scale), (y_unit, y_scale))
        files: dict[Path, bytes | str] = {
            out / f"{rotor.stem}-map.csv": csv_tables.stability_map_csv(result, rotor_source(document), "tmm",
                                                                        speeds, *units)
        }
        if not no_plot:
            from asymrotor_cli.outputs.map_plots import stability_map_png

            files[out / f"{rotor.stem}-map.{plot_format.value}"] = stability_map_png(
                result, *units, title=f"{rotor_model.name or rotor.stem}: stability map", fmt=plot_format.value)
        written = atomic_files.write_files(files)
        if json_:
            from asymrotor_cli.outputs.json_records import stability_map_record, to_json

            typer.echo(to_json(stability_map_record(result)), nl=False)
        else:
            echo(_summary(rotor, result, units, written), quiet)
        status = report_incomplete(result.complete, result.warnings, accept_incomplete)
    if status:
        raise typer.Exit(status)


def _summary(rotor: Path, result: Any, units: Any, written: Sequence[Path]) -> str:
    (x_unit, x_scale), (y_unit, y_scale) = units
    points = result.peak_reals.size
    lines = [f"{rotor.name}: {result.x_values.size} x {result.y_values.size} points, "
             f"{result.unstable_count} unstable, {points - result.unstable_count} stable or undecided"]
    crossings = result.row_crossings()
    if crossings:
        lines.append("  stability boundary (peak real part = 0) along each row:")
        lines.extend(f"    {result.y_paths[0]} = {number_text(y / y_scale, '.6g')} {y_unit}: "
                     f"{result.x_paths[0]} = {number_text(x / x_scale, '.6g')} {x_unit}" for x, y in crossings)
    else:
        lines.append("  no stability boundary on the grid")
    lines.extend(f"  wrote {path}" for path in written)
    return "\n".join(lines)


def register(app: typer.Typer) -> None:
    """Add the ``map`` command to the ``asymrotor`` app."""
    app.command("map")(stability_map)
