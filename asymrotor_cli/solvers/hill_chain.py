"""Hill's method in the transfer chain: anisotropic supports on an asymmetric shaft.

With a support whose fixed-frame stiffness or damping is anisotropic the
rotating-frame equations are periodic with period ``pi / Omega``
(:mod:`asymrotor_cli.solvers.floquet`), and a free vibration is, by Floquet's
theorem, ``exp(S t)`` times a periodic function: a sum of harmonics
``q_n exp(2 i n Omega t)``.  Truncated to ``n = -N..N`` the chain carries one
internal state (:mod:`asymrotor_cli.solvers.transfer`) per harmonic:

* fields are independent of S and act on every harmonic alike;
* a station's isotropic dynamic stiffness acts on harmonic n as today's
  station matrix evaluated at ``S_n = S + 2 i n Omega``;
* a support's anisotropic part couples neighbouring harmonics.  In circular
  components (``u+ = xi + i eta``, ``u- = xi - i eta``, over sqrt 2) the
  anisotropic part ``P = [[d, s], [s, -d]]`` of a fixed-frame matrix is
  ``[[0, p], [conj p, 0]]`` with ``p = d + i s``, and turned into the
  rotating frame (``R^T P R = R(-2 Omega t) P``) it multiplies ``u+`` by
  ``exp(-2 i Omega t)`` and ``u-`` by ``exp(2 i Omega t)``.  The force the
  shaft supplies at harmonic n is therefore, besides the isotropic terms::

      +:  (p_k + p_c (S_n + i Omega)) u-_{n+1}
      -:  (conj p_k + conj p_c (S_n - i Omega)) u+_{n-1}

  (``p_k`` from the stiffness, ``p_c`` from the damping; ``S_n + i Omega`` is
  the fixed-frame rate of that motion, so the damping acts on the fixed-frame
  velocity as it must).

The 4 (2N+1) unknown displacements and slopes of all harmonics at the free
left end give the moments and shears of all harmonics at the free right end;
the boundary determinant of that 4(2N+1) square matrix is analytic in S, and
its roots are the characteristic exponents of the truncated system (every
exponent appears 2N+1 times, shifted by multiples of ``2 i Omega``; see
:mod:`asymrotor_cli.solvers.periodic_roots` for which copies are kept).  With
isotropic supports nothing couples the harmonics and the block of harmonic 0
is exactly today's chain.

Numerics as in the numpy chain of :mod:`asymrotor_cli.solvers.transfer`: the
state is held in each field's principal axes (a support's coupling is turned
with it: ``p -> p exp(-2 i theta)``), the S-derivative is carried along, and
the 4(2N+1) columns are re-orthonormalised (Householder QR) when one has grown
past ``GROWTH_LIMIT`` or after ``QR_STRIDE`` stations, the discarded
triangular factors accumulated in ``log_scale``.

:meth:`HillSystem.evaluate` runs compiled (:mod:`asymrotor_cli.solvers.hill_kernel`,
numba) whenever the time-invariant chain does (:func:`~asymrotor_cli.solvers.transfer.chain_in_use`:
numba importable, ``ASYMROTOR_KERNEL=numpy`` not set); the numpy loop here is
the reference and the fallback, and :meth:`HillSystem.harmonic_modes` always
runs it.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from types import ModuleType

import numpy as np

from asymrotor_cli.model.rotor import RotorModel
from asymrotor_cli.solvers.determinant_values import (
    DeterminantValues,
    boundary_log_derivative,
)
from asymrotor_cli.solvers.transfer import GROWTH_LIMIT, QR_STRIDE, chain_in_use
from asymrotor_cli.solvers.transfer_matrices import (
    INTERNAL_BASIS,
    scaled_fields,
    scaled_station_polynomials,
)

__all__ = ["HillSystem", "HarmonicModes", "hill_system", "coupling_polynomials"]

#: Trial values carried through the chain together (bounds memory: the state
#: of 64 trial values at N = 4 is 64 x 9 x 8 x 36 complex, 2.6 MB, with its derivative).
HILL_TRIAL_CHUNK = 64


@dataclass(frozen=True)
class HarmonicModes:
    """Station amplitudes of free vibrations of the periodic system, by harmonic.

    Parameters
    ----------
    orders : numpy.ndarray
        Harmonic orders n = -N..N, shape (H,): harmonic n turns at
        ``S + 2 i n Omega`` in the rotating frame.
    shapes : numpy.ndarray
        Complex (xi, eta, alpha, beta) per root, harmonic and station, shape
        (K, H, N_stations, 4), in scaled units (translations divided by the
        chain's characteristic length), each root normalised to unit largest
        translation over all harmonics.
    """

    orders: np.ndarray
    shapes: np.ndarray

    @property
    def weights(self) -> np.ndarray:
        """Share of each harmonic in the translational energy, shape (K, H), rows summing to 1."""
        energy = np.sum(np.abs(self.shapes[..., 0:2]) ** 2, axis=(2, 3))
        total = energy.sum(axis=1, keepdims=True)
        return energy / np.where(total > 0, total, 1.0)

    @property
    def centres(self) -> np.ndarray:
        """Harmonic centre ``sum n w_n`` of each root (weights :attr:`weights`), shape (K,)."""
        return self.weights @ self.orders.astype(float)

    @property
    def dominant(self) -> np.ndarray:
        """Index (into :attr:`orders`) of each root's largest harmonic, shape (K,)."""
        return np.argmax(self.weights, axis=1)


def coupling_polynomials(model: RotorModel, speeds: np.ndarray) -> np.ndarray:
    """The harmonic couplings of the anisotropic supports, per speed and station (SI).

    Parameters
    ----------
    model : RotorModel
        The lumped rotor.
    speeds : numpy.ndarray
        Running speeds Omega [rad/s], shape (P,).

    Returns
    -------
    numpy.ndarray
        Complex, shape (P, N, 2, 2): ``[..., 0, :]`` the coefficients (of S^0,
        S^1) of ``a(S) = p_k + p_c (S + i Omega)``, the gain from ``u-`` of
        harmonic n+1 to the + force of harmonic n, evaluated at ``S_n``;
        ``[..., 1, :]`` those of ``b(S) = conj p_k + conj p_c (S - i Omega)``,
        from ``u+`` of harmonic n-1 to the - force of harmonic n
        [N/m and N s/m], in rotor-fixed axes at t = 0.
    """
    speeds = np.asarray(speeds, dtype=float).reshape(-1)
    table = np.array([model.support_anisotropy(float(om)) for om in speeds]).reshape(
        speeds.size, model.station_count, 4
    )
    p_k = table[..., 0] + 1j * table[..., 1]
    p_c = table[..., 2] + 1j * table[..., 3]
    om = speeds[:, None]
    out = np.empty((speeds.size, model.station_count, 2, 2), dtype=complex)
    out[..., 0, 0] = p_k + 1j * om * p_c
    out[..., 0, 1] = p_c
    out[..., 1, 0] = p_k.conj() - 1j * om * p_c.conj()
    out[..., 1, 1] = p_c.conj()
    return out


class HillSystem:
    """The truncated harmonic transfer chain of one rotor at one or several speeds.

    Build it with :func:`hill_system`; :meth:`evaluate` has the interface of
    :meth:`asymrotor_cli.solvers.transfer.TransferSystem.evaluate`, so that
    the root searches of :mod:`asymrotor_cli.solvers.roots` run on it.

    Parameters
    ----------
    fields_internal : numpy.ndarray
        Real scaled field matrices in internal components, each in its own
        principal axes, shape (N-1, 8, 8).
    principal_angles : numpy.ndarray
        Principal angle of each field [rad], shape (N-1,).
    polynomials : numpy.ndarray
        Scaled station polynomials, shape (P, N, 4, 3)
        (:func:`~asymrotor_cli.solvers.transfer_matrices.scaled_station_polynomials`).
    couplings : numpy.ndarray
        Scaled harmonic couplings, shape (P, N, 2, 2) (:func:`coupling_polynomials`
        times the translational scale).
    coupled : numpy.ndarray
        Boolean, shape (N,): stations with an anisotropic support (structural,
        from the model; never decided from the values).
    speeds : numpy.ndarray
        Running speeds [rad/s], shape (P,).
    harmonics : int
        N: harmonics -N..N are kept.
    compiled : bool, optional
        Evaluate with the compiled chain where it is available (default);
        False keeps the numpy implementation (the reference the kernel is
        tested against).
    """

    def __init__(
        self,
        fields_internal: np.ndarray,
        principal_angles: np.ndarray,
        polynomials: np.ndarray,
        couplings: np.ndarray,
        coupled: np.ndarray,
        speeds: np.ndarray,
        harmonics: int,
        compiled: bool = True,
    ):
        if harmonics < 0:
            raise ValueError(f"harmonics must be >= 0, got {harmonics}")
        self.speeds = np.asarray(speeds, dtype=float).reshape(-1)
        self.harmonics = int(harmonics)
        self.orders = np.arange(-self.harmonics, self.harmonics + 1)
        self.station_count = polynomials.shape[1]
        self._fields = np.asarray(fields_internal, dtype=float).reshape(-1, 8, 8)
        angles = np.asarray(principal_angles, dtype=float).reshape(-1)
        self._angles = angles
        steps = np.diff(angles, prepend=angles[:1]) if angles.size else angles
        self._turned = steps != 0.0
        self._turns = np.ascontiguousarray(
            np.stack([np.cos(steps), np.sin(steps), self._turned.astype(float)], axis=1).reshape(-1, 3)
        )
        signs = np.tile([-1.0, 1.0], 4)
        self._row_phases = np.exp(1j * signs[None, :] * steps[:, None])[:, :, None, None, None]
        # the frame each station is held in: field n-1's axes (station 0: field 0's)
        frame = np.concatenate([angles[:1], angles])[: self.station_count] if angles.size else np.zeros(self.station_count)
        self._frame = frame
        at, bt, ar, br = (polynomials[:, :, j] for j in range(4))
        gains = np.stack([-(at + 1j * bt), -(at - 1j * bt), ar + 1j * br, ar - 1j * br], axis=2)
        self._gains = np.ascontiguousarray(gains.transpose(3, 1, 2, 0))  # (3, N, 4, P)
        turn = np.exp(-2j * frame)[None, :, None]
        couplings = np.array(couplings, dtype=complex)
        couplings[:, :, 0, :] *= turn
        couplings[:, :, 1, :] *= turn.conj()
        self._couplings = couplings
        self._coupled = np.asarray(coupled, dtype=bool).reshape(-1)
        # as in the time-invariant chain: a lone station without rotary inertia or
        # angular support has free slopes that nothing resists
        self._dofs = 4
        if self.station_count == 1 and not np.any(self._gains[:, :, 2:4]):
            self._dofs = 2
        self._kernel = _hill_kernel() if compiled else None

    @property
    def compiled(self) -> bool:
        """Whether :meth:`evaluate` runs the compiled chain (:mod:`asymrotor_cli.solvers.hill_kernel`)."""
        return self._kernel is not None

    @property
    def size(self) -> int:
        """Order of the boundary matrix, ``dofs (2N+1)``."""
        return self._dofs * self.orders.size

    def _speed_indices(self, group: np.ndarray | None, shape: tuple[int, ...]) -> np.ndarray:
        if group is None or self.speeds.size == 1:
            return np.zeros(shape, dtype=int)
        indices = np.broadcast_to(np.asarray(group, dtype=int).ravel(), shape)
        if indices.size and (indices.min() < 0 or indices.max() >= self.speeds.size):
            raise IndexError(f"speed index out of range 0..{self.speeds.size - 1}: {indices.min()}..{indices.max()}")
        return indices

    def _propagate(self, s: np.ndarray, group: np.ndarray, record: bool = False):
        """Carry the harmonic state ``Z`` and ``dZ/dS`` from the left end to the right end.

        The state is laid out (8 rows, H harmonics, M columns, K trial values),
        so that a field is one real matrix product over everything else.
        Returns the final ``Z`` and ``dZ``, ``log_scale`` (K,), the
        log-derivative part taken out at the normalisations (K,), and with
        ``record`` the displacements and slopes before each station (N, 4,
        H, M, K) and the normalisation factors (K, M, M) by station.
        """
        k, h, d = s.size, self.orders.size, self._dofs
        m = d * h
        omega = self.speeds[group]
        s_h = s[None, :] + 2j * self.orders[:, None] * omega[None, :]  # (H, K)
        z = np.zeros((8, h, m, k), dtype=complex)
        for j in range(h):
            for r in range(d):
                z[r, j, j * d + r] = 1.0
        dz = np.zeros_like(z)
        log_scale = np.zeros(k, dtype=complex)
        shift = np.zeros(k, dtype=complex)
        before = np.empty((self.station_count, 4, h, m, k), dtype=complex) if record else None
        factors: dict[int, np.ndarray] = {}
        limit = GROWTH_LIMIT**2
        since = 0
        last = self.station_count - 1
        x = s_h[None, :, None, :]  # (1, H, 1, K)
        for n in range(self.station_count):
            if record:
                before[n] = z[0:4]
            c0, c1, c2 = (self._gains[j, n][:, group][:, None, None, :] for j in range(3))  # (4, 1, 1, K)
            gain = c0 + x * (c1 + x * c2)
            dgain = c1 + 2.0 * x * c2
            top, dtop = z[0:4], dz[0:4]
            dz[4:8] += dgain * top
            dz[4:8] += gain * dtop
            z[4:8] += gain * top
            if self._coupled[n] and h > 1:
                a0, a1 = (self._couplings[group, n, 0, j] for j in range(2))
                b0, b1 = (self._couplings[group, n, 1, j] for j in range(2))
                a = (a0 + a1 * s_h)[:-1, None, :]  # harmonic n gets u- of n+1
                b = (b0 + b1 * s_h)[1:, None, :]  # harmonic n gets u+ of n-1
                u_minus, du_minus = z[1, 1:], dz[1, 1:]
                u_plus, du_plus = z[0, :-1], dz[0, :-1]
                dz[4, :-1] -= a1 * u_minus + a * du_minus
                dz[5, 1:] -= b1 * u_plus + b * du_plus
                z[4, :-1] -= a * u_minus
                z[5, 1:] -= b * u_plus
            if n == last:
                break
            if self._turned[n]:
                z *= self._row_phases[n]
                dz *= self._row_phases[n]
            field = self._fields[n]
            z = (field @ z.view(float).reshape(8, -1)).view(complex).reshape(8, h, m, k)
            dz = (field @ dz.view(float).reshape(8, -1)).view(complex).reshape(8, h, m, k)
            since += 1
            flat = z.view(float).reshape(8 * h, m, k, 2)
            norms = np.einsum("rmkc,rmkc->mk", flat, flat)
            if since == QR_STRIDE or np.any(norms > limit):
                since = 0
                rows = np.moveaxis(z.reshape(8 * h, m, k), 2, 0)  # (K, 8H, M)
                q, r = np.linalg.qr(rows)
                drows = np.moveaxis(dz.reshape(8 * h, m, k), 2, 0)
                w = np.swapaxes(np.linalg.solve(np.swapaxes(r, 1, 2), np.swapaxes(drows, 1, 2)), 1, 2)
                projection = np.conj(np.swapaxes(q, 1, 2)) @ w
                w -= q @ projection
                shift += np.trace(projection, axis1=1, axis2=2)
                log_scale += np.sum(np.log(np.diagonal(r, axis1=1, axis2=2)), axis=1)
                z = np.ascontiguousarray(np.moveaxis(q, 0, 2)).reshape(8, h, m, k)
                dz = np.ascontiguousarray(np.moveaxis(w, 0, 2)).reshape(8, h, m, k)
                if record:
                    factors[n] = r
        return z, dz, log_scale, shift, before, factors

    def _boundary(self, z: np.ndarray) -> np.ndarray:
        """The (K, dofs H, dofs H) boundary matrices: shears (and moments) of every harmonic."""
        h, d, k = self.orders.size, self._dofs, z.shape[3]
        rows = np.swapaxes(z[4 : 4 + d], 0, 1)  # (H, d, M, K): row index (harmonic, component)
        return np.moveaxis(rows.reshape(h * d, h * d, k), 2, 0)

    def evaluate(self, s: np.ndarray | complex, group: np.ndarray | None = None) -> DeterminantValues:
        """Boundary determinant of the harmonic chain and its log-derivative at trial S.

        Parameters
        ----------
        s : array_like of complex
            Trial exponents S [1/s], any shape (flattened).
        group : array_like of int, optional
            Speed index of each trial value (systems built at several speeds).

        Returns
        -------
        DeterminantValues
        """
        s = np.atleast_1d(np.asarray(s, dtype=complex)).ravel()
        group = self._speed_indices(group, s.shape)
        k = s.size
        if self._kernel is not None:
            boundary, dboundary, log_scale, shift = self._kernel.propagate_with_derivative(
                self._fields, self._turns, self._gains, self._couplings, self._coupled, self.orders,
                self.speeds, s, group, self._dofs, QR_STRIDE, GROWTH_LIMIT,
            )  # fmt: skip
            log_derivative = boundary_log_derivative(boundary, dboundary) + shift
            return DeterminantValues(s, np.linalg.det(boundary), log_scale, log_derivative)
        det_scaled = np.empty(k, dtype=complex)
        log_scale = np.empty(k, dtype=complex)
        log_derivative = np.empty(k, dtype=complex)
        for first in range(0, k, HILL_TRIAL_CHUNK):
            part = slice(first, min(first + HILL_TRIAL_CHUNK, k))
            z, dz, log_scale[part], shift, _, _ = self._propagate(s[part], group[part])
            boundary, dboundary = self._boundary(z), self._boundary(dz)
            det_scaled[part] = np.linalg.det(boundary)
            log_derivative[part] = boundary_log_derivative(boundary, dboundary) + shift
        return DeterminantValues(s, det_scaled, log_scale, log_derivative)

    def harmonic_modes(self, s: np.ndarray, group: np.ndarray | None = None) -> HarmonicModes:
        """Station amplitudes by harmonic of the free vibrations at roots.

        Parameters
        ----------
        s : array_like of complex
            Roots of the determinant [1/s], shape (K,).
        group : array_like of int, optional
            Speed index of each root.

        Returns
        -------
        HarmonicModes
        """
        s = np.atleast_1d(np.asarray(s, dtype=complex)).ravel()
        group = self._speed_indices(group, s.shape)
        k, h, d = s.size, self.orders.size, self._dofs
        out = np.empty((k, h, self.station_count, 4), dtype=complex)
        signs = np.array([1.0, -1.0, 1.0, -1.0])
        back = np.exp(1j * signs[None, :] * self._frame[:, None])  # (N, 4): internal -> rotor-fixed
        for first in range(0, k, HILL_TRIAL_CHUNK):
            part = slice(first, min(first + HILL_TRIAL_CHUNK, k))
            z, _, _, _, before, factors = self._propagate(s[part], group[part], record=True)
            _, _, vh = np.linalg.svd(self._boundary(z))
            c = vh[:, -1, :].conj()  # (K', M)
            circular = np.empty((c.shape[0], h, self.station_count, 4), dtype=complex)
            end = self.station_count
            for m in sorted(factors, reverse=True) + [-1]:
                # stations m+1 .. end-1 were recorded after the factor of station m
                circular[:, :, m + 1 : end] = np.einsum("nihmk,km->khni", before[m + 1 : end], c)
                end = m + 1
                if m >= 0:
                    c = np.linalg.solve(factors[m], c[:, :, None])[:, :, 0]
            circular *= back[None, None]
            shapes = circular @ INTERNAL_BASIS[0:4, 0:4].conj()
            if d == 2:
                shapes[..., 2:4] = 0.0
            out[part] = shapes
        largest = np.max(np.abs(out[..., 0:2]), axis=(1, 2, 3))
        largest = np.where(largest > 0, largest, 1.0)
        return HarmonicModes(self.orders.copy(), out / largest[:, None, None, None])


@lru_cache(maxsize=1)
def _hill_kernel() -> ModuleType | None:
    """:mod:`asymrotor_cli.solvers.hill_kernel` when the compiled chains run, else None.

    The rule (and the fallback warning) of the time-invariant chain; imported
    on first use, as numba takes a few tenths of a second to import.
    """
    if chain_in_use()[0] != "compiled":
        return None
    from asymrotor_cli.solvers import hill_kernel

    return hill_kernel if hill_kernel.available() else None


def hill_system(model: RotorModel, speed: float | np.ndarray, harmonics: int, compiled: bool = True) -> HillSystem:
    """The scaled harmonic transfer chain of a rotor at one or several speeds.

    Parameters
    ----------
    model : RotorModel
        The lumped rotor (isotropic or anisotropic supports).
    speed : float or array_like of float
        Running speed(s) Omega [rad/s].
    harmonics : int
        N: the harmonics -N..N of ``2 Omega`` are kept.
    compiled : bool, optional
        Evaluate with the compiled chain where it is available
        (:func:`~asymrotor_cli.solvers.transfer.chain_in_use`).

    Returns
    -------
    HillSystem
    """
    internal, angles, _, lc, eic = scaled_fields(model)
    speeds = np.atleast_1d(np.asarray(speed, dtype=float))
    polynomials = scaled_station_polynomials(model, speeds)
    couplings = coupling_polynomials(model, speeds) * (lc**3 / eic)
    coupled = np.zeros(model.station_count, dtype=bool)
    for support in model.supports:
        if support.anisotropic:
            coupled[support.station_index] = True
    return HillSystem(internal, angles, polynomials, couplings, coupled, speeds, harmonics, compiled=compiled)
