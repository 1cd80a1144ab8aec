"""One BLAS thread around the solvers' own calls, for callers of the Python API.

The solvers multiply many small matrices; a multi-threaded BLAS only spins
on them, and on a shared machine it is ruinous (issue 18: one 872 x 872
dense eig from 0.8 s to 7.6-12 s, an in-process sweep from about 12 s to
62-90 s, on two busy cores).  The command line sets
``OPENBLAS_NUM_THREADS=1`` before numpy loads; a Python caller has numpy
loaded already, so the public entry points limit the BLAS thread pools with
threadpoolctl (a small, well-kept library made for exactly this) for the
duration of the call and restore them afterwards.  Only the outermost
decorated call of a thread changes the limits, so nested calls cost nothing.
"""

from __future__ import annotations

import functools
import threading
from collections.abc import Callable
from typing import Any, TypeVar

__all__ = ["one_blas_thread", "is_limited"]

F = TypeVar("F", bound=Callable[..., Any])

_state = threading.local()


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
        if getattr(_state, "depth", 0):
            return function(*args, **kwargs)
        from threadpoolctl import threadpool_limits

        _state.depth = 1
        try:
            with threadpool_limits(limits=1, user_api="blas"):
                return function(*args, **kwargs)
        finally:
            _state.depth = 0

    limited.one_blas_thread = True  # type: ignore[attr-defined]
    return limited  # type: ignore[return-value]


def is_limited(function: Any) -> bool:
    """Whether a function was decorated with :func:`one_blas_thread`."""
    return bool(getattr(function, "one_blas_thread", False))
