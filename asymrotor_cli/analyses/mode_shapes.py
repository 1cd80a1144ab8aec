"""Mode shapes of the least stable modes at one running speed.

A root ``S`` of the rotating-frame equations comes with the complex
amplitudes ``(xi*, eta*, alpha*, beta*)`` at every station: the free motion
is ``xi(t) = Re(xi* exp(S t))`` along the rotor-fixed xi axis, likewise eta,
and the slopes.  Seen from the fixed frame each station moves on the sum of
two circles, ``a exp((lambda + i(Omega + omega')) t)`` and
``b exp((lambda + i(Omega - omega')) t)`` with ``a = (xi* + i eta*)/2`` and
``b = conj(xi* - i eta*)/2`` (:func:`~asymrotor_cli.solvers.root_sets.classify_root`);
the share of a station's motion in the components that turn forward is its
forward share.

The shapes are normalised the usual way: the largest translation amplitude
(over stations and both planes) is 1 and has phase zero (the first of
several equal ones, see :data:`PEAK_TIE`).  Slopes are then in
radians per metre of that largest amplitude.

The transfer chain gives the shapes from the null vector of the boundary
matrix carried along the chain
(:meth:`~asymrotor_cli.solvers.transfer.TransferSystem.mode_shapes`); the
dense formulation from its eigenvectors
(:func:`~asymrotor_cli.solvers.dense_eigenproblem.dense_eigen`).  Both agree
to 1e-8 (tests/test_mode_shapes.py).

Only time-invariant systems (isotropic supports) have one shape per root;
with anisotropic supports the motion is a sum of harmonics and is refused
here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from asymrotor_cli.analyses.root_evaluation import eig_roots
from asymrotor_cli.errors import ModelError, OptionError
from asymrotor_cli.model.rotor import RotorModel
from asymrotor_cli.solvers.blas_threads import one_blas_thread
from asymrotor_cli.solvers.root_sets import Root, RootSet

__all__ = [
    "ModeShape",
    "ModeShapeResult",
    "mode_shapes",
    "least_stable_order",
    "station_forward_shares",
    "first_largest",
    "normalised",
]


#: Roots closer than this (relative to |S|, or absolute below |S| = 1 1/s) are
#: copies of one multiple root and are shown once.
SAME_ROOT = 1e-9
#: Decimals [deg] to which phases are given (far below any physical meaning).
PHASE_DECIMALS = 9
#: A station moving less than this fraction of the mode's largest
#: translation has no forward share (NaN): the shapes are accurate to about
#: 1e-10 of the largest (transfer chain against dense eigenvectors).
SHARE_FLOOR = 1e-8
#: Components whose modulus is within this fraction of the largest count as
#: tied for the phase reference; the first of them (lowest station, xi before
#: eta) is taken, so that a circular whirl (|xi*| = |eta*|) or a symmetric
#: rotor's equal antinodes do not pick their reference by rounding.
PEAK_TIE = 1e-6


@dataclass(frozen=True)
class ModeShape:
    """One mode at one speed: its root and its normalised shape along the shaft.

    Parameters
    ----------
    root : Root
        The rotating-frame root (value [1/s], fixed-frame whirl, log decrement).
    translations : numpy.ndarray
        Complex amplitudes (xi*, eta*) at every station, shape (N, 2),
        normalised: the largest modulus is 1 and is real and positive [-].
    slopes : numpy.ndarray
        Complex slope amplitudes (alpha*, beta*), shape (N, 2), in the same
        normalisation [rad per metre of the largest translation].
    forward_shares : numpy.ndarray
        Share of each station's motion in forward-whirling fixed-frame
        components, shape (N,), 0..1 [-]; NaN at a station that does not
        move (see :func:`station_forward_shares`).
    multiplicity : int
        How many roots share this value (a round rotor's two planes at
        standstill): then any combination of their shapes is a shape too, and
        the one given is one of them, not the only one.
    """

    root: Root
    translations: np.ndarray
    slopes: np.ndarray
    forward_shares: np.ndarray
    multiplicity: int = 1

    @property
    def largest_station(self) -> int:
        """Index of the station that moves most (the first of tied ones, :func:`first_largest`)."""
        return first_largest(np.max(np.abs(self.translations), axis=1))

    @property
    def amplitudes(self) -> np.ndarray:
        """Moduli of the translations, shape (N, 2) (xi, eta) [-]."""
        return np.abs(self.translations)

    @property
    def phases_deg(self) -> np.ndarray:
        """Phases of the translations, shape (N, 2), in (-180, 180] [deg]; 0 where the amplitude is 0.

        Rounded to :data:`PHASE_DECIMALS` decimals, so that the rounding
        noise of a real shape (phases 0 and 180) gives exactly 0 and 180,
        never -180 or -4e-15.
        """
        phases = np.round(np.degrees(np.angle(self.translations)), PHASE_DECIMALS)
        phases = np.where(phases <= -180.0, phases + 360.0, phases) + 0.0
        return np.where(self.amplitudes > 0, phases, 0.0)


@dataclass(frozen=True)
class ModeShapeResult:
    """The least stable modes of a rotor at one speed.

    Parameters
    ----------
    model : RotorModel
        The rotor (its stations give the axial positions, its supports and
        sections the drawing).
    speed : float
        Running speed Omega [rad/s].
    modes : tuple of ModeShape
        Least stable first (see :func:`least_stable_order`).
    root_set : RootSet
        Every root found at the speed, with the search's certificate
        (``complete``, ``zero_count``, ``warnings``).
    method : str
        ``"tmm"`` or ``"dense"``: where the roots and shapes came from.
    """

    model: RotorModel
    speed: float
    modes: tuple[ModeShape, ...]
    root_set: RootSet
    method: str

    @property
    def axial_positions(self) -> np.ndarray:
        """Station positions z, shape (N,) [m]."""
        return np.array([s.axial_position for s in self.model.stations])

    @property
    def complete(self) -> bool:
        """Whether the root search accounted for every zero in its region."""
        return bool(self.root_set.complete)

    @property
    def warnings(self) -> tuple[str, ...]:
        return tuple(self.root_set.warnings)


def least_stable_order(root_set: RootSet) -> list[int]:
    """Indices of a root set's roots, least stable first.

    Smallest log decrement first (the engineer's measure: API 617 asks for
    at least 0.1), then the lowest whirl frequency.  A neutral root (real
    part within its stability tolerance of zero, as every root of an
    undamped rotor) counts as log decrement 0, so that rounding does not
    order the modes of an undamped rotor: they come lowest frequency first.
    """
    roots = root_set.roots
    neutral = np.abs(root_set.values.real) <= root_set.tolerances

    def key(i: int) -> tuple[float, float]:
        decrement = 0.0 if neutral[i] else roots[i].log_decrement
        return decrement, abs(roots[i].whirl_frequency)

    return sorted(range(len(roots)), key=key)


def station_forward_shares(value: complex, translations: np.ndarray, speed: float) -> np.ndarray:
    """Forward share of each station's motion, shape (N,) [-]; NaN where the station does not move.

    A station whose translation is below :data:`SHARE_FLOOR` of the mode's
    largest (a node, as the middle of a symmetric rotor in an antisymmetric
    mode) has no whirl direction to the accuracy of the shape: NaN there.

    Parameters
    ----------
    value : complex
        Root S [1/s] with Im S >= 0.
    translations : numpy.ndarray
        (xi*, eta*) at every station, shape (N, 2).
    speed : float
        Running speed Omega [rad/s].
    """
    xi, eta = translations[:, 0], translations[:, 1]
    a = np.abs(xi + 1j * eta) ** 2  # turns at Omega + omega'
    b = np.abs(xi - 1j * eta) ** 2  # turns at Omega - omega'
    total = a + b
    forward = a * (speed + value.imag >= 0) + b * (speed - value.imag >= 0)
    moving = total > (SHARE_FLOOR**2) * float(total.max(initial=0.0))
    return np.where(moving, forward / np.where(moving, total, 1.0), np.nan)


def first_largest(values: np.ndarray) -> int:
    """Index of the first value within :data:`PEAK_TIE` of the largest (of a flattened array, in order).

    Ties (a circular whirl's equal planes, a symmetric rotor's mirror
    stations) go to the first, never to whichever rounding made larger.
    """
    values = np.asarray(values, dtype=float).ravel()
    return int(np.flatnonzero(values >= (1.0 - PEAK_TIE) * values.max())[0])


def normalised(translations: np.ndarray, slopes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Scale so that the largest translation modulus is 1 and the reference component has phase 0.

    The reference is the first component (lowest station, xi before eta)
    whose modulus is within :data:`PEAK_TIE` of the largest
    (:func:`first_largest`); ``slopes`` (any array) take the same factor.
    """
    flat = translations.ravel()
    moduli = np.abs(flat)
    largest = float(moduli.max()) if moduli.size else 0.0
    if not largest > 0:
        raise ModelError("a mode shape without translation: the shape of this root is undefined")
    reference = flat[first_largest(moduli)]
    factor = largest * reference / abs(reference)
    return translations / factor, slopes / factor


