"""Multiple and nearly multiple roots, and searches that recover when the count and the roots found disagree."""

from __future__ import annotations

import math

import numpy as np

from asymrotor_cli.model.rotor import RotorModel
from asymrotor_cli.solvers.newton import (
    RESOLVED_RADIUS,
    merged_roots,
    newton_batch,
    resolved_simple_zeros,
)
from asymrotor_cli.solvers.root_sets import (
    DENSE_FALLBACK_STATIONS,
    REAL_TOLERANCE,
    Root,
    RootSet,
    SearchRegion,
    classify_root,
    sorted_roots,
)
from asymrotor_cli.solvers.transfer import TransferSystem
from asymrotor_cli.solvers.zero_counting import (
    circle_phase_steps,
    cluster_zeros,
    multiple_zeros_near,
    zeros_represented,
)

__all__ = [
    "NOISY_REJECTIONS",
    "distinct_zeros",
    "recover_roots",
    "grown_region",
    "certified_root_set",
    "dense_root_set",
    "checked_dense_root_set",
    "DENSE_AGREEMENT",
]


#: Rejections by the resolution test after which a speed skips further search
#: rounds and goes to the recovery (when the dense fallback is available).
NOISY_REJECTIONS = 3


def distinct_zeros(system: TransferSystem, found: np.ndarray, group: int, size: float) -> np.ndarray:
    """Values that stand for distinct zeros: close clusters checked by winding number.

    Two iterates can stall a little apart on the same ill-conditioned root;
    kept both, they would stand in for a missing root and fake a complete
    count.  Values closer than ``1e-6 x size`` are grouped, and a cluster of
    n values is kept n times only if a small circle around it holds n zeros;
    otherwise it is listed as many times as the circle counts zeros.
    """
    if found.size < 2:
        return found
    close = 1e-6 * size
    order = np.argsort(found.real + 1e-3 * found.imag)
    values = found[order]
    out: list[complex] = []
    used = np.zeros(values.size, dtype=bool)
    for j in range(values.size):
        if used[j]:
            continue
        members = np.nonzero(~used & (np.abs(values - values[j]) <= close))[0]
        used[members] = True
        if members.size == 1:
            out.append(complex(values[j]))
            continue
        cluster = values[members]
        centre = complex(np.mean(cluster))
        spread = float(np.max(np.abs(cluster - centre)))
        # well outside the determinant's noise around the cluster, well inside
        # the distance to any other root
        others = np.delete(values, members)
        nearest = float(np.min(np.abs(others - centre))) if others.size else size
        radius = min(0.3 * nearest, max(100.0 * spread, 1e-5 * size))
        zeros = cluster_zeros(system, centre, group, radius, size)
        keep = min(members.size, zeros.size)
        # from the contour moments: the iterates of a double zero stall about
        # sqrt(rounding) apart, those of a triple one (a free rotor's rigid-body
        # modes) about its cube root, with real parts of either sign; the
        # moments give the pair, or the mean of more, as accurately as a simple zero
        out.extend(complex(v) for v in zeros[:keep])
    return np.array(out, dtype=complex)


def _verified(system: TransferSystem, found: np.ndarray, group: int, size: float) -> np.ndarray:
    """The found values that are zeros of the determinant (winding number >= 1).

    Near the top of a lumped spectrum, or for ill-conditioned roots, the
    determinant is mostly rounding noise and Newton can settle on points that
    are no roots; a small circle around a genuine root winds once.
    """
    keep = []
    for j, s in enumerate(found):
        others = np.delete(found, j)
        spacing = np.min(np.abs(others - s)) if others.size else size
        radius = min(1e-5 * size, 0.3 * spacing) if spacing > 0 else 1e-5 * size
        if _winds(system, complex(s), group, max(radius, 1e-12 * size)):
            keep.append(s)
    return np.array(keep, dtype=complex)


def _winds(system: TransferSystem, s: complex, group: int, radius: float, points: int = 24) -> bool:
    """Whether the determinant's phase turns (at least once) around a small circle."""
    steps = circle_phase_steps(system, np.array([s]), np.array([radius]), np.array([group]), points)
    return abs(float(np.sum(steps))) > np.pi


