"""Compiled inner loop of the transfer chain (numba), for real field matrices.

:meth:`asymrotor_cli.solvers.transfer.TransferSystem.evaluate` spends nearly all its
time carrying the state ``[Z | dZ]`` (8 rows, 8 columns, K trial values)
through the stations and fields.  In numpy that is five array operations per
station, each a pass over the whole state; with the few dozen trial values a
root search evaluates at a time, the per-call overhead and the memory traffic
dominate.  This module does the same arithmetic compiled, ``LANES`` trial
values at a time so that the state stays in the first-level cache, with
loops over the lanes that LLVM vectorises, and with only the 28 of 64 entries
of a field matrix that can be nonzero in the internal circular components
(``FIELD_PATTERN``).

Every rotor takes it: each field matrix is held in its own principal axes,
where it is real in circular components and has exactly the pattern by
construction (:func:`asymrotor_cli.solvers.transfer_matrices.internal_field`), and a section
whose principal axes are turned against the previous one's costs a diagonal
phase on the state between them (:func:`_turn`).  The numpy implementation in
:mod:`asymrotor_cli.solvers.transfer` runs only when numba is missing or
``ASYMROTOR_KERNEL=numpy`` is set; the two agree to rounding
(``tests/test_transfer_kernel.py``).

The compiled code is cached on disk (numba ``cache=True``): the first call
after installation compiles for several seconds, later processes load it in
a fraction of a second.

Numerics are those of the numpy path (see :mod:`asymrotor_cli.solvers.transfer`):
modified Gram-Schmidt applied twice re-orthonormalises the four columns ``Z``
when they have grown past a limit (or after a maximum number of stations),
``dZ`` is right-multiplied by the inverse of the same triangular factor and
its part along ``Z`` taken out into a log-derivative shift, and the logs of
the factor's (real, positive) diagonal are accumulated.

Loops over the lanes take their trip count from an array's shape at run
time: with the constant ``LANES`` LLVM unrolls them into scalar code instead
of vectorising (measured).  The state is held as one array per buffer
(real and imaginary parts stacked) so that LLVM's run-time alias checks stay
within its limits.
"""

from __future__ import annotations

import os

import numpy as np

__all__ = ["FIELD_PATTERN", "available", "circular_mode_shapes", "fits_pattern", "propagate_with_derivative", "unavailable_reason"]

#: Entries (row, column) of a field matrix in internal components
#: (u+, u-, w+, w-, V+, V-, M+, M-) that may be nonzero when the field is real
#: there: the diagonal, the displacements from the slopes of the same circular
#: component, from both shears and both moments; the slopes from both shears
#: and moments; each moment from the shear of its own component.
FIELD_PATTERN: tuple[tuple[int, int], ...] = (
    (0, 0), (0, 2), (0, 4), (0, 5), (0, 6), (0, 7),
    (1, 1), (1, 3), (1, 4), (1, 5), (1, 6), (1, 7),
    (2, 2), (2, 4), (2, 5), (2, 6), (2, 7),
    (3, 3), (3, 4), (3, 5), (3, 6), (3, 7),
    (4, 4), (5, 5), (6, 4), (6, 6), (7, 5), (7, 7),
)  # fmt: skip

#: Trial values carried through the chain together by the compiled loop: the
#: two state buffers (32 KiB) stay in the first-level cache, and few lanes
#: are wasted on the last, partly filled block of a call (32 was no faster).
LANES = 16

_OUTSIDE_PATTERN = np.ones((8, 8), dtype=bool)
for _row, _column in FIELD_PATTERN:
    _OUTSIDE_PATTERN[_row, _column] = False

#: Why the compiled chain is off ("" when it is on).
_UNAVAILABLE_REASON = ""
try:  # numba is a dependency; the numpy path remains the reference and the fallback
    if os.environ.get("ASYMROTOR_KERNEL", "").strip().lower() == "numpy":
        raise ImportError("ASYMROTOR_KERNEL=numpy is set")
    import numba  # noqa: F401 (importable: the kernels below are compiled)

    from asymrotor_cli.solvers.kernel_cache import jit as _cached_jit

    _jit = _cached_jit(fastmath={"contract"}, error_model="numpy")
