"""The study command: many cases of one rotor (tolerances, design grids, sensitivity) on a Dask cluster."""

from __future__ import annotations

import shlex
import sys
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated, Any, Callable, Optional

import typer

from asymrotor_cli import __version__
from asymrotor_cli.cli.common import echo, rpm_text, user_errors, warn
from asymrotor_cli.cli.options import (
    AcceptOpt,
    FormatOpt,
    JsonOpt,
    NoPlotOpt,
    OutOpt,
    PlotFormat,
    QuietOpt,
    check_out,
)
from asymrotor_cli.errors import OptionError

__all__ = ["study", "register"]


def study(
    study_file: Annotated[Path, typer.Argument(metavar="STUDY", help="Study file (YAML), see docs/studies.md.",
                                               show_default=False)],
    out: OutOpt = Path("."),
    scheduler: Annotated[Optional[str], typer.Option(
        "--scheduler", help="Address (tcp://host:8786) or scheduler file of a running Dask cluster. "
        "Default: a local cluster on this machine.", show_default=False)] = None,
    workers: Annotated[Optional[int], typer.Option(
        "--workers", help="Worker processes of the local cluster. Default: one per CPU.", show_default=False)] = None,
    json_: JsonOpt = False,
    no_plot: NoPlotOpt = False,
    plot_format: FormatOpt = PlotFormat.png,
    quiet: QuietOpt = False,
    accept_incomplete: AcceptOpt = False,
) -> None:
    """Run a study: every case of a design over one rotor file, on a Dask cluster.

    Writes OUT/<name>-cases.csv and .parquet (one row per case), OUT/<name>-ranges.csv
    (unstable ranges), OUT/<name>-summary.json (statistics, units, provenance) and the
    plots; finished cases are kept in OUT/<name>-store.jsonl as they arrive, so a rerun
    resumes where the last one stopped.  Exit 1 if any case has no certified answer.
    """
    with user_errors():
        if workers is not None and workers < 1:
            raise OptionError(f"--workers must be at least 1, got {workers}")
        if workers is not None and scheduler is not None:
            raise OptionError("--workers sizes the local cluster; with --scheduler the cluster has its own workers")
        check_out(out, [study_file])
        with _status(quiet) as status:
            status(f"reading {study_file.name}")
            from asymrotor_cli.rotorfile.study_file import read_study
            from asymrotor_cli.studies.runner import run_study

            definition = read_study(study_file)
            status("starting the Dask cluster" if scheduler is None else f"connecting to {scheduler}")
            result = run_study(definition, out, scheduler=scheduler, workers=workers,
                               progress=lambda p: status(_progress_text(definition.name, p)))
        summary = _summary(result)
        files = _files(result, summary, out, no_plot, plot_format.value)
        from asymrotor_cli.outputs import atomic_files, json_records

        written = atomic_files.write_files(files)
        if json_:
            typer.echo(json_records.to_json(summary), nl=False)
        else:
            echo(_summary_text(study_file, result, written), quiet)
        failed = result.summary.failed
        if failed and not accept_incomplete:
            warn(f"{failed} of {result.summary.cases} cases have no certified answer (their reasons are in "
                 f"{out / (definition.name + '-summary.json')}); they count in no estimate")
    if failed and not accept_incomplete:
        raise typer.Exit(1)


@contextmanager
def _status(quiet: bool) -> Iterator[Callable[[str], None]]:
    """One status line on stderr (a terminal only), updated in place, with the elapsed time."""
    if quiet or not sys.stderr.isatty():
        yield lambda text: None
        return
    from rich.console import Console
    from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

    with Progress(SpinnerColumn(), TextColumn("{task.description}"), TimeElapsedColumn(),
                  console=Console(stderr=True), transient=True) as bar:
        task = bar.add_task("", total=None)
        yield lambda text: bar.update(task, description=text)


def _progress_text(name: str, progress: Any) -> str:
    text = f"study {name}: {progress.done}/{progress.total} cases, {progress.failed} failed"
    if progress.reused:
        text += f", {progress.reused} from the store"
    rate = progress.rate
    if rate:
        left = (progress.total - progress.done) / rate
        text += f", {rate:.3g} cases/s, about {left:.0f} s left"
    return text


