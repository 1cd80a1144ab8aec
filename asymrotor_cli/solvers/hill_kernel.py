"""Compiled inner loop of Hill's harmonic transfer chain (numba).

:meth:`asymrotor_cli.solvers.hill_chain.HillSystem.evaluate` carries, for
every trial value ``S``, the state ``Z`` (8 rows by H = 2N+1 harmonics, M =
4H columns) and ``dZ/dS`` through the stations and fields: at N = 2 that is
2M = 40 complex columns of 40 entries per trial value, 25 times the state of
the time-invariant chain.  In numpy every station and field is a handful of
passes over the state of a whole chunk of trial values, most of them
through memory; this module does the same arithmetic compiled, one trial
value at a time, its state (26 KiB at N = 2) in the first-level cache.

With that many columns per trial value the vectors run over the columns,
not over trial values as in :mod:`asymrotor_cli.solvers.transfer_kernel`
(which carries only 8): the state is a flat array of blocks of ``LANES``
columns of one harmonic, each block holding four planes (real and imaginary
parts of ``Z`` and of ``dZ``) of 8 rows of its columns, then their squared
norms.  A station and the field after it are one pass over the blocks
(:func:`_station_field`): per column the 32 values are loaded, turned to
the field's principal axes where they turn, given the station's gains and
passed through the field with only the 28 entries of ``FIELD_PATTERN``, and
stored back in place.  The columns of a block are an unrolled loop at
constant offsets from the block's start, which LLVM's SLP vectoriser turns
into vector code without run-time alias checks (loops over a run-time
count of such short runs were left scalar, or spent their time in the
checks and scalar remainders: measured).  ``LANES`` = 4, a 256-bit vector:
the 4 (2N+1) columns of a harmonic fill whole blocks, and on the AMD EPYC it
was measured on (which splits 512-bit vectors) 4 was 8 % faster than 8 with
its padding (24 of 20 columns at N = 2).  A lone station without slopes
(2 columns per harmonic) pads its harmonics' blocks with zero columns.

Per station, as in the numpy chain of :mod:`asymrotor_cli.solvers.hill_chain`:

* at a station with an anisotropic support, the harmonic coupling
  (:func:`_couple`): the ``V+`` row of harmonic h gets ``-(a0 + a1 S_h) u-``
  of harmonic h+1, the ``V-`` row ``-(b0 + b1 S_h) u+`` of harmonic h-1,
  ``dZ`` also the derivative ``-a1 u-``, ``-b1 u+``;
* the isotropic dynamic stiffness of each harmonic at ``S_h = S + 2 i n_h
  Omega`` and its S-derivative (:func:`_gains`);
* the turn to the next field's principal axes (a diagonal phase, which
  commutes with the isotropic station but not with the coupling), the real
  field, and a normalisation when a column of ``Z`` has grown past the
  growth limit or after the stride.

The normalisation (:func:`_orthonormalise`) copies the columns out of the
blocks, orthonormalises the M columns of ``Z`` (modified Gram-Schmidt,
applied twice to each column), takes ``dZ -> W = dZ R^-1`` and its part
``Q (Q^H W)`` out of ``W``, adding its trace to the log-derivative shift,
and accumulates ``log det R``: the numerics of the numpy chain, which uses
Householder QR and decides for a chunk of trial values at once where this
module decides for each trial value.  The two agree to rounding
(``tests/test_hill_kernel.py``).

Availability is that of :mod:`asymrotor_cli.solvers.transfer_kernel` (numba
importable, ``ASYMROTOR_KERNEL=numpy`` not set).  The compiled code is
cached on disk (numba ``cache=True``): the first call after installation
compiles for several seconds.
"""

from __future__ import annotations

import numpy as np

from asymrotor_cli.solvers.transfer_kernel import available, unavailable_reason

__all__ = ["BLOCK", "LANES", "NORM", "PLANE", "available", "propagate_with_derivative", "unavailable_reason"]

