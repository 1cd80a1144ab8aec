"""Roots, root sets and search regions: what a root search returns, and when a root is unstable."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from asymrotor_cli.errors import OptionError
from asymrotor_cli.model.rotor import RotorModel

__all__ = [
    "MAX_ITERATIONS",
    "CONTINUATION_ITERATIONS",
    "STEP_TOLERANCE",
    "STAGNATION_TOLERANCE",
    "DUPLICATE_TOLERANCE",
    "DENSE_FALLBACK_STATIONS",
    "REAL_TOLERANCE",
    "STABILITY_RELATIVE",
    "STABILITY_FLOOR",
    "SearchRegion",
    "Root",
    "RootSet",
    "stability_tolerance",
    "classify_root",
    "default_region",
    "sorted_roots",
]


#: Newton iterations per batch before an iterate counts as not converged.
MAX_ITERATIONS = 60
#: Iterations for the roots continued from an earlier speed.  Nearly all
#: converge in 3 or 4; those still moving after this many are crawling
#: towards roots about to meet on (or leave) the real axis, and the
#: axis-event starting points tried next find those in fewer evaluations
#: (on the bundled rotors' sweeps: 35-50 % fewer evaluation calls).
CONTINUATION_ITERATIONS = 8
#: Relative step size (to the region size) at which an iterate has converged.
STEP_TOLERANCE = 1e-12
#: Steps below this (relative to the root) that no longer shrink mean Newton
#: has reached the accuracy the determinant allows (still within the 1e-8
#: relative agreement with the dense formulation that the tests demand).
STAGNATION_TOLERANCE = 1e-10
#: Roots closer than this (relative to the region size) are the same root.
DUPLICATE_TOLERANCE = 1e-9
#: Largest model (stations) for which an incomplete search falls back on the
#: dense formulation's roots as starting points.
DENSE_FALLBACK_STATIONS = 400
#: Imaginary parts below this (relative to the region size) are snapped to zero.
REAL_TOLERANCE = 1e-9
#: A root is unstable when its real part exceeds this fraction of |S| ...
STABILITY_RELATIVE = 1e-8
#: ... and this fraction of the search region's size (100 times the Newton
#: step tolerance: the absolute accuracy of a root near S = 0).
STABILITY_FLOOR = 100 * STEP_TOLERANCE


@dataclass(frozen=True)
class SearchRegion:
    """Rectangle of the rotating-frame S plane searched for roots.

    Symmetric about the real axis: ``|Im S| <= max_imag`` and
    ``min_real <= Re S <= max_real``.

    Parameters
    ----------
    max_imag : float
        Largest rotating-frame frequency |omega'| searched [rad/s].
    min_real : float
        Most negative real part searched [1/s].
    max_real : float
        Most positive real part searched [1/s].
    """

    max_imag: float
    min_real: float
    max_real: float

    def __post_init__(self) -> None:
        if not (self.max_imag > 0 and self.min_real < 0 < self.max_real):
            raise OptionError(
                "search region must have max_imag > 0 and min_real < 0 < max_real, got "
                f"max_imag={self.max_imag!r}, min_real={self.min_real!r}, max_real={self.max_real!r}"
            )

    @classmethod
    def for_speed(
        cls, speed: float, top_speed: float, frequency_factor: float = 2.0
    ) -> "SearchRegion":
        """Region holding every root whose fixed-frame whirl frequency is below a limit.

        A root's fixed-frame whirl frequency omega_f and rotating-frame
        frequency omega' satisfy ``|omega'| <= |omega_f| + Omega``, so the
        region ``|Im S| <= frequency_factor * top_speed + speed`` holds every
        root with ``|omega_f| <= frequency_factor * top_speed``.  The real
        part is searched over the same width on either side of zero.

        Parameters
        ----------
        speed : float
            Running speed Omega [rad/s].
        top_speed : float
            Top speed of the analysis [rad/s].
        frequency_factor : float
            Whirl-frequency limit as a multiple of ``top_speed``.
        """
        if top_speed <= 0 or frequency_factor <= 0:
            raise OptionError(
                "cannot choose a search region: the top analysis speed and the frequency factor "
                f"must be positive (got top speed {top_speed * 30 / math.pi:.6g} rpm, "
                f"factor {frequency_factor!r}); give a speed range"
            )
        width = frequency_factor * top_speed + abs(speed)
        return cls(max_imag=width, min_real=-width, max_real=width)

    @property
    def size(self) -> float:
        """A length scale of the region [1/s]."""
        return max(self.max_imag, self.max_real - self.min_real)

    def contains(self, s: complex) -> bool:
        """Whether S lies inside the region (boundary included)."""
        return self.min_real <= s.real <= self.max_real and abs(s.imag) <= self.max_imag


@dataclass(frozen=True)
class Root:
    """One rotating-frame eigenvalue and what it means in the fixed frame.

    Parameters
    ----------
    value : complex
        S = lambda + i omega' [1/s], with omega' >= 0.
    whirl_frequency : float
        Signed frequency of the dominant fixed-frame whirl component
        [rad/s]; positive is forward whirl.
    forward_fraction : float
        Share of the mode's energy whirling forward in the fixed frame, 0..1
        (see :func:`classify_root`).
    speed : float
        Running speed at which the root was found [rad/s].
    harmonic_order : int
        For an exponent of a periodic system (anisotropic supports, Hill's
        method): the order n of its principal harmonic, which turns at
        ``S + 2 i n Omega`` and whose dominant component
        ``whirl_frequency`` is; 0 for a time-invariant system.
    harmonic_share : float
        Share of the mode's translational energy in that harmonic, 0..1 (1
        for a time-invariant system).
    """

    value: complex
    whirl_frequency: float
    forward_fraction: float
    speed: float = 0.0
    harmonic_order: int = 0
    harmonic_share: float = 1.0

    @property
    def real_per_s(self) -> float:
        """Real part lambda [1/s]; positive is unstable."""
        return float(self.value.real)

    @property
    def imag_rotating_rad_per_s(self) -> float:
        """Imaginary part omega' in the rotating frame [rad/s]."""
        return float(self.value.imag)

    @property
    def whirl_frequency_hz(self) -> float:
        """Absolute fixed-frame whirl frequency [Hz]."""
        return abs(self.whirl_frequency) / (2.0 * math.pi)

    @property
    def whirl(self) -> str:
        """``"forward"`` or ``"backward"`` (sense of the dominant whirl)."""
        return "forward" if self.whirl_frequency >= 0 else "backward"

    @property
    def damping_ratio(self) -> float:
        """``-lambda / sqrt(lambda^2 + omega_f^2)`` [-]."""
        magnitude = math.hypot(self.value.real, self.whirl_frequency)
        return -self.value.real / magnitude if magnitude > 0 else 0.0

    @property
    def log_decrement(self) -> float:
        """``-2 pi lambda / |omega_f|`` [-]; infinite for a non-oscillating root."""
        if self.whirl_frequency == 0.0:
            return -math.copysign(math.inf, self.value.real) if self.value.real else 0.0
        return -2.0 * math.pi * self.value.real / abs(self.whirl_frequency)


