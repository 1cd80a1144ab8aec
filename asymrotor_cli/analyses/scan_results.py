"""Frozen results of parameter and diameter scans (numbers only)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from asymrotor_cli.analyses.sweep_results import ThresholdResult

__all__ = [
    "ParameterThresholdResult",
    "DiameterPoint",
    "DiameterScanResult",
    "result_margin",
]


# --------------------------------------------------------------------------
# result objects
# --------------------------------------------------------------------------


@dataclass(frozen=True)
class ParameterThresholdResult:
    """Where the peak real part over the speed range reaches zero as a parameter varies.

    Parameters
    ----------
    path : str
        Parameter path in the rotor file, e.g. ``supports.damper.damping``;
        several moved together are joined by `` + ``.
    values : tuple of float
        Parameter values of the curve (SI).
    peak_reals : tuple of float
        Peak real part over the speed range at each value [1/s].
    peak_speeds : tuple of float
        Speed of that peak [rad/s].
    crossings : tuple of float
        Every parameter value (SI) where the stability margin changes sign
        between two curve values, located by brentq: where the peak real
        part crosses zero (to within the deciding root's tolerance, see
        :func:`asymrotor_cli.solvers.root_sets.stability_tolerance`).
    real_tolerance : float or None
        A fixed real part above which a root counts as unstable [1/s], or
        None: each root's own tolerance.
    complete : bool
        Whether every root search was certified complete.
    warnings : tuple of str
        Warnings collected on the way.
    margins : tuple of float
        Stability margin at each value [1/s].
    paths : tuple of str
        Every parameter path moved (all take each value).
    """

    path: str
    values: tuple[float, ...]
    peak_reals: tuple[float, ...]
    peak_speeds: tuple[float, ...]
    crossings: tuple[float, ...]
    real_tolerance: float | None
    complete: bool
    warnings: tuple[str, ...]
    margins: tuple[float, ...] = ()
    paths: tuple[str, ...] = ()

    @property
    def threshold_value(self) -> float | None:
        """The first crossing from the start of the curve (SI), or None."""
        return self.crossings[0] if self.crossings else None


@dataclass(frozen=True)
class DiameterPoint:
    """Stability of the rotor at one major diameter of its flats.

    Parameters
    ----------
    major_diameter : float
        Major diameter of the flattened sections [m].
    threshold : ThresholdResult
        Threshold analysis of the rotor with that diameter.
    """

    major_diameter: float
    threshold: ThresholdResult

    @property
    def peak_real(self) -> float:
        """Peak real part over the speed range [1/s]."""
        return self.threshold.peak_real

    @property
    def peak_speed(self) -> float:
        """Speed of the peak real part [rad/s]."""
        return self.threshold.peak_speed

    @property
    def unstable_from(self) -> float | None:
        """Start of the first unstable range [rad/s], or None."""
        ranges = self.threshold.unstable_ranges
        return ranges[0].start if ranges else None

    @property
    def unstable_to(self) -> float | None:
        """End of the last unstable range [rad/s], or None."""
        ranges = self.threshold.unstable_ranges
        return ranges[-1].end if ranges else None


@dataclass(frozen=True)
class DiameterScanResult:
    """Peak real part against the major diameter of the flats (the paper's Fig. 6).

    Parameters
    ----------
    sections : tuple of str
        Names of the sections whose major diameter was varied.
    points : tuple of DiameterPoint
        One analysis per diameter, in the order given.
    crossings : tuple of float
        Every diameter [m] where the stability margin changes sign between
        two scanned diameters (the peak real part crosses zero), located by
        brentq.
    real_tolerance : float or None
        A fixed real part above which a root counts as unstable [1/s], or
        None: each root's own tolerance.
    warnings : tuple of str
        Warnings collected on the way.
    """

    sections: tuple[str, ...]
    points: tuple[DiameterPoint, ...]
    crossings: tuple[float, ...]
    real_tolerance: float | None
    warnings: tuple[str, ...]

    @property
    def diameters(self) -> np.ndarray:
        """Scanned major diameters [m]."""
        return np.array([p.major_diameter for p in self.points])

    @property
    def peak_reals(self) -> np.ndarray:
        """Peak real part at each diameter [1/s]."""
        return np.array([p.peak_real for p in self.points])

    @property
    def stabilising_diameter(self) -> float | None:
        """Largest diameter [m] at which the rotor turns stable, or None.

        The crossing below which the peak real part is negative and above which
        it is positive, as in the paper's Fig. 6; the first crossing if the
        curve does not rise through zero anywhere.
        """
        if not self.crossings:
            return None
        rising = [d for d in self.crossings if self._rises_through(d)]
        return max(rising) if rising else self.crossings[0]

    @property
    def complete(self) -> bool:
        """Whether every root search was certified complete."""
        return all(p.threshold.complete for p in self.points)

    def _rises_through(self, diameter: float) -> bool:
        d = self.diameters
        margin = np.array([result_margin(p.threshold, self.real_tolerance) for p in self.points])
        below = margin[d < diameter]
        above = margin[d > diameter]
        if below.size == 0 or above.size == 0:
            return False
        return bool(below[np.argmax(d[d < diameter])] <= 0) and bool(above[np.argmin(d[d > diameter])] > 0)


def result_margin(result: ThresholdResult, real_tolerance: float | None) -> float:
    """A threshold result's stability margin [1/s], finite: positive exactly when unstable."""
    value = result.margin if real_tolerance is None else result.peak_real - real_tolerance
    return max(value, -1e300)