def _chain_shapes(model: RotorModel, speed: float, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Transfer-chain shapes: translations [m-scaled] and slopes [rad], each (K, N, 2)."""
    from asymrotor_cli.solvers.transfer import transfer_system
    from asymrotor_cli.solvers.transfer_matrices import length_scale

    shapes = transfer_system(model, speed).mode_shapes(values)
    return shapes[:, :, 0:2] * length_scale(model), shapes[:, :, 2:4]


def _dense_shapes(model: RotorModel, speed: float, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Dense eigenvectors of the eigenvalues nearest to ``values``: translations [m], slopes [rad]."""
    from asymrotor_cli.solvers.dense_eigenproblem import dense_eigen

    eigenvalues, vectors = dense_eigen(model, speed)
    chosen = [int(np.argmin(np.abs(eigenvalues - value))) for value in values]
    blocks = vectors[:, chosen].T.reshape(len(chosen), -1, 4)
    return blocks[:, :, 0:2], blocks[:, :, 2:4]


@one_blas_thread
def mode_shapes(
    model: RotorModel,
    speed: float,
    count: int = 4,
    *,
    method: str = "tmm",
    frequency_factor: float | None = None,
) -> ModeShapeResult:
    """The ``count`` least stable modes at one running speed, with their shapes.

    Parameters
    ----------
    model : RotorModel
        The rotor; its supports must be isotropic.
    speed : float
        Running speed Omega [rad/s], non-negative.
    count : int, optional
        How many modes to return (fewer when fewer roots lie in the search
        region).
    method : {"tmm", "dense"}
        Roots and shapes from the transfer chain (default) or from the dense
        formulation.
    frequency_factor : float or None
        Search region as for :func:`~asymrotor_cli.analyses.root_evaluation.eig_roots`.

    Returns
    -------
    ModeShapeResult

    Raises
    ------
    OptionError
        If ``count`` is not a positive integer or ``method`` is unknown.
    ModelError
        If the supports are anisotropic (the motion is then a sum of
        harmonics, not one shape).
    """
    if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 1:
        raise OptionError(f"the number of modes must be a positive integer, got {count!r}")
    if method not in ("tmm", "dense"):
        raise OptionError(f"method must be 'tmm' or 'dense', got {method!r}")
    if not (math.isfinite(speed) and speed >= 0):
        raise OptionError(f"running speed must be a non-negative number, got {speed!r} rad/s")
    if model.has_anisotropic_supports() and speed > 0:
        raise ModelError(
            "mode shapes need isotropic supports: with anisotropic supports the motion is a sum of harmonics "
            "(Hill's method), not one shape per root"
        )
    root_set = eig_roots(model, speed, method=method, frequency_factor=frequency_factor)
    roots = root_set.roots
    chosen: list[Root] = []
    copies: list[int] = []
    for i in least_stable_order(root_set):  # a multiple root once, with its multiplicity
        value = roots[i].value
        same = [k for k, root in enumerate(chosen) if abs(root.value - value) <= SAME_ROOT * max(abs(value), 1.0)]
        if same:
            copies[same[0]] += 1
        elif len(chosen) < int(count):
            chosen.append(roots[i])
            copies.append(1)
    values = np.array([r.value for r in chosen], dtype=complex)
    if values.size:
        shapes = _chain_shapes if method == "tmm" else _dense_shapes
        translations, slopes = shapes(model, speed, values)
    else:
        translations = slopes = np.zeros((0, model.station_count, 2), dtype=complex)
    modes = []
    for root, translation, slope, multiplicity in zip(chosen, translations, slopes, copies):
        translation, slope = normalised(translation, slope)
        translation.setflags(write=False)
        slope.setflags(write=False)
        shares = station_forward_shares(root.value, translation, speed)
        shares.setflags(write=False)
        modes.append(ModeShape(root, translation, slope, shares, multiplicity))
    return ModeShapeResult(model, float(speed), tuple(modes), root_set, method)