@dataclass(frozen=True)
class RootSet:
    """All roots in a search region at one running speed.

    Parameters
    ----------
    speed : float
        Running speed [rad/s].
    roots : tuple of Root
        Roots sorted by imaginary part, then real part.
    region : SearchRegion
        Where the roots were searched.
    method : str
        ``"tmm"``, ``"dense"`` or ``"hill"`` (anisotropic supports: the
        roots are the accepted characteristic exponents, see
        :mod:`asymrotor_cli.solvers.periodic_roots`).
    complete : bool
        Whether the roots found account for every zero in the region.
    zero_count : int or None
        Zeros of the determinant counted in the (symmetric) region by the
        argument principle: 2 for each complex root listed (it and its
        conjugate), 1 for each real root; None for the dense method.
    warnings : tuple of str
        What went wrong, for the user.
    harmonics : int or None
        N of Hill's method (harmonics -N..N kept); None for a time-invariant
        system.
    """

    speed: float
    roots: tuple[Root, ...]
    region: SearchRegion
    method: str
    complete: bool = True
    zero_count: int | None = None
    warnings: tuple[str, ...] = field(default=())
    harmonics: int | None = None

    @property
    def values(self) -> np.ndarray:
        """Root values S [1/s], shape (n,)."""
        return np.array([r.value for r in self.roots], dtype=complex)

    @property
    def max_real(self) -> float:
        """Largest real part [1/s]; ``-inf`` when there is no root."""
        return max((r.real_per_s for r in self.roots), default=-math.inf)

    @property
    def least_stable(self) -> Root | None:
        """The root with the largest real part."""
        return max(self.roots, key=lambda r: r.real_per_s, default=None)

    @property
    def tolerances(self) -> np.ndarray:
        """Real part above which each root counts as unstable [1/s] (:func:`stability_tolerance`)."""
        return stability_tolerance(self.values, self.region.size)

    @property
    def unstable(self) -> tuple[Root, ...]:
        """The roots whose real part exceeds their stability tolerance."""
        tolerances = self.tolerances
        return tuple(r for r, tol in zip(self.roots, tolerances) if r.value.real > tol)

    @property
    def margin(self) -> float:
        """Stability margin [1/s]: positive exactly when a root is unstable.

        The largest real part among the roots that are not neutral (a
        neutral root lies within its tolerance of the imaginary axis, see
        :func:`stability_tolerance`); ``-inf`` when every root is neutral or
        there is none.  Between a stable and an unstable speed it changes
        sign where the deciding root's real part crosses its tolerance, which
        is zero to within that tolerance.
        """
        real = self.values.real
        keep = np.abs(real) > self.tolerances
        return float(np.max(real[keep])) if np.any(keep) else -math.inf


