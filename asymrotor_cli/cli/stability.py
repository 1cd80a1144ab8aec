"""The sweep and threshold commands (threshold speed, or the threshold value of a rotor-file parameter)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Annotated, Any, Optional

import typer

from asymrotor_cli.cli.common import (
    EXIT_CHECK_FAILED,
    echo,
    number_text,
    progress_bar,
    read_rotor,
    report_incomplete,
    report_verdict,
    rotor_source,
    rpm_text,
    user_errors,
    warn,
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
    "sweep",
    "threshold",
    "register",
    "parameter_file_stem",
]


def sweep(
    rotors: Annotated[list[Path], typer.Argument(help="Rotor files (YAML).", metavar="ROTOR", show_default=False)],
    from_rpm: FromRpmOpt = None,
    to_rpm: ToRpmOpt = None,
    count: Annotated[
        Optional[int], typer.Option("--count", help="Number of speeds. Default: rotor file, else 101.", show_default=False)
    ] = None,
    out: OutOpt = Path("."),
    method: MethodOpt = Method.tmm,
    frequency_factor: FactorOpt = None,
    json_: JsonOpt = False,
    no_plot: NoPlotOpt = False,
    plot_format: FormatOpt = PlotFormat.png,
    quiet: QuietOpt = False,
    accept_incomplete: AcceptOpt = False,
) -> None:
    """Roots over a speed range, tracked into modes: CSV table, Fig. 5 and Campbell plots.

    Writes OUT/<stem>-sweep.csv, OUT/<stem>-real-part.png,
    OUT/<stem>-campbell.png and OUT/<stem>-log-decrement.png for each rotor
    file (all files are read and checked before any work, and every output is
    written at the end).
    """
    with user_errors():
        check_speed_options(from_rpm, to_rpm, count)
        check_out(out, rotors)
        stems = [r.stem for r in rotors]
        repeated = sorted({s for s in stems if stems.count(s) > 1})
        if repeated:
            raise OptionError(f"two rotor files would write the same outputs ({', '.join(repeated)}): give "
                              "files with different names")
        read = [read_rotor(rotor) for rotor in rotors]
        grids = [speeds_from_options(rotor_model, from_rpm, to_rpm, count) for _, rotor_model in read]
        from asymrotor_cli.outputs import atomic_files

        files: dict[Path, bytes | str] = {}
        results = []
        for rotor, (document, rotor_model), speeds in zip(rotors, read, grids):
            result, campbell, outputs = _sweep_one(rotor, document, rotor_model, speeds, out, method.value,
                                                   frequency_factor, no_plot, plot_format.value, quiet)
            files.update(outputs)
            results.append((rotor, rotor_model, result, campbell, list(outputs)))
        written = atomic_files.write_files(files)
        if json_:
            from asymrotor_cli.outputs.json_records import sweep_record, to_json

            typer.echo(to_json([sweep_record(str(rotor), result) for rotor, _, result, _, _ in results]), nl=False)
        status = 0
        for rotor, rotor_model, result, campbell, names in results:
            if not json_:
                echo(_sweep_summary(rotor, result, [p for p in written if p in names],
                                    _range_basis(rotor_model, to_rpm), campbell), quiet)
            status = max(status, report_verdict(result, result.warnings, accept_incomplete))
    if status:
        raise typer.Exit(status)


def _sweep_one(rotor: Path, document: Any, rotor_model: Any, speeds: Any, out: Path, method: str,
               frequency_factor: float | None, no_plot: bool, fmt: str, quiet: bool
               ) -> tuple[Any, Any, dict[Path, bytes | str]]:
    """One rotor's sweep, its Campbell data and its output files (not yet written)."""
    from asymrotor_cli.analyses import stability
    from asymrotor_cli.outputs import csv_tables

    with progress_bar(f"sweep {rotor.name}", quiet) as progress:
        result = stability.sweep(rotor_model, speeds, method=method,
                                 frequency_factor=frequency_factor, progress=progress)
    from asymrotor_cli.analyses.campbell import campbell_data

    campbell = campbell_data(result)
    stem = rotor.stem
    files: dict[Path, bytes | str] = {out / f"{stem}-sweep.csv": csv_tables.sweep_csv(result, rotor_source(document))}
    if not no_plot:
        from asymrotor_cli.outputs import campbell_plots, plots

        title = f"{rotor_model.name or stem}: "
        files[out / f"{stem}-real-part.{fmt}"] = plots.real_part_png(
            result, title=title + "real part of the roots", fmt=fmt)
        files[out / f"{stem}-campbell.{fmt}"] = campbell_plots.campbell_png(
            campbell, title=title + "Campbell diagram", fmt=fmt)
        files[out / f"{stem}-log-decrement.{fmt}"] = campbell_plots.log_decrement_png(
            campbell, title=title + "log decrement of the modes", fmt=fmt)
    return result, campbell, files


