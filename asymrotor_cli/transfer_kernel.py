"""Compiled inner loop of the transfer chain (numba), for real field matrices.

:meth:`asymrotor_cli.transfer.TransferSystem.evaluate` spends nearly all its
time carrying the state ``[Z | dZ]`` (8 rows, 8 columns, K trial values)
through the stations and fields.  In numpy that is five array operations per
station, each a pass over the whole state; with the few dozen trial values a
root search evaluates at a time, the per-call overhead and the memory traffic
dominate.  This module does the same arithmetic in one compiled pass per
station: the station's gains and the field's product are applied to each
column while it is in registers, exploiting the fixed pattern of nonzeros of a
field matrix in the internal circular components (``FIELD_PATTERN``: 28 of 64
entries).

It is used only when every field matrix is real in circular components (no
section with principal axes turned against the rotor-fixed axes) and fits the
pattern; otherwise, and when numba is missing or ``ASYMROTOR_KERNEL=numpy`` is
set, the numpy implementation in :mod:`asymrotor_cli.transfer` runs.  The two
agree to rounding (``tests/test_transfer_kernel.py``).

The compiled code is cached on disk (numba ``cache=True``): the first call
after installation compiles for a few seconds, later processes load it in a
fraction of a second.

Numerics are those of the numpy path (see :mod:`asymrotor_cli.transfer`):
modified Gram-Schmidt applied twice re-orthonormalises the four columns ``Z``
every ``stride`` stations, ``dZ`` is right-multiplied by the inverse of the
same triangular factor, and the logs of its (real, positive) diagonal are
accumulated.
"""

from __future__ import annotations

import os

import numpy as np

__all__ = ["FIELD_PATTERN", "available", "circular_mode_shapes", "fits_pattern", "propagate_with_derivative"]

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

#: Trial values carried through the chain together by the compiled loop (the
#: two state buffers, 64 KiB, stay in the first- and second-level caches).
LANES = 16

_OUTSIDE_PATTERN = np.ones((8, 8), dtype=bool)
for _row, _column in FIELD_PATTERN:
    _OUTSIDE_PATTERN[_row, _column] = False

try:  # numba is a dependency; the numpy path remains the reference and the fallback
    if os.environ.get("ASYMROTOR_KERNEL", "").strip().lower() == "numpy":
        raise ImportError("ASYMROTOR_KERNEL=numpy")
    import numba

    _jit = numba.njit(cache=True, fastmath={"contract"}, error_model="numpy")
    _AVAILABLE = True
except ImportError:  # pragma: no cover - exercised with ASYMROTOR_KERNEL=numpy
    _AVAILABLE = False

    def _jit(function):
        return function


def available() -> bool:
    """Whether the compiled kernel is in use (numba importable and not disabled)."""
    return _AVAILABLE


def fits_pattern(fields_internal: np.ndarray) -> bool:
    """Whether real internal field matrices, shape (M, 8, 8), fit ``FIELD_PATTERN``."""
    return not np.any(fields_internal[:, _OUTSIDE_PATTERN])


@_jit
def _gains(coefficients_re, coefficients_im, station, s_re, s_im, group, g_re, g_im, dg_re, dg_im):
    """Row gains ``c0 + c1 S + c2 S^2`` of one station and their S-derivatives, (4, LANES)."""
    for row in range(4):
        for k in range(LANES):
            p = group[k]
            c1_re = coefficients_re[1, station, row, p]
            c1_im = coefficients_im[1, station, row, p]
            c2_re = coefficients_re[2, station, row, p]
            c2_im = coefficients_im[2, station, row, p]
            c2s_re = c2_re * s_re[k] - c2_im * s_im[k]
            c2s_im = c2_re * s_im[k] + c2_im * s_re[k]
            t_re = c2s_re + c1_re
            t_im = c2s_im + c1_im
            g_re[row, k] = t_re * s_re[k] - t_im * s_im[k] + coefficients_re[0, station, row, p]
            g_im[row, k] = t_re * s_im[k] + t_im * s_re[k] + coefficients_im[0, station, row, p]
            dg_re[row, k] = 2.0 * c2s_re + c1_re
            dg_im[row, k] = 2.0 * c2s_im + c1_im