except ImportError as error:  # pragma: no cover - exercised with ASYMROTOR_KERNEL=numpy
    _UNAVAILABLE_REASON = str(error) if "ASYMROTOR_KERNEL" in str(error) else f"numba cannot be imported ({error})"

    def _jit(function):
        return function


def available() -> bool:
    """Whether the compiled kernel is in use (numba importable and not disabled)."""
    return not _UNAVAILABLE_REASON


def unavailable_reason() -> str:
    """Why the compiled kernel is not in use, or "" when it is."""
    return _UNAVAILABLE_REASON


def fits_pattern(fields_internal: np.ndarray) -> bool:
    """Whether real internal field matrices, shape (M, 8, 8), fit ``FIELD_PATTERN``.

    :func:`asymrotor_cli.solvers.transfer_matrices.internal_field` builds them so by
    construction; this is for the tests.
    """
    return not np.any(fields_internal[:, _OUTSIDE_PATTERN])


@_jit
def _gains(coefficients_re, coefficients_im, station, s_re, s_im, group, g):
    """Row gains ``c0 + c1 S + c2 S^2`` of one station and their S-derivatives.

    ``g`` (4, 4, LANES): real and imaginary parts of the gains, then of their
    derivatives, by row.
    """
    lanes = g.shape[2]  # a run-time trip count: LLVM vectorises the loops over it
    for row in range(4):
        for k in range(lanes):
            p = group[k]
            c1_re = coefficients_re[1, station, row, p]
            c1_im = coefficients_im[1, station, row, p]
            c2_re = coefficients_re[2, station, row, p]
            c2_im = coefficients_im[2, station, row, p]
            c2s_re = c2_re * s_re[k] - c2_im * s_im[k]
            c2s_im = c2_re * s_im[k] + c2_im * s_re[k]
            t_re = c2s_re + c1_re
            t_im = c2s_im + c1_im
            g[0, row, k] = t_re * s_re[k] - t_im * s_im[k] + coefficients_re[0, station, row, p]
            g[1, row, k] = t_re * s_im[k] + t_im * s_re[k] + coefficients_im[0, station, row, p]
            g[2, row, k] = 2.0 * c2s_re + c1_re
            g[3, row, k] = 2.0 * c2s_im + c1_im


@_jit
def _station(columns, x, g):
    """Station on the state x, in place: (V, M) += gain (u, w); dZ also += dgain Z.

    Every loop is a short loop over the lanes, which LLVM vectorises.
    """
    lanes = x.shape[3]  # a run-time trip count: LLVM vectorises the loops over it
    for column in range(columns):
        for row in range(4):
            for k in range(lanes):
                ur, ui = x[0, row, column, k], x[1, row, column, k]
                x[0, 4 + row, column, k] += g[0, row, k] * ur - g[1, row, k] * ui
                x[1, 4 + row, column, k] += g[0, row, k] * ui + g[1, row, k] * ur
            if column >= 4:
                for k in range(lanes):
                    zr, zi = x[0, row, column - 4, k], x[1, row, column - 4, k]
                    x[0, 4 + row, column, k] += g[2, row, k] * zr - g[3, row, k] * zi
                    x[1, 4 + row, column, k] += g[2, row, k] * zi + g[3, row, k] * zr


@_jit
def _turn(columns, x, cosine, sine):
    """Turn the state in place to the next field's principal axes.

    Multiplies the ``+`` rows (0, 2, 4, 6) by ``exp(-i t)`` and the ``-``
    rows by ``exp(+i t)``, where ``t`` (cosine, sine) is the angle from the
    previous field's principal axes to the next one's.
    """
    lanes = x.shape[3]
    for row in range(8):
        s = -sine if row % 2 == 0 else sine
        for column in range(columns):
            for k in range(lanes):
                re, im = x[0, row, column, k], x[1, row, column, k]
                x[0, row, column, k] = cosine * re - s * im
                x[1, row, column, k] = cosine * im + s * re