def _range_basis(rotor_model: Any, to_rpm: float | None) -> str | None:
    """Lines on what was judged: how the default top speed was chosen (when it was), rigid-body modes."""
    from asymrotor_cli.analyses.band_screen import rigid_body_modes
    from asymrotor_cli.analyses.speed_grids import default_range_basis

    lines = []
    if to_rpm is None:
        lines.append(default_range_basis(rotor_model))
    rigid = rigid_body_modes(rotor_model)
    if rigid:
        lines.append(f"{rigid} rigid-body mode(s): nothing holds the rotor in some direction; their roots "
                     "(S = 0 in the fixed frame, +-i x speed in the rotating frame) are neutral, not unstable")
    text = "\n  ".join(line for line in lines if line)
    return text or None


def _critical_text(campbell: Any) -> str | None:
    """The forward-whirl critical speeds (1x, 2x) of the Campbell diagram, in one line, or None."""
    forward = [c for c in campbell.critical_speeds if c.whirl == "forward"]
    if not forward:
        return None
    shown = [f"{c.order}x {number_text(c.speed_rpm, '.6g')} rpm (mode {c.mode}"
             + ("" if c.event == "crosses" else f", {c.event}") + ")" for c in forward[:8]]
    more = f", and {len(forward) - 8} more" if len(forward) > 8 else ""
    return ("critical speeds (forward whirl meeting the 1x or 2x line, to the grid): " + ", ".join(shown) + more)


def _sweep_summary(rotor: Path, result: Any, written: Sequence[Path], basis: str | None = None,
                   campbell: Any = None) -> str:
    speeds = result.speeds
    lines = [
        f"{rotor.name}: {len(speeds)} speeds from {rpm_text(speeds[0])} to {rpm_text(speeds[-1])}, "
        f"method {result.method}, {result.mode_count} modes tracked"
    ]
    if basis is not None:
        lines.append(f"  {basis}")
    for r in result.unstable_ranges:
        lines.append(f"  unstable from {rpm_text(r.start)} to {rpm_text(r.end)} "
                     "(ends interpolated; 'asymrotor threshold' locates them to 0.01 rpm)")
    best = result.least_stable
    verdict = {True: "stable over the range", False: "UNSTABLE",
               None: "stability UNKNOWN (root search incomplete or a speed interval undecided)"}[result.stable]
    lines.append(f"  {verdict}")
    if best is not None:
        lines.append(
            f"  least stable root on the grid: real part {number_text(best.real_per_s, '.6g')} 1/s at {rpm_text(best.speed)} "
            f"(mode {best.mode}, {best.root.whirl} whirl at {best.root.whirl_frequency_hz:.6g} Hz, "
            f"log decrement {number_text(best.root.log_decrement)})"
        )
        between = [(value, speed) for value, speed in zip(result.sample_max_real, result.sample_speeds)
                   if value > best.real_per_s and speed not in result.speeds]
        if between:
            value, speed = max(between)
            lines.append(f"  largest real part between grid speeds: {number_text(value, '.6g')} 1/s at {rpm_text(speed)}")
    critical = None if campbell is None else _critical_text(campbell)
    if critical is not None:
        lines.append(f"  {critical}")
    lines.extend(f"  wrote {path}" for path in written)
    return "\n".join(lines)


