"""The diameter-scan command: peak real part against the major diameter of the flats."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Annotated, Any, Optional

import typer

from asymrotor_cli.cli.common import (
    echo,
    progress_bar,
    read_rotor,
    report_incomplete,
    rotor_source,
    rpm_text,
    user_errors,
)
from asymrotor_cli.cli.options import (
    AcceptOpt,
    FactorOpt,
    FormatOpt,
    FromRpmOpt,
    JobsOpt,
    JsonOpt,
    Method,
    MethodOpt,
    NoPlotOpt,
    OutOpt,
    PlotFormat,
    QuietOpt,
    RotorArg,
    ToRpmOpt,
    check_out,
    check_scan_count,
    check_speed_options,
    parse_quantity,
    speeds_from_options,
    worker_count,
)
from asymrotor_cli.errors import OptionError

__all__ = [
    "diameter_scan",
    "register",
]


def diameter_scan(
    rotor: RotorArg,
    diameter_from: Annotated[str, typer.Option("--from", help="First major diameter, with unit, e.g. '4.5 cm'.", show_default=False)],
    diameter_to: Annotated[str, typer.Option("--to", help="Last major diameter, with unit, e.g. '6.51 cm'.", show_default=False)],
    count: Annotated[int, typer.Option("--count", help="Number of diameters.")] = 11,
    section: Annotated[
        Optional[list[str]],
        typer.Option("--section", help="Flattened section to vary (repeatable). Default: all of them.", show_default=False),
    ] = None,
    from_rpm: FromRpmOpt = None,
    to_rpm: ToRpmOpt = None,
    speed_count: Annotated[
        Optional[int], typer.Option("--speed-count", help="Number of speeds per diameter. Default: the rotor file's, at most 41.", show_default=False)
    ] = None,
    out: OutOpt = Path("."),
    method: MethodOpt = Method.tmm,
    frequency_factor: FactorOpt = None,
    json_: JsonOpt = False,
    jobs: JobsOpt = None,
    no_plot: NoPlotOpt = False,
    plot_format: FormatOpt = PlotFormat.png,
    quiet: QuietOpt = False,
    accept_incomplete: AcceptOpt = False,
) -> None:
    """Peak real part and unstable range against the major diameter of the flats (Fig. 5, Fig. 6).

    Keeps the distance across the flats.  Writes OUT/<stem>-diameter-scan.csv,
    OUT/<stem>-diameter-peak.png (Fig. 6) and OUT/<stem>-diameter-real-part.png
    (Fig. 5, one curve per diameter), and prints the stabilising diameter.
    """
    with user_errors():
        check_speed_options(from_rpm, to_rpm, speed_count, "--speed-count")
        if count < 1:
            raise OptionError(f"--count must be at least 1, got {count}")
        if count > 1:
            check_scan_count(count, "--count")
        workers = worker_count(jobs)
        first, _, _ = parse_quantity(diameter_from, "length", "--from")
        last, _, _ = parse_quantity(diameter_to, "length", "--to")
        for name, value, text in (("--from", first, diameter_from), ("--to", last, diameter_to)):
            if value <= 0:
                raise OptionError(f"{name} must be a positive length, got {text!r}")
        if count > 1 and first == last:
            raise OptionError(f"--from and --to give the same diameter ({diameter_from}); use --count 1")
        check_out(out, [rotor])
        document, rotor_model = read_rotor(rotor)
        speeds = speeds_from_options(rotor_model, from_rpm, to_rpm, speed_count, scan=True)
        import numpy as np

        from asymrotor_cli.analyses import scans
        from asymrotor_cli.outputs import atomic_files, csv_tables, json_records

        diameters = np.linspace(first, last, count) if count > 1 else np.array([first])
        with progress_bar(f"diameter scan {rotor.name}", quiet) as progress:
            result = scans.diameter_scan(
                document.data, document.path, section, diameters, speeds, method=method.value,
                frequency_factor=frequency_factor, workers=workers, progress=progress,
            )
        stem = rotor.stem
        files: dict[Path, bytes | str] = {
            out / f"{stem}-diameter-scan.csv": csv_tables.diameter_scan_csv(result, rotor_source(document), method.value)
        }
        if not no_plot:
            from asymrotor_cli.outputs import plots

            name = rotor_model.name or stem
            fmt = plot_format.value
            files[out / f"{stem}-diameter-peak.{fmt}"] = plots.diameter_peak_png(
                result, title=f"{name}: peak real part vs major diameter", fmt=fmt)
            files[out / f"{stem}-diameter-real-part.{fmt}"] = plots.diameter_family_png(
                result, title=f"{name}: largest real part vs speed", fmt=fmt)
        written = atomic_files.write_files(files)
        if json_:
            typer.echo(json_records.to_json(json_records.diameter_scan_record(result)), nl=False)
        else:
            echo(_diameter_summary(rotor, result, written), quiet)
        status = report_incomplete(result.complete, result.warnings, accept_incomplete)
    if status:
        raise typer.Exit(status)


def _diameter_summary(rotor: Path, result: Any, written: Sequence[Path]) -> str:
    lines = [f"{rotor.name}: {len(result.points)} major diameters of {', '.join(result.sections)}"]
    for p in result.points:
        if p.threshold.stable is False:
            state = f"unstable {rpm_text(p.unstable_from)} to {rpm_text(p.unstable_to)}"
        else:
            state = "stable" if p.threshold.stable else "stability unknown (incomplete)"
        peak = (f"peak real part {p.peak_real:.5g} 1/s at {rpm_text(p.peak_speed)}"
                if math.isfinite(p.peak_real) else "no root found")
        lines.append(f"  D = {p.major_diameter * 100:.5g} cm: {peak}, {state}")
    stabilising = result.stabilising_diameter
    if stabilising is None:
        lines.append("  no stabilising diameter in the scanned range (the peak real part does not cross zero)")
    else:
        lines.append(f"  stabilising diameter (peak real part = 0): {stabilising * 100:.5g} cm "
                     f"({stabilising:.6g} m)")
        others = [d for d in result.crossings if d != stabilising]
        if others:
            lines.append("  further crossings: " + ", ".join(f"{d * 100:.5g} cm" for d in others))
    lines.extend(f"  wrote {path}" for path in written)
    return "\n".join(lines)


def register(app: typer.Typer) -> None:
    """Add the ``diameter-scan`` command to the ``asymrotor`` app."""
    app.command("diameter-scan")(diameter_scan)