@_jit
def _field(fields, station, columns, x, y, growth, norm):
    """Field ``station`` from x into y; ``growth[k]``: largest squared norm of the columns ``Z`` after it.

    ``norm`` is scratch, one value per lane.

    Only the entries of ``FIELD_PATTERN`` are used: displacements (rows 0,
    1) from themselves, their slopes and all shears and moments; slopes
    (2, 3) from themselves and all shears and moments; shears (4, 5) from
    themselves; moments (6, 7) from themselves and their shear.
    """
    lanes = x.shape[3]  # a run-time trip count: LLVM vectorises the loops over it
    f = fields[station]
    for k in range(lanes):
        growth[k] = 0.0
    for column in range(columns):
        for part in range(2):  # real and imaginary parts: the field is real
            for row in range(2):  # u+-: own row, own slope, V+-, M+-
                a, b = f[row, row], f[row, 2 + row]
                c4, c5, c6, c7 = f[row, 4], f[row, 5], f[row, 6], f[row, 7]
                for k in range(lanes):
                    y[part, row, column, k] = (
                        a * x[part, row, column, k] + b * x[part, 2 + row, column, k]
                        + c4 * x[part, 4, column, k] + c5 * x[part, 5, column, k]
                        + c6 * x[part, 6, column, k] + c7 * x[part, 7, column, k]
                    )  # fmt: skip
            for row in range(2, 4):  # w+-: own row, V+-, M+-
                a = f[row, row]
                c4, c5, c6, c7 = f[row, 4], f[row, 5], f[row, 6], f[row, 7]
                for k in range(lanes):
                    y[part, row, column, k] = (
                        a * x[part, row, column, k]
                        + c4 * x[part, 4, column, k] + c5 * x[part, 5, column, k]
                        + c6 * x[part, 6, column, k] + c7 * x[part, 7, column, k]
                    )  # fmt: skip
            for row in range(4, 6):  # V+-: own row
                a = f[row, row]
                for k in range(lanes):
                    y[part, row, column, k] = a * x[part, row, column, k]
            for row in range(6, 8):  # M+-: own row, own shear
                a, b = f[row, row], f[row, row - 2]
                for k in range(lanes):
                    y[part, row, column, k] = a * x[part, row, column, k] + b * x[part, row - 2, column, k]
        if column < 4:
            for k in range(lanes):
                norm[k] = 0.0
            for row in range(8):
                for k in range(lanes):
                    norm[k] += y[0, row, column, k] * y[0, row, column, k] + y[1, row, column, k] * y[1, row, column, k]
            for k in range(lanes):
                growth[k] = max(growth[k], norm[k])


