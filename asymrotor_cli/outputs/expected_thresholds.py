"""Expected threshold speeds (``threshold --expect``), read back from a threshold output.

The file is either a ``threshold.csv`` (its ``#`` header lines skipped) or the
JSON list printed by ``threshold --json``; each gives the threshold speed [rpm]
of every rotor file, or none for a file that was stable.  A file that cannot
be read or is neither form is an :class:`~asymrotor_cli.errors.OptionError`.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from pathlib import Path
from typing import Any

from asymrotor_cli.errors import OptionError
from asymrotor_cli.outputs.atomic_files import error_reason
from asymrotor_cli.outputs.formatting import text_from_spreadsheet

__all__ = ["read_expected_thresholds"]


def read_expected_thresholds(path: str | os.PathLike[str]) -> dict[str, float | None]:
    """Threshold speeds [rpm] by file from a threshold.csv or ``--json`` output.

    Parameters
    ----------
    path : path-like
        A ``threshold.csv`` or the JSON list printed by ``threshold --json``.

    Returns
    -------
    dict
        File (as written in the table) -> threshold speed [rpm], None for
        a file that was stable.

    Raises
    ------
    OptionError
        If the file cannot be read or is neither form.
    """
    location = Path(path)
    try:
        text = location.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise OptionError(f"--expect {path}: cannot read the file ({error_reason(error)})") from None
    if text.lstrip().startswith("["):
        return _expected_from_json(text, str(path))
    return _expected_from_csv(text, str(path))


def _expected_from_json(text: str, path: str) -> dict[str, float | None]:
    try:
        records = json.loads(text)
        return {str(r["file"]): _optional_float(r.get("threshold_speed_rpm")) for r in records}
    except (ValueError, TypeError, KeyError) as error:
        raise OptionError(
            f"--expect {path}: not a threshold JSON list with 'file' and 'threshold_speed_rpm' ({error})"
        ) from None


def _expected_from_csv(text: str, path: str) -> dict[str, float | None]:
    # only the leading block of '#' lines is provenance: a data row may start with '#'
    # (a rotor file named so), and a quoted cell may hold a line break
    lines = text.splitlines(keepends=True)
    start = 0
    while start < len(lines) and (lines[start].startswith("#") or not lines[start].strip()):
        start += 1
    reader = csv.DictReader(io.StringIO("".join(lines[start:])))
    if not reader.fieldnames or not {"file", "threshold_speed_rpm"} <= set(reader.fieldnames):
        raise OptionError(
            f"--expect {path}: expected a threshold.csv with columns 'file' and 'threshold_speed_rpm'"
        )
    try:
        return {text_from_spreadsheet(row["file"]): _optional_float(row["threshold_speed_rpm"]) for row in reader}
    except ValueError as error:
        raise OptionError(f"--expect {path}: bad threshold value ({error})") from None


def _optional_float(value: Any) -> float | None:
    if value is None or value == "":
        return None
    number = float(value)
    if not math.isfinite(number):
        raise ValueError(f"threshold {value!r} is not finite")
    return number
