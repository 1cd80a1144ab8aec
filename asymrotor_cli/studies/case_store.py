"""The store of a study's finished cases: one JSON line per case, appended as results arrive.

The store is the one output that is not written atomically: it is the log
that a rerun resumes from.  Each batch's lines are flushed and fsynced
before the next is taken, a line torn by a crash (kill -9, power loss) is
cut off when the store is opened again, and a record is taken back only if
its key is a case of the current study (so an edited study reruns exactly
the cases it changed).  An exclusive lock keeps two runs off one store.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import IO, Any

from asymrotor_cli.errors import OptionError

__all__ = ["CaseStore"]


class CaseStore:
    """An append-only file of case records, locked while open.

    Parameters
    ----------
    path : Path
        The store file (created if absent).

    Raises
    ------
    OptionError
        If another run holds the store.
    """

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        self._file: IO[bytes] | None = None

    def __enter__(self) -> CaseStore:
        if self.path.exists():  # a new store is made with its first records: a run that fails first leaves nothing
            self._open()
        return self

    def _open(self) -> None:
        import fcntl

        self.path.parent.mkdir(parents=True, exist_ok=True)
        handle = open(self.path, "a+b")
        try:
            fcntl.flock(handle.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            handle.close()
            raise OptionError(f"{self.path} is in use by another run of this study; wait for it or use another --out") from None
        self._file = handle

    def __exit__(self, *_: Any) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None

    def load(self, wanted: Mapping[str, int]) -> dict[str, dict[str, Any]]:
        """The stored records of the wanted cases, by key; a torn last line is cut off.

        Parameters
        ----------
        wanted : mapping of str to int
            Key -> case number of the current study's cases.

        Returns
        -------
        dict
            Key -> record (its ``case`` set to the current case number).
        """
        if self._file is None:
            return {}
        handle = self._file
        handle.seek(0)
        data = handle.read()
        good = data.rfind(b"\n") + 1  # everything after the last newline is a torn line
        if good < len(data):
            handle.truncate(good)
            handle.flush()
            os.fsync(handle.fileno())
        found: dict[str, dict[str, Any]] = {}
        for line in data[:good].splitlines():
            try:
                record = json.loads(line)
            except ValueError:
                continue
            key = record.get("key") if isinstance(record, dict) else None
            if key in wanted and key not in found:
                record["case"] = wanted[key]
                found[key] = record
        handle.seek(0, os.SEEK_END)
        return found

    def append(self, records: Iterable[Mapping[str, Any]]) -> None:
        """Append records, one JSON line each, and make them durable (the store is made if new)."""
        if self._file is None:
            self._open()
        handle = self._handle()
        text = "".join(json.dumps(r, sort_keys=True, allow_nan=False, separators=(",", ":")) + "\n" for r in records)
        handle.write(text.encode())
        handle.flush()
        os.fsync(handle.fileno())

    def _handle(self) -> IO[bytes]:
        if self._file is None:
            raise RuntimeError("the case store is not open")
        return self._file