@_jit
def _orthonormalise(columns, x, r, log_scale, shift):
    """Normalise the state; see :func:`asymrotor_cli.solvers.column_normalisation.orthonormalise`.

    ``Z -> Q`` (modified Gram-Schmidt twice) and ``log_scale += log det R``;
    when ``columns`` is 8 also ``dZ -> W = dZ R^-1``, then ``W -> W - Q X``
    with ``X = Q^H W``, adding ``trace X`` to ``shift`` (2, lanes)
    (:func:`asymrotor_cli.solvers.column_normalisation.project_out`).  ``r`` receives R, (2, 4,
    4, lanes).  Lanes are the outer loops here (measured faster than
    vectorising over them).
    """
    lanes = x.shape[3]
    for j in range(4):
        for i in range(4):
            for k in range(lanes):
                r[0, i, j, k] = 0.0
                r[1, i, j, k] = 0.0
        for _ in range(2 if j else 0):
            for q in range(j):
                for k in range(lanes):
                    c_re = 0.0
                    c_im = 0.0
                    for a in range(8):  # c = <q, v>
                        c_re += x[0, a, q, k] * x[0, a, j, k] + x[1, a, q, k] * x[1, a, j, k]
                        c_im += x[0, a, q, k] * x[1, a, j, k] - x[1, a, q, k] * x[0, a, j, k]
                    for a in range(8):  # v -= c q
                        x[0, a, j, k] -= c_re * x[0, a, q, k] - c_im * x[1, a, q, k]
                        x[1, a, j, k] -= c_re * x[1, a, q, k] + c_im * x[0, a, q, k]
                    r[0, q, j, k] += c_re
                    r[1, q, j, k] += c_im
        for k in range(lanes):
            norm = 0.0
            for a in range(8):
                norm += x[0, a, j, k] * x[0, a, j, k] + x[1, a, j, k] * x[1, a, j, k]
            norm = np.sqrt(norm)
            r[0, j, j, k] = norm
            inverse = 1.0 / norm
            for a in range(8):
                x[0, a, j, k] *= inverse
                x[1, a, j, k] *= inverse
            log_scale[k] += np.log(norm)
    for j in range(columns - 4):  # W R = dZ, column by column
        for q in range(j):
            for a in range(8):
                for k in range(lanes):
                    c_re, c_im = r[0, q, j, k], r[1, q, j, k]
                    w_re, w_im = x[0, a, 4 + q, k], x[1, a, 4 + q, k]
                    x[0, a, 4 + j, k] -= w_re * c_re - w_im * c_im
                    x[1, a, 4 + j, k] -= w_re * c_im + w_im * c_re
        for a in range(8):
            for k in range(lanes):
                inverse = 1.0 / r[0, j, j, k]
                x[0, a, 4 + j, k] *= inverse
                x[1, a, 4 + j, k] *= inverse
    for j in range(columns - 4):  # W -= Q (Q^H W), trace to the shift
        for q in range(4):
            for k in range(lanes):
                c_re = 0.0
                c_im = 0.0
                for a in range(8):
                    c_re += x[0, a, q, k] * x[0, a, 4 + j, k] + x[1, a, q, k] * x[1, a, 4 + j, k]
                    c_im += x[0, a, q, k] * x[1, a, 4 + j, k] - x[1, a, q, k] * x[0, a, 4 + j, k]
                for a in range(8):
                    x[0, a, 4 + j, k] -= c_re * x[0, a, q, k] - c_im * x[1, a, q, k]
                    x[1, a, 4 + j, k] -= c_re * x[1, a, q, k] + c_im * x[0, a, q, k]
                if q == j:
                    shift[0, k] += c_re
                    shift[1, k] += c_im


