"""The monolithic reference: Newton–Raphson on the coupled thermal + structural unknowns at every
Newmark step (Ko & Kim, "Governing Equation": eqs. (12) and (13) solved simultaneously).

Unknowns of the step t -> t + dt: the nodal temperatures T1 and the beam displacements u1. Residuals:

    R_T(T1, u1) = thermal theta-method residual of eq. (12) with the slopes s1 = S_V u1 in the heating
                  cos(beta - s1) (``ThermalModel.residual``)
    R_U(T1, u1) = K_eff u1 - b - G (L T1 + l0)        (Newmark average acceleration, eq. (13))

with L, l0 the thermal-load operator of the thermal model, G the load operator and S the slope
operator of the beam. The Jacobian

    J = [[dR_T/dT1, dR_T/ds1 S_V],
         [-G L,      K_eff     ]]

(with a spacecraft bus, u holds the bus attitude too and S gives the slopes in the sun's frame:
:class:`thermoflutter.analysis.spacecraft.BeamOnBus`)
is factorized with a sparse LU and reused while the iteration contracts fast (modified Newton,
refreshed when the contraction ratio exceeds 0.2, after 8 iterations, or when dt changes by more than
thermal_fe.CHORD_DT_RTOL: not for the ulp-level differences of a uniform grid's steps). The same
discrete equations are what the FMUs solve, so a converged Gauss–Seidel co-simulation reproduces this
solution to the coupling tolerance.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from beam_fe import N_FREQUENCY_OUTPUTS, BeamModel
from thermal_fe import ThermalModel, chord_serves
from thermoflutter.analysis.spacecraft import BeamOnBus


class MonolithicError(RuntimeError):
    """Newton did not converge (or produced non-finite values) in a monolithic step."""

    def __init__(self, message: str, time: float, iteration: int, residual: float) -> None:
        super().__init__(message)
        self.time = time
        self.iteration = iteration
        self.residual = residual


class MonolithicSolver:
    """Coupled thermal + structural time stepping with Newton–Raphson per Newmark step."""

    def __init__(
        self,
        thermal: ThermalModel,
        beam: BeamModel | BeamOnBus,
        tol_T: float = 1e-11,
        tol_u: float = 1e-12,
        max_iterations: int = 50,
    ) -> None:
        if thermal.n_stations != beam.n_stations:
            raise ValueError(
                f"thermal model has {thermal.n_stations} stations but the beam has "
                f"{beam.n_stations}; both must use the same number of axial elements"
            )
        self.thermal = thermal
        self.beam = beam
        self.tol_T = tol_T
        self.tol_u = tol_u
        self.max_iterations = max_iterations
        self.L, self.l0 = thermal.load_operator()
        self.L = sp.csr_matrix(self.L)
        self._set_slope_operator(0.0)
        G = beam.G.toarray() if sp.issparse(beam.G) else np.asarray(beam.G)
        self.G = sp.csr_matrix(G)
        self.GL = sp.csr_matrix(self.G @ self.L)
        self._lu = None
        self._lu_dt = math.nan  # the step size the chord LU was made for (NaN: none)
        self._keff_cache: dict[float, np.ndarray] = {}
        self.nT = thermal.n_dof
        self.nU = beam.n_free
        self.t = 0.0
        self.last_iterations = 0

    def _set_slope_operator(self, t: float) -> None:
        """Inertial slopes = S_in(t) u: the beam works in the body frame when it spins, the heating needs
        the inertial slope (beam_fe.spin.body_to_inertial, the same transformation the structural FMU applies
        to its outputs)."""
        n_st = self.beam.n_stations
        S = np.asarray(self.beam.inertial_slope_operator(t))
        self.S_V = sp.csr_matrix(S[:n_st])
        self.S_W = sp.csr_matrix(S[n_st:])

    def initialize(self, t0: float) -> None:
        """Thermal first (undeformed beam: zero slopes), then the beam with the thermal loads at t0."""
        n_st = self.beam.n_stations
        self._set_slope_operator(t0)
        self.thermal.initialize(t0, np.zeros(n_st), np.zeros(n_st))
        self.beam.initialize(t0, self.loads(self.thermal.T))
        self.t = float(t0)

    def loads(self, T: np.ndarray) -> np.ndarray:
        return self.L @ T + self.l0

    def _keff(self, dt: float) -> np.ndarray:
        """K_eff of the exact dt (it enters the residual), for the few step sizes of a uniform grid
        (t_(k+1) - t_k: h to an ulp of t, a few values at a time)."""
        K = self._keff_cache.get(dt)
        if K is None:
            if len(self._keff_cache) >= 8:
                self._keff_cache.pop(next(iter(self._keff_cache)))
            K = self._keff_cache[dt] = effective_matrix(self.beam, dt)
        return K

    def _factorize(self, T1: np.ndarray, sV1: np.ndarray, dt: float) -> None:
        Keff = sp.csr_matrix(self._keff(dt))
        J_T = self.thermal.jacobian_T(T1, dt)
        J_s = self.thermal.jacobian_slope(sV1, dt)
        J = sp.bmat([[J_T, sp.csr_matrix(J_s) @ self.S_V], [-self.GL, Keff]], format="csc")
        self._lu = splu(J)
        self._lu_dt = dt

    def step(self, dt: float) -> int:
        """One coupled step; returns the number of Newton iterations."""
        th, bm = self.thermal, self.beam
        if bm.Omega != 0.0:
            self._set_slope_operator(self.t + dt)
        b = bm.predictor_rhs(dt)
        Keff = self._keff(dt)
        T1 = th.T.copy()
        u1 = bm.u.copy()
        t1 = self.t + dt
        prev = math.inf
        refreshed = False
        if self._lu is None or not chord_serves(dt, self._lu_dt):  # the Newton chord, as in the thermal FMU
            self._factorize(T1, self.S_V @ u1, dt)
            refreshed = True
        for k in range(1, self.max_iterations + 1):
            sV1 = self.S_V @ u1
            r_T = th.residual(T1, sV1, dt)
            r_U = Keff @ u1 - b - self.G @ self.loads(T1)
            rhs = np.concatenate([r_T, r_U])
            if not np.all(np.isfinite(rhs)):
                raise MonolithicError(
                    f"monolithic Newton: non-finite residual at t = {t1:g} s, iteration {k}", t1, k, math.nan
                )
            dz = self._lu.solve(rhs)
            dT, du = dz[: self.nT], dz[self.nT :]
            T1 -= dT
            u1 -= du
            nT = float(np.max(np.abs(dT)))
            nu = float(np.max(np.abs(du)))
            # at long steps K_eff ~ K is ill-conditioned and the double-precision structural residual has a
            # rounding floor ~ eps cond(K) |u|: once the update stops contracting there (nT within 1e3 tol_T,
            # du within 1e-8 |u|), the iterate is converged to rounding; u1 is recomputed below anyway
            stalled = (
                (k > 3 and nT / prev > 0.5 and nT <= 1e3 * self.tol_T and nu <= 1e-8 * float(np.max(np.abs(u1))))
                if math.isfinite(prev)
                else False
            )
            if (nT <= self.tol_T and nu <= self.tol_u) or stalled:
                self.last_iterations = k
                # the structural block is linear: take u1 from the beam's own (refined) Newmark solve with
                # the converged loads, exactly as the structural FMU computes it
                loads1 = self.loads(T1)
                u1 = bm.effective_solve(dt, b + self.G @ loads1)
                th.commit(T1, self.S_V @ u1, self.S_W @ u1, dt)
                bm.commit(u1, dt, loads1)
                self.t = t1
                return k
            ratio = nT / prev if prev > 0 else 0.0
            prev = nT
            if (ratio > 0.2 or k >= 8) and not refreshed:
                self._factorize(T1, self.S_V @ u1, dt)
                refreshed = True
                prev = math.inf
        raise MonolithicError(
            f"monolithic Newton did not converge at t = {t1:g} s after {self.max_iterations} iterations "
            f"(last |dT| = {nT:.3e} K, |du| = {nu:.3e} m)",
            t1,
            self.max_iterations,
            nT,
        )

    # ------------------------------------------------------------------------------------ outputs
    def outputs(self) -> dict[str, dict]:
        """Outputs by component, with the FMUs' variable names (thermal: T_mean, ..., T_max; structure:
        slope_V, ..., tip_V, root_force_U, ..., root_torque, momentum_U, ...; with a bus, bus: attitude_V, ...)."""
        out = {
            "thermal": {
                **self.thermal.outputs(),
                **self.thermal.scalar_outputs(),
                "newton_iterations": float(self.last_iterations),
            },
            "structure": {
                **self.beam.outputs(),
                **self.beam.root_loads(),
                **self.beam.momentum(),
                "frequency_hz": self._frequencies(),
            },
        }
        if isinstance(self.beam, BeamOnBus):
            out["bus"] = self.beam.bus.outputs()
        return out

    def _frequencies(self) -> np.ndarray:
        """The structural FMU's ``frequency_hz[k]`` outputs (its six lowest natural frequencies), computed once."""
        cached = getattr(self, "_frequency_cache", None)
        if cached is None:
            n = N_FREQUENCY_OUTPUTS
            f = np.zeros(n)
            got = self.beam.frequencies_hz(n)
            f[: len(got)] = got
            self._frequency_cache = cached = f
        return cached

    def sample(self, variables: list[tuple[str, str]]) -> np.ndarray:
        """Values of (component, variable) pairs such as ("thermal", "T_mean[3]"), ("structure", "tip_V")."""
        out = self.outputs()
        return np.array([_lookup(out[c], v) for c, v in variables])


def effective_matrix(beam: BeamModel | BeamOnBus, dt: float) -> np.ndarray:
    """Newmark average-acceleration effective stiffness K + (2/dt) C + (4/dt^2) M."""
    if isinstance(beam, BeamOnBus):
        return beam.effective_matrix(dt)
    K, C, M = (m.toarray() if sp.issparse(m) else np.asarray(m) for m in (beam.K, beam.C, beam.M))
    return K + (2.0 / dt) * C + (4.0 / dt**2) * M


def _lookup(outputs: dict, variable: str) -> float:
    if variable.endswith("]"):
        base, idx = variable[:-1].split("[")
        return float(outputs[base][int(idx) - 1])
    return float(outputs[variable])
