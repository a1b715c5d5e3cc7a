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

from thermoflutter.analysis.stability import (
    BIG_DT,
    NEUTRAL_GROWTH_PER_RADIAN,
    check_heated,
    check_not_spinning,
    steady_temperature,
)

#: the boom's two bending planes and the tip displacement of each (beam_fe: V lateral, W transverse)
PLANES = {"lateral": "V", "transverse": "W"}


@dataclasses.dataclass
class LinearStability:
    eigenvalue: complex
    growth_rate_1_s: float
    frequency_rad_s: float
    T_mean_K: float
    tip_V_m: float
    eigenvalues: np.ndarray
    # the bending plane of the least stable mode near omega_1 (that of ``eigenvalue``): "lateral" (V, the plane
    # of the solar heating's slope feedback, eq. (15)'s mode), "transverse" (W, no feedback: -zeta omega), or
    # "lateral and transverse" (a double eigenvalue: no feedback to tell the planes apart); "" when not asked
    plane: str = "lateral"
    # the least stable lateral mode near omega_1, the one eq. (15) describes (``eigenvalue`` when it is lateral)
    lateral_eigenvalue: complex | None = None

    def as_dict(self) -> dict:
        return {
            "growth_rate_1_s": self.growth_rate_1_s,
            "frequency_rad_s": self.frequency_rad_s,
            "T_mean_K": self.T_mean_K,
            "steady_tip_V_m": self.tip_V_m,
            "plane": self.plane,
            "lateral_growth_rate_1_s": None if self.lateral_eigenvalue is None else self.lateral_eigenvalue.real,
        }


def coupled_steady_state(thermal, beam, tol: float = 1e-9, max_iterations: int = 40):
    """(T*, u*) of the coupled steady problem: the structure is linear and static, u = K^-1 G (L T + l0), so
    Newton runs on T alone with the exact Jacobian J_T + J_s S_V K^-1 G L (dense, n_T x n_T;
    :func:`~thermoflutter.analysis.stability.steady_temperature`, whose SteadyStateError it raises)."""
    import scipy.linalg as sla

    n_st = beam.n_stations
    L, l0 = thermal.load_operator()
    L = np.asarray(L.toarray())
    S_V = np.asarray(beam.S)[:n_st]
    kf = sla.cho_factor(beam.K)
    P = sla.cho_solve(kf, beam.G @ L)  # u = P T + p0
    p0 = sla.cho_solve(kf, beam.G @ l0)
    T = steady_temperature(thermal, (S_V @ P, S_V @ p0), tol, max_iterations)  # slopes = Q T + q0
    return T, P @ T + p0


def linear_stability(thermal_params, beam_params, section=None, n_modes: int = 40, bus_params=None) -> LinearStability:
    """Eigenvalues of the coupled FE model linearized about its steady state; the structure is expanded in
    its lowest ``n_modes`` modes (mass-normalized; the thermal field keeps every DOF). With ``bus_params``
    (bus_dynamics.BusParams) the boom sits on the rigid bus: the structure is the boom + bus model
    (thermoflutter.analysis.spacecraft.BeamOnBus, its rigid-body modes included) and the heating sees the slopes
    in the sun's frame, V' + theta_bus. The steady state is the clamped boom's (the thermal loads are internal: no
    torque reaches the bus at rest, so a bus at rest stays at theta = 0)."""
    return LinearModel(thermal_params, beam_params, section, n_modes, bus_params).solve(float(beam_params.zeta))