@_jit
def _propagate(
    fields, turns, coefficients_re, coefficients_im, s, group, stride, growth_limit, columns, record,
    boundary, dboundary, log_scale, log_derivative_shift, before, factors, normalised,
):  # fmt: skip
    """The chain for all trial values, ``LANES`` at a time (see the public wrappers)."""
    station_count = coefficients_re.shape[1]
    last = station_count - 1
    limit = growth_limit * growth_limit
    # state buffers: (real and imaginary part, 8 rows, 8 columns, lanes); few
    # distinct arrays keep LLVM's run-time alias checks within its limits
    a = np.zeros((2, 8, 8, LANES))
    b = np.zeros((2, 8, 8, LANES))
    g = np.empty((4, 4, LANES))
    r = np.empty((2, 4, 4, LANES))
    growth = np.zeros(LANES)
    norm = np.zeros(LANES)
    lane_log = np.zeros(LANES)
    shift = np.zeros((2, LANES))
    s_re = np.zeros(LANES)
    s_im = np.zeros(LANES)
    lane_group = np.zeros(LANES, dtype=np.int64)
    total = s.shape[0]
    for first in range(0, total, LANES):
        used = min(LANES, total - first)
        for k in range(LANES):  # unused lanes repeat the last trial value and are discarded
            source = first + min(k, used - 1)
            s_re[k] = s[source].real
            s_im[k] = s[source].imag
            lane_group[k] = group[source]
            lane_log[k] = 0.0
            shift[0, k] = 0.0
            shift[1, k] = 0.0
        a[:] = 0.0
        for j in range(4):  # unit displacements and slopes, M = V = 0
            for k in range(LANES):
                a[0, j, j, k] = 1.0
        in_a = True
        since = 0
        for station in range(station_count):
            x = a if in_a else b
            y = b if in_a else a
            if record:  # displacements and slopes of Z before the station
                for i in range(4):
                    for j in range(4):
                        for k in range(used):
                            before[station, i, j, first + k] = complex(x[0, i, j, k], x[1, i, j, k])
            _gains(coefficients_re, coefficients_im, station, s_re, s_im, lane_group, g)
            _station(columns, x, g)
            if station < last:
                if turns[station, 2] != 0.0:
                    _turn(columns, x, turns[station, 0], turns[station, 1])
                _field(fields, station, columns, x, y, growth, norm)
                in_a = not in_a
                since += 1
                grown = False  # a lane whose growth is NaN (a NaN or inf trial value) must not decide
                for k in range(LANES):
                    grown = grown or growth[k] > limit
                if since == stride or grown:
                    _orthonormalise(columns, y, r, lane_log, shift)
                    since = 0
                    if record:
                        for k in range(used):
                            normalised[station, first + k] = True
                        for i in range(4):
                            for j in range(4):
                                for k in range(used):
                                    factors[station, i, j, first + k] = complex(r[0, i, j, k], r[1, i, j, k])
        x = a if in_a else b
        for k in range(used):
            for i in range(4):
                for j in range(4):
                    boundary[first + k, i, j] = complex(x[0, 4 + i, j, k], x[1, 4 + i, j, k])
                    if columns == 8:
                        dboundary[first + k, i, j] = complex(x[0, 4 + i, 4 + j, k], x[1, 4 + i, 4 + j, k])
            log_scale[first + k] = lane_log[k]
            log_derivative_shift[first + k] = complex(shift[0, k], shift[1, k])


@_jit
def _back_substitute(before, factors, normalised, coefficients, shapes):
    """Displacements and slopes ``Z c`` at every station, right end to left.

    ``coefficients`` (K, 4) are the null vectors at the right end.  Crossing
    a normalisation after field n (``Z_after R = Z_before``) takes them to
    ``R^-1 c``.  They are not rescaled there: the mode's scale is free, but
    it must be one scale along the whole rotor.
    """
    station_count = before.shape[0]
    c = np.empty(4, dtype=np.complex128)
    for k in range(coefficients.shape[0]):
        for j in range(4):
            c[j] = coefficients[k, j]
        for station in range(station_count - 1, -1, -1):
            for i in range(4):
                value = 0j
                for j in range(4):
                    value += before[station, i, j, k] * c[j]
                shapes[k, station, i] = value
            if station > 0 and normalised[station - 1, k]:
                for i in range(3, -1, -1):  # upper triangular solve R c_new = c
                    value = c[i]
                    for j in range(i + 1, 4):
                        value -= factors[station - 1, i, j, k] * c[j]
                    c[i] = value / factors[station - 1, i, i, k]


def _run(fields, turns, coefficients_re, coefficients_im, s, group, stride, growth_limit, derivative, record):
    total = s.shape[0]
    station_count = coefficients_re.shape[1]
    recorded = station_count if record else 0
    boundary = np.empty((total, 4, 4), dtype=complex)
    dboundary = np.empty((total if derivative else 0, 4, 4), dtype=complex)
    log_scale = np.zeros(total, dtype=complex)
    shift = np.zeros(total, dtype=complex)
    before = np.empty((recorded, 4, 4, total), dtype=complex)
    factors = np.empty((recorded, 4, 4, total), dtype=complex)
    normalised = np.zeros((recorded, total), dtype=np.bool_)
    if total:
        _propagate(
            np.ascontiguousarray(fields, dtype=float),
            np.ascontiguousarray(turns, dtype=float),
            coefficients_re,
            coefficients_im,
            np.ascontiguousarray(s, dtype=complex),
            np.ascontiguousarray(group, dtype=np.int64),
            int(stride),
            float(growth_limit),
            8 if derivative else 4,
            record,
            boundary,
            dboundary,
            log_scale,
            shift,
            before,
            factors,
            normalised,
        )
    return boundary, dboundary, log_scale, shift, before, factors, normalised


