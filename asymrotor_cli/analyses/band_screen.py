"""Where the shaft's asymmetry can open unstable bands: a first-order screen at standstill.

An asymmetric shaft turning at Omega stiffens and softens every plane twice
per revolution.  Seen from the ground that is a parametric excitation at
``2 Omega``; it opens an unstable band wherever ``2 Omega`` is near the sum
of two natural frequencies, ``Omega ~ (w_I + w_J) / 2``: the critical-speed
band of a mode family when ``I = J`` (between its two critical speeds), a
combination band between two families otherwise (sections whose principal
axes are turned against each other, or a weakened part that the modes do not
share alike).  Whether a band opens depends on how strongly the asymmetry
couples the two families against their damping.

This module estimates it from the rotor at standstill, where the rotating and
the fixed frame agree:

* the stiffness of the rotor turned by an angle ``a`` about its axis is
  ``K(a) = K_iso + cos 2a D_c + sin 2a D_s``; the mean ``K_iso`` and the
  deviatoric parts ``D_c = (K(0) - K(90 deg)) / 2``, ``D_s = (K(45 deg) -
  K(135 deg)) / 2`` come from the dense formulation's reduced stiffness
  (:func:`asymrotor_cli.solvers.dense_reduction.reduce`) of the model with
  every field turned (massless DOFs condensed statically);
* the undamped modes of ``(K_iso, M)``, mass-normalised, grouped in families
  of two (the two planes of one bending shape); a family's critical-speed
  band lies between its two natural frequencies of ``(K(0), M)``;
* the coupling of families I and J, ``kappa = 1/2 sqrt(|B_c|^2 + |B_s|^2)``
  with ``B = Phi_I^T D Phi_J`` (Frobenius norms: independent of the basis in
  each family), gives the undamped growth rate at the band centre and the
  band's half-width in speed, both ``mu = kappa / (2 sqrt(w_I w_J))``
  (first-order theory of combination resonance; for the Jeffcott rotor, with
  ``kappa = dk / m``, it is exactly half the distance between the two
  critical speeds and the growth rate there);
* the modal decay rates ``sigma = tr(Phi_I^T C Phi_I) / (2 n_I)``: a band
  needs ``mu > sqrt(sigma_I sigma_J)`` (the Jeffcott rotor's threshold
  damping ``c* = m (w2 - w1)`` in this form).  Dampers at massless stations
  are left out of sigma (the screen errs towards more bands).

The screen errs on the generous side on purpose: a band counts as possible
when ``mu >= SCREEN_FACTOR sqrt(sigma_I sigma_J)``.  Checked against dense
sweeps in tests/test_band_screen.py.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import scipy.linalg

from asymrotor_cli.errors import ModelError
from asymrotor_cli.model.rotor import RotorModel
from asymrotor_cli.solvers.dense_reduction import reduce

__all__ = [
    "SCREENED_FAMILIES",
    "SCREEN_FACTOR",
    "COUPLING_FLOOR",
    "CandidateBand",
    "candidate_bands",
    "rigid_body_modes",
]

#: Mode families screened (the lowest, counted at standstill, rigid-body modes left out).
SCREENED_FAMILIES: int = 4
#: A band counts as possible when its undamped growth rate reaches this
#: fraction of the modal damping it must overcome (first-order estimate,
#: with a factor 10 to spare).
SCREEN_FACTOR: float = 0.1
#: Couplings below this fraction of the band centre are rounding, not asymmetry.
COUPLING_FLOOR: float = 1e-6
#: Modes below this fraction of the highest frequency are rigid-body modes.
RIGID_FRACTION: float = 1e-6


@dataclass(frozen=True)
class CandidateBand:
    """A band that the shaft's asymmetry may open, estimated at standstill.

    Parameters
    ----------
    families : tuple of int
        The two mode families (1 = lowest), equal for a critical-speed band.
    start, end : float
        Ends of the undamped band [rad/s]: for a critical-speed band the
        family's two natural frequencies at standstill (exact for a Jeffcott
        rotor); for a combination band ``(w_I + w_J) / 2 -+ mu``.
    growth_rate : float
        Undamped growth rate at the centre, ``mu`` [1/s].
    damping_rate : float
        The decay rate the band must overcome, ``sqrt(sigma_I sigma_J)`` [1/s].
    """

    families: tuple[int, int]
    start: float
    end: float
    growth_rate: float
    damping_rate: float

    @property
    def centre(self) -> float:
        """Middle of the band [rad/s]."""
        return 0.5 * (self.start + self.end)

    @property
    def possible(self) -> bool:
        """Whether the screen counts the band as possible (see the module notes)."""
        if self.growth_rate < COUPLING_FLOOR * self.end:
            return False
        return self.growth_rate >= SCREEN_FACTOR * self.damping_rate


def _turned(model: RotorModel, angle: float) -> RotorModel:
    fields = tuple(replace(f, principal_angle=f.principal_angle + angle) for f in model.fields)
    return replace(model, fields=fields)


def _condensed(model: RotorModel, speed: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Masses, damping and stiffness of the second-order DOFs (supports at ``speed``), the rest condensed statically."""
    reduction, (mass, damping, stiffness) = reduce(model, speed)
    n = reduction.second.size
    kept = stiffness[:n, :n]
    if stiffness.shape[0] > n:
        kept = kept - stiffness[:n, n:] @ np.linalg.pinv(stiffness[n:, n:]) @ stiffness[n:, :n]
    return np.diag(mass)[:n].copy(), damping[:n, :n], kept


