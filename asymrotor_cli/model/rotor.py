"""The resolved lumped rotor model that the solvers see.

Everything here is SI and frozen.  A :class:`RotorModel` is what remains of a
rotor file after units, section geometry and lumping of the shaft's own mass
have been resolved (see :mod:`asymrotor_cli.rotorfile.assembly`).  It is the only input of
the transfer-matrix solver (:mod:`asymrotor_cli.solvers.transfer`) and of the dense
reference formulation (:mod:`asymrotor_cli.solvers.dense_assembly`).

Conventions
-----------
* Stations are numbered 0 .. N-1 along +z; field ``i`` joins station ``i`` and
  station ``i + 1``.
* Rotor-fixed axes (xi, eta) turn with the shaft at the running speed Omega
  about +z.  A field's principal axis 1 is turned by ``principal_angle`` from
  xi towards eta; ``second_moment_xi`` governs bending deflection along axis 1
  (along xi when the angle is zero), ``second_moment_eta`` along axis 2.
* Supports act between a station and ground and are isotropic in the fixed
  frame: ``F_x = -k x - kc y``, ``F_y = kc x - k y``, likewise for damping and
  for the angular coefficients acting on the slopes.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from asymrotor_cli.errors import ModelError

__all__ = [
    "Station",
    "Field",
    "SupportCoefficients",
    "Support",
    "Unbalance",
    "Reference",
    "RotorModel",
    "COEFFICIENT_NAMES",
    "ANISOTROPY_NAMES",
    "CoefficientModel",
]

#: Names of the eight support coefficients, in the order used by the arrays
#: returned by :meth:`RotorModel.support_coefficients`.
COEFFICIENT_NAMES: tuple[str, ...] = (
    "stiffness",
    "cross_stiffness",
    "damping",
    "cross_damping",
    "angular_stiffness",
    "angular_cross_stiffness",
    "angular_damping",
    "angular_cross_damping",
)

#: Names of the four anisotropic parts of a support's translational
#: coefficients, in the order used by :meth:`RotorModel.support_anisotropy`.
ANISOTROPY_NAMES: tuple[str, ...] = (
    "stiffness_anisotropy",
    "cross_stiffness_anisotropy",
    "damping_anisotropy",
    "cross_damping_anisotropy",
)


@dataclass(frozen=True)
class Station:
    """A point on the shaft carrying concentrated inertia.

    Parameters
    ----------
    name : str
        Name of the station, unique in the rotor.
    axial_position : float
        Position along the shaft axis [m].
    mass : float
        Concentrated mass, including any lumped shaft mass [kg].
    transverse_inertia : float
        Transverse (diametral) moment of inertia Jt [kg m^2].
    polar_inertia : float
        Polar moment of inertia Jp [kg m^2].
    """

    name: str
    axial_position: float
    mass: float
    transverse_inertia: float
    polar_inertia: float


@dataclass(frozen=True)
class Field:
    """A massless Timoshenko beam between two neighbouring stations.

    Parameters
    ----------
    length : float
        Length of the field [m].
    elastic_modulus : float
        Young's modulus E [Pa].
    shear_modulus : float
        Shear modulus G [Pa].
    area : float
        Cross-section area A [m^2].
    second_moment_xi : float
        Second moment of area governing deflection along principal axis 1
        (the xi axis when ``principal_angle`` is zero) [m^4].
    second_moment_eta : float
        Second moment of area governing deflection along principal axis 2 [m^4].
    shear_coefficient : float
        Timoshenko shear coefficient kappa [-]; the shear stiffness is
        ``kappa G A``.  ``math.inf`` switches shear deformation off.
    principal_angle : float
        Angle from the rotor-fixed xi axis to principal axis 1 [rad].
    name : str
        Name of the shaft section the field belongs to.
    """

    length: float
    elastic_modulus: float
    shear_modulus: float
    area: float
    second_moment_xi: float
    second_moment_eta: float
    shear_coefficient: float
    principal_angle: float = 0.0
    name: str = ""

    @property
    def compliance(self) -> np.ndarray:
        """Bending compliance 1/(E I) in rotor-fixed axes, 2x2 [1/(N m^2)]."""
        c, s = np.cos(self.principal_angle), np.sin(self.principal_angle)
        rotation = np.array([[c, -s], [s, c]])
        principal = np.diag(
            [
                1.0 / (self.elastic_modulus * self.second_moment_xi),
                1.0 / (self.elastic_modulus * self.second_moment_eta),
            ]
        )
        return rotation @ principal @ rotation.T

    @property
    def shear_compliance(self) -> float:
        """Shear compliance 1/(kappa G A) [1/N]; zero when shear is off."""
        shear_stiffness = self.shear_coefficient * self.shear_modulus * self.area
        return 0.0 if np.isinf(shear_stiffness) else 1.0 / shear_stiffness


@dataclass(frozen=True)
class SupportCoefficients:
    """Coefficients of one support at one running speed.

    The translational stiffness acts in the fixed frame as
    ``F_x = -(k_xx x + k_xy y)``, ``F_y = -(k_yx x + k_yy y)`` (damping the
    same with velocities), and is stored split into the part that is the
    same in every direction and the part that is not:

    ``k_xx = stiffness + stiffness_anisotropy``,
    ``k_yy = stiffness - stiffness_anisotropy``,
    ``k_xy = cross_stiffness + cross_stiffness_anisotropy``,
    ``k_yx = -cross_stiffness + cross_stiffness_anisotropy``.

    In complex notation ``q = x + i y`` the force is
    ``-(k+ q + k- conj(q))`` with ``k+ = stiffness - i cross_stiffness`` and
    ``k- = stiffness_anisotropy + i cross_stiffness_anisotropy``: the
    isotropic part keeps the rotating-frame equations time-invariant, the
    anisotropic part ``k-`` makes them periodic with period pi/Omega.

    Parameters
    ----------
    stiffness, cross_stiffness : float
        Isotropic direct and cross-coupled translational stiffness k, kc [N/m].
    damping, cross_damping : float
        Isotropic direct and cross-coupled translational damping c, cc [N s/m].
    angular_stiffness, angular_cross_stiffness : float
        Direct and cross-coupled angular stiffness [N m/rad] (isotropic).
    angular_damping, angular_cross_damping : float
        Direct and cross-coupled angular damping [N m s/rad] (isotropic).
    stiffness_anisotropy, cross_stiffness_anisotropy : float
        Anisotropic parts ``(k_xx - k_yy)/2`` and ``(k_xy + k_yx)/2`` [N/m].
    damping_anisotropy, cross_damping_anisotropy : float
        Anisotropic parts ``(c_xx - c_yy)/2`` and ``(c_xy + c_yx)/2`` [N s/m].
    """

    stiffness: float = 0.0
    cross_stiffness: float = 0.0
    damping: float = 0.0
    cross_damping: float = 0.0
    angular_stiffness: float = 0.0
    angular_cross_stiffness: float = 0.0
    angular_damping: float = 0.0
    angular_cross_damping: float = 0.0
    stiffness_anisotropy: float = 0.0
    cross_stiffness_anisotropy: float = 0.0
    damping_anisotropy: float = 0.0
    cross_damping_anisotropy: float = 0.0

    @classmethod
    def from_matrices(
        cls, stiffness: np.ndarray, damping: np.ndarray, **angular: float
    ) -> SupportCoefficients:
        """Coefficients from the fixed-frame 2x2 translational matrices.

        Parameters
        ----------
        stiffness : array_like, shape (2, 2)
            ``[[k_xx, k_xy], [k_yx, k_yy]]`` [N/m].
        damping : array_like, shape (2, 2)
            ``[[c_xx, c_xy], [c_yx, c_yy]]`` [N s/m].
        **angular : float
            The angular coefficients by name (``angular_stiffness``, ...).
        """
        (kxx, kxy), (kyx, kyy) = np.asarray(stiffness, dtype=float).tolist()
        (cxx, cxy), (cyx, cyy) = np.asarray(damping, dtype=float).tolist()
        return cls(
            stiffness=0.5 * (kxx + kyy), cross_stiffness=0.5 * (kxy - kyx),
            damping=0.5 * (cxx + cyy), cross_damping=0.5 * (cxy - cyx),
            stiffness_anisotropy=0.5 * (kxx - kyy), cross_stiffness_anisotropy=0.5 * (kxy + kyx),
            damping_anisotropy=0.5 * (cxx - cyy), cross_damping_anisotropy=0.5 * (cxy + cyx),
            **angular,
        )

    @property
    def stiffness_matrix(self) -> np.ndarray:
        """``[[k_xx, k_xy], [k_yx, k_yy]]`` in the fixed frame [N/m]."""
        return _fixed_frame_matrix(self.stiffness, self.cross_stiffness,
                                   self.stiffness_anisotropy, self.cross_stiffness_anisotropy)

    @property
    def damping_matrix(self) -> np.ndarray:
        """``[[c_xx, c_xy], [c_yx, c_yy]]`` in the fixed frame [N s/m]."""
        return _fixed_frame_matrix(self.damping, self.cross_damping,
                                   self.damping_anisotropy, self.cross_damping_anisotropy)

    def as_array(self) -> np.ndarray:
        """The eight isotropic coefficients in :data:`COEFFICIENT_NAMES` order."""
        return np.array([getattr(self, name) for name in COEFFICIENT_NAMES])

    def anisotropy_array(self) -> np.ndarray:
        """The four anisotropic parts in :data:`ANISOTROPY_NAMES` order."""
        return np.array([getattr(self, name) for name in ANISOTROPY_NAMES])

    def anisotropy_matrices(self) -> tuple[np.ndarray, np.ndarray]:
        """The anisotropic parts as fixed-frame 2x2 matrices, scaled reflections ``[[d, s], [s, -d]]``.

        Returns
        -------
        stiffness, damping : numpy.ndarray
            ``P_k`` [N/m] and ``P_c`` [N s/m]: the stiffness and damping
            matrices minus their isotropic parts.
        """
        return (_reflection(self.stiffness_anisotropy, self.cross_stiffness_anisotropy),
                _reflection(self.damping_anisotropy, self.cross_damping_anisotropy))


def _reflection(difference: float, skew: float) -> np.ndarray:
    return np.array([[difference, skew], [skew, -difference]])


def _fixed_frame_matrix(direct: float, cross: float, difference: float, skew: float) -> np.ndarray:
    """The fixed-frame 2x2 matrix of isotropic parts and anisotropic parts."""
    return np.array([[direct + difference, cross + skew], [-cross + skew, direct - difference]])


class CoefficientModel(Protocol):
    """A physical model of a support (e.g. a journal bearing) that gives its coefficients."""

    def coefficients_at(self, speed: float) -> SupportCoefficients:
        """The coefficients at a running speed [rad/s]."""
        ...


@dataclass(frozen=True)
class Support:
    """A support (bearing, seal, damper) from a station to ground.

    Parameters
    ----------
    name : str
        Name of the support.
    station_index : int
        Index of the station the support acts on.
    speeds : tuple of float
        Running speeds of the coefficient table [rad/s], strictly increasing.
        Empty for constant coefficients.
    table : tuple of SupportCoefficients
        Coefficients at each of ``speeds``; exactly one entry when ``speeds``
        is empty.
    anisotropic : bool
        Whether the support was given as anisotropic (the fixed-frame 2x2
        form, or a bearing model).  Decided by how the support is described,
        never by comparing its coefficients: an anisotropic support whose
        anisotropic parts happen to vanish still counts as anisotropic.
        The anisotropic parts of an isotropic support are zero.
    coefficient_model : CoefficientModel or None
        A physical model that gives the coefficients at every speed (then
        ``speeds`` and ``table`` are empty and ``anisotropic`` is True).
    """

    name: str
    station_index: int
    speeds: tuple[float, ...]
    table: tuple[SupportCoefficients, ...]
    anisotropic: bool = False
    coefficient_model: CoefficientModel | None = None

    def __post_init__(self) -> None:
        if self.coefficient_model is not None and (self.speeds or self.table or not self.anisotropic):
            raise ModelError(f"support '{self.name}': a coefficient model comes without a table and is anisotropic")
        if not self.anisotropic and any(np.any(entry.anisotropy_array() != 0.0) for entry in self.table):
            raise ModelError(f"support '{self.name}' has anisotropic coefficients but is not marked anisotropic")

    def coefficients_at(self, speed: float) -> SupportCoefficients:
        """Coefficients at a running speed, linearly interpolated in the table.

        Parameters
        ----------
        speed : float
            Running speed [rad/s].

        Raises
        ------
        ModelError
            If the speed lies outside the table.
        """
        if self.coefficient_model is not None:
            return self.coefficient_model.coefficients_at(speed)
        if not self.speeds:
            return self.table[0]
        lo, hi = self.speeds[0], self.speeds[-1]
        tolerance = 1e-9 * max(abs(lo), abs(hi), 1.0)
        if speed < lo - tolerance or speed > hi + tolerance:
            rpm = 30.0 / np.pi
            raise ModelError(
                f"running speed {speed * rpm:.6g} rpm is outside the coefficient table of "
                f"support '{self.name}' ({lo * rpm:.6g} to {hi * rpm:.6g} rpm); "
                "extend the table to cover the analysis speed range"
            )
        names = (*COEFFICIENT_NAMES, *ANISOTROPY_NAMES)
        values = np.array([[getattr(entry, name) for name in names] for entry in self.table])
        interpolated = [np.interp(speed, self.speeds, values[:, j]) for j in range(len(names))]
        return SupportCoefficients(**dict(zip(names, map(float, interpolated))))


@dataclass(frozen=True)
class Unbalance:
    """A concentrated unbalance, fixed in the rotor.

    Parameters
    ----------
    station_index : int
        Station carrying the unbalance.
    amount : float
        Unbalance mass times eccentricity [kg m].
    angle : float
        Angle in the rotor from xi towards eta [rad].
    """

    station_index: int
    amount: float
    angle: float = 0.0


@dataclass(frozen=True)
class Reference:
    """Reference values a rotor file may carry for comparison.

    Parameters
    ----------
    predicted_threshold_speed : float or None
        Threshold speed predicted by the source [rad/s].
    observed_threshold_speed : float or None
        Threshold speed observed in a test [rad/s].
    stable : bool or None
        The source's stability verdict over the speed range.
    source : str
        Where the values come from.
    """

    predicted_threshold_speed: float | None = None
    observed_threshold_speed: float | None = None
    stable: bool | None = None
    source: str = ""


@dataclass(frozen=True)
class RotorModel:
    """A lumped rotor: stations, massless fields between them, supports.

    Parameters
    ----------
    stations : tuple of Station
        Stations in order of axial position.
    fields : tuple of Field
        ``len(stations) - 1`` fields; field i joins station i and i + 1.
    supports : tuple of Support
        Supports to ground.
    name : str
        Name of the rotor.
    speed_range : tuple of float or None
        Default analysis speed range (from, to) [rad/s].
    speed_count : int or None
        Default number of speeds in the analysis range.
    frequency_factor : float
        Default search region: roots whose fixed-frame whirl frequency lies
        below ``frequency_factor`` times the top analysis speed.
    unbalances : tuple of Unbalance
        Unbalance distribution for forced response.
    probes : tuple of int
        Station indices where responses are reported.
    reference : Reference
        Reference values from the source of the model.
    """

    stations: tuple[Station, ...]
    fields: tuple[Field, ...]
    supports: tuple[Support, ...] = ()
    name: str = ""
    speed_range: tuple[float, float] | None = None
    speed_count: int | None = None
    frequency_factor: float = 2.0
    unbalances: tuple[Unbalance, ...] = ()
    probes: tuple[int, ...] = ()
    reference: Reference = field(default_factory=Reference)

    def __post_init__(self) -> None:
        if len(self.stations) < 1:
            raise ModelError("a rotor needs at least one station")
        if len(self.fields) != len(self.stations) - 1:
            raise ModelError(
                f"a rotor with {len(self.stations)} stations needs "
                f"{len(self.stations) - 1} fields, got {len(self.fields)}"
            )

    @property
    def station_count(self) -> int:
        """Number of stations N."""
        return len(self.stations)

    @property
    def masses(self) -> np.ndarray:
        """Station masses, shape (N,) [kg]."""
        return np.array([s.mass for s in self.stations], dtype=float)

    @property
    def transverse_inertias(self) -> np.ndarray:
        """Station transverse inertias Jt, shape (N,) [kg m^2]."""
        return np.array([s.transverse_inertia for s in self.stations], dtype=float)

    @property
    def polar_inertias(self) -> np.ndarray:
        """Station polar inertias Jp, shape (N,) [kg m^2]."""
        return np.array([s.polar_inertia for s in self.stations], dtype=float)

    def support_coefficients(self, speed: float) -> np.ndarray:
        """Support coefficients summed per station at a running speed.

        Parameters
        ----------
        speed : float
            Running speed [rad/s].

        Returns
        -------
        numpy.ndarray
            Shape (N, 8), columns in :data:`COEFFICIENT_NAMES` order, SI units.
        """
        return self._summed_per_station(speed, SupportCoefficients.as_array, 8)

    def support_anisotropy(self, speed: float) -> np.ndarray:
        """Anisotropic parts of the support coefficients summed per station.

        Parameters
        ----------
        speed : float
            Running speed [rad/s].

        Returns
        -------
        numpy.ndarray
            Shape (N, 4), columns in :data:`ANISOTROPY_NAMES` order [N/m, N s/m];
            zero rows at stations without an anisotropic support.
        """
        return self._summed_per_station(speed, SupportCoefficients.anisotropy_array, 4)

    def _summed_per_station(self, speed: float, values, width: int) -> np.ndarray:
        """``values(coefficients)`` of every support at a speed, summed per station, shape (N, width)."""
        total = np.zeros((self.station_count, width))
        for support in self.supports:
            total[support.station_index] += values(support.coefficients_at(speed))
        return total

    def has_anisotropic_supports(self) -> bool:
        """Whether any support was given as anisotropic (see :attr:`Support.anisotropic`)."""
        return any(s.anisotropic for s in self.supports)

    def require_isotropic_supports(self, solver: str) -> None:
        """Refuse a model with anisotropic supports for a time-invariant solver.

        Parameters
        ----------
        solver : str
            What refuses (for the message), e.g. ``"the transfer-matrix chain"``.

        Raises
        ------
        ModelError
            Naming the first anisotropic support.
        """
        for support in self.supports:
            if support.anisotropic:
                raise ModelError(
                    f"support '{support.name}' is anisotropic (k_xx != k_yy or k_xy != -k_yx): "
                    f"{solver} needs isotropic supports, because only then are the equations of "
                    "motion time-invariant in the rotating frame"
                )

    def has_speed_dependent_supports(self) -> bool:
        """Whether any support coefficient varies with running speed."""
        return any(len(s.speeds) > 1 or s.coefficient_model is not None for s in self.supports)
