"""The rotating-frame transfer chain of a rotor and the choice of its compiled or numpy path.

The state on either side of a station is the real-component vector
``(xi, eta, alpha, beta, M_xi, M_eta, V_xi, V_eta)`` of complex amplitudes for
an eigen-solution ``q(t) = q* exp(S t)`` in rotor-fixed axes (Smalley,
Tessarzik and Badgley, eqs. 11-21; signs as in ``docs/theory.md``).  Starting
from a free left end (``M = V = 0``) with the four unknown displacements and
slopes, the chain of station and field matrices
(:mod:`asymrotor_cli.solvers.transfer_matrices`, scaled to dimensionless form)
gives the moments and shears at the free right end as ``T(S)`` times the
unknowns.  The roots of ``Delta(S) = det T(S)``
(:mod:`asymrotor_cli.solvers.determinant_values`) are the eigenvalues.

Numerics
--------
* The four propagated columns are re-orthonormalised
  (:mod:`asymrotor_cli.solvers.column_normalisation`) as soon as one has
  grown past ``GROWTH_LIMIT``, and after at most ``QR_STRIDE`` stations.
* The derivative ``dT/dS`` is carried along the chain (the paper's eq. 22-23)
  by propagating the augmented 16x4 state ``[Z; dZ/dS]``.
* Each field is held in its own principal axes, where its matrix is real in
  circular components; where a field's principal axes are turned against the
  previous field's, the state is turned by a diagonal phase between them.
  Stations are diagonal in circular components and commute with the turns,
  so the determinant is exactly that of the chain in rotor-fixed axes.
* The inner loop runs compiled (:mod:`asymrotor_cli.solvers.transfer_kernel`, numba)
  for every rotor; the numpy loop below is the reference and the fallback
  when numba is missing or ``ASYMROTOR_KERNEL=numpy`` is set
  (:func:`chain_in_use` says which runs and why).
* Everything is batched over many trial values of ``S`` at once.
"""

from __future__ import annotations

import importlib.util
import os
import warnings
from functools import lru_cache

import numpy as np

from asymrotor_cli.errors import ChainFallbackWarning
from asymrotor_cli.model.rotor import RotorModel
from asymrotor_cli.solvers.column_normalisation import orthonormalise, project_out
from asymrotor_cli.solvers.determinant_values import (
    DeterminantValues,
    boundary_log_derivative,
)
from asymrotor_cli.solvers.transfer_matrices import (
    INTERNAL_BASIS,
    gain_values,
    physical_block,
    scaled_fields,
    scaled_station_polynomials,
)

__all__ = [
    "TransferSystem",
    "transfer_system",
    "chain_in_use",
    "planned_chain",
]


#: Re-orthonormalise the propagated columns as soon as one of them has grown
#: past this norm (they have unit norm after each normalisation).  With
#: growth unchecked, a long chain's columns line up with the fastest-growing
#: solution and the determinant is lost to cancellation (40 random stations,
#: the fixed stride of 24 used until session 3: log |Delta| wrong by order
#: one; see tests/test_transfer_kernel.py).  1e2 keeps log |Delta| and the
#: log-derivative within 1.3e-11 of normalising after every station on such
#: rotors (1e3: 5e-11).
GROWTH_LIMIT = 1e2
#: ... and after at most this many stations whatever the growth (a guard: on
#: the bundled and random rotors the growth limit alone gives the same values).
QR_STRIDE = 64
#: Roots whose mode shapes are recorded at a time (bounds memory: N x 32 KiB).
MODE_SHAPE_CHUNK = 64
#: Stations per block when building batched station matrices (bounds memory).
STATION_BLOCK = 64
#: Trial values carried through the chain together (the state of 256 trial
#: values, 256 KiB, stays in cache).
TRIAL_CHUNK = 256




