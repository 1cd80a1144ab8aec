"""Number formatting and provenance shared by the CSV tables and JSON records.

Floats are written with :data:`FLOAT_FORMAT` (no negative zero), speeds are
converted from rad/s to rpm with :data:`RPM_PER_RAD_S`, and a table's header of
``#`` lines records where its numbers came from: the tool version, the rotor
file (:class:`RotorSource`: its name, never its directory, and SHA-256), the
method and transfer chain, the speed grid, the stability criterion and any
warnings.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from asymrotor_cli import __version__

__all__ = [
    "FLOAT_FORMAT",
    "RPM_PER_RAD_S",
    "RotorSource",
    "format_float",
    "round_trip_float",
    "table_cell",
    "spreadsheet_text",
    "text_from_spreadsheet",
    "in_rpm",
    "header_lines",
    "tolerance_text",
    "chain_text",
    "warning_lines",
    "reference_values",
]

#: Format of every float in a table: 12 significant digits, which hides
#: last-bit round-off while keeping far more precision than the physics.
FLOAT_FORMAT = ".12g"
RPM_PER_RAD_S = 30.0 / math.pi


@dataclass(frozen=True)
class RotorSource:
    """Where a result came from, for table headers.

    Parameters
    ----------
    name : str
        Rotor file name as given by the user (only its final component is
        written, so that outputs do not depend on the working directory).
    sha256 : str
        SHA-256 of the rotor file's text, hex.
    """

    name: str
    sha256: str

    @property
    def file_name(self) -> str:
        """The file's final path component."""
        return Path(self.name).name


# --------------------------------------------------------------------------
# formatting
# --------------------------------------------------------------------------


def format_float(value: float | None) -> str:
    """A float for a table cell: ``.12g``, ``""`` for None, no negative zero."""
    if value is None:
        return ""
    value = float(value)
    if value == 0.0:
        return "0"
    if math.isnan(value):
        return "nan"
    if math.isinf(value):
        return "inf" if value > 0 else "-inf"
    return format(value, FLOAT_FORMAT)


def round_trip_float(value: float) -> str:
    """A float as the shortest text that reads back to the same double (``repr``); nan, inf, -inf."""
    value = float(value)
    if math.isnan(value):
        return "nan"
    if math.isinf(value):
        return "inf" if value > 0 else "-inf"
    return "0" if value == 0.0 else repr(value)


def table_cell(value: Any, float_text: Callable[[float], str] = format_float) -> str:
    """One CSV cell: ``""`` for None, true/false, integers as they are, floats by ``float_text``, text made safe.

    Parameters
    ----------
    value : None, bool, int, float or other
    float_text : callable
        How a float is written: :func:`format_float` (12 significant digits,
        the analyses' tables) or :func:`round_trip_float` (exact, a study's tables).
    """
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return float_text(value)
    return spreadsheet_text(str(value))


#: First characters that make a spreadsheet read a cell as a formula (OWASP, CSV injection).
FORMULA_STARTS = ("=", "+", "-", "@", "\t", "\r")


def spreadsheet_text(text: str) -> str:
    """A text cell that no spreadsheet runs as a formula.

    Text starting with ``= + - @``, a tab or a carriage return gets a leading
    apostrophe, as OWASP recommends for CSV export (``=HYPERLINK(...)`` in a
    file name is shown, not run); so does text that already starts with an
    apostrophe followed by one of them, so that :func:`text_from_spreadsheet`
    gives back exactly the original.  Numbers are never passed here.
    """
    if text.startswith(FORMULA_STARTS) or (text.startswith("'") and text[1:].startswith(("'", *FORMULA_STARTS))):
        return "'" + text
    return text


def text_from_spreadsheet(cell: str) -> str:
    """The text :func:`spreadsheet_text` was given."""
    if cell.startswith("'") and cell[1:].startswith(("'", *FORMULA_STARTS)):
        return cell[1:]
    return cell


def in_rpm(speed: float | None) -> float | None:
    return None if speed is None else speed * RPM_PER_RAD_S


def _grid_text(speeds: Sequence[float]) -> str:
    rpm = [s * RPM_PER_RAD_S for s in speeds]
    if len(rpm) < 2:
        return f"{format_float(rpm[0])} rpm (1 speed)" if rpm else "none"
    steps = [b - a for a, b in zip(rpm, rpm[1:])]
    uniform = max(steps) - min(steps) <= 1e-9 * max(abs(rpm[-1]), 1.0)
    kind = "evenly spaced" if uniform else "unevenly spaced"
    return f"{format_float(rpm[0])} to {format_float(rpm[-1])} rpm, {len(rpm)} speeds, {kind}"


def header_lines(kind: str, source: RotorSource | None, method: str | None, speeds: Sequence[float] | None,
                 extra: Sequence[str] = ()) -> list[str]:
    lines = [f"asymrotor {__version__} {kind}"]
    if source is not None:
        lines.append(f"rotor: {source.file_name} sha256: {source.sha256}")
    if method is not None:
        lines.append(f"method: {method}")
        if method == "tmm":
            lines.append(f"transfer chain: {chain_text()}")
    if speeds is not None:
        lines.append(f"speeds: {_grid_text(speeds)}")
    lines.extend(extra)
    return lines


def tolerance_text(real_tolerance: float | None) -> str:
    """The stability criterion in words: a fixed tolerance, or each root's own."""
    if real_tolerance is not None:
        return f"{format_float(real_tolerance)} 1/s"
    from asymrotor_cli.solvers.root_sets import STABILITY_FLOOR, STABILITY_RELATIVE

    return (f"max({format_float(STABILITY_RELATIVE)} |S|, {format_float(STABILITY_FLOOR)} x search region size) "
            "(each root's own tolerance)")


def chain_text() -> str:
    """Which transfer chain computed the results (this process's), with the reason for a fallback."""
    from asymrotor_cli.solvers.transfer import chain_in_use

    name, reason = chain_in_use()
    return name if not reason else f"{name} ({reason})"


def warning_lines(warnings: Iterable[str], complete: bool) -> list[str]:
    lines = [] if complete else ["WARNING: root search incomplete; roots may be missing"]
    lines.extend(f"warning: {w}" for w in warnings)
    return lines


def reference_values(reference: Any) -> tuple[float | None, float | None, bool | None, str]:
    if reference is None:
        return None, None, None, ""
    return (
        in_rpm(reference.predicted_threshold_speed),
        in_rpm(reference.observed_threshold_speed),
        reference.stable,
        reference.source or "",
    )
