"""Dense reference formulation, reduction: the retained DOFs of the quadratic eigenproblem.

Stations that carry nothing at all - no mass, no inertia, no support, such as
a station that only splits a field - are taken out first: the fields on
either side act in series and are merged into one compound field through
their flexibilities (a sum of positive terms), and a massless overhang beyond
the last loaded station is dropped (it moves rigidly).  Condensing such a
station from the assembled stiffness instead would subtract entries of the
size of its stiffest field, and the rounding of those moves roots that depend
on small stiffnesses (a rotor rocking on a soft support next to a 4 mm field:
1e-7 relative).  Their displacements are restored from the static deflection
of the compound field.

``M`` is diagonal and may be singular (massless stations, zero inertias).  The
DOFs come in pairs (xi, eta) and (alpha, beta) that share one inertia and one
2x2 block of ``C``, so each pair is one of

* *second order*: inertia > 0;
* *first order*: inertia 0, damping/gyroscopic block non-zero (the block has
  the form ``a I + b Jrot`` and is invertible);
* *algebraic*: inertia 0 and damping block exactly 0.

Algebraic pairs are condensed out exactly (their rows read ``K_sr q_r + K_ss
q_s = 0``, independent of S); the rest is solved by
:mod:`asymrotor_cli.solvers.dense_eigenproblem`.  (Algebraic DOFs on which
nothing acts at all, such as the slopes of a lone station without angular
support, are indeterminate; they are dropped and reported as zero in the mode
shapes.)  Before that, rotations are measured in units of a reference length
(the mean field length) to balance translations and rotations.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from asymrotor_cli.errors import ModelError
from asymrotor_cli.model.rotor import Field, RotorModel
from asymrotor_cli.solvers.dense_assembly import (
    DOFS,
    field_stiffness,
    shaft_stiffness,
    station_matrices,
)

__all__ = ["Reduction", "reduce"]


# --------------------------------------------------------------------------
# massless, unsupported stations: merged into compound fields

def _segment_flexibility(field: Field) -> np.ndarray:
    """Tip flexibility of one field clamped at its start, 4x4 [SI].

    Tip displacements (xi, eta, alpha, beta) per tip load (V_xi, V_eta, M_xi,
    M_eta) in rotor-fixed axes, with ``C = R diag(1/EI_1, 1/EI_2) R^T``::

        [[l^3/3 C + l/(kappa G A) I,  l^2/2 C],
         [l^2/2 C,                    l C    ]]

    (the inverse of the tip block of
    :func:`~asymrotor_cli.solvers.dense_assembly.beam_plane_stiffness` in each plane).
    """
    c, s = np.cos(field.principal_angle), np.sin(field.principal_angle)
    rotation = np.array([[c, -s], [s, c]])
    compliance = rotation @ np.diag(
        [1.0 / (field.elastic_modulus * field.second_moment_xi),
         1.0 / (field.elastic_modulus * field.second_moment_eta)]
    ) @ rotation.T
    l = field.length
    return np.block(
        [
            [l**3 / 3.0 * compliance + l * field.shear_compliance * np.eye(2), l**2 / 2.0 * compliance],
            [l**2 / 2.0 * compliance, l * compliance],
        ]
    )


def _rigid(distance: float) -> np.ndarray:
    """Rigid-body transfer of (xi, eta, alpha, beta) over ``distance`` along +z, 4x4."""
    transfer = np.eye(4)
    transfer[0, 2] = transfer[1, 3] = distance
    return transfer


def _compound(fields: tuple[Field, ...]) -> tuple[np.ndarray, list[np.ndarray]]:
    """Stiffness of consecutive fields joined by massless, unsupported stations.

    The fields act in series: the compound is clamped at its first end and
    its tip flexibility is the sum of the fields' flexibilities, each carried
    to the tip (``sum A_k^T F_k A_k``, ``A_k`` turning tip loads into the loads
    at the end of field k) - a sum of positive terms, so a very short, very
    stiff field costs no digits.  The 8x8 stiffness on both ends follows from
    the inverse flexibility ``K_F`` and rigid-body motion ``R`` over the whole
    length::

        [[ R^T K_F R, -R^T K_F],
         [-K_F R,      K_F    ]]

    Condensing the inner stations from the assembled stiffness instead
    subtracts entries of the stiff field's size (a 4 mm piece of a 73 mm shaft:
    2e13 N/m) to leave the compound's, and the rounding, ~1e-16 of the large
    entries, moves the roots that depend on small stiffnesses (a rotor rocking
    on a soft support) by up to 1e-7 relative.

    Returns the stiffness and, per inner station, the 4x8 map from the end
    displacements to the station's displacements (static deflection).
    """
    lengths = np.array([field.length for field in fields])
    ends = np.cumsum(lengths)  # position of each field's far end from the first end
    total = float(ends[-1])

    def loads(distance: float) -> np.ndarray:  # loads at a cut ``distance`` before a tip
        carry = np.eye(4)
        carry[2, 0] = carry[3, 1] = distance
        return carry

    flexibilities = [_segment_flexibility(field) for field in fields]
    flexibility = sum(
        loads(total - end).T @ f @ loads(total - end) for f, end in zip(flexibilities, ends)
    )
    flexibility = 0.5 * (flexibility + flexibility.T)
    tip_stiffness = np.linalg.inv(flexibility)
    tip_stiffness = 0.5 * (tip_stiffness + tip_stiffness.T)
    rigid = _rigid(total)
    stiffness = np.block(
        [
            [rigid.T @ tip_stiffness @ rigid, -rigid.T @ tip_stiffness],
            [-tip_stiffness @ rigid, tip_stiffness],
        ]
    )
    inner = []
    for station in range(1, len(fields)):
        here = float(ends[station - 1])
        # deflection at ``here`` of the clamped compound under tip loads p = K_F (x1 - R x0)
        reach = sum(
            loads(here - end).T @ f @ loads(total - end)
            for f, end in zip(flexibilities[:station], ends[:station])
        ) @ tip_stiffness
        inner.append(np.hstack([_rigid(here) - reach @ rigid, reach]))
    return stiffness, inner


@dataclass(frozen=True)
class _Core:
    """The rotor without its massless, unsupported stations (see :func:`_core`)."""

    matrices: tuple[np.ndarray, np.ndarray, np.ndarray]
    expansion: np.ndarray
    lengths: tuple[float, ...]
    names: tuple[str, ...]


def _core(model: RotorModel, speed: float) -> _Core:
    """System matrices on the stations that carry anything, fields merged across the rest.

    A station without mass, inertia and support (such as one that only splits
    a field) transmits the shaft's loads and nothing else; its neighbouring
    fields are merged into one compound field (:func:`_compound`), and one at
    an end of the rotor is dropped with its fields (an unloaded massless beam
    moves rigidly).  ``expansion`` (4N, 4N_core) gives every station's
    displacements from the kept ones [SI].  Without such stations, or when
    every station is such, the model is kept as it is.
    """
    mass, damping, stiffness = station_matrices(model, speed)
    count = model.station_count
    blocks = [slice(DOFS * i, DOFS * i + DOFS) for i in range(count)]
    free = np.array(
        [not (mass[b, b].any() or damping[b, b].any() or stiffness[b, b].any()) for b in blocks]
    )
    if not free.any() or free.all():
        return _Core(
            (mass, damping, shaft_stiffness(model) + stiffness),
            np.eye(DOFS * count),
            tuple(field.length for field in model.fields),
            tuple(station.name for station in model.stations),
        )
    kept = np.flatnonzero(~free)
    dofs = np.concatenate([np.arange(DOFS * i, DOFS * i + DOFS) for i in kept])
    mass, damping, stiffness = (matrix[np.ix_(dofs, dofs)] for matrix in (mass, damping, stiffness))
    expansion = np.zeros((DOFS * count, dofs.size))
    lengths = []
    for position, (start, end) in enumerate(zip(kept[:-1], kept[1:])):
        fields = model.fields[start:end]
        if len(fields) == 1:
            compound, inner = field_stiffness(fields[0]), []
        else:
            compound, inner = _compound(fields)
        span = slice(DOFS * position, DOFS * position + 8)
        stiffness[span, span] += compound
        lengths.append(sum(field.length for field in fields))
        for offset, mapping in enumerate(inner, start=1):
            expansion[blocks[start + offset], span] = mapping
    for position, station in enumerate(kept):
        expansion[blocks[station], DOFS * position : DOFS * position + DOFS] = np.eye(DOFS)
    first, last = kept[0], kept[-1]
    for station in range(first):  # unloaded massless overhangs move rigidly
        distance = -sum(field.length for field in model.fields[station:first])
        expansion[blocks[station], 0:DOFS] = _rigid(distance)
    for station in range(last + 1, count):
        distance = sum(field.length for field in model.fields[last:station])
        expansion[blocks[station], -DOFS:] = _rigid(distance)
    return _Core(
        (mass, damping, stiffness),
        expansion,
        tuple(lengths),
        tuple(model.stations[i].name for i in kept),
    )


@dataclass(frozen=True)
class Reduction:
    """Index sets and scaling that turn ``(M, C, K)`` into a first-order system.

    ``second``, ``first`` and ``algebraic`` index the DOFs of the scaled
    problem; ``condensation`` maps the retained DOFs (``second`` then
    ``first``) to the algebraic ones; ``unit`` converts scaled DOFs back to SI
    (``q = unit * q_scaled``); ``expansion`` maps the SI DOFs of the kept
    stations to those of all stations (:class:`_Core`).
    """

    second: np.ndarray
    first: np.ndarray
    algebraic: np.ndarray
    condensation: np.ndarray
    unit: np.ndarray
    expansion: np.ndarray


def _reference_length(lengths: tuple[float, ...]) -> float:
    """Mean field length [m] (1 m without fields): the unit rotations are measured in."""
    return float(np.mean(lengths)) if lengths else 1.0


def _classify_pairs(mass: np.ndarray, damping: np.ndarray) -> tuple[np.ndarray, ...]:
    """DOF indices of second-order, first-order and algebraic pairs (see module docstring)."""
    second, first, algebraic = [], [], []
    for start in range(0, mass.shape[0], 2):
        pair = [start, start + 1]
        if mass[start, start] != 0.0:
            second += pair
        elif np.any(damping[start : start + 2, start : start + 2] != 0.0):
            first += pair
        else:
            algebraic += pair
    return tuple(np.array(indices, dtype=int) for indices in (second, first, algebraic))


def _condensation(
    stiffness: np.ndarray,
    retained: np.ndarray,
    algebraic: np.ndarray,
    names: tuple[str, ...],
) -> np.ndarray:
    """``G`` with ``q_algebraic = G q_retained`` from ``K_sr q_r + K_ss q_s = 0``.

    ``K_ss`` is equilibrated by its diagonal and inverted through its singular
    value decomposition.  Directions in its null space that are also decoupled
    from the retained DOFs (nothing at all acts on them, e.g. the slopes of a
    lone station without angular support) are indeterminate and irrelevant to
    the roots; they are set to zero.

    Raises
    ------
    ModelError
        If a null direction of ``K_ss`` is coupled to the retained DOFs: then
        massless, undamped DOFs form a mechanism that constrains the others and
        the quadratic eigenproblem is singular.
    """
    if algebraic.size == 0:
        return np.zeros((0, retained.size))
    k_ss = stiffness[np.ix_(algebraic, algebraic)]
    k_sr = stiffness[np.ix_(algebraic, retained)]
    k_rs = stiffness[np.ix_(retained, algebraic)]
    diagonal = np.sqrt(np.abs(np.diag(k_ss)))
    diagonal[diagonal == 0.0] = 1.0
    u, singular, vt = np.linalg.svd(k_ss / np.outer(diagonal, diagonal))
    null = singular <= 1e-13 * max(singular.max(), 1e-300)
    if null.any():
        constraint = u[:, null].T @ (k_sr / diagonal[:, None])
        influence = (k_rs / diagonal[None, :]) @ vt[null].T
        coupling = max(np.abs(k_sr / diagonal[:, None]).max(initial=0.0), 1e-300)
        if max(np.abs(constraint).max(initial=0.0), np.abs(influence).max(initial=0.0)) > (
            1e-10 * coupling
        ):
            raise ModelError(
                "the massless, undamped degrees of freedom at stations "
                f"{_station_list(algebraic, null, vt, names)} form a mechanism that constrains "
                "the rest of the rotor, so the eigenproblem is singular; give those stations "
                "mass or inertia, or change their supports"
            )
    keep = ~null
    pseudo_inverse = (vt[keep].T / singular[keep]) @ u[:, keep].T
    return -(pseudo_inverse @ (k_sr / diagonal[:, None])) / diagonal[:, None]


def _station_list(
    algebraic: np.ndarray, null: np.ndarray, vt: np.ndarray, names: tuple[str, ...]
) -> str:
    """Names of the stations taking part in the null directions of ``K_ss``."""
    involved = np.abs(vt[null]).max(axis=0) > 1e-8
    stations = sorted({int(index) // DOFS for index in algebraic[involved]})
    return ", ".join(repr(names[i]) for i in stations)


def reduce(
    model: RotorModel, speed: float
) -> tuple[Reduction, tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Merge fields across empty stations, scale rotations, classify DOFs, condense.

    Returns the reduction and the retained ``(M, C, K)`` (order: second-order
    DOFs, then first-order DOFs), in scaled units.  Anisotropic supports enter
    whole at standstill (``speed == 0``, where the equations are
    time-invariant) and by their isotropic parts at any other speed (the
    Floquet reference adds the periodic rest).
    """
    negative = [s.name for s in model.stations if min(s.mass, s.transverse_inertia) < 0.0]
    if negative:
        raise ModelError(
            f"stations {', '.join(map(repr, negative))} have a negative mass or transverse "
            "inertia; both must be zero or positive"
        )
    core = _core(model, speed)
    length = _reference_length(core.lengths)
    unit = np.tile([1.0, 1.0, 1.0 / length, 1.0 / length], len(core.names))
    mass, damping, stiffness = (matrix * np.outer(unit, unit) for matrix in core.matrices)
    second, first, algebraic = _classify_pairs(mass, damping)
    retained = np.concatenate([second, first])
    condensation = _condensation(stiffness, retained, algebraic, core.names)
    reduced_stiffness = stiffness[np.ix_(retained, retained)]
    if algebraic.size:
        coupling = stiffness[np.ix_(retained, algebraic)]
        reduced_stiffness = reduced_stiffness + coupling @ condensation
    reduction = Reduction(second, first, algebraic, condensation, unit, core.expansion)
    reduced = (
        mass[np.ix_(retained, retained)],
        damping[np.ix_(retained, retained)],
        reduced_stiffness,
    )
    return reduction, reduced