class TransferSystem:
    """The transfer chain of one rotor at one or several running speeds.

    Build it with :func:`transfer_system`; evaluate the boundary determinant
    for many trial S at once with :meth:`evaluate`.

    Internally the state is held in circular components
    (:data:`~asymrotor_cli.solvers.transfer_matrices.INTERNAL_BASIS`) and
    laid out as (8 rows, 8 columns, K trial values): the four propagated
    columns ``Z`` and their S-derivatives ``dZ``.  Each field is held in its
    own principal axes, where it is a real matrix
    (:func:`~asymrotor_cli.solvers.transfer_matrices.internal_field`);
    every field is then one real matrix product over all columns and trial
    values at once, every station a diagonal update over contiguous memory,
    and a turn of the principal axes from one field to the next a diagonal
    phase (``+`` components times ``exp(-i t)``, ``-`` components times
    ``exp(i t)``).

    Parameters
    ----------
    fields_internal : numpy.ndarray
        Real scaled field matrices in internal components, each in its own
        principal axes, shape (N-1, 8, 8).
    principal_angles : numpy.ndarray
        Angle of each field's principal axis 1 from the rotor-fixed xi axis,
        shape (N-1,) [rad].
    polynomials : numpy.ndarray
        Scaled station polynomials (see
        :func:`~asymrotor_cli.solvers.transfer_matrices.station_gain_polynomials`),
        shape (P, N, 4, 3).
    speeds : numpy.ndarray
        Running speeds [rad/s], shape (P,).
    compiled : bool, optional
        Evaluate with the compiled chain where it is available (default);
        False keeps the numpy implementation (the reference the kernel is
        tested against).
    fields_physical : numpy.ndarray, optional
        The same fields as scaled matrices in rotor-fixed (xi, eta)
        components, shape (N-1, 8, 8): only for :meth:`boundary_matrix`,
        the unnormalised reference chain.
    """

    def __init__(
        self,
        fields_internal: np.ndarray,
        principal_angles: np.ndarray,
        polynomials: np.ndarray,
        speeds: np.ndarray,
        compiled: bool = True,
        fields_physical: np.ndarray | None = None,
    ):
        self.speeds = np.asarray(speeds, dtype=float).reshape(-1)
        self.station_count = polynomials.shape[1]
        self._fields_internal = np.ascontiguousarray(np.asarray(fields_internal, dtype=float).reshape(-1, 8, 8))
        self.fields = None if fields_physical is None else np.asarray(fields_physical).reshape(-1, 8, 8)
        angles = np.asarray(principal_angles, dtype=float).reshape(-1)
        self._angles = angles
        # turn before field n: from field n-1's principal axes to field n's
        # (decided by the input angles, never by rounding)
        steps = np.diff(angles, prepend=angles[:1]) if angles.size else angles
        self._turns = np.ascontiguousarray(
            np.stack([np.cos(steps), np.sin(steps), (steps != 0.0).astype(float)], axis=1).reshape(-1, 3)
        )
        #: per-field row phases of the numpy chain, shape (N-1, 8, 1, 1), and whether to apply them
        signs = np.tile([-1.0, 1.0], 4)
        self._row_phases = np.exp(1j * signs[None, :] * steps[:, None])[:, :, None, None]
        self._turned = steps != 0.0
        # circular gains alpha +- i beta.  Row gains at a station, in the order
        # (V+, V-, M+, M-): (-gamma_t+, -gamma_t-, gamma_r+, gamma_r-), as
        # coefficients of S^0, S^1, S^2; laid out (3, N, 4, P).
        at, bt, ar, br = (polynomials[:, :, j] for j in range(4))
        gains = np.stack([-(at + 1j * bt), -(at - 1j * bt), ar + 1j * br, ar - 1j * br], axis=2)
        self._coefficients = np.ascontiguousarray(gains.transpose(3, 1, 2, 0))
        # A lone station without rotary inertia or angular support has free
        # slopes that nothing resists: Delta vanishes identically.  Its slopes
        # are indeterminate and drop out (as in the dense formulation); the
        # determinant is then that of the translational block alone.
        self._dofs = 4
        if self.station_count == 1 and not np.any(self._coefficients[:, :, 2:4]):
            self._dofs = 2
        self._kernel = _kernel_module() if compiled else None
        if self._kernel is not None:
            self._coefficients_re = np.ascontiguousarray(self._coefficients.real)
            self._coefficients_im = np.ascontiguousarray(self._coefficients.imag)

    @property
    def compiled(self) -> bool:
        """Whether :meth:`evaluate` runs the compiled chain (:mod:`asymrotor_cli.solvers.transfer_kernel`)."""
        return self._kernel is not None

    @property
    def speed(self) -> float:
        """Running speed of a single-speed system [rad/s]."""
        return float(self.speeds[0])

    def _speed_indices(self, group: np.ndarray | None, shape: tuple[int, ...]) -> np.ndarray | None:
        """``group`` as int indices of shape ``shape``, or None for a single-speed system.

        Raises
        ------
        IndexError
            If an index is outside the system's speeds (the compiled chain
            would read outside its arrays).
        """
        if group is None or self.speeds.size == 1:
            return None
        indices = np.broadcast_to(np.asarray(group, dtype=int).ravel(), shape)
        if indices.size and (indices.min() < 0 or indices.max() >= self.speeds.size):
            raise IndexError(f"speed index out of range 0..{self.speeds.size - 1}: {indices.min()}..{indices.max()}")
        return indices

    def _station_gains(
        self, s: np.ndarray, start: int, stop: int, group: np.ndarray | None
    ) -> tuple[np.ndarray, np.ndarray]:
        """Diagonal station gains and their S-derivatives, shape (n, 4, 1, K).

        ``group[k]`` is the index of the running speed of trial value k.
        """
        coefficients = self._coefficients[:, start:stop]  # (3, n, 4, P)
        if group is None or coefficients.shape[3] == 1:
            return gain_values(coefficients[..., 0:1], s)
        ends = np.flatnonzero(np.diff(group)) + 1
        if ends.size >= 16 or s.size <= 8 * (ends.size + 1):
            return gain_values(coefficients[..., group], s)
        # long runs of trial values at one speed (as the callers build them):
        # evaluate each run's polynomials by broadcasting instead of gathering
        value = np.empty((stop - start, 4, 1, s.size), dtype=complex)
        deriv = np.empty_like(value)
        bounds = [0, *ends.tolist(), s.size]
        for first, last in zip(bounds[:-1], bounds[1:]):
            p = int(group[first])
            value[..., first:last], deriv[..., first:last] = gain_values(
                coefficients[..., p : p + 1], s[first:last]
            )
        return value, deriv

    def _propagate(
        self, s: np.ndarray, group: np.ndarray | None, record: bool = False, derivative: bool = True
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray | None, dict[int, np.ndarray]]:
        """Carry ``[Z | dZ]`` (or only ``Z``) from the free left end to the free right end.

        Returns the final state (8, 8, K), or (8, 4, K) without ``derivative``,
        the accumulated log of the normalisation factors (K,), the part of
        the log-derivative taken out of ``dZ`` at the normalisations (K,;
        :func:`~asymrotor_cli.solvers.column_normalisation.project_out`), and
        with ``record`` the displacements and slopes ``Z[0:4, 0:4]`` before each station, shape (N, 4, 4, K), and
        the triangular normalisation factors by station, each (4, 4, K).
        """
        k = s.shape[0]
        columns = 8 if derivative else 4
        buffers = (np.zeros((8, columns, k), dtype=complex), np.empty((8, columns, k), dtype=complex))
        for j in range(4):
            buffers[0][j, j, :] = 1.0  # unit displacements and slopes, M = V = 0
        # the fields are real: one real product over real and imaginary parts
        views = [(b[0:4], b[4:8], b[0:4, 0:4], b[4:8, 4:8], b.view(float).reshape(8, -1)) for b in buffers]
        product = np.empty((4, columns, k), dtype=complex)
        dproduct = np.empty((4, 4, k), dtype=complex)
        log_scale = np.zeros(k, dtype=complex)
        shift = np.zeros(k, dtype=complex)
        before = np.empty((self.station_count, 4, 4, k), dtype=complex) if record else None
        factors: dict[int, np.ndarray] = {}
        fields = self._fields_internal
        last = self.station_count - 1
        current = 0
        since = 0
        limit = GROWTH_LIMIT**2  # on the squared column norms
        multiply, add, matmul = np.multiply, np.add, np.matmul
        for start in range(0, self.station_count, STATION_BLOCK):
            stop = min(start + STATION_BLOCK, self.station_count)
            gains, dgains = self._station_gains(s, start, stop, group)
            for n in range(start, stop):
                top, bottom, top_z, bottom_dz, _ = views[current]
                if record:
                    before[n] = top_z
                # (V, M) += gain (u, w) for Z and dZ; dZ also gets dgain (u, w) of Z
                multiply(gains[n - start], top, out=product)
                add(bottom, product, out=bottom)
                if derivative:
                    multiply(dgains[n - start], top_z, out=dproduct)
                    add(bottom_dz, dproduct, out=bottom_dz)
                if n < last:
                    if self._turned[n]:
                        multiply(buffers[current], self._row_phases[n], out=buffers[current])
                    matmul(fields[n], views[current][4], out=views[1 - current][4])
                    current = 1 - current
                    since += 1
                    z = buffers[current][:, 0:4]
                    # any(...) rather than max(...) > limit: a NaN lane must not switch the test off
                    grown = np.any(np.einsum("ijk,ijk->jk", z, z.conj()).real > limit)
                    if since == QR_STRIDE or grown:
                        since = 0
                        r = orthonormalise(buffers[current])
                        log_scale += np.sum(np.log(np.einsum("jjk->jk", r)), axis=0)
                        if derivative:
                            shift += project_out(buffers[current])
                        if record:
                            factors[n] = r
        return buffers[current], log_scale, shift, before, factors

    def evaluate(self, s: np.ndarray | complex, group: np.ndarray | None = None) -> DeterminantValues:
        """Boundary determinant and its log-derivative at trial eigenvalues.

        Parameters
        ----------
        s : array_like of complex
            Trial eigenvalues S [1/s], any shape (flattened).
        group : array_like of int, optional
            For a system built at several speeds: index of the speed of each
            trial value.  Default: the first (only) speed.

        Returns
        -------
        DeterminantValues
        """
        s = np.atleast_1d(np.asarray(s, dtype=complex)).ravel()
        group = self._speed_indices(group, s.shape)
        k = s.shape[0]
        d = self._dofs
        if self._kernel is not None:
            boundary, dboundary, log_scale, shift = self._kernel.propagate_with_derivative(
                self._fields_internal,
                self._turns,
                self._coefficients_re,
                self._coefficients_im,
                s,
                np.zeros(k, dtype=np.int64) if group is None else group,
                QR_STRIDE,
                GROWTH_LIMIT,
            )
            boundary, dboundary = boundary[:, 0:d, 0:d], dboundary[:, 0:d, 0:d]
            return DeterminantValues(
                s, np.linalg.det(boundary), log_scale, boundary_log_derivative(boundary, dboundary) + shift
            )
        det_scaled = np.empty(k, dtype=complex)
        log_scale = np.empty(k, dtype=complex)
        log_derivative = np.empty(k, dtype=complex)
        for first in range(0, k, TRIAL_CHUNK):
            part = slice(first, min(first + TRIAL_CHUNK, k))
            state, log_scale[part], shift, _, _ = self._propagate(s[part], None if group is None else group[part])
            boundary = np.moveaxis(state[4 : 4 + d, 0:d], 2, 0)
            dboundary = np.moveaxis(state[4 : 4 + d, 4 : 4 + d], 2, 0)
            det_scaled[part] = np.linalg.det(boundary)
            log_derivative[part] = boundary_log_derivative(boundary, dboundary) + shift
        return DeterminantValues(s, det_scaled, log_scale, log_derivative)

    def boundary_matrix(self, s: complex) -> tuple[np.ndarray, np.ndarray]:
        """Unnormalised 4x4 boundary matrix T(S) and dT/dS (scaled, xi-eta units).

        The reference chain: rotor-fixed (xi, eta) components, the fields as
        :func:`~asymrotor_cli.solvers.transfer_matrices.field_matrix` gives them
        (compliance turned into rotor-fixed axes), stations as real 2x2 blocks ``alpha I + beta Jrot``; no
        circular components, no turns, no normalisation.  Only for checks on
        short chains: without normalisation it may overflow.

        Raises
        ------
        ValueError
            If the system was built without ``fields_physical``.
        """
        if self.fields is None:
            raise ValueError("boundary_matrix needs the physical fields (build with transfer_system)")
        s_arr = np.array([s], dtype=complex)
        gains, dgains = self._station_gains(s_arr, 0, self.station_count, None)
        state = np.zeros((8, 8), dtype=complex)  # physical rows (u, w, M, V); columns [Z | dZ]
        state[0:4, 0:4] = np.eye(4)
        for n in range(self.station_count):
            # internal gains (V+, V-, M+, M-) back to alpha I + beta Jrot on (xi, eta)
            g, dg = gains[n][:, 0, 0], dgains[n][:, 0, 0]
            blocks = [physical_block(g[0], g[1]), physical_block(g[2], g[3])]
            dblocks = [physical_block(dg[0], dg[1]), physical_block(dg[2], dg[3])]
            top = state[0:4].copy()
            state[6:8] += blocks[0] @ top[0:2]  # V from u
            state[4:6] += blocks[1] @ top[2:4]  # M from w
            state[6:8, 4:8] += dblocks[0] @ top[0:2, 0:4]
            state[4:6, 4:8] += dblocks[1] @ top[2:4, 0:4]
            if n < self.station_count - 1:
                state = self.fields[n] @ state
        return state[4:8, 0:4], state[4:8, 4:8]

    def mode_shapes(self, s: np.ndarray, group: np.ndarray | None = None) -> np.ndarray:
        """Station displacements and slopes of the free vibrations at roots.

        Parameters
        ----------
        s : array_like of complex
            Eigenvalues S [1/s] (roots of the determinant), shape (K,).
        group : array_like of int, optional
            Speed index of each root, as in :meth:`evaluate`.

        Returns
        -------
        numpy.ndarray
            Shape (K, N, 4) complex: (xi, eta, alpha, beta) at each station in
            scaled units (translations divided by the characteristic length),
            each mode normalised to unit largest translation.
        """
        s = np.atleast_1d(np.asarray(s, dtype=complex)).ravel()
        group = self._speed_indices(group, s.shape)
        k = s.shape[0]
        d = self._dofs
        circular = np.empty((k, self.station_count, 4), dtype=complex)
        for first in range(0, k, MODE_SHAPE_CHUNK):  # bounds the recorded states
            part = slice(first, min(first + MODE_SHAPE_CHUNK, k))
            part_group = None if group is None else group[part]
            if self._kernel is not None:
                circular[part] = self._kernel.circular_mode_shapes(
                    self._fields_internal,
                    self._turns,
                    self._coefficients_re,
                    self._coefficients_im,
                    s[part],
                    np.zeros(part.stop - part.start, dtype=np.int64) if part_group is None else part_group,
                    QR_STRIDE,
                    GROWTH_LIMIT,
                    d,
                )
            else:
                circular[part] = self._circular_mode_shapes(s[part], part_group)
        # station n was recorded in the principal axes of field n-1 (station 0: of field 0): turn back
        if self._angles.size:
            frame = np.concatenate([self._angles[:1], self._angles])[: self.station_count]
            signs = np.array([1.0, -1.0, 1.0, -1.0])
            circular = circular * np.exp(1j * signs[None, :] * frame[:, None])[None]
        shapes = circular @ INTERNAL_BASIS[0:4, 0:4].conj()  # y -> x: x = B^H y, row form
        largest = np.max(np.abs(shapes[:, :, 0:2]), axis=(1, 2))
        fallback = np.max(np.abs(shapes), axis=(1, 2))
        largest = np.where(largest > 0, largest, fallback)
        return shapes / largest[:, None, None]

    def _circular_mode_shapes(self, s: np.ndarray, group: np.ndarray | None) -> np.ndarray:
        """The numpy chain's mode shapes in internal circular components, (K, N, 4)."""
        k = s.shape[0]
        d = self._dofs
        state, _, _, before, factors = self._propagate(s, group, record=True, derivative=False)
        boundary = np.moveaxis(state[4 : 4 + d, 0:d], 2, 0)
        _, _, vh = np.linalg.svd(boundary)
        c = np.zeros((k, 4), dtype=complex)
        c[:, 0:d] = vh[:, -1, :].conj()  # null vectors (free slopes set to zero)
        circular = np.empty((k, self.station_count, 4), dtype=complex)
        # Z_after R = Z_before (propagated)  =>  c_before = R^-1 c_after; the
        # coefficients are constant between normalisations (stations n > m
        # for a factor at station m, up to the next factor)
        end = self.station_count
        for m in sorted(factors, reverse=True) + [-1]:
            circular[:, m + 1 : end, :] = np.einsum("nijk,kj->kni", before[m + 1 : end], c)
            end = m + 1
            if m >= 0:
                r = np.moveaxis(factors[m], 2, 0)  # (K, 4, 4)
                c = np.linalg.solve(r, c[:, :, None])[:, :, 0]  # not rescaled: that would break the shape
        return circular

    def mode_shape(self, s: complex) -> np.ndarray:
        """Mode shape at one root, shape (N, 4); see :meth:`mode_shapes`."""
        return self.mode_shapes(np.array([s]))[0]


