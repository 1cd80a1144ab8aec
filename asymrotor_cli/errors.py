"""The exception hierarchy of asymrotor.

Every error the tool raises on purpose derives from :class:`AsymrotorError`.
The command-line layer catches exactly these, prints their one-line message to
stderr and exits with status 2 (bad input or options).  Anything else that
escapes is a bug and keeps its traceback.
"""

from __future__ import annotations

__all__ = [
    "Terminated",
    "AsymrotorError",
    "RotorFileError",
    "OptionError",
    "ModelError",
    "ConvergenceError",
    "IncompleteRootSetError",
    "AsymrotorWarning",
    "ChainFallbackWarning",
    "KernelCacheWarning",
]


class Terminated(BaseException):
    """The process was asked to stop by a signal (SIGTERM, SIGHUP), as Ctrl-C stops it.

    A BaseException, like KeyboardInterrupt, so that no ``except Exception``
    swallows it and every ``finally`` (the atomic writes' clean-up) runs.

    Parameters
    ----------
    signal_number : int
        The signal received.
    """

    def __init__(self, signal_number: int) -> None:
        super().__init__(signal_number)
        self.signal_number = signal_number


class AsymrotorError(Exception):
    """Base class of every error asymrotor raises deliberately."""


class RotorFileError(AsymrotorError, ValueError):
    """A rotor file that cannot be read, parsed or validated.

    Parameters
    ----------
    file : str
        Path of the rotor file as the user gave it.
    message : str
        What was found and what was expected.
    line : int or None
        1-based line number in the file, where known.
    field_path : str or None
        Dotted path of the offending field, e.g. ``sections[2].shape.major_diameter``.
    """

    def __init__(
        self,
        file: str,
        message: str,
        line: int | None = None,
        field_path: str | None = None,
    ) -> None:
        self.file = file
        self.line = line
        self.field_path = field_path
        self.message = message
        super().__init__(str(self))

    def __str__(self) -> str:
        where = self.file if self.line is None else f"{self.file}:{self.line}"
        path = f" {self.field_path}:" if self.field_path else ""
        return f"{where}:{path} {self.message}"


class OptionError(AsymrotorError, ValueError):
    """A command-line option or analysis argument that makes no sense."""


class ModelError(AsymrotorError, ValueError):
    """A rotor model that cannot be evaluated where it was asked to be.

    For example a running speed outside a bearing's speed-coefficient table.
    """


class ConvergenceError(AsymrotorError, RuntimeError):
    """A root search that did not converge.

    Parameters
    ----------
    message : str
        What failed.
    speed : float or None
        Running speed [rad/s] of the failed search.
    start : complex or None
        Starting point of the Newton iteration [1/s].
    iterations : int or None
        Number of iterations spent.
    """

    def __init__(
        self,
        message: str,
        speed: float | None = None,
        start: complex | None = None,
        iterations: int | None = None,
    ) -> None:
        self.speed = speed
        self.start = start
        self.iterations = iterations
        super().__init__(message)


class IncompleteRootSetError(ConvergenceError):
    """The roots found do not account for every zero in the search region."""


class AsymrotorWarning(UserWarning):
    """Base class of the warnings asymrotor issues (the CLI prints each as one line)."""


class ChainFallbackWarning(AsymrotorWarning):
    """The compiled transfer chain is not in use; the numpy chain (slower) runs instead."""


class KernelCacheWarning(AsymrotorWarning):
    """The compiled kernels cannot be cached on disk; they are compiled in memory on every run."""
