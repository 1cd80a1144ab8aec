"""The ``asymrotor`` command line: parse, call one analysis, write, report.

Exit status: 0 done; 1 a check failed (``--expect`` found a moved threshold,
or a root search was not certified complete and ``--accept-incomplete`` was
not given); 2 bad input or options (one line on stderr, no traceback, no
output file); 130 interrupted.

Only typer and the standard library are imported at start-up, so that
``asymrotor --help`` stays fast; numpy, scipy, pint, pydantic and matplotlib
are imported inside the commands that need them.
"""

from __future__ import annotations

import os

# The solvers multiply many small matrices; a multi-threaded BLAS only spins on
# them (measured: a 200-speed sweep 13 s with OpenBLAS threads on a busy
# 2-core machine, 1.2 s with one thread).  The CLI therefore asks for one BLAS
# thread unless the user set a value; numpy is imported later, lazily.
for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

import re
import sys
from typing import Annotated, Any

import typer
from typer.core import TyperCommand, TyperGroup

from asymrotor_cli import __version__
from asymrotor_cli.cli.common import (
    EXIT_BAD_INPUT,
    EXIT_INTERRUPTED,
    one_line,
    report_terminated,
    show_notes,
    stop_on_signals,
)
from asymrotor_cli.errors import Terminated

__all__ = [
    "app",
    "main",
]


def _shown(value: Any) -> str:
    """A value given on the command line, quoted, escaped and at most about 60 characters."""
    text = repr(value)
    return text if len(text) <= 60 else text[:56] + "...'"


def _usage_message(error: Exception) -> str:
    """typer's message for a usage error, with the value that was given.

    typer from 0.2x converts option values with pydantic and reports only
    what was expected ("Invalid value for '--count': Input should be a valid
    integer, unable to parse string as an integer"); the value given is in
    the validation error the usage error was raised from.  That becomes
    "Invalid value for '--count': expected a valid integer, got 'abc'".
    Messages that carry no validation error (older typer, whose click types
    quote the value themselves; missing options; unknown commands) are kept.
    """
    message = one_line(error.format_message())
    errors = getattr(error.__cause__, "errors", None)
    if getattr(error, "param", None) is None or not callable(errors):
        return message
    try:
        first = errors()[0]
        given = _shown(first["input"])
        reason = one_line(str(first["msg"]))
    except (LookupError, TypeError, AttributeError):
        return message
    detail = one_line(str(getattr(error, "message", "")))
    if not detail or not message.endswith(detail):
        return message
    prefix = message[: len(message) - len(detail)]
    reason = reason.removeprefix("Value error, ").rstrip(".")
    if reason.startswith("Input should be "):
        reason = "expected " + reason.removeprefix("Input should be ").split(", ")[0]
    if given in reason:
        return prefix + reason
    return f"{prefix}{reason}, got {given}"


class _OneLineErrors(TyperGroup):
    """A command group whose usage errors are one line on stderr, exit 2."""

    def main(self, *args: Any, standalone_mode: bool = True, **kwargs: Any) -> Any:  # noqa: D102
        try:
            result = super().main(*args, standalone_mode=False, **kwargs)
        except typer.TyperException as error:
            if not standalone_mode:
                raise
            if type(error).__name__ == "NoArgsIsHelpError":
                error.show()  # the help text, as typer itself would show it
                sys.exit(getattr(error, "exit_code", EXIT_BAD_INPUT))
            context = getattr(error, "ctx", None)
            hint = f" (see '{context.command_path} --help')" if context is not None else ""
            typer.echo(f"asymrotor: error: {_usage_message(error)}{hint}", err=True)
            sys.exit(getattr(error, "exit_code", EXIT_BAD_INPUT))
        except typer.Abort:
            if not standalone_mode:
                raise
            typer.echo("asymrotor: aborted", err=True)
            sys.exit(EXIT_INTERRUPTED)
        if not standalone_mode:
            return result
        sys.exit(result if isinstance(result, int) else 0)


app = typer.Typer(
    name="asymrotor",
    cls=_OneLineErrors,
    help=(
        "Stability of flexible rotors with asymmetric shafts: rotating-frame eigenvalues "
        "by the transfer-matrix method (Smalley, Tessarzik and Badgley)."
    ),
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
    context_settings={"help_option_names": ["-h", "--help"]},
)


# --------------------------------------------------------------------------
# shared options
# --------------------------------------------------------------------------


def _version(value: bool) -> None:
    if value:
        typer.echo(f"asymrotor {__version__}")
        raise typer.Exit()


@app.callback()
def _main_options(
    version: Annotated[
        bool,
        typer.Option("--version", callback=_version, is_eager=True, help="Print the version and exit."),
    ] = False,
) -> None:
    """Stability of flexible rotors with asymmetric shafts."""


# the commands, in the order ``asymrotor --help`` lists them
from asymrotor_cli.cli import (  # noqa: E402
    critical,
    diameter_scan,
    halfpower,
    inspection,
    modes,
    report,
    response,
    stability,
    stability_map,
    study,
)

inspection.register(app)  # model, eig, schema
modes.register(app)  # modes
stability.register(app)  # sweep, threshold
diameter_scan.register(app)  # diameter-scan
critical.register(app)  # critical
stability_map.register(app)  # map
response.register(app)  # response
halfpower.register(app)  # halfpower
report.register(app)  # report
study.register(app)  # study


#: How a value is named in the help text: the shell's words, not Python's types.
_VALUE_NAMES = {"float": "NUMBER", "int": "INTEGER", "str": "TEXT", "path": "PATH", "Path": "PATH",
                "list[Path]": "PATH...", "list[str]": "TEXT", "list[float]": "NUMBER", "list[int]": "INTEGER"}


def plain_value_names(text: str) -> str:
    """Help text with typer's Python type hints (``<float>``, ``<list[Path]>``) as NUMBER, PATH... and so on.

    The spaces after a name are adjusted so that the help column stays where it was.
    """
    def name(match: re.Match[str]) -> str:
        token, spaces = match[0][: len(match[0]) - len(match[2])], match[2]
        inner = match[1]
        plain = _VALUE_NAMES.get(inner) or (f"[{inner}]" if "|" in inner else token)
        if not spaces:
            return plain
        return plain + " " * max(2 if len(spaces) >= 2 else 1, len(spaces) + len(token) - len(plain))

    return re.sub(r"<([A-Za-z_\[\]|.-]+)>( *)", name, text)


class _PlainHelpCommand(TyperCommand):
    """A command whose help names its values the shell way (NUMBER, INTEGER, TEXT, PATH)."""

    def get_help(self, ctx: Any) -> str:  # noqa: D102
        return plain_value_names(super().get_help(ctx))


for _command in app.registered_commands:  # typer's default command class, with plain value names
    if _command.cls in (None, TyperCommand):
        _command.cls = _PlainHelpCommand


def main() -> None:
    """Console-script entry point of ``asymrotor``."""
    stop_on_signals()
    show_notes()
    try:
        app()
    except Terminated as stop:  # outside a command's own handling (parsing options, help)
        sys.exit(report_terminated(stop))


if __name__ == "__main__":  # pragma: no cover
    main()
