"""Result objects of the steady forced response (:mod:`asymrotor_cli.analyses.response`).

Amplitudes are fixed-frame complex whirl components [m]: ``x + i y`` of a
station is ``sum_k c_k e^{i k Omega t}`` over whirl orders ``k`` (positive:
forward, negative: backward, 0: static sag).  With isotropic supports the
response has exactly the orders 0 and 2 (gravity) and 1 (unbalance), all
forward; with anisotropic supports every order may appear and the whole
spectrum is kept (:mod:`asymrotor_cli.analyses.harmonic_balance`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from asymrotor_cli.analyses.harmonic_balance import WhirlSpectrum
from asymrotor_cli.model.rotor import Unbalance

__all__ = ["RPM_PER_RAD_S", "REPORTED_FRACTION", "StationResponse", "ResponseResult", "phase_deg"]

RPM_PER_RAD_S: float = 30.0 / math.pi
#: Whirl orders above 4x are reported where they reach this fraction of the
#: largest semi-major axis of any order [-].
REPORTED_FRACTION: float = 1e-3


def _peak(values: np.ndarray) -> float:
    finite = values[np.isfinite(values)]
    return float(finite.max()) if finite.size else 0.0


@dataclass(frozen=True)
class StationResponse:
    """Fixed-frame steady response of every station at one speed.

    ``x + i y = sag + synchronous e^{i Omega t} + twice e^{2 i Omega t}`` [m]
    with isotropic supports; with anisotropic ones ``spectrum`` holds every
    whirl order (the three fields are then its orders 1, 0 and 2).

    Parameters
    ----------
    speed : float
        Running speed Omega [rad/s].
    synchronous : numpy.ndarray
        Complex 1x whirl from unbalance, shape (N,) [m].
    sag : numpy.ndarray
        Complex static deflection from gravity, shape (N,) [m].
    twice : numpy.ndarray
        Complex 2x whirl from gravity, shape (N,) [m].
    spectrum : WhirlSpectrum or None
        Unbalance and gravity together, every whirl order (anisotropic
        supports only).
    """

    speed: float
    synchronous: np.ndarray
    sag: np.ndarray
    twice: np.ndarray
    spectrum: WhirlSpectrum | None = None

    def component(self, order: int) -> np.ndarray:
        """Complex amplitude of the whirl order ``order`` at every station [m] (zeros if absent)."""
        if self.spectrum is not None:
            return self.spectrum.component(order)
        known = {0: self.sag, 1: self.synchronous, 2: self.twice}
        return known[order].copy() if order in known else np.zeros_like(self.synchronous)


@dataclass(frozen=True)
class ResponseResult:
    """Steady response at chosen stations over a range of speeds.

    Arrays have shape (speeds, stations); entries are complex amplitudes in
    the fixed frame [m] (see :class:`StationResponse`) and NaN where there is
    no steady state.

    Parameters
    ----------
    speeds : numpy.ndarray
        Running speeds [rad/s], increasing.
    stations : tuple of int
        Station indices reported.
    station_names : tuple of str
        Their names.
    synchronous, sag, twice : numpy.ndarray
        Forward 1x (unbalance), 0x and forward 2x (gravity) complex amplitudes [m].
    steady : tuple of (bool or None)
        Whether a steady state exists at each speed: False inside an
        unstable range, None where no instability was found but the root
        search was not certified complete.
    max_real : numpy.ndarray
        Largest real part of the roots at each speed [1/s].
    unstable_ranges : tuple of SpeedRange
        Speed ranges without a steady state (ends located as by
        ``asymrotor threshold``).
    unbalances : tuple of Unbalance
        The unbalance distribution used.
    gravity : float
        Acceleration of gravity used [m/s^2] (0: off).
    method : str
        Root-search method of the stability check.
    complete : bool
        Whether every root search was certified complete.
    warnings : tuple of str
        Warnings of the root searches (and of a harmonic balance that did
        not converge).
    orders : tuple of int
        Whirl orders held in ``components`` (anisotropic supports only; empty
        otherwise, when the response has exactly the orders 0, 1 and 2).
    components : numpy.ndarray or None
        Complex whirl components, shape (speeds, len(orders), stations) [m].
    harmonics : tuple of (int or None)
        Rotating-frame harmonics ``N`` of the harmonic balance at each speed
        (anisotropic supports only; None without steady state).
    """

    speeds: np.ndarray
    stations: tuple[int, ...]
    station_names: tuple[str, ...]
    synchronous: np.ndarray
    sag: np.ndarray
    twice: np.ndarray
    steady: tuple[bool | None, ...]
    max_real: np.ndarray
    unstable_ranges: tuple[Any, ...]
    unbalances: tuple[Unbalance, ...]
    gravity: float
    method: str
    complete: bool
    warnings: tuple[str, ...]
    orders: tuple[int, ...] = ()
    components: np.ndarray | None = None
    harmonics: tuple[int | None, ...] = ()

    @property
    def speeds_rpm(self) -> np.ndarray:
        """Running speeds [rpm]."""
        return np.asarray(self.speeds) * RPM_PER_RAD_S

    def component(self, order: int) -> np.ndarray:
        """Complex amplitude of one whirl order, shape (speeds, stations) [m]; NaN without steady state.

        Parameters
        ----------
        order : int
            Whirl order k: ``k Omega`` forward for k > 0, ``|k| Omega``
            backward for k < 0, the static sag for 0.
        """
        if self.components is not None and order in self.orders:
            return self.components[:, self.orders.index(order), :].copy()
        if self.components is None and order in (0, 1, 2):
            return {0: self.sag, 1: self.synchronous, 2: self.twice}[order].copy()
        # an order that does not appear: zero where there is a steady state (the sag is NaN where not)
        return np.where(np.isnan(self.sag), np.nan, 0.0).astype(complex)

    def whirl_amplitude(self, order: int) -> np.ndarray:
        """Semi-major axis of the orbit at ``order`` times the running speed [m], NaN without steady state.

        ``|c_k| + |c_-k|`` of the forward and backward components: the radius
        of a circular forward whirl, the half length of an ellipse.

        Parameters
        ----------
        order : int
            Positive whirl order k.
        """
        return np.abs(self.component(order)) + np.abs(self.component(-order))

    def whirl_orders(self, relative: float = REPORTED_FRACTION) -> tuple[int, ...]:
        """Positive whirl orders worth reporting.

        Isotropic supports: (1, 2), the only ones there are.  Anisotropic
        supports: 1 to 4 always, and every higher order whose semi-major axis
        somewhere reaches ``relative`` times the largest of all orders.

        Parameters
        ----------
        relative : float
            Fraction of the largest semi-major axis [-].
        """
        if self.components is None:
            return (1, 2)
        positive = sorted({abs(k) for k in self.orders if k != 0})
        peaks = {k: _peak(self.whirl_amplitude(k)) for k in positive}
        largest = max(peaks.values(), default=0.0)
        extra = tuple(k for k in positive if k > 4 and peaks[k] >= relative * largest > 0.0)
        return (1, 2, 3, 4) + extra

    @property
    def synchronous_amplitude(self) -> np.ndarray:
        """Semi-major axis of the 1x orbit [m] (radius of a circular whirl), NaN without steady state."""
        return self.whirl_amplitude(1)

    @property
    def twice_amplitude(self) -> np.ndarray:
        """Semi-major axis of the 2x orbit [m] (radius of a circular whirl), NaN without steady state."""
        return self.whirl_amplitude(2)

    @property
    def synchronous_phase_deg(self) -> np.ndarray:
        """Phase of the forward 1x whirl [deg] in (-180, 180], NaN where undefined."""
        return phase_deg(self.synchronous)

    @property
    def twice_phase_deg(self) -> np.ndarray:
        """Phase of the forward 2x whirl [deg] in (-180, 180], NaN where undefined."""
        return phase_deg(self.twice)


def phase_deg(values: np.ndarray) -> np.ndarray:
    """Angle of complex amplitudes in degrees, in (-180, 180]; NaN for zero, infinite or missing values."""
    with np.errstate(invalid="ignore"):
        phase = np.degrees(np.angle(values))
    phase = np.where(phase <= -180.0, phase + 360.0, phase)
    undefined = ~np.isfinite(values) | (values == 0)
    return np.where(undefined, np.nan, phase)