#: Columns per block of the state (one vector of 4 doubles): each harmonic's
#: M columns are padded with zero columns to a whole number of blocks.
LANES = 4
#: Doubles per plane of a block (Z real, Z imaginary, dZ real, dZ imaginary): 8 rows of LANES.
PLANE = 8 * LANES
#: Offset in a block of the squared norms of its columns of ``Z`` (one row of LANES after the planes).
NORM = 4 * PLANE
#: Doubles per block: four planes and the norms.
BLOCK = NORM + LANES

if available():
    from asymrotor_cli.solvers.kernel_cache import jit as _cached_jit

    _jit = _cached_jit(fastmath={"contract"}, error_model="numpy")
    #: the normalisation's sums over columns vectorise only when they may be reassociated
    _jit_sums = _cached_jit(fastmath={"contract", "reassoc"}, error_model="numpy")
    _inline = _cached_jit(fastmath={"contract"}, error_model="numpy", inline="always")
else:  # pragma: no cover - exercised with ASYMROTOR_KERNEL=numpy

    def _jit(function):
        return function

    _jit_sums = _inline = _jit


@_jit
def _gains(coefficients, couplings, station, group, s, omega, orders, gains, links):
    """Station gains of every harmonic at ``S_h``, and the couplings, for one trial value.

    ``gains`` (H, 16) real: by harmonic, the real parts of the row gains
    ``c0 + c1 S_h + c2 S_h^2`` (V+, V-, M+, M-), their imaginary parts, and
    the same of their S-derivatives; ``links`` (4, H) complex: ``a(S_h)``,
    ``a1``, ``b(S_h)``, ``b1``.
    """
    for h in range(orders.shape[0]):
        x = s + 2j * orders[h] * omega
        for row in range(4):
            c0 = coefficients[0, station, row, group]
            c1 = coefficients[1, station, row, group]
            c2 = coefficients[2, station, row, group]
            g = c0 + x * (c1 + x * c2)
            dg = c1 + 2.0 * x * c2
            gains[h, row] = g.real
            gains[h, 4 + row] = g.imag
            gains[h, 8 + row] = dg.real
            gains[h, 12 + row] = dg.imag
        a1 = couplings[group, station, 0, 1]
        b1 = couplings[group, station, 1, 1]
        links[0, h] = couplings[group, station, 0, 0] + a1 * x
        links[1, h] = a1
        links[2, h] = couplings[group, station, 1, 0] + b1 * x
        links[3, h] = b1


@_jit
def _couple_block(x, target, source, target_row, source_row, gain, dgain):
    """Row ``target_row`` of block ``target`` -= gain row ``source_row`` of block ``source`` (dZ: + dgain Z)."""
    g_re, g_im, e_re, e_im = gain.real, gain.imag, dgain.real, dgain.imag
    o = target * BLOCK + target_row * LANES
    i = source * BLOCK + source_row * LANES
    for l in range(LANES):
        zr, zi = x[i + l], x[i + PLANE + l]
        dr, di = x[i + 2 * PLANE + l], x[i + 3 * PLANE + l]
        x[o + l] -= g_re * zr - g_im * zi
        x[o + PLANE + l] -= g_re * zi + g_im * zr
        x[o + 2 * PLANE + l] -= g_re * dr - g_im * di + e_re * zr - e_im * zi
        x[o + 3 * PLANE + l] -= g_re * di + g_im * dr + e_re * zi + e_im * zr


@_jit
def _couple(x, links, harmonics, per_harmonic):
    """Harmonic coupling of an anisotropic support, in place.

    ``V+`` (row 4) of harmonic h -= ``a(S_h) u-`` (row 1) of harmonic h+1;
    ``V-`` (row 5) of harmonic h -= ``b(S_h) u+`` (row 0) of harmonic h-1;
    the derivative columns also get the gain's derivative times ``Z``.
    """
    for h in range(harmonics - 1):
        for block in range(per_harmonic):
            target, source = h * per_harmonic + block, (h + 1) * per_harmonic + block
            _couple_block(x, target, source, 4, 1, links[0, h], links[1, h])
    for h in range(1, harmonics):
        for block in range(per_harmonic):
            target, source = h * per_harmonic + block, (h - 1) * per_harmonic + block
            _couple_block(x, target, source, 5, 0, links[2, h], links[3, h])


