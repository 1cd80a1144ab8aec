"""Compiled inner loop of Hill's harmonic transfer chain (numba).

:meth:`asymrotor_cli.solvers.hill_chain.HillSystem.evaluate` carries, for
every trial value ``S``, the state ``Z`` (8 rows, H = 2N+1 harmonics, M = 4H
columns) and ``dZ/dS`` through the stations and fields: at N = 2 that is 200
complex columns of 8 rows per trial value, and nearly all the time goes into
the fields.  In numpy each station and field is a handful of passes over the
state of a whole chunk of trial values, most of it through memory; this
module does the same arithmetic compiled, one trial value at a time, with
the state of that trial value (2 x 8 x 2HM doubles: 51 KiB with both
buffers at N = 2) in the first-level cache.

Unlike :mod:`asymrotor_cli.solvers.transfer_kernel`, whose 8 columns are too
few, the loops that LLVM vectorises here run over the columns of all
harmonics: a field acts alike on every harmonic and every column, so each of
its rows is one loop over ``2 H M`` contiguous values, with only the 28
entries of ``FIELD_PATTERN``; and no lanes are wasted on a partly filled last
block of trial values.  The state is held as real and imaginary parts
stacked, ``(2, 8, H * 2M)``, the column index running over (harmonic,
column of ``[Z | dZ]``).

Per station, as in the numpy chain (:mod:`asymrotor_cli.solvers.hill_chain`):

* the isotropic dynamic stiffness of harmonic ``h`` at ``S_h = S + 2 i n_h
  Omega`` (and its S-derivative) on that harmonic's block;
* at a station with an anisotropic support the harmonic coupling: the ``V+``
  row of harmonic h gets ``-(a0 + a1 S_h) u-`` of harmonic h+1, the ``V-`` row
  ``-(b0 + b1 S_h) u+`` of harmonic h-1, with their derivatives;
* then the turn to the next field's principal axes (a diagonal phase), the
  real field on every harmonic block, and a normalisation (:func:`_orthonormalise`)
  when a column of ``Z`` has grown past the growth limit or after the stride.

The normalisation is Gram-Schmidt applied twice (classical, its projections
vectorised over the columns) to the M columns of length 8H, ``dZ -> dZ
R^-1`` and its part ``Q (Q^H dZ)`` taken out with its trace added to the
log-derivative shift, as in the numpy chain (which uses Householder QR and
decides for a chunk of trial values at once where this module decides for
each trial value: the two agree to rounding, ``tests/test_hill_kernel.py``).

Availability is that of :mod:`asymrotor_cli.solvers.transfer_kernel` (numba
importable, ``ASYMROTOR_KERNEL=numpy`` not set); the compiled code is cached
on disk (numba ``cache=True``).
"""

from __future__ import annotations

import numpy as np

from asymrotor_cli.solvers.transfer_kernel import available, unavailable_reason

__all__ = ["available", "propagate_with_derivative", "unavailable_reason"]

if available():
    import numba

    _jit = numba.njit(cache=True, fastmath={"contract"}, error_model="numpy")
    #: the normalisation's sums over columns vectorise only when they may be reassociated
    _jit_sums = numba.njit(cache=True, fastmath={"contract", "reassoc"}, error_model="numpy")
else:  # pragma: no cover - exercised with ASYMROTOR_KERNEL=numpy

    def _jit(function):
        return function

    _jit_sums = _jit


@_jit
def _gains(coefficients, couplings, station, group, s, omega, orders, gains, links):
    """Station gains of every harmonic at ``S_h``, and the couplings, for one trial value.

    ``gains`` (2, H, 4) complex: the row gains ``c0 + c1 S_h + c2 S_h^2`` and
    their S-derivatives; ``links`` (4, H) complex: ``a(S_h)``, ``a1``,
    ``b(S_h)``, ``b1``.
    """
    for h in range(orders.shape[0]):
        x = s + 2j * orders[h] * omega
        for row in range(4):
            c0 = coefficients[0, station, row, group]
            c1 = coefficients[1, station, row, group]
            c2 = coefficients[2, station, row, group]
            gains[0, h, row] = c0 + x * (c1 + x * c2)
            gains[1, h, row] = c1 + 2.0 * x * c2
        a1 = couplings[group, station, 0, 1]
        b1 = couplings[group, station, 1, 1]
        links[0, h] = couplings[group, station, 0, 0] + a1 * x
        links[1, h] = a1
        links[2, h] = couplings[group, station, 1, 0] + b1 * x
        links[3, h] = b1