def propagate_with_derivative(
    fields: np.ndarray,
    turns: np.ndarray,
    coefficients_re: np.ndarray,
    coefficients_im: np.ndarray,
    s: np.ndarray,
    group: np.ndarray,
    stride: int,
    growth_limit: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Carry ``[Z | dZ]`` from the free left end to the free right end.

    Parameters
    ----------
    fields : numpy.ndarray
        Real scaled field matrices in internal components, each in its own
        principal axes, shape (N-1, 8, 8), fitting ``FIELD_PATTERN`` (see
        :func:`fits_pattern`).
    turns : numpy.ndarray
        Shape (N-1, 3): cosine and sine of the angle from field n-1's
        principal axes to field n's, and 1.0 where that angle is nonzero
        (0.0: no turn before field n) [-].
    coefficients_re, coefficients_im : numpy.ndarray
        Real and imaginary parts of the circular row gains as coefficients of
        S^0, S^1, S^2, shape (3, N, 4, P) (scaled).
    s : numpy.ndarray
        Trial eigenvalues [1/s], complex, shape (K,).
    group : numpy.ndarray
        Speed index (into P) of each trial value, integer, shape (K,).
    stride : int
        Re-orthonormalise after at most this many stations.
    growth_limit : float
        ... and as soon as a column of ``Z`` has grown past this norm
        (dimensionless; the columns have unit norm after each normalisation).

    Returns
    -------
    boundary, dboundary : numpy.ndarray
        Final shears and moments of the four columns ``Z`` and of ``dZ``,
        shape (K, 4, 4) complex each (rows in internal order).
    log_scale : numpy.ndarray
        Accumulated log of the normalisation factors, shape (K,) complex.
    log_derivative_shift : numpy.ndarray
        The part of ``Delta'/Delta`` taken out of ``dZ`` at the
        normalisations, shape (K,) complex: ``Delta'/Delta =
        trace(boundary^-1 dboundary) + log_derivative_shift``.
    """
    boundary, dboundary, log_scale, shift, _, _, _ = _run(
        fields, turns, coefficients_re, coefficients_im, s, group, stride, growth_limit, derivative=True, record=False
    )
    return boundary, dboundary, log_scale, shift


def circular_mode_shapes(
    fields: np.ndarray,
    turns: np.ndarray,
    coefficients_re: np.ndarray,
    coefficients_im: np.ndarray,
    s: np.ndarray,
    group: np.ndarray,
    stride: int,
    growth_limit: float,
    dofs: int,
) -> np.ndarray:
    """Displacements and slopes at every station of the free vibrations at roots.

    Parameters are those of :func:`propagate_with_derivative`, with ``s``
    the roots and ``dofs`` the number of end unknowns that take part (4, or
    2 for a lone station without rotary inertia, whose slopes drop out).

    Returns
    -------
    numpy.ndarray
        Shape (K, N, 4) complex, internal circular components
        ``(u+, u-, w+, w-)`` in scaled units, each mode at an arbitrary scale,
        at station n in the principal axes of field n-1 (of field 0 at
        station 0): the caller turns them back.
    """
    boundary, _, _, _, before, factors, normalised = _run(
        fields, turns, coefficients_re, coefficients_im, s, group, stride, growth_limit, derivative=False, record=True
    )
    total = s.shape[0]
    _, _, vh = np.linalg.svd(boundary[:, 0:dofs, 0:dofs])
    null = np.zeros((total, 4), dtype=complex)
    null[:, 0:dofs] = vh[:, -1, :].conj()  # null vectors (free slopes of a lone station set to zero)
    shapes = np.empty((total, coefficients_re.shape[1], 4), dtype=complex)
    if total:
        _back_substitute(before, factors, normalised, null, shapes)
    return shapes