def threshold(
    rotors: Annotated[list[Path], typer.Argument(help="Rotor files (YAML).", metavar="ROTOR", show_default=False)],
    from_rpm: FromRpmOpt = None,
    to_rpm: ToRpmOpt = None,
    count: Annotated[
        Optional[int], typer.Option("--count", help="Number of grid speeds. Default: rotor file, else 101 (with --param: at most 41).", show_default=False)
    ] = None,
    out: OutOpt = Path("."),
    method: MethodOpt = Method.tmm,
    frequency_factor: FactorOpt = None,
    json_: JsonOpt = False,
    param: Annotated[
        Optional[list[str]],
        typer.Option("--param", help="Parameter path, e.g. supports.damper.damping: find its threshold value "
                     "(give it again to move several paths together, e.g. both bearings' damping).",
                     show_default=False, metavar="PATH"),
    ] = None,
    value_from: Annotated[
        Optional[str], typer.Option("--from", help="Start of the parameter interval, with unit, e.g. '1 lbf s/in' (a bare number only for a dimensionless parameter, or 0).", show_default=False)
    ] = None,
    value_to: Annotated[
        Optional[str], typer.Option("--to", help="End of the parameter interval, with unit.", show_default=False)
    ] = None,
    param_count: Annotated[int, typer.Option("--param-count", help="Parameter values on the curve.")] = 21,
    jobs: JobsOpt = None,
    expect: Annotated[
        Optional[Path],
        typer.Option("--expect", help="threshold.csv or JSON from an earlier run: exit 1 if a threshold moved.", show_default=False),
    ] = None,
    tolerance_rpm: Annotated[
        float, typer.Option("--tolerance-rpm", help="Allowed threshold change for --expect [rpm].")
    ] = 1.0,
    no_plot: NoPlotOpt = False,
    plot_format: FormatOpt = PlotFormat.png,
    quiet: QuietOpt = False,
    accept_incomplete: AcceptOpt = False,
) -> None:
    """Threshold speed of instability, unstable ranges and peak real part, one row per file.

    Writes OUT/threshold.csv.  With --param PATH --from V1 --to V2 finds
    instead the parameter value where the peak real part over the speed range
    reaches zero, and writes OUT/<stem>-param-<PATH>.csv and .png.
    """
    with user_errors():
        check_speed_options(from_rpm, to_rpm, count)
        _check_threshold_options(rotors, param, value_from, value_to, param_count, expect, tolerance_rpm)
        workers = worker_count(jobs)
        check_out(out, rotors)
        if param:
            status = _parameter_threshold(
                rotors[0], param, value_from, value_to, param_count, from_rpm, to_rpm, count, out,
                method.value, frequency_factor, json_, no_plot, quiet, accept_incomplete, workers,
                plot_format.value,
            )
        else:
            status = _speed_thresholds(
                rotors, from_rpm, to_rpm, count, out, method.value, frequency_factor, json_,
                expect, tolerance_rpm, quiet, accept_incomplete,
            )
    if status:
        raise typer.Exit(status)


def _check_threshold_options(rotors: Sequence[Path], param: Sequence[str] | None, value_from: str | None,
                             value_to: str | None, param_count: int, expect: Path | None,
                             tolerance_rpm: float) -> None:
    if not param and (value_from is not None or value_to is not None):
        raise OptionError("--from and --to give a parameter interval and need --param")
    if param:
        if value_from is None or value_to is None:
            raise OptionError("--param needs both --from and --to (the parameter interval, with units)")
        if len(rotors) != 1:
            raise OptionError(f"--param works on one rotor file, got {len(rotors)}")
        if expect is not None:
            raise OptionError("--expect compares threshold speeds and cannot be combined with --param")
        check_scan_count(param_count, "--param-count")
    if not math.isfinite(tolerance_rpm) or tolerance_rpm < 0:
        raise OptionError(f"--tolerance-rpm must be a non-negative number, got {tolerance_rpm!r}")
    seen: dict[Path, Path] = {}
    for rotor in rotors:
        key = rotor.resolve()
        if key in seen:
            raise OptionError(f"rotor file given more than once: {seen[key]} and {rotor}")
        seen[key] = rotor


