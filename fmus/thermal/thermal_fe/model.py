"""Bilinear (x, phi) finite-element model of the thin-walled boom wall temperature (paper eq. (1), (2), (12)).

Strong form (eq. (1), per unit middle-surface area, x in [0, L], phi periodic; frames: ``geometry``):

    rho c h dT/dt = h (k_x T_xx + k_s T_phiphi / R^2) + sigma eps (T_med^4 - T^4)
                    + alpha_s S0 s(t) max(cos(phi + Omega t), 0) c_beta(x),    c_beta = cos(beta - V'(x)) (coupled)

adiabatic ends (or T = T_root at x = 0), initial condition T = T0 (eq. (2)).

Semi-discrete form (eq. (12)): C dT/dt + K T + F_rad(T) = F_sol(V', t) with

    C = rho c h (Mx kron Mp),   K = h [k_x (Kx kron Mp) + k_s (Mx kron Kp)],
    F_rad(T) = sigma eps (Mx kron Mp) (T^4 - T_med^4)                         (group / product approximation),
    F_sol = alpha_s S0 s(t) (Mx c_nodes) kron g(t),
    g_j(t) = int N_j(phi) max(cos(phi + Omega t), 0) R dphi   (exact).

The group approximation interpolates T^4 with the same bilinear shape functions as T; its error is O(h^2), the
same order as the bilinear discretization itself, and its Jacobian 4 sigma eps (Mx kron Mp) diag(T^3) is exact
and cheap.  c_nodes = c_beta at the axial nodes (nodal interpolation of the flux factor).

Time integration (theta-method, theta = 1/2 Crank-Nicolson, theta = 1 backward Euler), t0 -> t1 = t0 + dt:

    R(T1) = C (T1 - T0)/dt + theta [K T1 + F_rad(T1) - F_sol(V'_1, t1)]
                           + (1 - theta) [K T0 + F_rad(T0) - F_sol(V'_0, t0)] = 0,

rows of Dirichlet root nodes replaced by T1 - T_root.  R = 0 is solved by a chord (modified) Newton method
with the matrix C/dt + theta (K + J_rad(T_lin)) factorized once and reused across iterations and steps.

Chord matrix.  J(T_lin) = A1 + theta sigma eps D M diag(c), c = 4 T_lin^3, is factorized with splu, unless its
radiation part is nearly uniform around each ring: with c = cbar (x) 1 + d (cbar: ring means of c) the matrix

    J_K = A1 + theta sigma eps D M diag(cbar (x) 1)
        = [Dx (rho c h/dt Mx + theta h k_x Kx + theta sigma eps Mx diag(cbar))] (x) Mp
          + [Dx theta h k_s Mx] (x) Kp + (I - Dx) (x) I

is a sum of Kronecker products with circulant phi factors, diagonalized by the real orthogonal DFT basis Q of
the ring: per circumferential mode k one (n_x + 1)-square axial matrix, inverted once.  A solve is then two
small products with Q and one batched matrix-vector product, ~4x cheaper than the sparse LU solve (744 nodes).
Using J_K as the chord matrix adds ||J_K^-1 theta sigma eps D M diag(d)|| <~ theta sigma eps max|d| / (rho c h / dt)
to the contraction rate of the chord iteration; J_K is used only while this bound is below
``_KRONECKER_RATE_LIMIT`` (1e-4; the HST and GR/EP cases at dt = 0.1 s: <= 1e-5, the order of the contraction of
a J(T_lin) that is stale by a few kelvin, same iteration counts), otherwise (long steps, strongly non-uniform
radiation) the exact J(T_lin).  The converged T1 solves the same R(T1) = 0 to
the same tolerance either way; the choice is a function of (T_lin, dt, theta) alone, so the solution path stays
a deterministic function of the state (``get_state``/``set_state``).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Protocol, TypedDict

import numpy as np
import numpy.typing as npt
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .fem1d import FloatArray, axial_matrices, first_harmonic_weights, lit_load_vector, periodic_matrices
from .params import ThermalParams

__all__ = ["ThermalModel", "ThermalSolverError", "ThermalState"]

_CONTRACTION_LIMIT = 0.2  # refactorize when |dT_k| / |dT_{k-1}| exceeds this
_ITER_PER_FACTOR = 8  # refactorize after this many chord iterations on the same factorization
_KRONECKER_RATE_LIMIT = 1e-4  # ring-mean (Kronecker) chord matrix while its added contraction bound is below this
# A chord factorization made for step dt_f serves a step dt with |dt - dt_f| <= CHORD_DT_RTOL dt. A master on a
# uniform grid passes t_(k+1) - t_k, which is h to an ulp of t (0.1, 0.09999999999999998, ...): a relative
# deviation of up to ~2.2e-16 t / h, 1e-12 at t = 500 s with h = 0.1 s, growing with t. Refactorizing for those
# would cost a factorization on most steps. The chord only sets the contraction rate of the modified Newton
# iteration (the residual uses the exact dt, so the converged temperatures are those of dt, to newton_tol); a
# relative change of 1e-6 in its rho c h / dt term changes that rate by ~1e-6 of itself, nothing next to the
# refresh threshold _CONTRACTION_LIMIT. 1e-6 covers grids of up to ~4e9 steps.
CHORD_DT_RTOL = 1e-6
#: the station (and mid-span ring) outputs of :meth:`ThermalModel.station_outputs`, the thermal FMU's array outputs
STATION_OUTPUTS = ("T_mean", "T_pert", "N_T", "M_T_V", "M_T_W", "T_ring")


def chord_serves(dt: float, dt_factorized: float) -> bool:
    """Whether a chord matrix factorized for ``dt_factorized`` serves a Newton step of size ``dt`` (False for
    NaN: never factorized)."""
    return abs(dt - dt_factorized) <= CHORD_DT_RTOL * dt


def _ring_basis(n_phi: int) -> FloatArray:
    """Real orthogonal DFT basis of the ring (columns: constant, cos/sin pairs of mode k, alternating mode for
    even ``n_phi``); it diagonalizes every symmetric circulant matrix of order ``n_phi``."""
    j = np.arange(n_phi)
    cols = [np.full(n_phi, 1.0 / math.sqrt(n_phi))]
    for k in range(1, (n_phi - 1) // 2 + 1):
        a = 2.0 * np.pi * k * j / n_phi
        cols += [math.sqrt(2.0 / n_phi) * np.cos(a), math.sqrt(2.0 / n_phi) * np.sin(a)]
    if n_phi % 2 == 0:
        cols.append((-1.0) ** j / math.sqrt(n_phi))
    return np.ascontiguousarray(np.column_stack(cols))


class _ChordSolver(Protocol):
    """A factorized chord matrix: ``_KroneckerSolver`` or scipy's ``SuperLU`` (``splu``)."""

    def solve(self, r: FloatArray, /) -> FloatArray: ...