@lru_cache(maxsize=1)
def _kernel_module():
    """:mod:`asymrotor_cli.solvers.transfer_kernel` when its compiled code can run, else None.

    Imported on first use: numba takes a few tenths of a second to import,
    which commands that solve nothing should not pay.
    """
    from asymrotor_cli.solvers import transfer_kernel

    if transfer_kernel.available():
        return transfer_kernel
    warnings.warn(
        ChainFallbackWarning(
            f"transfer chain: numpy, not the compiled one ({transfer_kernel.unavailable_reason()}); "
            "same results, about 3x slower"
        ),
        stacklevel=3,
    )
    return None


def chain_in_use(compiled: bool = True) -> tuple[str, str]:
    """Which transfer chain :func:`transfer_system` builds, and why.

    Parameters
    ----------
    compiled : bool
        As for :func:`transfer_system`.

    Returns
    -------
    tuple of str
        ``("compiled", "")`` or ``("numpy", reason)``.
    """
    if not compiled:
        return "numpy", "compiled=False was asked for"
    kernel = _kernel_module()
    if kernel is None:
        from asymrotor_cli.solvers import transfer_kernel

        return "numpy", transfer_kernel.unavailable_reason()
    return "compiled", ""


def planned_chain() -> tuple[str, str]:
    """The chain the solving commands will use, without importing numba.

    ``("compiled", "")`` when ``ASYMROTOR_KERNEL`` does not ask for numpy and
    numba is installed, else ``("numpy", reason)``; :func:`chain_in_use` is
    the answer after the import (a broken numba installation shows only
    there).
    """
    if os.environ.get("ASYMROTOR_KERNEL", "").strip().lower() == "numpy":
        return "numpy", "ASYMROTOR_KERNEL=numpy is set"
    if importlib.util.find_spec("numba") is None:
        return "numpy", "numba is not installed"
    return "compiled", ""


def transfer_system(model: RotorModel, speed: float | np.ndarray, compiled: bool = True) -> TransferSystem:
    """The scaled transfer chain of a rotor at one or several running speeds.

    Parameters
    ----------
    model : RotorModel
        The lumped rotor.
    speed : float or array_like of float
        Running speed(s) Omega [rad/s].  With several speeds, pass
        ``group`` (the speed index of each trial value) to
        :meth:`TransferSystem.evaluate`.
    compiled : bool, optional
        Use the compiled chain where it is available (see :func:`chain_in_use`).

    Returns
    -------
    TransferSystem

    Raises
    ------
    ModelError
        If a support is anisotropic (the chain is time-invariant only with
        isotropic supports).
    """
    model.require_isotropic_supports("the transfer-matrix chain")
    internal, angles, physical, _, _ = scaled_fields(model)
    speeds = np.atleast_1d(np.asarray(speed, dtype=float))
    polynomials = scaled_station_polynomials(model, speeds)
    return TransferSystem(internal, angles, polynomials, speeds, compiled=compiled, fields_physical=physical)