@_inline
def _rotate(re, im, cosine, sine):
    """``(re + i im) (cosine + i sine)`` as its real and imaginary parts."""
    return cosine * re - sine * im, cosine * im + sine * re


@_inline
def _load(x, base):
    """Rows ``base + LANES row``, row 0..7."""
    return (
        x[base], x[base + LANES], x[base + 2 * LANES], x[base + 3 * LANES],
        x[base + 4 * LANES], x[base + 5 * LANES], x[base + 6 * LANES], x[base + 7 * LANES],
    )  # fmt: skip


@_inline
def _field_plane(x, base, fc, u0, u1, u2, u3, u4, u5, u6, u7):
    """Store the field (entries ``fc``, in ``FIELD_PATTERN`` order) times u at rows ``base + LANES row``."""
    x[base] = fc[0] * u0 + fc[1] * u2 + fc[2] * u4 + fc[3] * u5 + fc[4] * u6 + fc[5] * u7
    x[base + LANES] = fc[6] * u1 + fc[7] * u3 + fc[8] * u4 + fc[9] * u5 + fc[10] * u6 + fc[11] * u7
    x[base + 2 * LANES] = fc[12] * u2 + fc[13] * u4 + fc[14] * u5 + fc[15] * u6 + fc[16] * u7
    x[base + 3 * LANES] = fc[17] * u3 + fc[18] * u4 + fc[19] * u5 + fc[20] * u6 + fc[21] * u7
    x[base + 4 * LANES] = fc[22] * u4
    x[base + 5 * LANES] = fc[23] * u5
    x[base + 6 * LANES] = fc[24] * u4 + fc[25] * u6
    x[base + 7 * LANES] = fc[26] * u5 + fc[27] * u7


@_inline
def _squares(x, base):
    """Sum of the squares of rows ``base + LANES row``, row 0..7."""
    u0, u1, u2, u3, u4, u5, u6, u7 = _load(x, base)
    return u0 * u0 + u1 * u1 + u2 * u2 + u3 * u3 + u4 * u4 + u5 * u5 + u6 * u6 + u7 * u7