def _speed_thresholds(rotors: Sequence[Path], from_rpm: float | None, to_rpm: float | None,
                      count: int | None, out: Path, method: str, frequency_factor: float | None,
                      json_: bool, expect: Path | None, tolerance_rpm: float, quiet: bool,
                      accept: bool) -> int:
    from asymrotor_cli.analyses import stability
    from asymrotor_cli.outputs import (
        atomic_files,
        csv_tables,
        expected_thresholds,
        json_records,
    )

    expected = None if expect is None else expected_thresholds.read_expected_thresholds(expect)
    loaded = [(rotor, *read_rotor(rotor)) for rotor in rotors]
    entries = []
    for rotor, document, rotor_model in loaded:
        speeds = speeds_from_options(rotor_model, from_rpm, to_rpm, count)
        with progress_bar(f"threshold {rotor.name}", quiet) as progress:
            result = stability.threshold(rotor_model, speeds, method=method,
                                        frequency_factor=frequency_factor, progress=progress)
        entries.append((rotor, document, rotor_model, result))
    table = csv_tables.threshold_csv([(rotor_source(d), r, m.reference) for _, d, m, r in entries])
    written = atomic_files.write_files({out / "threshold.csv": table})
    if json_:
        records = [json_records.threshold_record(str(p), r, m.reference) for p, _, m, r in entries]
        typer.echo(json_records.to_json(records), nl=False)
    else:
        for rotor, _, rotor_model, result in entries:
            echo(_threshold_summary(rotor, rotor_model, result, _range_basis(rotor_model, to_rpm)), quiet)
        echo("\n".join(f"wrote {path}" for path in written), quiet)
    status = 0
    for rotor, _, _, result in entries:
        status = max(status, report_verdict(result, [f"{rotor.name}: {w}" for w in result.warnings], accept))
    if expected is not None:
        status = max(status, _compare_expected(entries, expected, tolerance_rpm, str(expect), quiet or json_))
    return status


def _threshold_summary(rotor: Path, rotor_model: Any, result: Any, basis: str | None = None) -> str:
    root = result.peak_root
    if result.stable is False:
        ranges = ", ".join(f"{rpm_text(r.start)} to {rpm_text(r.end)}" for r in result.unstable_ranges)
        where = "" if result.threshold_located else " (at or below the start of the range)"
        if not result.verdict_certified:
            where += " (not certified: a search below it was not, so it may lie lower)"
        text = (f"{rotor.name}: UNSTABLE, threshold {rpm_text(result.threshold_speed)}{where}; "
                f"unstable {ranges}; peak real part {result.peak_real:.6g} 1/s at {rpm_text(result.peak_speed)}")
    else:
        verdict = "stable" if result.stable else "stability UNKNOWN (root search incomplete or a speed interval undecided)"
        speeds = result.sweep.speeds
        least = (f"least stable root {number_text(result.peak_real, '.6g')} 1/s at {rpm_text(result.peak_speed)}"
                 if math.isfinite(result.peak_real) else "no root found")  # -inf: every set empty
        if result.stable and result.peak_real > 0 and result.peak_root_set is not None:
            from asymrotor_cli.solvers.root_sets import stability_tolerance

            tolerance = float(stability_tolerance([root.value], result.peak_root_set.region.size)[0])
            least += f" (neutral: within its tolerance {number_text(tolerance, '.3g')} 1/s)"
        text = f"{rotor.name}: {verdict} from {rpm_text(speeds[0])} to {rpm_text(speeds[-1])}; {least}"
        if root is not None:
            text += f" (log decrement {number_text(root.log_decrement)}, {root.whirl_frequency_hz:.6g} Hz)"
    reference = rotor_model.reference
    notes = []
    if reference.predicted_threshold_speed is not None:
        notes.append(f"predicted {rpm_text(reference.predicted_threshold_speed)}")
    if reference.observed_threshold_speed is not None:
        notes.append(f"observed {rpm_text(reference.observed_threshold_speed)}")
    if reference.stable is not None:
        notes.append("stable" if reference.stable else "unstable")
    if notes:
        text += f"; reference ({reference.source or 'rotor file'}): {', '.join(notes)}"
    if basis is not None:
        text += f"\n  {basis}"
    return text


def _compare_expected(entries: Sequence[tuple[Any, ...]], expected: dict[str, float | None],
                      tolerance_rpm: float, expect_name: str, quiet: bool) -> int:
    failed = False
    for rotor, _, _, result in entries:
        key = _expected_key(rotor, expected)
        now = result.threshold_speed_rpm
        if key is None:
            warn(f"--expect {expect_name}: no entry for {rotor}; check failed")
            failed = True
            continue
        before = expected[key]
        if before is None and now is None:
            verdict, ok = "still no threshold", True
        elif before is None or now is None:
            verdict, ok = f"was {_maybe_rpm(before)}, now {_maybe_rpm(now)}", False
        else:
            moved = now - before
            ok = abs(moved) <= tolerance_rpm
            verdict = f"{now:.6g} rpm, expected {before:.6g} rpm, moved {moved:+.3g} rpm"
        if ok:
            echo(f"check {rotor.name}: {verdict} (within {tolerance_rpm:g} rpm)", quiet)
        else:
            warn(f"check {rotor.name} FAILED: {verdict} (tolerance {tolerance_rpm:g} rpm)")
            failed = True
    return EXIT_CHECK_FAILED if failed else 0