@_jit
def _station(x, gains, harmonics, columns):
    """Isotropic station on the state x in place: (V, M) += gain (u, w); dZ also += dgain Z."""
    width = 2 * columns
    for h in range(harmonics):
        z0 = h * width
        d0 = z0 + columns
        for row in range(4):
            g_re, g_im = gains[0, h, row].real, gains[0, h, row].imag
            e_re, e_im = gains[1, h, row].real, gains[1, h, row].imag
            for c in range(z0, z0 + columns):
                ur, ui = x[0, row, c], x[1, row, c]
                x[0, 4 + row, c] += g_re * ur - g_im * ui
                x[1, 4 + row, c] += g_re * ui + g_im * ur
            for c in range(columns):
                ur, ui = x[0, row, d0 + c], x[1, row, d0 + c]
                zr, zi = x[0, row, z0 + c], x[1, row, z0 + c]
                x[0, 4 + row, d0 + c] += g_re * ur - g_im * ui + e_re * zr - e_im * zi
                x[1, 4 + row, d0 + c] += g_re * ui + g_im * ur + e_re * zi + e_im * zr


@_jit
def _couple_rows(x, target, source, target_block, source_block, gain, dgain, columns):
    """Row ``target`` of one harmonic block -= gain row ``source`` of another; dZ with the derivative."""
    g_re, g_im = gain.real, gain.imag
    e_re, e_im = dgain.real, dgain.imag
    for c in range(columns):
        ur, ui = x[0, source, source_block + c], x[1, source, source_block + c]
        x[0, target, target_block + c] -= g_re * ur - g_im * ui
        x[1, target, target_block + c] -= g_re * ui + g_im * ur
    for c in range(columns):
        zr, zi = x[0, source, source_block + c], x[1, source, source_block + c]
        ur, ui = x[0, source, source_block + columns + c], x[1, source, source_block + columns + c]
        x[0, target, target_block + columns + c] -= g_re * ur - g_im * ui + e_re * zr - e_im * zi
        x[1, target, target_block + columns + c] -= g_re * ui + g_im * ur + e_re * zi + e_im * zr


@_jit
def _couple(x, links, harmonics, columns):
    """Harmonic coupling of an anisotropic support, in place.

    ``V+`` of harmonic h -= ``a(S_h) u-`` of harmonic h+1; ``V-`` of harmonic
    h -= ``b(S_h) u+`` of harmonic h-1 (rows 4, 1, 5, 0 in internal order).
    """
    width = 2 * columns
    for h in range(harmonics - 1):
        _couple_rows(x, 4, 1, h * width, (h + 1) * width, links[0, h], links[1, h], columns)
    for h in range(1, harmonics):
        _couple_rows(x, 5, 0, h * width, (h - 1) * width, links[2, h], links[3, h], columns)


@_jit
def _turn(x, cosine, sine):
    """Multiply the ``+`` rows (0, 2, 4, 6) by ``exp(-i t)`` and the ``-`` rows by ``exp(i t)``, in place."""
    for row in range(8):
        s = -sine if row % 2 == 0 else sine
        for c in range(x.shape[2]):
            re, im = x[0, row, c], x[1, row, c]
            x[0, row, c] = cosine * re - s * im
            x[1, row, c] = cosine * im + s * re