@_jit
def _station_and_field(fields, station, last, columns, x_re, x_im, y_re, y_im, g_re, g_im, dg_re, dg_im, growth):
    """Station ``station`` on the state x; then field ``station`` from x into y.

    At the last station (no field follows) the result stays in x.  Columns
    4-7 (``dZ``, when ``columns`` is 8) also receive ``dgain * Z`` from
    columns 0-3 of x, which the field writes only to y, so they are read
    unchanged.  ``growth[k]`` receives the largest squared norm of the four
    columns ``Z`` after the field.
    """
    for k in range(LANES):
        growth[k] = 0.0
    with_field = station < last
    f00 = f02 = f04 = f05 = f06 = f07 = 0.0
    f11 = f13 = f14 = f15 = f16 = f17 = 0.0
    f22 = f24 = f25 = f26 = f27 = 0.0
    f33 = f34 = f35 = f36 = f37 = 0.0
    f44 = f55 = f64 = f66 = f75 = f77 = 0.0
    if with_field:
        f = fields[station]
        f00, f02, f04, f05, f06, f07 = f[0, 0], f[0, 2], f[0, 4], f[0, 5], f[0, 6], f[0, 7]
        f11, f13, f14, f15, f16, f17 = f[1, 1], f[1, 3], f[1, 4], f[1, 5], f[1, 6], f[1, 7]
        f22, f24, f25, f26, f27 = f[2, 2], f[2, 4], f[2, 5], f[2, 6], f[2, 7]
        f33, f34, f35, f36, f37 = f[3, 3], f[3, 4], f[3, 5], f[3, 6], f[3, 7]
        f44, f55, f64, f66, f75, f77 = f[4, 4], f[5, 5], f[6, 4], f[6, 6], f[7, 5], f[7, 7]
    for column in range(columns):
        derivative_column = column >= 4
        for k in range(LANES):
            # station: (V, M) += gain (u, w)
            u0r, u0i = x_re[0, column, k], x_im[0, column, k]
            u1r, u1i = x_re[1, column, k], x_im[1, column, k]
            w0r, w0i = x_re[2, column, k], x_im[2, column, k]
            w1r, w1i = x_re[3, column, k], x_im[3, column, k]
            v0r = x_re[4, column, k] + g_re[0, k] * u0r - g_im[0, k] * u0i
            v0i = x_im[4, column, k] + g_re[0, k] * u0i + g_im[0, k] * u0r
            v1r = x_re[5, column, k] + g_re[1, k] * u1r - g_im[1, k] * u1i
            v1i = x_im[5, column, k] + g_re[1, k] * u1i + g_im[1, k] * u1r
            m0r = x_re[6, column, k] + g_re[2, k] * w0r - g_im[2, k] * w0i
            m0i = x_im[6, column, k] + g_re[2, k] * w0i + g_im[2, k] * w0r
            m1r = x_re[7, column, k] + g_re[3, k] * w1r - g_im[3, k] * w1i
            m1i = x_im[7, column, k] + g_re[3, k] * w1i + g_im[3, k] * w1r
            if derivative_column:
                # dZ also gets dgain (u, w) of the matching column of Z
                z = column - 4
                zr, zi = x_re[0, z, k], x_im[0, z, k]
                v0r += dg_re[0, k] * zr - dg_im[0, k] * zi
                v0i += dg_re[0, k] * zi + dg_im[0, k] * zr
                zr, zi = x_re[1, z, k], x_im[1, z, k]
                v1r += dg_re[1, k] * zr - dg_im[1, k] * zi
                v1i += dg_re[1, k] * zi + dg_im[1, k] * zr
                zr, zi = x_re[2, z, k], x_im[2, z, k]
                m0r += dg_re[2, k] * zr - dg_im[2, k] * zi
                m0i += dg_re[2, k] * zi + dg_im[2, k] * zr
                zr, zi = x_re[3, z, k], x_im[3, z, k]
                m1r += dg_re[3, k] * zr - dg_im[3, k] * zi
                m1i += dg_re[3, k] * zi + dg_im[3, k] * zr
            if with_field:
                y_re[0, column, k] = f00 * u0r + f02 * w0r + f04 * v0r + f05 * v1r + f06 * m0r + f07 * m1r
                y_im[0, column, k] = f00 * u0i + f02 * w0i + f04 * v0i + f05 * v1i + f06 * m0i + f07 * m1i
                y_re[1, column, k] = f11 * u1r + f13 * w1r + f14 * v0r + f15 * v1r + f16 * m0r + f17 * m1r
                y_im[1, column, k] = f11 * u1i + f13 * w1i + f14 * v0i + f15 * v1i + f16 * m0i + f17 * m1i
                y_re[2, column, k] = f22 * w0r + f24 * v0r + f25 * v1r + f26 * m0r + f27 * m1r
                y_im[2, column, k] = f22 * w0i + f24 * v0i + f25 * v1i + f26 * m0i + f27 * m1i
                y_re[3, column, k] = f33 * w1r + f34 * v0r + f35 * v1r + f36 * m0r + f37 * m1r
                y_im[3, column, k] = f33 * w1i + f34 * v0i + f35 * v1i + f36 * m0i + f37 * m1i
                y_re[4, column, k] = f44 * v0r
                y_im[4, column, k] = f44 * v0i
                y_re[5, column, k] = f55 * v1r
                y_im[5, column, k] = f55 * v1i
                y_re[6, column, k] = f64 * v0r + f66 * m0r
                y_im[6, column, k] = f64 * v0i + f66 * m0i
                y_re[7, column, k] = f75 * v1r + f77 * m1r
                y_im[7, column, k] = f75 * v1i + f77 * m1i
                if not derivative_column:
                    norm = 0.0
                    for row in range(8):
                        norm += y_re[row, column, k] * y_re[row, column, k] + y_im[row, column, k] * y_im[row, column, k]
                    growth[k] = max(growth[k], norm)
            else:
                x_re[4, column, k], x_im[4, column, k] = v0r, v0i
                x_re[5, column, k], x_im[5, column, k] = v1r, v1i
                x_re[6, column, k], x_im[6, column, k] = m0r, m0i
                x_re[7, column, k], x_im[7, column, k] = m1r, m1i