# step operators (A, B, A1, Mr, A - B) of ThermalModel._ops, scipy.sparse CSR matrices
_StepOps = tuple[sp.csr_matrix, sp.csr_matrix, sp.csr_matrix, sp.csr_matrix, sp.csr_matrix]
# the stored-state key of ThermalModel._rhs and _initial_residual: bits of T, slope_V_prev; t, dt, theta
_StateKey = tuple[bytes, bytes, float, float, float]


class ThermalState(TypedDict):
    """What :meth:`ThermalModel.get_state` returns: everything the next step depends on."""

    t: float
    T: FloatArray
    slope_V_prev: FloatArray
    slope_W_prev: FloatArray
    T_lin: FloatArray
    fact_dt: float
    fact_theta: float


class _KroneckerSolver:
    """Solver of J_K z = r for the ring-mean chord matrix (module docstring): ``Tinv[k]`` is the inverse of the
    axial matrix of circumferential mode k (column k of ``Q``)."""

    def __init__(self, Q: FloatArray, Tinv: FloatArray) -> None:
        self.Q = Q
        self.Tinv = Tinv
        self._shape = (Tinv.shape[1], Q.shape[0])

    def solve(self, r: FloatArray, /) -> FloatArray:
        """z with J_K z = r (r: nodal vector, node index i_x * n_phi + j_phi)."""
        Y = self.Q.T @ r.reshape(self._shape).T  # (modes, stations)
        Z: FloatArray = np.matmul(self.Tinv, Y[:, :, None])[:, :, 0]
        return (Z.T @ self.Q.T).ravel()


class ThermalSolverError(RuntimeError):
    """Failure of the nonlinear thermal step (NaN/inf or no convergence).  Never a silently wrong value."""

    def __init__(self, message: str, time: float = math.nan, iteration: int = -1, residual: float = math.nan) -> None:
        self.time = float(time)
        self.iteration = int(iteration)
        self.residual = float(residual)
        super().__init__(
            f"{message} (time = {self.time!r} s, iteration = {self.iteration}, residual = {self.residual:.6e})"
        )


def _same_bits(a: npt.ArrayLike, b: npt.ArrayLike) -> bool:
    return np.asarray(a, dtype=np.float64).tobytes() == np.asarray(b, dtype=np.float64).tobytes()


