"""Atomic writing of a command's set of output files.

Files are written atomically: each goes to a temporary file in its target
directory and is renamed over the target with :func:`os.replace` only when
complete, so an error or an interrupt (Ctrl-C) leaves either the old file or
none, never half of one.  Several files of one command are committed
together (:func:`write_files`): all are staged before any is renamed.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path

from asymrotor_cli.errors import OptionError

__all__ = ["write_files", "check_writable_directory", "error_reason"]


def write_files(files: Mapping[Path, bytes | str]) -> list[Path]:
    """Write several files atomically, all staged before any is renamed.

    Parameters
    ----------
    files : mapping of Path to bytes or str
        Target path -> content (str is encoded as UTF-8).  Parent
        directories are created.

    Returns
    -------
    list of Path
        The paths written, in the order given.

    Raises
    ------
    OptionError
        If a target cannot be written (the message names it).  No temporary
        file is left behind, on this or any other exception, including
        KeyboardInterrupt.
    """
    staged: list[tuple[str, Path]] = []
    try:
        for target, content in files.items():
            staged.append((_stage(Path(target), content), Path(target)))
        for temporary, target in staged:
            os.replace(temporary, target)
        staged.clear()
    except OSError as error:
        raise OptionError(f"cannot write {getattr(error, 'filename', '') or 'output'}: {error_reason(error)}") from None
    finally:
        for temporary, _ in staged:
            _remove_quietly(temporary)
    return [Path(t) for t in files]


def _stage(target: Path, content: bytes | str) -> str:
    data = content.encode("utf-8") if isinstance(content, str) else content
    target.parent.mkdir(parents=True, exist_ok=True)
    descriptor, temporary = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    try:
        with os.fdopen(descriptor, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.chmod(temporary, 0o666 & ~_umask())
    except BaseException:
        _remove_quietly(temporary)
        raise
    return temporary


def _umask() -> int:
    current = os.umask(0)
    os.umask(current)
    return current


def _remove_quietly(path: str) -> None:
    try:
        os.unlink(path)
    except OSError:
        pass


#: The longest name a command writes from a rotor file's stem, after the stem.
LONGEST_SUFFIX = "-diameter-real-part.png"
#: What staging adds to a name: ``.NAME.`` + 8 random characters + ``.tmp`` (:func:`_stage`).
STAGING_EXTRA = len("..") + 8 + len(".tmp")
#: Longest file name [bytes] where the file system cannot say (Linux, macOS, Windows: 255).
DEFAULT_NAME_LIMIT = 255


def check_writable_directory(directory: Path, inputs: Sequence[Path] = ()) -> None:
    """Fail early, before any computation, if ``directory`` cannot hold the outputs.

    Parameters
    ----------
    directory : Path
        The ``--out`` directory (created later if missing).
    inputs : sequence of Path
        Rotor files whose stems name outputs and whose paths go into tables.

    Raises
    ------
    OptionError
        If it exists and is not a directory, cannot be reached or written, a
        name is not valid UTF-8 (it goes into tables), or an output name
        (with what staging adds) is longer than the file system allows.
    """
    for path, what in [(directory, "--out"), *((p, "rotor file") for p in inputs)]:
        try:
            str(path).encode("utf-8")
        except UnicodeEncodeError:
            raise OptionError(
                f"{what} {str(path).encode('utf-8', 'backslashreplace').decode()}: the name is not valid "
                "UTF-8 (it goes into the tables); rename it or reach it through a link"
            ) from None
    for part in directory.parts:
        if len(os.fsencode(part)) > DEFAULT_NAME_LIMIT:
            raise OptionError(f"--out {directory}: a directory name is longer than {DEFAULT_NAME_LIMIT} bytes")
    probe = directory
    try:
        if directory.exists() and not directory.is_dir():
            raise OptionError(f"--out {directory}: exists and is not a directory")
        while not probe.exists():
            probe = probe.parent
    except PermissionError:
        raise OptionError(f"--out {directory}: cannot reach it (no permission to search a parent directory)") from None
    except OSError as error:
        raise OptionError(f"--out {directory}: cannot reach it ({error_reason(error)})") from None
    if not os.access(probe, os.W_OK | os.X_OK):
        raise OptionError(f"--out {directory}: no permission to write there")
    limit = _name_limit(probe)
    for rotor in inputs:
        longest = len(os.fsencode(rotor.stem + LONGEST_SUFFIX)) + STAGING_EXTRA
        if longest > limit:
            raise OptionError(
                f"rotor file {rotor.name}: its outputs would be named {rotor.stem}{LONGEST_SUFFIX} and so on, "
                f"longer than the {limit} bytes a file name may have here; rename it"
            )


def _name_limit(directory: Path) -> int:
    """Longest file name the file system under ``directory`` takes [bytes]."""
    try:
        return int(os.pathconf(directory, "PC_NAME_MAX"))
    except (OSError, ValueError, AttributeError):
        return DEFAULT_NAME_LIMIT


def error_reason(error: BaseException) -> str:
    return getattr(error, "strerror", None) or type(error).__name__