def _summary(result: Any) -> dict[str, Any]:
    from asymrotor_cli.outputs.study_tables import summary_record

    command = shlex.join(["asymrotor", *sys.argv[1:]])
    return summary_record(result, command, __version__)


def _files(result: Any, summary: dict[str, Any], out: Path, no_plot: bool, fmt: str) -> dict[Path, bytes | str]:
    from asymrotor_cli.outputs import json_records, study_tables

    name = result.study.name
    files: dict[Path, bytes | str] = {
        out / f"{name}-cases.csv": study_tables.cases_csv(result),
        out / f"{name}-cases.parquet": study_tables.cases_parquet(result),
        out / f"{name}-summary.json": json_records.to_json(summary),
    }
    if result.analysis.type == "threshold":
        files[out / f"{name}-ranges.csv"] = study_tables.ranges_csv(result)
    if not no_plot:
        from asymrotor_cli.outputs.study_plots import study_figures

        for suffix, content in study_figures(result, fmt).items():
            files[out / f"{name}-{suffix}.{fmt}"] = content
    return files


def _percentiles(pairs: Sequence[tuple[float, float | None]], text: Callable[[float], str], above: str) -> str:
    return ", ".join(f"P{p:g} {above if v is None else text(v)}" for p, v in pairs)


def _summary_text(study_file: Path, result: Any, written: Sequence[Path]) -> str:
    study, summary, analysis = result.study, result.summary, result.analysis
    described = {"threshold": "threshold", "parameter-threshold": "parameter threshold", "peak-real": "peak real part"}
    what = described[analysis.type]
    if analysis.grid:
        what += f", {rpm_text(analysis.grid[0])} to {rpm_text(analysis.grid[-1])}"
    lines = [f"{study_file.name}: {summary.cases} {study.method} cases of {Path(study.rotor.path).name} ({what}): "
             f"{summary.ok} with a certified answer, {summary.failed} failed"
             + (f", {result.reused} taken from the store" if result.reused else "")]
    if summary.threshold_percentiles_rpm:
        lines.append("  threshold speed: " + _percentiles(summary.threshold_percentiles_rpm, lambda v: f"{v:.6g} rpm", "above range")
                     + f"; {summary.stable_in_range} cases stable over the whole range")
    if summary.crossing_percentiles:
        unit = result.scan_unit
        lines.append(f"  stabilising value [{unit}]: "
                     + _percentiles(summary.crossing_percentiles, lambda v: f"{v:.6g}", "no crossing"))
    share = "fraction of the designs unstable" if study.method == "grid" else "probability of instability"
    for speed, found in summary.running:
        if found.estimate is None:
            lines.append(f"  at {rpm_text(speed)}: no case with an answer")
            continue
        lines.append(f"  at {rpm_text(speed)}: {share} {found.estimate:.3g} "
                     f"(95 % interval {found.low:.3g} to {found.high:.3g}; {found.hits} of {found.decided} cases"
                     + (f"; {found.worst:.3g} with the {found.failed} failed cases counted unstable" if found.failed else "")
                     + ")")
    for each in summary.sensitivities:
        if each.method == "sobol":
            parts = [f"{n} S1 {s1:.2f}+-{c1:.2f} ST {st:.2f}+-{ct:.2f}"
                     for n, s1, c1, st, ct in zip(each.names, each.first, each.first_conf, each.total, each.total_conf)]
            lines.append(f"  Sobol indices of {each.output}: " + "; ".join(parts))
        else:
            parts = [f"{n} {r:+.2f}" for n, r in zip(each.names, each.first) if r == r]
            lines.append(f"  rank correlation with {each.output}: " + ", ".join(parts))
    lines.extend(f"  note: {n}" for n in summary.notes)
    if result.tasks:
        overhead = "" if result.overhead is None else f", {100 * result.overhead:.1f} % of the workers' time not in cases"
        lines.append(f"  engine: {result.workers} workers, {result.tasks} tasks of up to {result.batch_size} cases, "
                     f"{result.wall_seconds:.1f} s{overhead}")
    lines.extend(f"  wrote {path}" for path in written)
    return "\n".join(lines)


def register(app: typer.Typer) -> None:
    """Add the ``study`` command to the ``asymrotor`` app."""
    app.command()(study)