class ThermalModel:
    """Thin-walled boom thermal FE model.

    Node ordering: index = i_x * n_phi + j_phi with axial stations x_i = i L / n_x (the stations shared
    with the beam model) and phi_j = 2 pi j / n_phi (body-fixed, from +Y toward +Z).
    """

    def __init__(self, params: ThermalParams) -> None:
        params.validate()
        self.params = dataclasses.replace(params)  # private copy: build a new model to change parameters
        p = params
        self.n_x = int(p.n_x)
        self.n_phi = int(p.n_phi)
        self.n_stations = self.n_x + 1
        self.n_dof = self.n_stations * self.n_phi
        self.x_stations = np.linspace(0.0, p.L, self.n_stations)
        self.phi_nodes = (2.0 * np.pi / self.n_phi) * np.arange(self.n_phi)
        self.theta = float(p.theta)

        Mx, Kx = axial_matrices(self.n_x, p.L)
        Mp, Kp = periodic_matrices(self.n_phi, p.R)
        self._Mx = Mx
        self._Mx_dense: FloatArray = Mx.toarray()
        self.M: sp.csr_matrix = sp.kron(Mx, Mp, format="csr")  # area mass matrix, int N_i N_j dA
        self.C: sp.csr_matrix = (p.rho * p.c * p.h) * self.M
        self.K: sp.csr_matrix = (
            p.k_axial * p.h * sp.kron(Kx, Mp, format="csr") + p.k_circ * p.h * sp.kron(Mx, Kp, format="csr")
        ).tocsr()
        self._sigeps = p.sigma * p.epsilon
        self._m1: FloatArray = np.asarray(self.M.sum(axis=0)).ravel()  # 1^T M
        self._c1: FloatArray = np.asarray(self.C.sum(axis=0)).ravel()  # 1^T C
        self._f_med: FloatArray = self._sigeps * p.T_med**4 * np.asarray(self.M.sum(axis=1)).ravel()
        self._f_med_sum = float(np.sum(self._f_med))
        self._q_sun = p.alpha_s * p.S0

        # Dirichlet root rows
        self.dirichlet = bool(math.isfinite(p.T_root))
        self._root = np.arange(self.n_phi) if self.dirichlet else np.arange(0)
        free = np.ones(self.n_dof)
        free[self._root] = 0.0
        self._free = free
        self._Dfree: sp.csr_matrix = sp.diags(free, format="csr")
        self._Droot: sp.csr_matrix = sp.diags(1.0 - free, format="csr")

        # thermal loads [N_T; M_T_V; M_T_W] = Lmat T + offset
        w0, wc, ws = first_harmonic_weights(self.n_phi)
        self._w0, self._wc, self._ws = w0, wc, ws
        eye = sp.identity(self.n_stations, format="csr")
        # n_T: axial thermal force of the wall per unit contour length and kelvin (isotropic E alpha_T h; a
        # composite laminate's reduced thermal resultant, computed by beam_fe.laminate and passed as a parameter)
        ea = p.E * p.alpha_T * p.h if p.n_T is None else p.n_T
        self._Lmat: sp.csr_matrix = sp.vstack(
            [
                ea * p.R * sp.kron(eye, sp.csr_matrix(w0[None, :])),
                ea * p.R**2 * sp.kron(eye, sp.csr_matrix(wc[None, :])),
                ea * p.R**2 * sp.kron(eye, sp.csr_matrix(ws[None, :])),
            ],
            format="csr",
        )
        self._Loffset: FloatArray = -(self._Lmat @ np.full(self.n_dof, p.T_reference))

        # ring-mean chord matrix (module docstring): ring basis, eigenvalues of Mp and Kp, dense axial factors
        Q = _ring_basis(self.n_phi)
        mp_d, kp_d = Q.T @ (Mp @ Q), Q.T @ (Kp @ Q)
        self._ring_Q = Q
        self._ring_lam = (np.diag(mp_d).copy(), np.diag(kp_d).copy())
        off = max(
            np.max(np.abs(mp_d - np.diag(self._ring_lam[0]))) / np.max(np.abs(mp_d)),
            np.max(np.abs(kp_d - np.diag(self._ring_lam[1]))) / np.max(np.abs(kp_d)),
        )
        self._kronecker_ok = bool(off < 1e-12)
        self._Kx_dense: FloatArray = Kx.toarray()
        self._Dx = np.ones(self.n_stations)
        if self.dirichlet:
            self._Dx[0] = 0.0
        self._b0_key: _StateKey | None = None
        self._b0: FloatArray | None = None
        self._free_f_med = self._free * self._f_med
        self._r0_key: _StateKey | None = None
        self._r0: tuple[FloatArray, FloatArray] | None = None

        self._ops_cache: dict[tuple[float, float], _StepOps] = {}
        self._g_cache: dict[bytes, FloatArray] = {}
        self._fsol_cache: dict[tuple[bytes, bytes, bytes], FloatArray] = {}
        self._lu: _ChordSolver | None = None
        self._fact_dt = math.nan
        self._fact_theta = math.nan
        self.initialize(0.0, np.zeros(self.n_stations), np.zeros(self.n_stations))

    # ------------------------------------------------------------------ helpers
    def _slope(self, s: npt.ArrayLike, name: str) -> FloatArray:
        a = np.asarray(s, dtype=float)
        if a.shape == (self.n_stations,):
            return a.copy()
        try:
            return np.broadcast_to(a, (self.n_stations,)).copy()
        except ValueError:
            raise ValueError(f"{name} must have shape ({self.n_stations},), got {a.shape}") from None

    MIN_STEPS_PER_REVOLUTION = 20

    def _check_spin_step(self, dt: float) -> None:
        """The heated side moves with the spin (cos(phi + Omega t)): a step must resolve the spin period.
        Refuse steps longer than 1/20 of a revolution (a coarser step would smear the moving heating into a
        wrong mean and phase) and say which step would do."""
        om = abs(self.params.Omega)
        if om > 0.0:
            dt_max = 2.0 * math.pi / om / self.MIN_STEPS_PER_REVOLUTION
            if dt > dt_max * (1 + 1e-12):
                raise ThermalSolverError(
                    f"time step dt = {dt:g} s is too coarse for the spin rate Omega = {self.params.Omega:g} rad/s "
                    f"(period {2 * math.pi / om:g} s): at most {dt_max:g} s "
                    f"({self.MIN_STEPS_PER_REVOLUTION} steps per revolution)",
                    time=self.t + dt,
                    iteration=0,
                )

    @staticmethod
    def _check_dt(dt: float) -> float:
        dt = float(dt)
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"dt = {dt} s is out of range: must be finite and > 0")
        return dt

    def _g(self, t: float) -> FloatArray:
        """Exact circumferential solar load vector g(t) (see fem1d.lit_load_vector), cached by Omega t."""
        shift = self.params.Omega * t
        key = np.float64(shift).tobytes()
        g = self._g_cache.get(key)
        if g is None:
            if len(self._g_cache) > 8:
                self._g_cache.clear()
            g = lit_load_vector(self.n_phi, self.params.R, shift)
            self._g_cache[key] = g
        return g

    def _c_nodes(self, slope_V: FloatArray) -> FloatArray:
        p = self.params
        if p.coupled:
            return np.cos(p.beta - slope_V)
        return np.full(self.n_stations, math.cos(p.beta))

    def solar_load(self, slope_V: npt.ArrayLike, t: float) -> FloatArray:
        """F_sol = alpha_s S0 (Mx c_nodes) kron g(t), c_nodes = cos(beta - V') (coupled) or cos(beta).

        Cached (pure function of the bits of V' and Omega t); callers must not modify the returned array."""
        return self._solar(self._slope(slope_V, "slope_V"), t)

    def _solar(self, sV: FloatArray, t: float) -> FloatArray:
        """:meth:`solar_load` for a validated slope array ``sV`` (float64, shape (n_stations,))."""
        p = self.params
        sun = p.sun_fraction(t)
        key = (sV.tobytes() if p.coupled else b"", np.float64(p.Omega * t).tobytes(), np.float64(sun).tobytes())
        F = self._fsol_cache.get(key)
        if F is None:
            if len(self._fsol_cache) > 8:
                self._fsol_cache.clear()
            F = np.multiply.outer(self._Mx_dense @ self._c_nodes(sV), self._g(t))
            F *= self._q_sun if sun == 1.0 else self._q_sun * sun
            F = F.ravel()
            F.flags.writeable = False
            self._fsol_cache[key] = F
        return F

    def radiation_load(self, T: npt.ArrayLike) -> FloatArray:
        """F_rad = sigma eps (Mx kron Mp) (T^4 - T_med^4)  (group approximation)."""
        T = np.asarray(T, dtype=float)
        F: FloatArray = self._sigeps * (self.M @ (T**4)) - self._f_med
        return F

    def _ops(self, dt: float, theta: float) -> _StepOps:
        """Cached step operators for (dt, theta): A = [D(C/dt + theta K) + P_root, theta sigma eps D M],
        B = D [C/dt - (1 - theta) K, -(1 - theta) sigma eps M]  (D: free-row selector, P_root: root rows);
        returns (A, B, A1, Mr, A - B) with A = [A1, Mr]."""
        key = (float(dt), float(theta))  # positive finite floats: equal values <=> equal bits
        ops = self._ops_cache.get(key)
        if ops is None:
            if len(self._ops_cache) > 4:
                self._ops_cache.clear()
            D = self._Dfree
            A1 = (D @ (self.C / dt + theta * self.K) + self._Droot).tocsr()
            Mr = (D @ ((theta * self._sigeps) * self.M)).tocsr()
            A = sp.hstack([A1, Mr], format="csr")
            B = (
                D @ sp.hstack([self.C / dt - (1.0 - theta) * self.K, (-(1.0 - theta) * self._sigeps) * self.M])
            ).tocsr()
            ops = (A, B, A1, Mr, (A - B).tocsr())
            self._ops_cache[key] = ops
        return ops

    def _rhs(self, dt: float, theta: float, slope_V1: FloatArray) -> FloatArray:
        """b with R(T1) = A [T1; T1^4] - b, from the stored state (t, T, slope_V_prev).

        The part that depends on the stored state only, B [T0; T0^4] + D (F_med + (1 - theta) F_sol(V'_0, t0)),
        is kept for the bits of (T, slope_V_prev, t, dt, theta): the passes of a co-simulation step that restart
        from the same state (rollback) recompute only the new solar load."""
        key: _StateKey = (self.T.tobytes(), self.slope_V_prev.tobytes(), self.t, dt, theta)
        b0 = self._b0
        if b0 is None or self._b0_key != key:  # (b0 is None only before the first call: key None)
            B = self._ops(dt, theta)[1]
            T0 = self.T
            Fs0 = self._solar(self.slope_V_prev, self.t)
            b0 = B @ np.concatenate([T0, T0**4]) + self._free * (self._f_med + (1.0 - theta) * Fs0)
            self._b0 = b0
            self._b0_key = key
        Fs1 = self._solar(slope_V1, self.t + dt)
        b = b0 + self._free * (theta * Fs1)
        if self.dirichlet:
            b[self._root] = self.params.T_root
        return b

    def _initial_residual(self, dt: float, theta: float, slope_V1: FloatArray) -> tuple[FloatArray, FloatArray]:
        """``(r0, x0)``: x0 = [T0; T0^4] of the stored state and the residual r0 = A x0 - b of the step to
        t + dt (b of :meth:`_rhs`), formed as (A - B) x0 - D (F_med + (1 - theta) F_sol0 + theta F_sol1) with
        the root rows T0 - T_root. The state part is kept for the bits of (T, slope_V_prev, t, dt, theta), so
        a rollback pass costs no matrix product for it; the chord iterates then need r(x) = r0 + A (x - x0)
        only (one product per iteration after the first)."""
        key: _StateKey = (self.T.tobytes(), self.slope_V_prev.tobytes(), self.t, dt, theta)
        r0 = self._r0
        if r0 is None or self._r0_key != key:  # (r0 is None only before the first call: key None)
            T0 = self.T
            x0 = np.concatenate([T0, T0**4])
            c0: FloatArray = self._ops(dt, theta)[4] @ x0
            c0 -= self._free_f_med
            c0 -= self._free_solar(self.slope_V_prev, self.t, 1.0 - theta)
            if self.dirichlet:
                c0[self._root] -= self.params.T_root
            r0 = (c0, x0)
            self._r0 = r0
            self._r0_key = key
        c0, x0 = r0
        return c0 - self._free_solar(slope_V1, self.t + dt, theta), x0

    def _free_solar(self, sV: FloatArray, t: float, weight: float) -> FloatArray:
        """``weight D F_sol(V', t)`` (D: free-row selector) as one outer product
        (Dx Mx c_nodes) (x) (weight alpha_s S0 g(t)); equal to ``weight * D @ solar_load(sV, t)`` up to rounding."""
        sun = self.params.sun_fraction(t)
        q = weight * self._q_sun if sun == 1.0 else weight * (self._q_sun * sun)
        return np.multiply.outer(self._Dx * (self._Mx_dense @ self._c_nodes(sV)), q * self._g(t)).ravel()

    def _kronecker_solver(self, c: FloatArray, dt: float, theta: float) -> _KroneckerSolver | None:
        """Solver of the ring-mean chord matrix J_K for the radiation tangent coefficients ``c`` (= 4 T_lin^3),
        or None if its added contraction bound theta sigma eps max|c - cbar| / (rho c h / dt) exceeds
        ``_KRONECKER_RATE_LIMIT`` (module docstring)."""
        if not self._kronecker_ok:
            return None
        p = self.params
        cr = c.reshape(self.n_stations, self.n_phi)
        with np.errstate(invalid="ignore", over="ignore"):  # a non-finite T_lin: the exact path reports it
            cbar = cr.mean(axis=1)
            spread = float(np.max(np.abs(cr - cbar[:, None])))
        cap = p.rho * p.c * p.h / dt
        if not (math.isfinite(spread) and theta * self._sigeps * spread <= _KRONECKER_RATE_LIMIT * cap):
            return None
        Dx = self._Dx[:, None]
        Mx = self._Mx_dense
        P = Dx * (cap * Mx + (theta * p.k_axial * p.h) * self._Kx_dense + (theta * self._sigeps) * (Mx * cbar[None, :]))
        Qx = Dx * ((theta * p.k_circ * p.h) * Mx)
        lam_m, lam_k = self._ring_lam
        Tk = lam_m[:, None, None] * P + lam_k[:, None, None] * Qx + np.diag(1.0 - self._Dx)[None, :, :]
        try:
            Tinv = np.linalg.inv(Tk)
        except np.linalg.LinAlgError:
            return None
        if not np.all(np.isfinite(Tinv)):
            return None
        return _KroneckerSolver(self._ring_Q, np.ascontiguousarray(Tinv))

    def _factorize(self, T_lin: FloatArray, dt: float, theta: float) -> _ChordSolver:
        """Factorize the chord matrix at ``T_lin`` for (dt, theta); store it and return it."""
        c = 4.0 * np.asarray(T_lin, dtype=float) ** 3
        solver: _ChordSolver | None = self._kronecker_solver(c, dt, theta)
        if solver is None:
            _, _, A1, Mr, _ = self._ops(dt, theta)
            J = (A1 + Mr @ sp.diags(c)).tocsc()
            solver = spla.splu(J, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.1, options={"SymmetricMode": True})
        self._lu = solver
        self.T_lin = np.array(T_lin, dtype=float)
        self._fact_dt = float(dt)
        self._fact_theta = float(theta)
        return solver

    # ------------------------------------------------------------------ state
    def initialize(self, t0: float, slope_V: npt.ArrayLike, slope_W: npt.ArrayLike) -> None:
        """Reset t = t0, T = T0 (eq. (2); T_root at the root nodes if given), store the slopes as previous."""
        p = self.params
        self.t = float(t0)
        T = np.full(self.n_dof, float(p.T0))
        if self.dirichlet:
            T[self._root] = p.T_root
        self.T = T
        self.slope_V_prev = self._slope(slope_V, "slope_V")
        self.slope_W_prev = self._slope(slope_W, "slope_W")
        self.T_lin = T.copy()
        self._lu = None
        self._fact_dt = math.nan
        self._fact_theta = math.nan

    def get_state(self) -> ThermalState:
        """Copies of everything the next step depends on (plain floats and float64 arrays,
        .npz-serializable)."""
        return {
            "t": float(self.t),
            "T": self.T.copy(),
            "slope_V_prev": self.slope_V_prev.copy(),
            "slope_W_prev": self.slope_W_prev.copy(),
            "T_lin": self.T_lin.copy(),
            "fact_dt": float(self._fact_dt),
            "fact_theta": float(self._fact_theta),
        }

    def set_state(self, state: Mapping[str, object]) -> None:
        """Restore a state from get_state(); refactorize iff T_lin/dt/theta differ bit-wise from the current
        factorization (so the solution path is a deterministic function of the state)."""

        def arr(name: str) -> FloatArray:
            a = np.array(state[name], dtype=float)
            n = self.n_stations if name.startswith("slope") else self.n_dof
            if a.shape != (n,):
                raise ValueError(f"state[{name!r}] must have shape ({n},), got {a.shape}")
            return a

        T, sV, sW, T_lin = arr("T"), arr("slope_V_prev"), arr("slope_W_prev"), arr("T_lin")
        fdt = float(np.asarray(state["fact_dt"]))
        fth = float(np.asarray(state["fact_theta"]))
        self._install(float(np.asarray(state["t"])), T, sV, sW, T_lin, fdt, fth)

    def set_own_state(self, state: ThermalState) -> None:
        """:meth:`set_state` of a state that :meth:`get_state` of this model returned, without the checks (its
        fields have the right types and shapes): copies of its arrays, bit-exact."""
        self._install(
            state["t"],
            state["T"].copy(),
            state["slope_V_prev"].copy(),
            state["slope_W_prev"].copy(),
            state["T_lin"].copy(),
            state["fact_dt"],
            state["fact_theta"],
        )

    def _install(
        self, t: float, T: FloatArray, sV: FloatArray, sW: FloatArray, T_lin: FloatArray, fdt: float, fth: float
    ) -> None:
        """Take the fields of a state (owned arrays); refactorize iff (T_lin, dt, theta) differ bit-wise."""
        self.t = t
        self.T, self.slope_V_prev, self.slope_W_prev = T, sV, sW
        if math.isnan(fdt):
            self._lu = None
            self._fact_dt = math.nan
            self._fact_theta = math.nan
            self.T_lin = T_lin
            return
        same = (
            self._lu is not None
            and _same_bits(T_lin, self.T_lin)
            and _same_bits(fdt, self._fact_dt)
            and _same_bits(fth, self._fact_theta)
        )
        if not same:
            self._factorize(T_lin, fdt, fth)
        self.T_lin = T_lin

    # ------------------------------------------------------------------ time stepping
    def step(self, dt: float, slope_V: npt.ArrayLike, slope_W: npt.ArrayLike) -> int:
        """Advance one theta-method step t -> t + dt with the slope inputs of the new time; return the number
        of chord-Newton iterations.  Raises ThermalSolverError on NaN/inf or non-convergence."""
        dt = self._check_dt(dt)
        self._check_spin_step(dt)
        sV = self._slope(slope_V, "slope_V")
        sW = self._slope(slope_W, "slope_W")
        theta = self.theta
        p = self.params
        t1 = self.t + dt
        A = self._ops(dt, theta)[0]
        r0, x0 = self._initial_residual(dt, theta, sV)
        lu = self._lu
        if lu is None or not chord_serves(dt, self._fact_dt) or theta != self._fact_theta:
            lu = self._factorize(self.T, dt, theta)
        n = self.n_dof
        x = x0.copy()
        Tk = x[:n]
        T4 = x[n:]
        dx = np.empty(2 * n)
        tol = p.newton_tol
        prev = math.inf
        since = 0
        r = r0
        nrm = math.nan
        for k in range(1, int(p.max_newton) + 1):
            if k > 1:  # r(x) = r0 + A (x - x0): R(T1) = A [T1; T1^4] - b is affine in [T1; T1^4]
                np.power(Tk, 4, out=T4)
                np.subtract(x, x0, out=dx)
                r = A @ dx
                r += r0
            dT = lu.solve(r)
            nrm = float(np.abs(dT).max())
            if since > 0 and (nrm > _CONTRACTION_LIMIT * prev or since >= _ITER_PER_FACTOR or not math.isfinite(nrm)):
                # chord contraction too slow (or diverging): refactorize at the current iterate and take the
                # full Newton increment from it instead
                lu = self._factorize(Tk, dt, theta)
                since = 0
                dT = lu.solve(r)
                nrm = float(np.abs(dT).max())
            if not math.isfinite(nrm):  # a non-finite residual gives a non-finite increment as well
                raise ThermalSolverError(
                    "thermal step produced NaN/inf", time=t1, iteration=k, residual=float(np.max(np.abs(r)))
                )
            Tk -= dT
            since += 1
            # stop when the increment, or the error estimate of the contracting chord iteration
            # rate/(1 - rate) |dT_k| (rate = |dT_k|/|dT_k-1|, Hairer & Wanner IV.8), is below the tolerance
            rate = nrm / prev if since > 1 and prev > 0 else 1.0
            if nrm <= tol or (rate < 0.5 and rate / (1.0 - rate) * nrm <= tol):
                self.t = t1
                self.T = Tk.copy()
                self.slope_V_prev = sV
                self.slope_W_prev = sW
                return k
            prev = nrm
        raise ThermalSolverError(
            f"thermal Newton did not converge to max|dT| <= {tol:g} K in "
            f"{int(p.max_newton)} iterations (last max|dT| = {nrm:.3e} K)",
            time=t1,
            iteration=int(p.max_newton),
            residual=float(np.max(np.abs(r))),
        )

    # ------------------------------------------------------------------ monolithic interface
    def residual(self, T1: npt.ArrayLike, slope_V1: npt.ArrayLike, dt: float) -> FloatArray:
        """R(T1) of the theta-step from the stored state to t + dt (root rows: T1 - T_root)."""
        dt = self._check_dt(dt)
        self._check_spin_step(dt)
        T1 = np.asarray(T1, dtype=float)
        A = self._ops(dt, self.theta)[0]
        b = self._rhs(dt, self.theta, self._slope(slope_V1, "slope_V1"))
        R: FloatArray = A @ np.concatenate([T1, T1**4]) - b
        return R

    def jacobian_T(self, T1: npt.ArrayLike, dt: float) -> sp.csr_matrix:
        """Exact dR/dT1 = C/dt + theta (K + 4 sigma eps M diag(T1^3)), identity rows at the Dirichlet
        root nodes."""
        dt = self._check_dt(dt)
        T1 = np.asarray(T1, dtype=float)
        _, _, A1, Mr, _ = self._ops(dt, self.theta)
        return (A1 + Mr @ sp.diags(4.0 * T1**3)).tocsr()

    def jacobian_slope(self, slope_V1: npt.ArrayLike, dt: float) -> sp.csr_matrix:
        """dR/dV'_1 = -theta alpha_s S0 (Mx diag(sin(beta - V'_1))) kron g(t + dt)  (n_dof x n_stations);
        zero when uncoupled and on Dirichlet rows."""
        dt = self._check_dt(dt)
        sV = self._slope(slope_V1, "slope_V1")
        p = self.params
        if not p.coupled:
            return sp.csr_matrix((self.n_dof, self.n_stations))
        g = self._g(self.t + dt)
        sun = p.sun_fraction(self.t + dt)
        dF = sp.kron(self._Mx @ sp.diags(np.sin(p.beta - sV)), sp.csr_matrix(g[:, None]))
        q = self._q_sun if sun == 1.0 else self._q_sun * sun
        return (self._Dfree @ ((-self.theta * q) * dF)).tocsr()

    def commit(self, T1: npt.ArrayLike, slope_V1: npt.ArrayLike, slope_W1: npt.ArrayLike, dt: float) -> None:
        """Accept T1 as the state at t + dt exactly as step() would (the factorization is left unchanged)."""
        dt = self._check_dt(dt)
        T1 = np.array(T1, dtype=float)
        if T1.shape != (self.n_dof,):
            raise ValueError(f"T1 must have shape ({self.n_dof},), got {T1.shape}")
        if not np.all(np.isfinite(T1)):
            raise ThermalSolverError("commit of a non-finite temperature field", time=self.t + dt, iteration=0)
        sV = self._slope(slope_V1, "slope_V1")
        sW = self._slope(slope_W1, "slope_W1")
        self.t = self.t + dt
        self.T = T1
        self.slope_V_prev = sV
        self.slope_W_prev = sW

    # ------------------------------------------------------------------ outputs
    def load_operator(self) -> tuple[sp.csr_matrix, FloatArray]:
        """(Lmat, offset) with [N_T; M_T_V; M_T_W] = Lmat @ T + offset (3 n_stations rows), exact for the
        piecewise-linear-in-phi field:  N_T = int E alpha_T (T - T_ref) dA,
        M_T_V = int E alpha_T (T - T_ref) y dA,
        M_T_W = int E alpha_T (T - T_ref) z dA,  dA = R h dphi,  y = R cos(phi), z = R sin(phi)."""
        return self._Lmat.copy(), self._Loffset.copy()

    def outputs(self) -> dict[str, FloatArray]:
        """Station outputs: T_mean, T_c, T_s (T ~ T_mean + T_c cos(phi) + T_s sin(phi)),
        T_pert = hypot(T_c, T_s), N_T, M_T_V = pi E alpha_T R^2 h T_c, M_T_W = pi E alpha_T R^2 h T_s; and
        T_ring, the nodal temperatures around the mid-span section (station n_x // 2, at phi_nodes)."""
        n, m = self.n_stations, self.n_phi
        out = {name: np.empty(m if name == "T_ring" else n) for name in (*STATION_OUTPUTS, "T_c", "T_s")}
        self.station_outputs(out)
        return out

    def station_outputs(self, out: Mapping[str, FloatArray]) -> None:
        """Write the station outputs of :meth:`outputs` into the arrays ``out[name]`` (for ``name`` in
        :data:`STATION_OUTPUTS`, and T_c, T_s when ``out`` has them): an FMU's output store, without temporaries."""
        Tm = self.T.reshape(self.n_stations, self.n_phi)
        np.matmul(Tm, self._w0, out=out["T_mean"])
        out["T_mean"] /= 2.0 * np.pi
        T_c = Tm @ self._wc
        T_c /= np.pi
        T_s = Tm @ self._ws
        T_s /= np.pi
        np.hypot(T_c, T_s, out=out["T_pert"])
        if "T_c" in out:
            out["T_c"][:] = T_c
            out["T_s"][:] = T_s
        loads = self._Lmat @ self.T
        loads += self._Loffset
        n = self.n_stations
        out["N_T"][:] = loads[:n]
        out["M_T_V"][:] = loads[n : 2 * n]
        out["M_T_W"][:] = loads[2 * n :]
        out["T_ring"][:] = Tm[self.n_stations // 2]

    def scalar_outputs(self) -> dict[str, float]:
        """Scalar diagnostics: T_max, T_min (K), absorbed_power, emitted_power (W)."""
        return {**self.temperature_range(), **self.powers()}

    def temperature_range(self) -> dict[str, float]:
        """T_max, T_min (K): the extremes of the nodal wall temperatures."""
        return {"T_max": float(self.T.max()), "T_min": float(self.T.min())}

    def powers(self) -> dict[str, float]:
        """absorbed_power (the solar load at the present slopes) and emitted_power (net radiation), W."""
        return {"absorbed_power": self._absorbed(), "emitted_power": self._emitted()}

    def energy(self) -> dict[str, float]:
        """stored = 1^T C T (J), absorbed = 1^T F_sol(V'_prev, t) (W), emitted = 1^T F_rad(T) (W)."""
        return {"stored": float(self._c1 @ self.T), "absorbed": self._absorbed(), "emitted": self._emitted()}

    def _absorbed(self) -> float:
        return float(np.sum(self.solar_load(self.slope_V_prev, self.t)))

    def _emitted(self) -> float:
        return float(self._sigeps * (self._m1 @ self.T**4) - self._f_med_sum)