class LinearModel:
    """The linearized system B x' = A(zeta) x of :func:`linear_stability`, built once for the boom's own zeta: A
    depends on the modal damping ratio only through the damping block, which is linear in zeta
    (modal_damping_matrix), so the damping boundary (:meth:`critical_damping`) costs one eigenvalue problem per
    trial zeta."""

    def __init__(self, thermal_params, beam_params, section, n_modes: int, bus_params) -> None:
        from beam_fe import BeamModel
        from thermal_fe import ThermalModel

        check_not_spinning(thermal_params, beam_params)
        check_heated(thermal_params)
        # linearized about the sunlit steady state (the eclipse off), as eq. (15)
        th = ThermalModel(dataclasses.replace(thermal_params.sunlit(), theta=1.0, newton_tol=1e-8))
        beam = BeamModel(beam_params, section=section)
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
        nT = T.size
        A = np.zeros((nT + 2 * m, nT + 2 * m))
        A[:nT, :nT] = -cap.solve(J_T.toarray())
        A[:nT, nT : nT + m] = -cap.solve(J_s @ (S_V @ phi))
        A[nT : nT + m, nT + m :] = np.eye(m)
        A[nT + m :, :nT] = phi.T @ (G @ L.toarray())
        A[nT + m :, nT : nT + m] = -np.diag(omega**2)
        self.A = A
        self.zeta = float(beam_params.zeta)
        self.damping = phi.T @ C @ phi  # the projected damping at the boom's own zeta
        self._split: tuple[np.ndarray, np.ndarray] | None = None  # (without modal damping, per unit zeta)
        self._rebuild = (beam_params, section, bus_params, phi)
        self.block = slice(nT + m, nT + 2 * m)
        self.omega_ref = omega_ref
        self.T_mean = float(np.mean(T))
        self.tip = float(beam.tip["tip_V"] @ u)
        # the tip's motion in each plane per modal coordinate: which plane an eigenvector bends in
        n_beam = beam.tip["tip_V"].size
        self._tip_per_mode = {plane: beam.tip[f"tip_{c}"] @ phi[:n_beam] for plane, c in PLANES.items()}
        self._n_T, self._m = nT, m

    def _damping_at(self, zeta: float) -> np.ndarray:
        """The projected damping at another zeta: the part without modal damping (the controller's Kd with a bus)
        plus zeta times the modal damping per unit zeta, from two structures built on the first call (a zeta > 0
        costs the boom's full eigensolution)."""
        if zeta == self.zeta:
            return self.damping
        if self._split is None:
            from beam_fe import BeamModel

            beam_params, section, bus_params, phi = self._rebuild
            unit = 0.5  # any zeta in (0, 1): the modal damping block is linear in it
            dampings = []
            for z in (0.0, unit):
                beam = BeamModel(dataclasses.replace(beam_params, zeta=z), section=section)
                if bus_params is None:
                    dampings.append(beam.C)
                else:
                    from bus_dynamics import BusModel
                    from thermoflutter.analysis.spacecraft import BeamOnBus

                    dampings.append(BeamOnBus(beam, BusModel(bus_params)).C)
            without = phi.T @ dampings[0] @ phi
            self._split = (without, (phi.T @ dampings[1] @ phi - without) / unit)
        without, per_unit = self._split
        return without + zeta * per_unit

    def critical_damping(self, rtol: float = 1e-6, max_iterations: int = 12) -> float:
        """The thermal-flutter boundary in damping: the boom's modal damping ratio zeta at which the flutter
        eigenvalue crosses the imaginary axis. The growth rate is nearly linear in zeta (sigma ~ sigma_0 -
        zeta omega), so a secant from zeta = 0 and the first-order estimate sigma_0 / omega converges in a few
        steps; 0 when the boom is stable undamped."""
        z0 = 0.0
        r0 = self.solve(z0, planes=False)
        g0 = r0.growth_rate_1_s
        if g0 <= 0.0:
            return 0.0
        z1 = g0 / r0.frequency_rad_s
        g1 = self.solve(z1, planes=False).growth_rate_1_s
        for _ in range(max_iterations):
            if g1 == g0:
                return float(z1)
            z2 = z1 - g1 * (z1 - z0) / (g1 - g0)
            if abs(z2 - z1) <= rtol * abs(z2):
                return float(z2)
            z0, g0, z1 = z1, g1, z2
            g1 = self.solve(z1, planes=False).growth_rate_1_s
        raise RuntimeError(f"the critical damping search did not converge (last zeta {z1:g}, growth {g1:g} 1/s)")

    def solve(self, zeta: float, planes: bool = True) -> LinearStability:
        """The least stable mode near omega_1 at modal damping ``zeta`` (one of each conjugate pair: the upper
        half-plane), and with ``planes`` the plane it bends in and the least stable lateral mode (a dense
        solve of the system per mode looked at: the damping search, which needs neither, leaves it out).
        Two modes whose growth rates agree within the neutral tolerance (NEUTRAL_GROWTH_PER_RADIAN of
        omega_1) are both the least stable (the round tube without feedback: its two planes bend alike, and
        at zeta = 0 their eigenvalue is double, its eigenvectors mixing the planes): "lateral and
        transverse"."""
        A = self.A.copy()
        A[self.block, self.block] = -self._damping_at(zeta)
        lam = np.linalg.eigvals(A)
        w = self.omega_ref
        near = lam[np.abs(lam.imag - w) < 0.05 * w]
        order = np.argsort(-near.real, kind="stable")
        top = complex(near[order[0]])
        plane, lateral = "", None
        if planes:
            if len(order) > 1 and top.real - near[order[1]].real <= NEUTRAL_GROWTH_PER_RADIAN * w:
                # two modes grow alike: which one is "top" is the round-off's choice
                plane, lateral = "lateral and transverse", top
            else:
                plane = self._plane(A, top)
                others = (complex(near[j]) for j in order[1:])
                lateral = (
                    top if plane == "lateral" else next((m for m in others if self._plane(A, m) == "lateral"), None)
                )
        return LinearStability(
            top, top.real, abs(top.imag), self.T_mean, self.tip, lam, plane=plane, lateral_eigenvalue=lateral
        )

    def _plane(self, A: np.ndarray, eigenvalue: complex) -> str:
        """The bending plane of the eigenvector of ``eigenvalue`` (one step of inverse iteration, which gives
        the eigenvector's direction to round-off for a simple eigenvalue): the plane whose tip motion is the
        larger."""
        n = A.shape[0]
        shift = eigenvalue + 1e-9 * abs(eigenvalue) * (1 + 1j)  # off the eigenvalue by far less than its neighbours
        v = np.linalg.solve(A - shift * np.eye(n), np.ones(n))
        q = v[self._n_T : self._n_T + self._m]
        amplitude = {plane: abs(row @ q) for plane, row in self._tip_per_mode.items()}
        return max(amplitude, key=amplitude.get)


def critical_modal_damping(thermal_params, beam_params, section=None, bus_params=None) -> float:
    """The thermal-flutter boundary in damping (:meth:`LinearModel.critical_damping`) of a boom, on a bus if
    ``bus_params``."""
    return LinearModel(thermal_params, beam_params, section, 40, bus_params).critical_damping()