def _maybe_rpm(value: float | None) -> str:
    return "stable (no threshold)" if value is None else f"{value:.6g} rpm"


def _expected_key(rotor: Path, expected: dict[str, float | None]) -> str | None:
    if str(rotor) in expected:
        return str(rotor)
    same_name = [key for key in expected if Path(key).name == rotor.name]
    return same_name[0] if len(same_name) == 1 else None


def parameter_file_stem(rotor: Path, paths: Sequence[str]) -> str:
    """``<stem>-param-<path>[+<path>...]``: the parameter in the output names, so studies do not overwrite."""
    import re

    return f"{rotor.stem}-param-" + "+".join(re.sub(r"[^A-Za-z0-9._-]", "_", path) for path in paths)


def _parameter_threshold(rotor: Path, param: Sequence[str], value_from: str | None, value_to: str | None,
                         param_count: int, from_rpm: float | None, to_rpm: float | None,
                         count: int | None, out: Path, method: str, frequency_factor: float | None,
                         json_: bool, no_plot: bool, quiet: bool, accept: bool, workers: int,
                         plot_format: str = "png") -> int:
    from asymrotor_cli.analyses import scans
    from asymrotor_cli.outputs import atomic_files, csv_tables, json_records
    document, rotor_model = read_rotor(rotor)
    paths = tuple(dict.fromkeys(param))
    start, stop, unit_label, scale = parameter_interval(document.data, paths, str(value_from), str(value_to),
                                                        "--param", "--from", "--to")
    speeds = speeds_from_options(rotor_model, from_rpm, to_rpm, count, scan=True)
    with progress_bar(f"{' + '.join(paths)} on {rotor.name}", quiet) as progress:
        result = scans.parameter_threshold(
            document.data, document.path, paths, start, stop, speeds, count=param_count,
            method=method, frequency_factor=frequency_factor, workers=workers, progress=progress,
        )
    files: dict[Path, bytes | str] = {
        out / f"{parameter_file_stem(rotor, paths)}.csv": csv_tables.parameter_csv(result, rotor_source(document), method,
                                                              unit_label, scale, speeds)
    }
    if not no_plot:
        from asymrotor_cli.outputs import plots

        files[out / f"{parameter_file_stem(rotor, paths)}.{plot_format}"] = plots.parameter_png(
            result, unit_label, scale, title=f"{rotor_model.name or rotor.stem}: peak real part vs {result.path}",
            fmt=plot_format)
    written = atomic_files.write_files(files)
    if json_:
        typer.echo(json_records.to_json(json_records.parameter_record(result, unit_label, scale)), nl=False)
    else:
        echo(_parameter_summary(rotor, result, unit_label, scale, written), quiet)
    return report_incomplete(result.complete, result.warnings, accept)


def _parameter_summary(rotor: Path, result: Any, unit: str, scale: float, written: Sequence[Path]) -> str:
    value = result.threshold_value
    if value is None:
        peaks = result.peak_reals
        side = "unstable" if min(result.margins, default=-math.inf) > 0 else "stable"
        if side == "stable" and not result.complete:
            side = "stability UNKNOWN (root search incomplete)"
        found = [peak for peak in peaks if math.isfinite(peak)]  # -inf: no root found at that value
        peak_range = f"peak real part {min(found):.4g} to {max(found):.4g} 1/s" if found else "no root found"
        text = (f"{rotor.name}: {result.path}: no threshold between {result.values[0] / scale:.6g} and "
                f"{result.values[-1] / scale:.6g} {unit}; {side}{'' if 'UNKNOWN' in side else ' throughout'} "
                f"({peak_range})")
    else:
        text = (f"{rotor.name}: threshold {result.path} = {value / scale:.6g} {unit} "
                f"({value:.6g} SI): the peak real part over the speed range reaches zero there")
        if len(result.crossings) > 1:
            others = ", ".join(f"{v / scale:.6g}" for v in result.crossings[1:])
            text += f"; further crossings at {others} {unit}"
    return "\n".join([text, *(f"wrote {path}" for path in written)])


def register(app: typer.Typer) -> None:
    """Add the ``sweep`` and ``threshold`` commands to the ``asymrotor`` app."""
    app.command()(sweep)
    app.command()(threshold)