@_jit
def _orthonormalise(columns, x_re, x_im, r_re, r_im, log_scale, shift_re, shift_im):
    """Normalise the state; see :func:`asymrotor_cli.transfer._orthonormalise`.

    ``Z -> Q`` (modified Gram-Schmidt twice) and ``log_scale += log det R``;
    when ``columns`` is 8 also ``dZ -> W = dZ R^-1``, then ``W -> W - Q X``
    with ``X = Q^H W`` (twice), adding ``trace X`` to ``shift``.
    """
    for j in range(4):
        for i in range(4):
            for k in range(LANES):
                r_re[i, j, k] = 0.0
                r_im[i, j, k] = 0.0
        for _ in range(2 if j else 0):
            for q in range(j):
                for k in range(LANES):
                    c_re = 0.0
                    c_im = 0.0
                    for a in range(8):  # c = <q, v>
                        c_re += x_re[a, q, k] * x_re[a, j, k] + x_im[a, q, k] * x_im[a, j, k]
                        c_im += x_re[a, q, k] * x_im[a, j, k] - x_im[a, q, k] * x_re[a, j, k]
                    for a in range(8):  # v -= c q
                        x_re[a, j, k] -= c_re * x_re[a, q, k] - c_im * x_im[a, q, k]
                        x_im[a, j, k] -= c_re * x_im[a, q, k] + c_im * x_re[a, q, k]
                    r_re[q, j, k] += c_re
                    r_im[q, j, k] += c_im
        for k in range(LANES):
            norm = 0.0
            for a in range(8):
                norm += x_re[a, j, k] * x_re[a, j, k] + x_im[a, j, k] * x_im[a, j, k]
            norm = np.sqrt(norm)
            r_re[j, j, k] = norm
            inverse = 1.0 / norm
            for a in range(8):
                x_re[a, j, k] *= inverse
                x_im[a, j, k] *= inverse
            log_scale[k] += np.log(norm)
    for j in range(columns - 4):  # W R = dZ, column by column
        for q in range(j):
            for a in range(8):
                for k in range(LANES):
                    c_re, c_im = r_re[q, j, k], r_im[q, j, k]
                    w_re, w_im = x_re[a, 4 + q, k], x_im[a, 4 + q, k]
                    x_re[a, 4 + j, k] -= w_re * c_re - w_im * c_im
                    x_im[a, 4 + j, k] -= w_re * c_im + w_im * c_re
        for a in range(8):
            for k in range(LANES):
                inverse = 1.0 / r_re[j, j, k]
                x_re[a, 4 + j, k] *= inverse
                x_im[a, 4 + j, k] *= inverse
    for j in range(columns - 4):  # W -= Q (Q^H W), trace to the shift
        for _ in range(2):
            for q in range(4):
                for k in range(LANES):
                    c_re = 0.0
                    c_im = 0.0
                    for a in range(8):
                        c_re += x_re[a, q, k] * x_re[a, 4 + j, k] + x_im[a, q, k] * x_im[a, 4 + j, k]
                        c_im += x_re[a, q, k] * x_im[a, 4 + j, k] - x_im[a, q, k] * x_re[a, 4 + j, k]
                    for a in range(8):
                        x_re[a, 4 + j, k] -= c_re * x_re[a, q, k] - c_im * x_im[a, q, k]
                        x_im[a, 4 + j, k] -= c_re * x_im[a, q, k] + c_im * x_re[a, q, k]
                    if q == j:
                        shift_re[k] += c_re
                        shift_im[k] += c_im