def stability_tolerance(values: np.ndarray, size: float) -> np.ndarray:
    """Real part above which a root counts as unstable [1/s].

    ``max(STABILITY_RELATIVE |S|, STABILITY_FLOOR size)``: a property of the
    root and of the accuracy it was found to, not of the analysis range
    (beyond the region size in the floor, about 5e-7 1/s for the bundled
    rotors).  It keeps the neutral roots of undamped models (real part zero
    to rounding) from reading as instabilities; a logarithmic decrement of
    ``2 pi 1e-8``, or a real part of 1e-8 1/s per 1/s of |S|, is physically
    nothing.

    Parameters
    ----------
    values : array_like of complex
        Roots S [1/s].
    size : float
        Size of the search region they were found in [1/s].
    """
    values = np.asarray(values, dtype=complex)
    return np.maximum(STABILITY_RELATIVE * np.abs(values), STABILITY_FLOOR * float(size))


# --------------------------------------------------------------------------
# fixed-frame interpretation


def classify_root(s: complex, translations: np.ndarray, speed: float) -> tuple[float, float]:
    """Dominant fixed-frame whirl of a rotating-frame root.

    With ``xi(t) = Re(xi* e^{St})`` and likewise eta, the fixed-frame complex
    displacement is ``a e^{(lambda + i(omega' + Omega))t} + b e^{(lambda + i(Omega - omega'))t}``
    with ``a = (xi* + i eta*)/2`` and ``b = conj(xi* - i eta*)/2``.

    Parameters
    ----------
    s : complex
        Root S [1/s] with Im S >= 0.
    translations : numpy.ndarray
        Complex amplitudes (xi*, eta*) at every station, shape (N, 2).
    speed : float
        Running speed Omega [rad/s].

    Returns
    -------
    tuple of float
        Signed whirl frequency of the dominant component [rad/s] (positive
        forward), and the forward fraction: the share of the mode's energy
        (sum over stations of |a|^2 and |b|^2) in components whirling
        forward (non-negative fixed-frame frequency).  A real root is
        synchronous forward whirl: both components turn at Omega.
    """
    xi, eta = translations[:, 0], translations[:, 1]
    a = float(np.sum(np.abs(xi + 1j * eta) ** 2))
    b = float(np.sum(np.abs(xi - 1j * eta) ** 2))
    total = a + b
    freq_a, freq_b = speed + s.imag, speed - s.imag
    if total == 0.0:
        return freq_a, 1.0 if freq_a >= 0 else 0.0
    forward = (a if freq_a >= 0 else 0.0) + (b if freq_b >= 0 else 0.0)
    dominant = freq_a if a >= b else freq_b
    return dominant, forward / total


def default_region(model: RotorModel, speed: float, frequency_factor: float | None = None) -> SearchRegion:
    """The default search region of a model at a running speed."""
    factor = model.frequency_factor if frequency_factor is None else frequency_factor
    top = abs(speed)
    if model.speed_range is not None:
        top = max(top, abs(model.speed_range[1]))
    return SearchRegion.for_speed(speed, top, factor)


def sorted_roots(roots: list[Root]) -> tuple[Root, ...]:
    return tuple(sorted(roots, key=lambda r: (round(r.value.imag, 9), r.value.real)))
