"""The modes command: the shapes of the least stable modes at one speed."""

from __future__ import annotations

import math
from collections.abc import Sequence
from enum import Enum
from pathlib import Path
from typing import Annotated, Any

import typer

from asymrotor_cli.cli.common import (
    RPM_PER_RAD_S,
    echo,
    number_text,
    read_rotor,
    report_incomplete,
    rotor_source,
    user_errors,
)
from asymrotor_cli.cli.options import (
    AcceptOpt,
    FactorOpt,
    FormatOpt,
    JsonOpt,
    NoPlotOpt,
    OutOpt,
    PlotFormat,
    QuietOpt,
    RotorArg,
    check_out,
)
from asymrotor_cli.errors import OptionError

__all__ = [
    "modes",
    "register",
    "speed_label",
    "ShapeMethod",
]

class ShapeMethod(str, Enum):
    """Where the roots and shapes of ``modes`` come from."""

    tmm = "tmm"
    dense = "dense"


#: Most modes one command draws (each is a PNG).
MAX_MODE_COUNT = 50


def speed_label(rpm: float) -> str:
    """The speed in output names: ``9000rpm``, ``1234.5rpm`` (at most 10 significant digits)."""
    return f"{rpm:.10g}rpm"


def modes(
    rotor: RotorArg,
    speed_rpm: Annotated[float, typer.Option("--speed-rpm", help="Running speed [rpm].", show_default=False)],
    count: Annotated[int, typer.Option("--count", help="Number of modes, least stable first.")] = 4,
    out: OutOpt = Path("."),
    method: Annotated[
        ShapeMethod,
        typer.Option("--method", help="Roots and shapes from the transfer chain (tmm) or the dense reference formulation."),
    ] = ShapeMethod.tmm,
    frequency_factor: FactorOpt = None,
    json_: JsonOpt = False,
    no_plot: NoPlotOpt = False,
    plot_format: FormatOpt = PlotFormat.png,
    quiet: QuietOpt = False,
    accept_incomplete: AcceptOpt = False,
) -> None:
    """Mode shapes of the least stable modes at one speed: CSV table and one PNG per mode.

    Least stable first: smallest log decrement (neutral roots count as 0),
    then lowest whirl frequency.  Shapes are normalised to a largest
    amplitude of 1 in the rotor-fixed xi and eta planes.  Writes
    OUT/<stem>-modes-<speed>rpm.csv and OUT/<stem>-mode<k>-<speed>rpm.png.
    """
    with user_errors():
        if not math.isfinite(speed_rpm) or speed_rpm < 0:
            raise OptionError(f"--speed-rpm must be a non-negative number, got {speed_rpm!r}")
        if not 1 <= count <= MAX_MODE_COUNT:
            raise OptionError(f"--count must be between 1 and {MAX_MODE_COUNT}, got {count}")
        check_out(out, [rotor])
        document, rotor_model = read_rotor(rotor)
        from asymrotor_cli.analyses.mode_shapes import mode_shapes
        from asymrotor_cli.outputs import atomic_files, csv_tables

        result = mode_shapes(rotor_model, speed_rpm / RPM_PER_RAD_S, count,
                             method=method.value, frequency_factor=frequency_factor)
        label = speed_label(speed_rpm)
        files: dict[Path, bytes | str] = {
            out / f"{rotor.stem}-modes-{label}.csv": csv_tables.mode_shapes_csv(result, rotor_source(document))
        }
        if not no_plot:
            from asymrotor_cli.outputs.mode_plots import mode_shape_png

            title = f"{rotor_model.name or rotor.stem}: "
            for k in range(len(result.modes)):
                files[out / f"{rotor.stem}-mode{k + 1}-{label}.{plot_format.value}"] = mode_shape_png(
                    result, k, title, plot_format.value)
        written = atomic_files.write_files(files)
        if json_:
            from asymrotor_cli.outputs.json_records import mode_shapes_record, to_json

            typer.echo(to_json(mode_shapes_record(result)), nl=False)
        else:
            echo(_modes_summary(rotor, result, written), quiet)
        status = report_incomplete(result.complete, result.warnings, accept_incomplete)
    if status:
        raise typer.Exit(status)


def _modes_summary(rotor: Path, result: Any, written: Sequence[Path]) -> str:
    root_set = result.root_set
    state = "complete" if root_set.complete else "INCOMPLETE"
    lines = [
        f"{rotor.name} at {number_text(result.speed * RPM_PER_RAD_S, '.6g')} rpm: the {len(result.modes)} least "
        f"stable of {len(root_set.roots)} roots (method {result.method}, search {state}, "
        f"|Im S| <= {root_set.region.max_imag:.6g} rad/s)",
        f"  {'mode':>4} {'whirl_hz':>11} {'whirl':>9} {'forward':>8} {'log_dec':>10} {'real_per_s':>13}"
        f"  largest at",
    ]
    names = [s.name for s in result.model.stations]
    for k, mode in enumerate(result.modes, start=1):
        root = mode.root
        peak = names[mode.largest_station]
        lines.append(
            f"  {k:>4} {root.whirl_frequency_hz:>11.6g} {root.whirl:>9} {root.forward_fraction:>8.3f}"
            f" {number_text(root.log_decrement):>10} {number_text(root.real_per_s, '.6g'):>13}  {peak}"
        )
    for k, mode in enumerate(result.modes, start=1):
        if mode.multiplicity > 1:
            lines.append(f"  mode {k} is a root of multiplicity {mode.multiplicity} (shown once): its shape is one "
                         "of a family, not unique")
    lines.extend(f"  wrote {path}" for path in written)
    return "\n".join(lines)


def register(app: typer.Typer) -> None:
    """Add the ``modes`` command to the ``asymrotor`` app."""
    app.command()(modes)