@_jit
def _propagate(
    fields, coefficients_re, coefficients_im, s, group, stride, growth_limit, columns, record,
    boundary, dboundary, log_scale, log_derivative_shift, before, factors, normalised,
):  # fmt: skip
    """The chain for all trial values, ``LANES`` at a time (see the public wrappers)."""
    station_count = coefficients_re.shape[1]
    last = station_count - 1
    limit = growth_limit * growth_limit
    a_re = np.zeros((8, 8, LANES))
    a_im = np.zeros((8, 8, LANES))
    b_re = np.zeros((8, 8, LANES))
    b_im = np.zeros((8, 8, LANES))
    g_re = np.empty((4, LANES))
    g_im = np.empty((4, LANES))
    dg_re = np.empty((4, LANES))
    dg_im = np.empty((4, LANES))
    r_re = np.empty((4, 4, LANES))
    r_im = np.empty((4, 4, LANES))
    growth = np.zeros(LANES)
    lane_log = np.zeros(LANES)
    shift_re = np.zeros(LANES)
    shift_im = np.zeros(LANES)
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
            shift_re[k] = 0.0
            shift_im[k] = 0.0
        a_re[:] = 0.0
        a_im[:] = 0.0
        for j in range(4):  # unit displacements and slopes, M = V = 0
            for k in range(LANES):
                a_re[j, j, k] = 1.0
        in_a = True
        since = 0
        for station in range(station_count):
            x_re, x_im = (a_re, a_im) if in_a else (b_re, b_im)
            y_re, y_im = (b_re, b_im) if in_a else (a_re, a_im)
            if record:  # displacements and slopes of Z before the station
                for i in range(4):
                    for j in range(4):
                        for k in range(used):
                            before[station, i, j, first + k] = complex(x_re[i, j, k], x_im[i, j, k])
            _gains(coefficients_re, coefficients_im, station, s_re, s_im, lane_group, g_re, g_im, dg_re, dg_im)
            _station_and_field(
                fields, station, last, columns, x_re, x_im, y_re, y_im, g_re, g_im, dg_re, dg_im, growth
            )
            if station < last:
                in_a = not in_a
                since += 1
                if since == stride or np.max(growth) > limit:
                    _orthonormalise(columns, y_re, y_im, r_re, r_im, lane_log, shift_re, shift_im)
                    since = 0
                    if record:
                        for k in range(used):
                            normalised[station, first + k] = True
                        for i in range(4):
                            for j in range(4):
                                for k in range(used):
                                    factors[station, i, j, first + k] = complex(r_re[i, j, k], r_im[i, j, k])
        x_re, x_im = (a_re, a_im) if in_a else (b_re, b_im)
        for k in range(used):
            for i in range(4):
                for j in range(4):
                    boundary[first + k, i, j] = complex(x_re[4 + i, j, k], x_im[4 + i, j, k])
                    if columns == 8:
                        dboundary[first + k, i, j] = complex(x_re[4 + i, 4 + j, k], x_im[4 + i, 4 + j, k])
            log_scale[first + k] = lane_log[k]
            log_derivative_shift[first + k] = complex(shift_re[k], shift_im[k])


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


def _run(fields, coefficients_re, coefficients_im, s, group, stride, growth_limit, derivative, record):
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
        Real scaled field matrices in internal components, shape (N-1, 8, 8),
        fitting ``FIELD_PATTERN`` (see :func:`fits_pattern`).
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
        fields, coefficients_re, coefficients_im, s, group, stride, growth_limit, derivative=True, record=False
    )
    return boundary, dboundary, log_scale, shift


def circular_mode_shapes(
    fields: np.ndarray,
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
        ``(u+, u-, w+, w-)`` in scaled units, each mode at an arbitrary scale.
    """
    boundary, _, _, _, before, factors, normalised = _run(
        fields, coefficients_re, coefficients_im, s, group, stride, growth_limit, derivative=False, record=True
    )
    total = s.shape[0]
    _, _, vh = np.linalg.svd(boundary[:, 0:dofs, 0:dofs])
    null = np.zeros((total, 4), dtype=complex)
    null[:, 0:dofs] = vh[:, -1, :].conj()  # null vectors (free slopes of a lone station set to zero)
    shapes = np.empty((total, coefficients_re.shape[1], 4), dtype=complex)
    if total:
        _back_substitute(before, factors, normalised, null, shapes)
    return shapes