@_jit
def _field(f, x, y):
    """The real field f (8, 8), ``FIELD_PATTERN`` entries only, from x into y on every column.

    Displacements (rows 0, 1) from themselves, their slopes and all shears
    and moments; slopes (2, 3) from themselves and all shears and moments;
    shears (4, 5) from themselves; moments (6, 7) from themselves and their shear.
    """
    n = x.shape[2]  # a run-time trip count: LLVM vectorises the loops over it
    for part in range(2):  # real and imaginary parts: the field is real
        for row in range(2):
            a, b = f[row, row], f[row, 2 + row]
            c4, c5, c6, c7 = f[row, 4], f[row, 5], f[row, 6], f[row, 7]
            for c in range(n):
                y[part, row, c] = (
                    a * x[part, row, c] + b * x[part, 2 + row, c]
                    + c4 * x[part, 4, c] + c5 * x[part, 5, c] + c6 * x[part, 6, c] + c7 * x[part, 7, c]
                )  # fmt: skip
        for row in range(2, 4):
            a = f[row, row]
            c4, c5, c6, c7 = f[row, 4], f[row, 5], f[row, 6], f[row, 7]
            for c in range(n):
                y[part, row, c] = (
                    a * x[part, row, c]
                    + c4 * x[part, 4, c] + c5 * x[part, 5, c] + c6 * x[part, 6, c] + c7 * x[part, 7, c]
                )  # fmt: skip
        for row in range(4, 6):
            a = f[row, row]
            for c in range(n):
                y[part, row, c] = a * x[part, row, c]
        for row in range(6, 8):
            a, b = f[row, row], f[row, row - 2]
            for c in range(n):
                y[part, row, c] = a * x[part, row, c] + b * x[part, row - 2, c]


@_jit
def _growth(x, harmonics, columns, norm):
    """Largest squared norm of the columns of ``Z`` (``norm``: scratch, one value per column)."""
    width = 2 * columns
    for c in range(columns):
        norm[c] = 0.0
    for part in range(2):
        for row in range(8):
            for h in range(harmonics):
                z0 = h * width
                for c in range(columns):
                    v = x[part, row, z0 + c]
                    norm[c] += v * v
    largest = 0.0
    for c in range(columns):
        largest = max(largest, norm[c])
    return largest


@_jit_sums
def _orthonormalise(x, harmonics, columns, r, t, p):
    """Normalise the state in place; return ``(log det R, trace X)``.

    ``Z -> Q`` (classical Gram-Schmidt twice, column by column), ``dZ -> W =
    dZ R^-1``, then ``W -> W - Q X`` with ``X = Q^H W``.  Scratch: ``r`` (2,
    M, M), R transposed (``r[:, j, q] = R[q, j]``); ``t`` (2, M); ``p`` (2, M, M),
    X.  A column's entries are rows ``(row, harmonic)`` of the state.
    """
    width = 2 * columns
    log_det = 0.0
    r[:] = 0.0
    for j in range(columns):
        for _ in range(2 if j else 0):
            t[:, 0:j] = 0.0
            for row in range(8):  # t = Q^H v over the previous columns, vectorised over them
                for h in range(harmonics):
                    z0 = h * width
                    vr, vi = x[0, row, z0 + j], x[1, row, z0 + j]
                    for q in range(j):
                        qr, qi = x[0, row, z0 + q], x[1, row, z0 + q]
                        t[0, q] += qr * vr + qi * vi
                        t[1, q] += qr * vi - qi * vr
            for row in range(8):  # v -= Q t
                for h in range(harmonics):
                    z0 = h * width
                    acc_re = 0.0
                    acc_im = 0.0
                    for q in range(j):
                        qr, qi = x[0, row, z0 + q], x[1, row, z0 + q]
                        acc_re += qr * t[0, q] - qi * t[1, q]
                        acc_im += qr * t[1, q] + qi * t[0, q]
                    x[0, row, z0 + j] -= acc_re
                    x[1, row, z0 + j] -= acc_im
            for q in range(j):
                r[0, j, q] += t[0, q]
                r[1, j, q] += t[1, q]
        norm = 0.0
        for part in range(2):
            for row in range(8):
                for h in range(harmonics):
                    v = x[part, row, h * width + j]
                    norm += v * v
        norm = np.sqrt(norm)
        r[0, j, j] = norm
        inverse = 1.0 / norm
        for part in range(2):
            for row in range(8):
                for h in range(harmonics):
                    x[part, row, h * width + j] *= inverse
        log_det += np.log(norm)
    for row in range(8):  # W R = dZ: a forward substitution along each row of the state
        for h in range(harmonics):
            d0 = h * width + columns
            for j in range(columns):
                acc_re = x[0, row, d0 + j]
                acc_im = x[1, row, d0 + j]
                for q in range(j):
                    wr, wi = x[0, row, d0 + q], x[1, row, d0 + q]
                    acc_re -= wr * r[0, j, q] - wi * r[1, j, q]
                    acc_im -= wr * r[1, j, q] + wi * r[0, j, q]
                inverse = 1.0 / r[0, j, j]
                x[0, row, d0 + j] = acc_re * inverse
                x[1, row, d0 + j] = acc_im * inverse
    p[:] = 0.0
    for row in range(8):  # X = Q^H W, vectorised over the columns of W
        for h in range(harmonics):
            z0 = h * width
            d0 = z0 + columns
            for i in range(columns):
                qr, qi = x[0, row, z0 + i], x[1, row, z0 + i]
                for j in range(columns):
                    wr, wi = x[0, row, d0 + j], x[1, row, d0 + j]
                    p[0, i, j] += qr * wr + qi * wi
                    p[1, i, j] += qr * wi - qi * wr
    for row in range(8):  # W -= Q X
        for h in range(harmonics):
            z0 = h * width
            d0 = z0 + columns
            for i in range(columns):
                qr, qi = x[0, row, z0 + i], x[1, row, z0 + i]
                for j in range(columns):
                    x[0, row, d0 + j] -= qr * p[0, i, j] - qi * p[1, i, j]
                    x[1, row, d0 + j] -= qr * p[1, i, j] + qi * p[0, i, j]
    trace = 0j
    for i in range(columns):
        trace += complex(p[0, i, i], p[1, i, i])
    return log_det, trace


