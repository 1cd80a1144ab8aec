"""numba's on-disk cache of the compiled kernels, and compiling in memory when there is nowhere to put it.

The kernels (:mod:`asymrotor_cli.solvers.transfer_kernel`,
:mod:`asymrotor_cli.solvers.hill_kernel`) are compiled with numba's
``cache=True``: numba keeps them beside the package's sources
(``__pycache__``), in ``NUMBA_CACHE_DIR`` when that is set, or in the
user's cache folder.  When none of these can be written (a read-only
install run with HOME unset or unwritable) numba refuses ``cache=True``
with a RuntimeError at decoration.  :func:`jit` then compiles the kernel in
memory instead, on every run, and a :class:`~asymrotor_cli.errors.KernelCacheWarning`
says so once (the CLI prints it as one note).
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from typing import Any

from asymrotor_cli.errors import KernelCacheWarning

__all__ = ["jit", "cache_in_use"]

#: False once a kernel could not be cached.
_CACHED = {"in use": True}


def cache_in_use() -> bool:
    """Whether every kernel compiled so far is cached on disk."""
    return _CACHED["in use"]


def jit(**options: Any) -> Callable[[Callable[..., Any]], Any]:
    """``numba.njit(cache=True, **options)``, or in memory when no cache folder can be written."""
    import numba

    def decorate(function: Callable[..., Any]) -> Any:
        try:
            return numba.njit(cache=True, **options)(function)
        except RuntimeError as error:
            if "cannot cache" not in str(error):
                raise
            if _CACHED["in use"]:
                _CACHED["in use"] = False
                warnings.warn(KernelCacheWarning(
                    "the compiled kernels cannot be cached (the install is read-only and there is no "
                    "writable cache folder: set NUMBA_CACHE_DIR to one); they are compiled in memory, "
                    "on every run"
                ), stacklevel=2)
            return numba.njit(cache=False, **options)(function)

    return decorate