def recover_roots(
    model: RotorModel,
    system: TransferSystem,
    speed: float,
    group: int,
    region: SearchRegion,
    found: np.ndarray,
    count: int,
    dense_fallback: bool = True,
) -> tuple[np.ndarray, list[str]]:
    """Recovery when the roots found do not account for the zero count.

    First drop values that are no zeros (winding test); then, for models of
    moderate size, start Newton from the dense formulation's roots; roots
    that the determinant cannot converge but the dense formulation has are
    taken from it, with a note.
    """
    notes: list[str] = []
    size = region.size
    genuine = _verified(system, found, group, size)
    if genuine.size < found.size:
        notes.append(f"dropped {found.size - genuine.size} value(s) that are not zeros of the determinant")
    found = genuine
    if zeros_represented(found, size) >= count or not dense_fallback or model.station_count > DENSE_FALLBACK_STATIONS:
        return found, notes
    dense = dense_root_set(model, speed, region).values
    sizes = np.zeros(system.speeds.size)
    sizes[group] = size
    lists = [np.zeros(0, dtype=complex) for _ in range(system.speeds.size)]
    lists[group] = found
    x, ok = newton_batch(system, dense, np.full(dense.size, group), lists, sizes)
    before = zeros_represented(found, size)
    found = distinct_zeros(system, merged_roots(found, x[ok], region), group, size)
    if zeros_represented(found, size) < count:
        # a multiple zero (a free rotor's rigid-body modes): Newton from the dense roots,
        # split by rounding about it, does not converge; a circle around them counts it
        found = multiple_zeros_near(system, found, list(dense), group, region)
    if zeros_represented(found, size) > before:
        notes.append("roots recovered from starting points given by the dense formulation")
    # Where the search needed the dense formulation the determinant is often
    # ill-conditioned, and a value it cannot resolve to RESOLVED_RADIUS may be
    # far from the root it stands for.  When the dense roots account for the
    # zero count, the set is the dense roots, each replaced by a resolved
    # transfer-matrix value that agrees with it.
    resolved = found
    if found.size:
        simple = resolved_simple_zeros(system, found, np.full(found.size, group), np.full(found.size, size))
        # the copies of a multiple zero, from a circle's contour moments, are no simple
        # zeros but are as accurate (see zero_counting.with_multiplicities)
        repeated = np.array([np.count_nonzero(found == v) > 1 for v in found], dtype=bool)
        resolved = found[simple | repeated]
    if resolved.size < found.size or zeros_represented(found, size) != count:
        if dense.size and zeros_represented(dense, size) == count:
            chosen = []
            for d in dense:
                gaps = np.abs(resolved - d) if resolved.size else np.array([np.inf])
                nearest = int(np.argmin(gaps))
                agree = gaps[nearest] <= 1e-6 * max(abs(d), 1e-3 * size)
                chosen.append(resolved[nearest] if agree else d)
            taken = int(sum(1 for c, d in zip(chosen, dense) if c == d))
            found = np.array(chosen, dtype=complex)
            if taken:
                notes.append(
                    f"{taken} root(s) taken from the dense formulation (the determinant could not "
                    f"converge or resolve them to {RESOLVED_RADIUS:.0e} relative)"
                )
        else:
            found = resolved
    return found, notes


def grown_region(region: SearchRegion, factor: float) -> SearchRegion:
    """The region with its edges moved outwards by a factor."""
    return SearchRegion(region.max_imag * factor, region.min_real * factor, region.max_real * factor)


def certified_root_set(
    speed: float,
    roots: tuple[Root, ...],
    region: SearchRegion,
    count: int,
    reliable: bool,
    notes: list[str] | None = None,
) -> RootSet:
    """A RootSet with the certification verdict and the user's warnings."""
    found_count = zeros_represented(np.array([r.value for r in roots], dtype=complex), region.size)
    rpm = speed * 30 / math.pi
    warnings = [f"at {rpm:.6g} rpm {note}" for note in (notes or [])]
    if not reliable:
        warnings.append(
            f"at {rpm:.6g} rpm the zero count on the search-region boundary did not converge "
            "(a root may lie on the boundary)"
        )
    if found_count != count:
        warnings.append(
            f"at {rpm:.6g} rpm found {found_count} zeros but the argument principle counts "
            f"{count} in the search region"
        )
    return RootSet(
        speed=speed,
        roots=roots,
        region=region,
        method="tmm",
        complete=reliable and found_count == count,
        zero_count=count,
        warnings=tuple(warnings),
    )


