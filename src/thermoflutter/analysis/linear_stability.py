"""Full-model linear stability: the coupled thermal + structural FE system linearized about
its steady state, and its eigenvalues.

Steady state (coupled): K_T T + F_rad(T) = F_sol(S_V u) and K u = G (L T + l0), solved by Newton (the
monolithic residuals with backward Euler and an infinite step). Linearized about (T*, u*):

    C_T dT' = -(K_T + J_rad(T*)) dT - J_s S_V du           (J_s = -dF_sol/dslope, eq. (12))
    M du'' + C du' + K du = G L dT                          (eq. (13))

i.e. B x' = A x with x = (dT, du, dv), B = diag(C_T, I, M). The eigenvalue next to i omega_1 (shift-invert
with a sparse LU of A - sigma B) is the thermal-flutter mode of the discretized model; its real part is the
exact growth rate of the FE model, to be compared with the one-mode estimate of eq. (15).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

BIG_DT = 1e15


@dataclasses.dataclass
class LinearStability:
    eigenvalue: complex
    growth_rate_1_s: float
    frequency_rad_s: float
    T_mean_K: float
    tip_V_m: float
    eigenvalues: np.ndarray

    def as_dict(self) -> dict:
        return {
            "growth_rate_1_s": self.growth_rate_1_s,
            "frequency_rad_s": self.frequency_rad_s,
            "T_mean_K": self.T_mean_K,
            "steady_tip_V_m": self.tip_V_m,
        }


def coupled_steady_state(thermal, beam, tol: float = 1e-9, max_iterations: int = 40):
    """(T*, u*) of the coupled steady problem: the structure is linear and static, u = K^-1 G (L T + l0), so
    Newton runs on T alone with the exact Jacobian J_T + J_s S_V K^-1 G L (dense, n_T x n_T)."""
    import scipy.linalg as sla

    from thermoflutter.analysis.stability import march_to_steady

    n_st = beam.n_stations
    march_to_steady(thermal)
    L, l0 = thermal.load_operator()
    L = np.asarray(L.toarray())
    S_V = np.asarray(beam.S)[:n_st]
    kf = sla.cho_factor(beam.K)
    P = sla.cho_solve(kf, beam.G @ L)  # u = P T + p0
    p0 = sla.cho_solve(kf, beam.G @ l0)
    Q, q0 = S_V @ P, S_V @ p0  # slopes = Q T + q0
    T = thermal.T.copy()
    for _ in range(max_iterations):
        sV = Q @ T + q0
        r = thermal.residual(T, sV, BIG_DT)
        J = thermal.jacobian_T(T, BIG_DT).toarray() + thermal.jacobian_slope(sV, BIG_DT).toarray() @ Q
        dT = np.linalg.solve(J, r)
        T -= dT
        if np.max(np.abs(dT)) < tol:
            return T, P @ T + p0
    raise RuntimeError(f"coupled steady state did not converge in {max_iterations} Newton iterations")


def linear_stability(thermal_params, beam_params, section=None, n_modes: int = 40, bus_params=None) -> LinearStability:
    """Eigenvalues of the coupled FE model linearized about its steady state; the structure is expanded in
    its lowest ``n_modes`` modes (mass-normalized; the thermal field keeps every DOF). With ``bus_params``
    (bus_dynamics.BusParams) the boom sits on the rigid bus: the structure is the boom + bus model
    (thermoflutter.analysis.spacecraft.BeamOnBus, its rigid-body modes included) and the heating sees the slopes
    in the sun's frame, V' + theta_bus. The steady state is the clamped boom's (the thermal loads are internal: no
    torque reaches the bus at rest, so a bus at rest stays at theta = 0)."""
    from beam_fe import BeamModel
    from thermal_fe import ThermalModel

    th = ThermalModel(dataclasses.replace(thermal_params, theta=1.0, newton_tol=1e-8))
    beam = BeamModel(beam_params, section=section)
    if beam.Omega != 0.0:
        raise ValueError("linear_stability is for the non-spinning boom (Omega = 0)")
    T, u = coupled_steady_state(th, beam)
    n_st = beam.n_stations
    L, _l0 = th.load_operator()
    if bus_params is None:
        S, G, C = np.asarray(beam.S), beam.G, beam.C
        omega, phi = beam.eigensolution(n_modes)
        omega_ref = float(omega[0])
        z = u
    else:
        from bus_dynamics import BusModel
        from thermoflutter.analysis.spacecraft import BeamOnBus

        system = BeamOnBus(beam, BusModel(bus_params))
        S, G, C = system.S, system.G, system.C
        omega, phi = system.mode_basis(n_modes)
        omega_ref = system.first_boom_frequency()
        z = np.concatenate([u, np.zeros(2)])
    S_V = S[:n_st]
    m = omega.size
    J_T = th.jacobian_T(T, BIG_DT)
    J_s = th.jacobian_slope(S_V @ z, BIG_DT).toarray()
    cap = spla.splu(sp.csc_matrix(th.C))
    a11 = -cap.solve(J_T.toarray())
    a12 = -cap.solve(J_s @ (S_V @ phi))
    a31 = phi.T @ (G @ L.toarray())
    cm = phi.T @ C @ phi
    nT = T.size
    A = np.zeros((nT + 2 * m, nT + 2 * m))
    A[:nT, :nT] = a11
    A[:nT, nT : nT + m] = a12
    A[nT : nT + m, nT + m :] = np.eye(m)
    A[nT + m :, :nT] = a31
    A[nT + m :, nT : nT + m] = -np.diag(omega**2)
    A[nT + m :, nT + m :] = -cm
    lam = np.linalg.eigvals(A)
    near = lam[np.abs(np.abs(lam.imag) - omega_ref) < 0.05 * omega_ref]
    k = int(np.argmax(near.real))
    tip = float(beam.tip["tip_V"] @ u)
    return LinearStability(complex(near[k]), float(near[k].real), float(abs(near[k].imag)), float(np.mean(T)), tip, lam)