def candidate_bands(model: RotorModel, families: int = SCREENED_FAMILIES) -> tuple[CandidateBand, ...]:
    """Every pair of the lowest mode families, with its band estimate.

    Parameters
    ----------
    model : RotorModel
        The rotor (its supports enter as they are at standstill).
    families : int
        Number of mode families screened.

    Returns
    -------
    tuple of CandidateBand
        One per pair ``I <= J``, in order of ``(I, J)``; empty when the rotor
        has no flexible mode.
    """
    mass, damping, stiffness = _condensed(model)
    if mass.size == 0 or not np.all(mass > 0):
        return ()
    turned = [_condensed(_turned(model, a))[2] for a in (math.pi / 2, math.pi / 4, 3 * math.pi / 4)]
    mean = 0.5 * (stiffness + turned[0])
    mean = 0.5 * (mean + mean.T)
    cosine = 0.5 * (stiffness - turned[0])
    sine = 0.5 * (turned[1] - turned[2])
    squares, shapes = scipy.linalg.eigh(mean, np.diag(mass))
    flexible = squares > (RIGID_FRACTION**2) * max(float(squares.max()), 0.0)
    frequencies, shapes = np.sqrt(squares[flexible]), shapes[:, flexible]
    actual = scipy.linalg.eigh(0.5 * (stiffness + stiffness.T), np.diag(mass), eigvals_only=True)
    actual = np.sqrt(np.clip(actual[actual > (RIGID_FRACTION**2) * max(float(actual.max()), 0.0)], 0.0, None))
    groups = [np.arange(i, min(i + 2, frequencies.size)) for i in range(0, frequencies.size, 2)][:families]
    rates = [float(np.trace(shapes[:, g].T @ damping @ shapes[:, g])) / (2 * g.size) for g in groups]
    bands = []
    for i, a in enumerate(groups):
        for j in range(i, len(groups)):
            b = groups[j]
            coupling = 0.5 * math.sqrt(
                float(np.sum((shapes[:, a].T @ cosine @ shapes[:, b]) ** 2))
                + float(np.sum((shapes[:, a].T @ sine @ shapes[:, b]) ** 2))
            )
            wa, wb = float(frequencies[a].mean()), float(frequencies[b].mean())
            growth = coupling / (2.0 * math.sqrt(wa * wb))
            if i == j and a[-1] < actual.size:
                start, end = float(actual[a[0]]), float(actual[a[-1]])
            else:
                start, end = 0.5 * (wa + wb) - growth, 0.5 * (wa + wb) + growth
            bands.append(CandidateBand(
                families=(i + 1, j + 1),
                start=start,
                end=end,
                growth_rate=growth,
                damping_rate=math.sqrt(max(rates[i], 0.0) * max(rates[j], 0.0)),
            ))
    return tuple(bands)


def rigid_body_modes(model: RotorModel) -> int:
    """Number of rigid-body modes: directions in which nothing holds the rotor.

    The dimension of the null space of the stiffness of the rotor at
    standstill (0 when its supports are not defined there, as a journal
    bearing's film is not: it holds the rotor once it turns): mass-scaled singular values below
    ``RIGID_FRACTION`` squared times the largest, as the squares of natural
    frequencies below that fraction of the highest (a free-free
    rotor has four: two translations, two tilts).  Their roots are neutral:
    S = 0 in the fixed frame, ``S = +-i Omega`` in the rotating frame.
    """
    try:
        mass, _, stiffness = _condensed(model, 0.0)
    except ModelError:  # supports undefined at standstill (a journal bearing): held when turning
        return 0
    if mass.size == 0 or not np.all(mass > 0):
        return 0
    # the null space of the mass-scaled stiffness (singular values: cross-coupled
    # supports make it unsymmetric and its symmetric part may be indefinite)
    scale = 1.0 / np.sqrt(mass)
    values = np.linalg.svd(stiffness * np.outer(scale, scale), compute_uv=False)
    return int(np.sum(values <= (RIGID_FRACTION**2) * float(values.max())))
