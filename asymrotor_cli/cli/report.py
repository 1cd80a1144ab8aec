"""The report command: one self-contained HTML page per rotor."""

from __future__ import annotations

import shlex
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Annotated, Any, Optional

import typer

from asymrotor_cli import __version__
from asymrotor_cli.cli.common import (
    echo,
    progress_bar,
    read_rotor,
    report_verdict,
    rotor_source,
    rpm_text,
    user_errors,
)
from asymrotor_cli.cli.options import (
    AcceptOpt,
    FromRpmOpt,
    MaxOperatingOpt,
    MinOperatingOpt,
    OutOpt,
    QuietOpt,
    RotorArg,
    ToRpmOpt,
    check_out,
    check_speed_options,
    operating_range,
    speeds_from_options,
)

__all__ = [
    "report",
    "register",
]


def report(
    rotor: RotorArg,
    from_rpm: FromRpmOpt = None,
    to_rpm: ToRpmOpt = None,
    count: Annotated[Optional[int], typer.Option("--count", help="Number of speeds. Default: rotor file, else 101.", show_default=False)] = None,
    min_operating_rpm: MinOperatingOpt = None,
    max_operating_rpm: MaxOperatingOpt = None,
    out: OutOpt = Path("."),
    quiet: QuietOpt = False,
    accept_incomplete: AcceptOpt = False,
) -> None:
    """One self-contained HTML page of the rotor: verdict, model, drawing to scale, Campbell and log
    decrement, critical speeds with margins, mode shapes, certificates and provenance.

    Writes OUT/<stem>-report.html (figures embedded; opens in any browser).
    """
    with user_errors():
        check_speed_options(from_rpm, to_rpm, count)
        operating = operating_range(min_operating_rpm, max_operating_rpm)
        check_out(out, [rotor])
        document, rotor_model = read_rotor(rotor)
        speeds = speeds_from_options(rotor_model, from_rpm, to_rpm, count)
        from asymrotor_cli.analyses.rotor_report import rotor_report
        from asymrotor_cli.outputs import atomic_files
        from asymrotor_cli.outputs.formatting import chain_text
        from asymrotor_cli.outputs.report_page import report_html

        with progress_bar(f"report {rotor.name}", quiet) as progress:
            result = rotor_report(rotor_model, speeds, operating_range=operating, progress=progress)
        figures = _figures(result, rotor_model.name or rotor.stem)
        command = "asymrotor " + " ".join(shlex.quote(a) for a in sys.argv[1:]) if sys.argv[1:] else "asymrotor report"
        page = report_html(result, rotor_source(document), command, chain_text(), figures, __version__)
        written = atomic_files.write_files({out / f"{rotor.stem}-report.html": page})
        echo(_summary(rotor, result, written), quiet)
        status = report_verdict(result.stability, result.stability.warnings, accept_incomplete)
    if status:
        raise typer.Exit(status)


def _figures(result: Any, name: str) -> dict[str, bytes]:
    from asymrotor_cli.outputs import campbell_plots, plots
    from asymrotor_cli.outputs.report_page import rotor_drawing_png

    figures = {
        "rotor": rotor_drawing_png(result.model, f"{name}: the rotor to scale"),
        "campbell": campbell_plots.campbell_png(result.campbell, f"{name}: Campbell diagram"),
        "log_decrement": campbell_plots.log_decrement_png(result.campbell, f"{name}: log decrement of the modes"),
        "real_part": plots.real_part_png(result.stability.sweep, result.stability.unstable_ranges,
                                         f"{name}: real part of the roots",
                                         peak=(result.stability.peak_speed, result.stability.peak_real)),
    }
    if result.critical_map is not None:
        from asymrotor_cli.outputs.critical_plots import critical_map_png

        operating = None if result.critical_speeds is None else result.critical_speeds.operating_range
        figures["critical_map"] = critical_map_png(result.critical_map, operating,
                                                   f"{name}: undamped critical-speed map")
    if result.modes is not None:
        from asymrotor_cli.outputs.mode_plots import mode_shape_png

        for k in range(len(result.modes.modes)):
            figures[f"mode{k + 1}"] = mode_shape_png(result.modes, k, f"{name}: ")
    return figures


def _summary(rotor: Path, result: Any, written: Sequence[Path]) -> str:
    stability = result.stability
    verdict = {True: "stable over the range", False: "UNSTABLE", None: "stability UNKNOWN"}[stability.stable]
    lines = [f"{rotor.name}: {verdict}"]
    for r in stability.unstable_ranges:
        lines.append(f"  unstable from {rpm_text(r.start)} to {rpm_text(r.end)}")
    if result.critical_speeds is not None:
        lines.append(f"  {len(result.critical_speeds.rows)} critical speed(s) in the range")
    lines.extend(f"  wrote {path}" for path in written)
    return "\n".join(lines)


def register(app: typer.Typer) -> None:
    """Add the ``report`` command to the ``asymrotor`` app."""
    app.command()(report)
