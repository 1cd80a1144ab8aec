"""Helpers shared by the ``asymrotor`` commands: exit statuses, messages, progress, reading a rotor file.

One place for the exit statuses, the one-line error and warning format, the
progress bar, number formatting and reading a rotor file, so that every
command reports the same way.  Like the command modules, this imports only
the standard library, typer and :mod:`asymrotor_cli.errors` at start-up;
numpy, pint, rich and the analysis modules are imported inside the functions
that need them, so that ``asymrotor --help`` stays fast.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any, NoReturn

import typer

from asymrotor_cli.errors import AsymrotorError, Terminated

__all__ = [
    "RPM_PER_RAD_S",
    "EXIT_CHECK_FAILED",
    "EXIT_BAD_INPUT",
    "EXIT_INTERRUPTED",
    "INCOMPLETE_ROOTS",
    "one_line",
    "show_notes",
    "fail",
    "warn",
    "echo",
    "user_errors",
    "progress_bar",
    "number_text",
    "rpm_text",
    "report_incomplete",
    "read_rotor",
    "rotor_source",
    "report_verdict",
    "report_terminated",
    "stop_on_signals",
]

#: rpm per rad/s: speeds are rad/s inside, rpm at the command line.
RPM_PER_RAD_S = 30.0 / math.pi
#: Exit status of a failed check (moved threshold, uncertified root search).
EXIT_CHECK_FAILED = 1
#: Exit status of bad input or options.
EXIT_BAD_INPUT = 2
#: Exit status after Ctrl-C.
EXIT_INTERRUPTED = 130
#: What an uncertified root search means for the stability commands.
INCOMPLETE_ROOTS = "the root search could not be certified complete: a root may be missing, so stability is not established"


# --------------------------------------------------------------------------
# options that read the same in every command
# --------------------------------------------------------------------------


# --------------------------------------------------------------------------
# reporting
# --------------------------------------------------------------------------


def one_line(text: str) -> str:
    """The text with every run of white space (newlines too) folded to one space.

    Parameters
    ----------
    text : str
        Any message; non-strings are converted with ``str``.

    Returns
    -------
    str
    """
    return " ".join(str(text).split())


def show_notes() -> None:
    """Print the tool's own warnings (:class:`~asymrotor_cli.errors.AsymrotorWarning`) as one line each.

    ``asymrotor: note: <message>`` on stderr, once per process for each
    message; other warnings keep Python's format.
    """
    import warnings

    from asymrotor_cli.errors import AsymrotorWarning

    default = warnings.showwarning

    def show(message, category, filename, lineno, file=None, line=None):  # noqa: ANN001
        if issubclass(category, AsymrotorWarning):
            typer.echo(f"asymrotor: note: {one_line(str(message))}", err=True)
        else:
            default(message, category, filename, lineno, file, line)

    warnings.showwarning = show
    warnings.simplefilter("once", AsymrotorWarning)


def fail(message: str, status: int = EXIT_BAD_INPUT) -> NoReturn:
    """Print ``asymrotor: error: MESSAGE`` as one line on stderr and exit.

    Parameters
    ----------
    message : str
        What was found and what was expected.
    status : int
        Exit status, :data:`EXIT_BAD_INPUT` unless told.

    Raises
    ------
    typer.Exit
        Always, with ``status``.
    """
    typer.echo(f"asymrotor: error: {one_line(message)}", err=True)
    raise typer.Exit(status)


def warn(message: str) -> None:
    """Print ``asymrotor: warning: MESSAGE`` as one line on stderr.

    Parameters
    ----------
    message : str
        The warning.
    """
    typer.echo(f"asymrotor: warning: {one_line(message)}", err=True)


def echo(text: str, quiet: bool) -> None:
    """Print a summary on stdout unless ``quiet``.

    Parameters
    ----------
    text : str
        The summary.
    quiet : bool
        The ``--quiet`` option.
    """
    if not quiet:
        typer.echo(text)


@contextmanager
def user_errors() -> Iterator[None]:
    """Turn the tool's own errors into one line on stderr and exit 2.

    Any :class:`~asymrotor_cli.errors.AsymrotorError` raised inside the block
    ends the command with its message and :data:`EXIT_BAD_INPUT`; Ctrl-C
    ends it with :data:`EXIT_INTERRUPTED`, SIGTERM and SIGHUP (once
    :func:`stop_on_signals` is in force) with 128 + the signal number, all
    after the atomic writes have removed their temporaries.  Anything else is a bug and keeps
    its traceback.

    Raises
    ------
    typer.Exit
        For the tool's own errors and for an interrupt.
    """
    try:
        yield
    except AsymrotorError as error:
        fail(str(error))
    except KeyboardInterrupt:
        typer.echo("asymrotor: interrupted; no output file was written or changed", err=True)
        raise typer.Exit(EXIT_INTERRUPTED) from None
    except Terminated as stop:
        raise typer.Exit(report_terminated(stop)) from None


def report_terminated(stop: Terminated) -> int:
    """Say that a signal stopped the command; its exit status, 128 + the signal number (SIGTERM 143, SIGHUP 129)."""
    import signal

    name = signal.Signals(stop.signal_number).name
    typer.echo(f"asymrotor: terminated ({name}); no output file was written or changed", err=True)
    return 128 + stop.signal_number


def stop_on_signals() -> None:
    """Make SIGTERM and SIGHUP stop the command as Ctrl-C does: clean up, one line, 128 + signal.

    Called once by the console entry point (not on import: a library must
    leave the host's signal handling alone).
    """
    import signal

    def stop(signal_number: int, _frame: Any) -> None:
        raise Terminated(signal_number)

    for name in ("SIGTERM", "SIGHUP"):
        number = getattr(signal, name, None)
        if number is not None:
            signal.signal(number, stop)


@contextmanager
def progress_bar(description: str, quiet: bool,
             auto_refresh: bool = False) -> Iterator[Callable[[int, int], None] | None]:
    """A rich progress bar on stderr, only when stderr is a terminal and not quiet.

    Parameters
    ----------
    description : str
        Label in front of the bar.
    quiet : bool
        The ``--quiet`` option: no bar.
    auto_refresh : bool
        Let rich redraw the bar from a thread of its own.  False (the
        default) redraws only on each update, with no thread: the scans fork
        worker processes, which is only safe while single-threaded.

    Yields
    ------
    callable or None
        ``update(done, total)`` for the analysis' ``progress`` argument, or
        None without a bar.
    """
    if quiet or not sys.stderr.isatty():
        yield None
        return
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
    )

    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn())
    with Progress(*columns, console=Console(stderr=True), transient=True, auto_refresh=auto_refresh) as bar:
        task = bar.add_task(description, total=None)
        if not auto_refresh:
            bar.refresh()

        def update(done: int, total: int) -> None:
            bar.update(task, completed=done, total=total)
            if not auto_refresh:
                bar.refresh()

        yield update


def number_text(value: float, spec: str = ".4g") -> str:
    """A number for a summary line, without negative zero.

    Parameters
    ----------
    value : float
        The number.
    spec : str
        Format specification.

    Returns
    -------
    str
    """
    return format(value + 0.0, spec)


def rpm_text(speed: float | None) -> str:
    """A speed for a summary line, e.g. ``"1234.57 rpm"``; ``"-"`` for None.

    Parameters
    ----------
    speed : float or None
        Running speed [rad/s].

    Returns
    -------
    str
    """
    return "-" if speed is None else f"{number_text(speed * RPM_PER_RAD_S, '.6g')} rpm"


def report_incomplete(complete: bool, warnings: Sequence[str], accept: bool,
                      consequence: str = INCOMPLETE_ROOTS) -> int:
    """Warn about incomplete root searches; the exit status they call for.

    Parameters
    ----------
    complete : bool
        Whether every root search was certified complete.
    warnings : sequence of str
        The analysis' warnings: all of them are printed when complete, else
        the first five and a count of the rest.
    accept : bool
        The ``--accept-incomplete`` option.
    consequence : str
        The last warning when incomplete: what a missing root means for this
        command.

    Returns
    -------
    int
        0, or :data:`EXIT_CHECK_FAILED` when incomplete and not accepted.
    """
    if complete:
        for text in warnings:
            warn(text)
        return 0
    _warn_first(warnings)
    warn(consequence + ("" if accept else "; exit status 1 (use --accept-incomplete to accept)"))
    return 0 if accept else EXIT_CHECK_FAILED


def _warn_first(warnings: Sequence[str], count: int = 5) -> None:
    """Print the first ``count`` warnings and how many more there are."""
    shown = list(warnings)[:count]
    for text in shown:
        warn(text)
    if len(warnings) > len(shown):
        warn(f"... and {len(warnings) - len(shown)} more")


def report_verdict(result: Any, warnings: Sequence[str], accept: bool) -> int:
    """Warn about uncertified searches of a sweep or threshold; the exit status they call for.

    A certified instability is a certified answer: when an unstable root was
    found and every search below the threshold was certified, the status is
    0 whatever happened above it, and the warning names the speeds left
    uncertified (another unstable range may be missing there).  Otherwise as
    :func:`report_incomplete`, with the consequence for an instability whose
    threshold is not certified.

    Parameters
    ----------
    result : SweepResult or ThresholdResult
        With ``complete``, ``stable``, ``verdict_certified`` and ``unstable_ranges``.
    warnings : sequence of str
        The analysis' warnings.
    accept : bool
        The ``--accept-incomplete`` option.
    """
    if result.complete or result.stable is not False:
        return report_incomplete(result.complete, warnings, accept)
    threshold = rpm_text(result.unstable_ranges[0].start)
    if not result.verdict_certified:
        return report_incomplete(
            False, warnings, accept,
            f"UNSTABLE is certain, but the threshold {threshold} is not: a search below it could not be "
            "certified, so the rotor may go unstable at a lower speed",
        )
    _warn_first(warnings)
    warn(f"UNSTABLE and the threshold {threshold} are certified (every search below it was); the searches "
         "named above were not, so another unstable range may be missing there")
    return 0


# --------------------------------------------------------------------------
# options and input
# --------------------------------------------------------------------------


def read_rotor(path: Path) -> tuple[Any, Any]:
    """(RotorDocument, RotorModel) of a rotor file, read once.

    Parameters
    ----------
    path : Path
        The rotor file.

    Returns
    -------
    tuple
        ``(RotorDocument, RotorModel)``.

    Raises
    ------
    RotorFileError
        If the file cannot be read, parsed or validated.
    """
    from asymrotor_cli.rotorfile.assembly import build_model
    from asymrotor_cli.rotorfile.document import read_rotor_document
    from asymrotor_cli.rotorfile.loading import validate_document

    document = read_rotor_document(path)
    return document, build_model(validate_document(document), document.path, document.lines)


def rotor_source(document: Any) -> Any:
    """The :class:`~asymrotor_cli.outputs.formatting.RotorSource` (path, sha256) of a rotor document.

    Parameters
    ----------
    document : RotorDocument
        As returned by :func:`read_rotor`.

    Returns
    -------
    RotorSource
    """
    from asymrotor_cli.outputs.formatting import RotorSource

    return RotorSource(document.path, document.sha256)