@_jit
def _station_field(x, f, gains, per_harmonic, turned, cosine, sine):
    """Turn, station and field f on every block of columns in place; the squared norms of the columns of ``Z``.

    Per column the 32 values of one column (Z and dZ, real and imaginary
    parts, 8 rows) are loaded, turned to the field's principal axes if
    ``turned`` (by the angle of cosine and sine; the turn commutes with the
    isotropic station), the station's gains (``gains``, see
    :func:`_gains`) added to the shears and moments, the field applied with
    only the entries of ``FIELD_PATTERN`` (displacements from themselves,
    their slopes and all shears and moments; slopes from themselves and all
    shears and moments; shears from themselves; moments from themselves and
    their shear), and the column stored back with its squared norm (of ``Z``,
    at ``NORM``).  The loop over a block's ``LANES`` columns is unrolled (a
    compile-time trip count) and vectorised by LLVM's SLP vectoriser: every
    offset within a block is a constant, so no run-time alias checks.
    """
    fc = (
        f[0, 0], f[0, 2], f[0, 4], f[0, 5], f[0, 6], f[0, 7],
        f[1, 1], f[1, 3], f[1, 4], f[1, 5], f[1, 6], f[1, 7],
        f[2, 2], f[2, 4], f[2, 5], f[2, 6], f[2, 7],
        f[3, 3], f[3, 4], f[3, 5], f[3, 6], f[3, 7],
        f[4, 4], f[5, 5], f[6, 4], f[6, 6], f[7, 5], f[7, 7],
    )  # fmt: skip
    for block in range(x.shape[0] // BLOCK):
        h = block // per_harmonic
        # gains of the harmonic: real (g) and imaginary (t) parts, of their derivatives (e, k)
        g0, g1, g2, g3 = gains[h, 0], gains[h, 1], gains[h, 2], gains[h, 3]
        t0, t1, t2, t3 = gains[h, 4], gains[h, 5], gains[h, 6], gains[h, 7]
        e0, e1, e2, e3 = gains[h, 8], gains[h, 9], gains[h, 10], gains[h, 11]
        k0, k1, k2, k3 = gains[h, 12], gains[h, 13], gains[h, 14], gains[h, 15]
        o = block * BLOCK
        for l in range(LANES):
            zr = o + l
            zi = zr + PLANE
            dr = zi + PLANE
            di = dr + PLANE
            a0, a1, a2, a3, a4, a5, a6, a7 = _load(x, zr)
            b0, b1, b2, b3, b4, b5, b6, b7 = _load(x, zi)
            c0, c1, c2, c3, c4, c5, c6, c7 = _load(x, dr)
            d0, d1, d2, d3, d4, d5, d6, d7 = _load(x, di)
            if turned:  # to the field's principal axes: + rows times exp(-i t), - rows times exp(i t)
                a0, b0 = _rotate(a0, b0, cosine, -sine)
                a1, b1 = _rotate(a1, b1, cosine, sine)
                a2, b2 = _rotate(a2, b2, cosine, -sine)
                a3, b3 = _rotate(a3, b3, cosine, sine)
                a4, b4 = _rotate(a4, b4, cosine, -sine)
                a5, b5 = _rotate(a5, b5, cosine, sine)
                a6, b6 = _rotate(a6, b6, cosine, -sine)
                a7, b7 = _rotate(a7, b7, cosine, sine)
                c0, d0 = _rotate(c0, d0, cosine, -sine)
                c1, d1 = _rotate(c1, d1, cosine, sine)
                c2, d2 = _rotate(c2, d2, cosine, -sine)
                c3, d3 = _rotate(c3, d3, cosine, sine)
                c4, d4 = _rotate(c4, d4, cosine, -sine)
                c5, d5 = _rotate(c5, d5, cosine, sine)
                c6, d6 = _rotate(c6, d6, cosine, -sine)
                c7, d7 = _rotate(c7, d7, cosine, sine)
            # dZ: dV, dM += gain (du, dw) + dgain (u, w); then Z: V, M += gain (u, w)
            c4 += g0 * c0 - t0 * d0 + e0 * a0 - k0 * b0
            c5 += g1 * c1 - t1 * d1 + e1 * a1 - k1 * b1
            c6 += g2 * c2 - t2 * d2 + e2 * a2 - k2 * b2
            c7 += g3 * c3 - t3 * d3 + e3 * a3 - k3 * b3
            d4 += g0 * d0 + t0 * c0 + e0 * b0 + k0 * a0
            d5 += g1 * d1 + t1 * c1 + e1 * b1 + k1 * a1
            d6 += g2 * d2 + t2 * c2 + e2 * b2 + k2 * a2
            d7 += g3 * d3 + t3 * c3 + e3 * b3 + k3 * a3
            a4 += g0 * a0 - t0 * b0
            a5 += g1 * a1 - t1 * b1
            a6 += g2 * a2 - t2 * b2
            a7 += g3 * a3 - t3 * b3
            b4 += g0 * b0 + t0 * a0
            b5 += g1 * b1 + t1 * a1
            b6 += g2 * b2 + t2 * a2
            b7 += g3 * b3 + t3 * a3
            _field_plane(x, zr, fc, a0, a1, a2, a3, a4, a5, a6, a7)
            _field_plane(x, zi, fc, b0, b1, b2, b3, b4, b5, b6, b7)
            _field_plane(x, dr, fc, c0, c1, c2, c3, c4, c5, c6, c7)
            _field_plane(x, di, fc, d0, d1, d2, d3, d4, d5, d6, d7)
            x[o + NORM + l] = _squares(x, zr) + _squares(x, zi)


@_jit
def _growth(x, harmonics, per_harmonic, columns):
    """Largest squared norm of the first ``columns`` columns of ``Z`` (over all harmonics)."""
    largest = 0.0
    for m in range(columns):
        block, lane = m // LANES, m % LANES
        total = 0.0
        for h in range(harmonics):
            total += x[(h * per_harmonic + block) * BLOCK + NORM + lane]
        largest = max(largest, total)
    return largest


@_jit
def _gather(x, per_harmonic, a, d):
    """Copy the columns of ``Z`` and ``dZ`` out of the blocks: ``a``, ``d`` (2, M, 8H), entries (harmonic, row)."""
    for m in range(a.shape[1]):
        block, lane = m // LANES, m % LANES
        for h in range(a.shape[2] // 8):
            o = (h * per_harmonic + block) * BLOCK + lane
            for row in range(8):
                i = o + row * LANES
                a[0, m, 8 * h + row], a[1, m, 8 * h + row] = x[i], x[i + PLANE]
                d[0, m, 8 * h + row], d[1, m, 8 * h + row] = x[i + 2 * PLANE], x[i + 3 * PLANE]


@_jit
def _scatter(x, per_harmonic, a, d):
    """The inverse of :func:`_gather`."""
    for m in range(a.shape[1]):
        block, lane = m // LANES, m % LANES
        for h in range(a.shape[2] // 8):
            o = (h * per_harmonic + block) * BLOCK + lane
            for row in range(8):
                i = o + row * LANES
                x[i], x[i + PLANE] = a[0, m, 8 * h + row], a[1, m, 8 * h + row]
                x[i + 2 * PLANE], x[i + 3 * PLANE] = d[0, m, 8 * h + row], d[1, m, 8 * h + row]


@_jit_sums
def _orthonormalise(a, d, r, p):
    """Normalise the columns in place; return ``(log det R, trace X)``.

    ``a`` (2, M, 8H): real and imaginary parts of the columns of ``Z``; ``d``
    the same of ``dZ``.  ``Z -> Q`` (Gram-Schmidt, modified, applied twice
    to each column), ``dZ -> W = dZ R^-1``, then ``W -> W - Q X`` with ``X =
    Q^H W``.  Scratch: ``r`` (2, M, M), R transposed (``r[:, j, q] = R[q,
    j]``); ``p`` (2, M, M), X.  Every inner loop runs over the 8H entries
    of a column.
    """
    columns, n = a.shape[1], a.shape[2]
    log_det = 0.0
    r[:] = 0.0
    for j in range(columns):
        for _ in range(2 if j else 0):
            for q in range(j):
                c_re = 0.0
                c_im = 0.0
                for i in range(n):  # c = <q, v>
                    c_re += a[0, q, i] * a[0, j, i] + a[1, q, i] * a[1, j, i]
                    c_im += a[0, q, i] * a[1, j, i] - a[1, q, i] * a[0, j, i]
                r[0, j, q] += c_re
                r[1, j, q] += c_im
                for i in range(n):  # v -= c q
                    a[0, j, i] -= a[0, q, i] * c_re - a[1, q, i] * c_im
                    a[1, j, i] -= a[0, q, i] * c_im + a[1, q, i] * c_re
        norm = 0.0
        for i in range(n):
            norm += a[0, j, i] * a[0, j, i] + a[1, j, i] * a[1, j, i]
        norm = np.sqrt(norm)
        r[0, j, j] = norm
        inverse = 1.0 / norm
        for i in range(n):
            a[0, j, i] *= inverse
            a[1, j, i] *= inverse
        log_det += np.log(norm)
    for j in range(columns):  # W R = dZ, column by column
        for q in range(j):
            c_re, c_im = r[0, j, q], r[1, j, q]
            for i in range(n):
                d[0, j, i] -= d[0, q, i] * c_re - d[1, q, i] * c_im
                d[1, j, i] -= d[0, q, i] * c_im + d[1, q, i] * c_re
        inverse = 1.0 / r[0, j, j]
        for i in range(n):
            d[0, j, i] *= inverse
            d[1, j, i] *= inverse
    for q in range(0, columns, 2):  # X = Q^H W, in 2 x 2 blocks (a column repeated past the end)
        q1 = min(q + 1, columns - 1)
        for j in range(0, columns, 2):
            j1 = min(j + 1, columns - 1)
            x00r = x00i = x01r = x01i = x10r = x10i = x11r = x11i = 0.0
            for i in range(n):
                ar, ai, br, bi = a[0, q, i], a[1, q, i], a[0, q1, i], a[1, q1, i]
                cr, ci, dr, di = d[0, j, i], d[1, j, i], d[0, j1, i], d[1, j1, i]
                x00r += ar * cr + ai * ci
                x00i += ar * ci - ai * cr
                x01r += ar * dr + ai * di
                x01i += ar * di - ai * dr
                x10r += br * cr + bi * ci
                x10i += br * ci - bi * cr
                x11r += br * dr + bi * di
                x11i += br * di - bi * dr
            p[0, q, j], p[1, q, j], p[0, q, j1], p[1, q, j1] = x00r, x00i, x01r, x01i
            p[0, q1, j], p[1, q1, j], p[0, q1, j1], p[1, q1, j1] = x10r, x10i, x11r, x11i
    for j in range(columns):  # W -= Q X, two columns of Q at a time
        for q in range(0, columns - 1, 2):
            c_re, c_im, e_re, e_im = p[0, q, j], p[1, q, j], p[0, q + 1, j], p[1, q + 1, j]
            for i in range(n):
                d[0, j, i] -= a[0, q, i] * c_re - a[1, q, i] * c_im + a[0, q + 1, i] * e_re - a[1, q + 1, i] * e_im
                d[1, j, i] -= a[0, q, i] * c_im + a[1, q, i] * c_re + a[0, q + 1, i] * e_im + a[1, q + 1, i] * e_re
        if columns % 2:
            q = columns - 1
            c_re, c_im = p[0, q, j], p[1, q, j]
            for i in range(n):
                d[0, j, i] -= a[0, q, i] * c_re - a[1, q, i] * c_im
                d[1, j, i] -= a[0, q, i] * c_im + a[1, q, i] * c_re
    trace = 0j
    for q in range(columns):
        trace += complex(p[0, q, q], p[1, q, q])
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
    per_harmonic = (columns + LANES - 1) // LANES  # blocks of columns per harmonic
    limit = growth_limit * growth_limit
    x = np.zeros(harmonics * per_harmonic * BLOCK)
    identity = np.eye(8)  # the last station has no field after it
    gains = np.empty((harmonics, 16))
    links = np.empty((4, harmonics), dtype=np.complex128)
    a = np.empty((2, columns, 8 * harmonics))
    d = np.empty((2, columns, 8 * harmonics))
    r = np.empty((2, columns, columns))
    p = np.empty((2, columns, columns))
    for k in range(s.shape[0]):
        p_index = group[k]
        omega = speeds[p_index]
        x[:] = 0.0
        for h in range(harmonics):  # unit displacements (and slopes) of every harmonic, M = V = 0
            for row in range(dofs):
                m = h * dofs + row
                x[(h * per_harmonic + m // LANES) * BLOCK + row * LANES + m % LANES] = 1.0
        since = 0
        lg = 0.0
        shift = 0j
        for station in range(station_count):
            _gains(coefficients, couplings, station, p_index, s[k], omega, orders, gains, links)
            if coupled[station] and harmonics > 1:
                _couple(x, links, harmonics, per_harmonic)
            if station == last:
                _station_field(x, identity, gains, per_harmonic, False, 1.0, 0.0)
                break
            # the turn commutes with the station (diagonal, alike on u+- and V+-), not with the coupling
            turned = turns[station, 2] != 0.0
            _station_field(x, fields[station], gains, per_harmonic, turned, turns[station, 0], turns[station, 1])
            since += 1
            largest = _growth(x, harmonics, per_harmonic, columns)
            if since == stride or largest > limit:
                _gather(x, per_harmonic, a, d)
                step, trace = _orthonormalise(a, d, r, p)
                _scatter(x, per_harmonic, a, d)
                lg += step
                shift += trace
                since = 0
        for h in range(harmonics):
            for row in range(dofs):
                for m in range(columns):
                    o = (h * per_harmonic + m // LANES) * BLOCK + (4 + row) * LANES + m % LANES
                    boundary[k, h * dofs + row, m] = complex(x[o], x[o + PLANE])
                    dboundary[k, h * dofs + row, m] = complex(x[o + 2 * PLANE], x[o + 3 * PLANE])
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
