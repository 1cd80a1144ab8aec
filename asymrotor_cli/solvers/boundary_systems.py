"""The boundary-determinant system that a root set was found on."""

from __future__ import annotations

import numpy as np

from asymrotor_cli.model.rotor import RotorModel
from asymrotor_cli.solvers.hill_chain import HillSystem, hill_system
from asymrotor_cli.solvers.transfer import TransferSystem, transfer_system

__all__ = ["boundary_system"]


def boundary_system(
    model: RotorModel, speeds: float | np.ndarray, harmonics: int | None = None
) -> TransferSystem | HillSystem:
    """The time-invariant chain, or Hill's harmonic chain with N harmonics.

    Parameters
    ----------
    model : RotorModel
        The lumped rotor.
    speeds : float or array_like of float
        Running speed(s) [rad/s].
    harmonics : int, optional
        N of a root set found by Hill's method (``RootSet.harmonics``); None
        for the time-invariant chain (isotropic supports).
    """
    if harmonics is None:
        return transfer_system(model, speeds)
    return hill_system(model, speeds, harmonics)