def dense_root_set(model: RotorModel, speed: float, region: SearchRegion) -> RootSet:
    """Roots of the dense formulation inside the region."""
    from asymrotor_cli.solvers.dense_eigenproblem import dense_eigen

    # Plain dense eigenvalues (no per-eigenvalue Newton polishing): accurate to
    # ~1e-12 relative on these well-scaled problems and a fair baseline.
    values, vectors = dense_eigen(model, speed, polish=0)
    # Conjugate pairs come out exactly conjugate and real roots exactly real,
    # so Im S >= 0 keeps one member of each pair, each real root once, and
    # every copy of a multiple root; a pair closer to the axis than
    # REAL_TOLERANCE (about to meet there) is kept twice, as two real roots,
    # as the argument principle counts it.
    near_axis = np.abs(values.imag) <= REAL_TOLERANCE * region.size
    keep = (
        ((values.imag >= 0.0) | near_axis)
        & (np.abs(values.imag) <= region.max_imag)
        & (values.real >= region.min_real)
        & (values.real <= region.max_real)
    )
    roots = []
    for s, vec in zip(values[keep], vectors.T[keep]):
        s = complex(s.real, 0.0) if abs(s.imag) <= REAL_TOLERANCE * region.size else complex(s)
        shape = np.asarray(vec).reshape(-1, 4)
        whirl, fraction = classify_root(s, shape[:, 0:2], speed)
        roots.append(Root(s, whirl, fraction, speed))
    return RootSet(speed, sorted_roots(roots), region, "dense", True, None, ())


#: The dense formulation's roots must be zeros of the transfer-matrix determinant to this, relative
#: to max(|S|, 1e-3 x region size) (its stated accuracy is 1e-8; the margin is the chain's own).
DENSE_AGREEMENT = 1e-7


def checked_dense_root_set(model: RotorModel, speed: float, region: SearchRegion) -> RootSet:
    """The dense formulation's roots (:func:`dense_root_set`), each checked in the boundary determinant.

    The dense formulation condenses massless DOFs out of the assembled
    stiffness; where stiffnesses far apart meet (a very stiff shaft on
    soft supports) the condensation subtracts large numbers and the roots
    that depend on the small ones lose digits, while the eigen-solver still
    returns every one.  Each root is checked in the other formulation's
    determinant: the Newton step ``Delta / Delta'`` there (the distance to
    its nearest zero, or a fraction of it at a multiple zero) must be within
    :data:`DENSE_AGREEMENT` of the root.  Where one is not, the set is marked
    incomplete with a warning naming the worst root, never "complete".
    Rotors on anisotropic supports are not checked (no time-invariant chain
    away from standstill).
    """
    found = dense_root_set(model, speed, region)
    if model.has_anisotropic_supports() or not found.roots:
        return found
    from asymrotor_cli.solvers.transfer import transfer_system

    values = found.values
    evaluated = transfer_system(model, np.array([float(speed)])).evaluate(values)
    with np.errstate(all="ignore"):
        steps = np.abs(1.0 / evaluated.log_derivative)
    steps = np.where(evaluated.det_scaled == 0, 0.0, steps)
    scale = np.maximum(np.abs(values), 1e-3 * region.size)
    off = ~(steps <= DENSE_AGREEMENT * scale)
    if not off.any():
        return found
    worst = int(np.argmax(np.where(np.isfinite(steps), steps / scale, np.inf)))
    rpm = speed * 30 / math.pi
    warning = (
        f"at {rpm:.6g} rpm {int(off.sum())} root(s) of the dense formulation are not zeros of the transfer-matrix "
        f"determinant to {DENSE_AGREEMENT:.0e} (worst {complex(values[worst]):.6g}, off by about "
        f"{steps[worst] / scale[worst]:.1e} relative): the dense formulation is ill-conditioned here "
        "(stiffnesses or masses far apart); use the transfer-matrix method"
    )
    return RootSet(found.speed, found.roots, found.region, "dense", False, None, (warning,))