@_jit
def _propagate(
    fields, turns, coefficients, couplings, coupled, orders, speeds, s, group, dofs, stride, growth_limit,
    boundary, dboundary, log_scale, log_derivative_shift,
):  # fmt: skip
    """The harmonic chain for every trial value, one at a time (see :func:`propagate_with_derivative`)."""
    station_count = coefficients.shape[1]
    last = station_count - 1
    harmonics = orders.shape[0]
    columns = dofs * harmonics
    width = 2 * columns
    limit = growth_limit * growth_limit
    a = np.zeros((2, 8, harmonics * width))
    b = np.zeros((2, 8, harmonics * width))
    gains = np.empty((2, harmonics, 4), dtype=np.complex128)
    links = np.empty((4, harmonics), dtype=np.complex128)
    norm = np.empty(columns)
    r = np.empty((2, columns, columns))
    t = np.empty((2, columns))
    p = np.empty((2, columns, columns))
    for k in range(s.shape[0]):
        p_index = group[k]
        omega = speeds[p_index]
        a[:] = 0.0
        for h in range(harmonics):  # unit displacements (and slopes) of every harmonic, M = V = 0
            for row in range(dofs):
                a[0, row, h * width + h * dofs + row] = 1.0
        in_a = True
        since = 0
        lg = 0.0
        shift = 0j
        for station in range(station_count):
            x = a if in_a else b
            y = b if in_a else a
            _gains(coefficients, couplings, station, p_index, s[k], omega, orders, gains, links)
            _station(x, gains, harmonics, columns)
            if coupled[station] and harmonics > 1:
                _couple(x, links, harmonics, columns)
            if station == last:
                break
            if turns[station, 2] != 0.0:
                _turn(x, turns[station, 0], turns[station, 1])
            _field(fields[station], x, y)
            in_a = not in_a
            since += 1
            if since == stride or _growth(y, harmonics, columns, norm) > limit:
                step, trace = _orthonormalise(y, harmonics, columns, r, t, p)
                lg += step
                shift += trace
                since = 0
        x = a if in_a else b
        for h in range(harmonics):
            for row in range(dofs):
                for m in range(columns):
                    c = h * width + m
                    boundary[k, h * dofs + row, m] = complex(x[0, 4 + row, c], x[1, 4 + row, c])
                    dboundary[k, h * dofs + row, m] = complex(x[0, 4 + row, c + columns], x[1, 4 + row, c + columns])
        log_scale[k] = lg
        log_derivative_shift[k] = shift


