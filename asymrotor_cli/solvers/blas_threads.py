"""One BLAS thread around the solvers' own calls, for callers of the Python API.

The solvers multiply many small matrices; a multi-threaded BLAS only spins
on them, and on a shared machine it is ruinous (issue 18: one 872 x 872
dense eig from 0.8 s to 7.6-12 s, an in-process sweep from about 12 s to
62-90 s, on two busy cores).  The command line sets
``OPENBLAS_NUM_THREADS=1`` before numpy loads; a Python caller has numpy
loaded already, so the public entry points limit the BLAS thread pools with
threadpoolctl (a small, well-kept library made for exactly this) for the
duration of the call and restore them afterwards.  Only the outermost
decorated call of a thread changes the limits, so nested calls cost nothing;
the scan of the loaded libraries is kept between calls (0.2 ms a call
instead of 6.5 ms with scipy loaded), and where the environment already
asks every pool for one thread (the command line) nothing is done.
"""

from __future__ import annotations

import functools
import os
import sys
import threading
from collections.abc import Callable
from typing import Any, TypeVar

__all__ = ["one_blas_thread", "is_limited"]

F = TypeVar("F", bound=Callable[..., Any])

_state = threading.local()
#: threadpoolctl's scan of the loaded libraries (about 20 ms), kept while no module has been imported since.
_scan: dict[str, Any] = {"modules": -1, "controller": None}
#: Set by the command line before numpy loads: every pool has one thread already.
_ONE_THREAD_ENVIRONMENT = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def _controller() -> Any:
    """threadpoolctl's controller of the BLAS pools loaded now (rescanned after new imports)."""
    count = len(sys.modules)
    if _scan["controller"] is None or _scan["modules"] != count:
        from threadpoolctl import ThreadpoolController

        _scan["controller"] = ThreadpoolController()
        _scan["modules"] = len(sys.modules)
    return _scan["controller"]


def _already_single() -> bool:
    return all(os.environ.get(name) == "1" for name in _ONE_THREAD_ENVIRONMENT)


def one_blas_thread(function: F) -> F:
    """Decorate a public numerical entry point: BLAS on one thread while it runs.

    Parameters
    ----------
    function : callable

    Returns
    -------
    callable
        The same function, marked with ``one_blas_thread = True``.
    """

    @functools.wraps(function)
    def limited(*args: Any, **kwargs: Any) -> Any:
        if getattr(_state, "depth", 0) or _already_single():
            return function(*args, **kwargs)
        _state.depth = 1
        try:
            with _controller().limit(limits=1, user_api="blas"):
                return function(*args, **kwargs)
        finally:
            _state.depth = 0

    limited.one_blas_thread = True  # type: ignore[attr-defined]
    return limited  # type: ignore[return-value]


def is_limited(function: Any) -> bool:
    """Whether a function was decorated with :func:`one_blas_thread`."""
    return bool(getattr(function, "one_blas_thread", False))
