"""The Floquet reference as root sets, so that every analysis can run on it (``--method floquet``).

:func:`floquet_root_set` turns the characteristic exponents of
:func:`~asymrotor_cli.solvers.floquet.floquet_exponents` into a
:class:`~asymrotor_cli.solvers.root_sets.RootSet` with ``method == "floquet"``:
one exponent of each conjugate pair, on the principal branch
(``0 <= Im S <= Omega``; an exponent with ``Im S = Omega`` is its own
conjugate modulo ``2 i Omega``), inside the search region.  The monodromy
matrix gives no mode shapes: a root's ``whirl_frequency`` is that of the
component ``xi + i eta`` (``Omega + Im S``) and its ``forward_fraction`` is
unknown (NaN).  Exponents of multipliers below rounding (strongly damped
modes, ``-inf``) are left out.
"""

from __future__ import annotations

import numpy as np

from asymrotor_cli.model.rotor import RotorModel
from asymrotor_cli.solvers.floquet import floquet_exponents
from asymrotor_cli.solvers.root_sets import Root, RootSet, SearchRegion, sorted_roots

__all__ = ["floquet_root_set", "floquet_values"]


def floquet_values(model: RotorModel, speed: float) -> np.ndarray:
    """Finite characteristic exponents with ``Im S >= 0`` on the principal branch [1/s]."""
    exponents = floquet_exponents(model, speed).exponents
    exponents = exponents[np.isfinite(exponents)]
    return exponents[exponents.imag >= 0.0]


def floquet_root_set(model: RotorModel, speed: float, region: SearchRegion) -> RootSet:
    """The Floquet exponents at one speed as a root set (see the module notes).

    Parameters
    ----------
    model : RotorModel
        The lumped rotor (anisotropic supports allowed; every station with one needs a mass).
    speed : float
        Running speed Omega [rad/s], positive.
    region : SearchRegion
        Exponents with real parts outside ``[min_real, max_real]`` are left out.

    Returns
    -------
    RootSet
    """
    values = floquet_values(model, speed)
    keep = (values.real >= region.min_real) & (values.real <= region.max_real)
    roots = [Root(complex(s), speed + float(s.imag), float("nan"), speed) for s in values[keep]]
    return RootSet(speed, sorted_roots(roots), region, "floquet", True, None, ())