def propagate_with_derivative(
    fields: np.ndarray,
    turns: np.ndarray,
    coefficients: np.ndarray,
    couplings: np.ndarray,
    coupled: np.ndarray,
    orders: np.ndarray,
    speeds: np.ndarray,
    s: np.ndarray,
    group: np.ndarray,
    dofs: int,
    stride: int,
    growth_limit: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Carry ``[Z | dZ]`` of every harmonic from the free left end to the free right end.

    Parameters
    ----------
    fields : numpy.ndarray
        Real scaled field matrices in internal components, each in its own
        principal axes, shape (N-1, 8, 8), fitting
        :data:`~asymrotor_cli.solvers.transfer_kernel.FIELD_PATTERN` (entries
        outside it are not read).
    turns : numpy.ndarray
        Shape (N-1, 3): cosine and sine of the angle from field n-1's
        principal axes to field n's, and 1.0 where that angle is nonzero [-].
    coefficients : numpy.ndarray
        Complex circular row gains (V+, V-, M+, M-) as coefficients of S^0,
        S^1, S^2, shape (3, N, 4, P) (scaled).
    couplings : numpy.ndarray
        Complex harmonic couplings in each station's frame, shape (P, N, 2, 2):
        ``[..., 0, :]`` the coefficients (of S^0, S^1) of ``a``, ``[..., 1, :]``
        those of ``b`` (scaled; see
        :func:`~asymrotor_cli.solvers.hill_chain.coupling_polynomials`).
    coupled : numpy.ndarray
        Boolean, shape (N,): stations whose couplings are applied.
    orders : numpy.ndarray
        Harmonic orders n = -N..N, shape (H,).
    speeds : numpy.ndarray
        Running speeds Omega [rad/s], shape (P,).
    s : numpy.ndarray
        Trial exponents [1/s], complex, shape (K,).
    group : numpy.ndarray
        Speed index (into P) of each trial value, integer, shape (K,).
    dofs : int
        End unknowns per harmonic (4, or 2 for a lone station whose slopes drop out).
    stride : int
        Re-orthonormalise after at most this many stations ...
    growth_limit : float
        ... and as soon as a column of ``Z`` has grown past this norm (dimensionless).

    Returns
    -------
    boundary, dboundary : numpy.ndarray
        Rows ``4 .. 4 + dofs`` of every harmonic of ``Z`` and of ``dZ``, shape
        (K, dofs H, dofs H) complex each, row index ``harmonic * dofs + row``.
    log_scale : numpy.ndarray
        Accumulated log of the normalisation factors, shape (K,) complex.
    log_derivative_shift : numpy.ndarray
        The part of ``Delta'/Delta`` taken out of ``dZ`` at the normalisations,
        shape (K,) complex: ``Delta'/Delta = trace(boundary^-1 dboundary) + shift``.
    """
    total = s.shape[0]
    size = dofs * orders.shape[0]
    boundary = np.empty((total, size, size), dtype=complex)
    dboundary = np.empty((total, size, size), dtype=complex)
    log_scale = np.zeros(total, dtype=complex)
    shift = np.zeros(total, dtype=complex)
    if total:
        _propagate(
            np.ascontiguousarray(fields, dtype=float),
            np.ascontiguousarray(turns, dtype=float),
            np.ascontiguousarray(coefficients, dtype=complex),
            np.ascontiguousarray(couplings, dtype=complex),
            np.ascontiguousarray(coupled, dtype=np.bool_),
            np.ascontiguousarray(orders, dtype=float),
            np.ascontiguousarray(speeds, dtype=float),
            np.ascontiguousarray(s, dtype=complex),
            np.ascontiguousarray(group, dtype=np.int64),
            int(dofs),
            int(stride),
            float(growth_limit),
            boundary,
            dboundary,
            log_scale,
            shift,
        )
    return boundary, dboundary, log_scale, shift
