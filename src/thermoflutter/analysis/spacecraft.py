"""The boom on a rigid spacecraft bus as one structural model: the monolithic reference of the three-FMU
system (thermal + structure + bus) and its modes (docs/spacecraft.md, docs/theory.md §S7).

Coordinates: z = (u, q) with u the boom's DOFs relative to the clamp (beam_fe) and q = (theta_V, theta_W) the
bus attitude (bus_dynamics). The clamp's motion is the base motion b = E q of the boom (beam_fe.BASE_MOTION):

    b = (acc_U, acc_V, acc_W, angular_V, angular_W) = (0, r theta_V, r theta_W, theta_V, theta_W),

with r = r_attach, so the boom's absolute displacements are u_full + R E q (R: the rigid motions of the mesh).
The kinetic energy 1/2 (u' + R E q')^T M_full (u' + R E q')_full + 1/2 q'^T J q', the strain energy of u alone
(R^T K_full = 0: rigid motions are strain free; R^T G = 0: so is the thermal strain's work) and the controller
Kp, Kd give

    [ M            (M_full R)_f E         ] [u'']   [C  0   ] [u']   [K  0   ] [u]   [G loads]
    [ sym   J + E^T (R^T M_full R) E      ] [q''] + [0  Kd I] [q'] + [0  Kp I] [q] = [0      ],

with, in the bus rows, what the root loads also carry: the modal damping forces E^T R_f^T C_D u' (modal damping
is not internal) and the thermal loads' resultant E^T R^T G loads (zero but for rounding).

Its last rows are the bus equation of bus_dynamics with the boom's root loads (beam_fe.BeamModel.root_loads):
the clamp's reactions summed over a rigid motion are the boom's momentum rate, R_c^T r = R^T M_full (u'' + R b)_full,
so J q'' = E^T (-r) - Kp q - Kd q' is the same equation. Newmark's average acceleration on this system is
therefore what a converged co-simulation of the structural and bus FMUs computes (both use that scheme).

The heating sees the slopes in the sun's frame, V' + theta_V (thermal_fe.geometry.slope_in_sun_frame): the slope
operator of z adds q to the boom's slopes.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt
import scipy.linalg as sla

from beam_fe import BeamModel
from beam_fe.modal import MODE_TYPES, eigensolve, group_energy_shares, separate_degenerate
from bus_dynamics import BusModel

FloatArray = npt.NDArray[np.float64]

#: the bus coordinates q, in this order
BUS_COORDINATES = ("attitude_V", "attitude_W")


def base_map(r_attach: float) -> FloatArray:
    """E (5 x 2): the boom's base motion (beam_fe.BASE_MOTION order) of a unit bus rotation theta_V, theta_W: the
    clamp at r_attach along +X moves by r theta and turns by theta."""
    e = np.zeros((5, 2))
    e[1, 0] = e[2, 1] = float(r_attach)
    e[3, 0] = e[4, 1] = 1.0
    return e


class BeamOnBus:
    """The boom (``beam``, relative to its clamp) and the rigid bus (``bus``) as one linear structural model,
    with the interface of :class:`beam_fe.BeamModel` that the monolithic solver uses (K, C, M, G, the slope
    operator, Newmark's predictor, effective solve and commit), and its modes."""

    def __init__(self, beam: BeamModel, bus: BusModel) -> None:
        if beam.Omega != 0.0:
            raise ValueError(
                f"the boom on a rotating bus: a spinning boom (Omega = {beam.Omega!r} rad/s) is not modelled "
                "(its base rotation couples with the spin; beam_fe.BeamModel.base_vector)"
            )
        self.beam = beam
        self.bus = bus
        p = bus.params
        n = beam.n_free
        self.n_beam = n
        self.n_free = n + 2
        self.n_stations = beam.n_stations
        self.Omega = 0.0
        self.E = base_map(p.r_attach)
        coupling = -beam.base_load @ self.E  # (M_full R)_free E
        zeros = np.zeros((n, 2))
        bus_mass = np.diag(bus.J) + self.E.T @ beam.rigid_mass @ self.E
        self.M: FloatArray = np.block([[beam.M, coupling], [coupling.T, bus_mass]])
        self.K: FloatArray = np.block([[beam.K, zeros], [zeros.T, p.Kp * np.eye(2)]])
        # the bus rows as the bus FMU takes them, with the boom's root loads (beam_fe.BeamModel.root_reactions, the
        # momentum form): the mass rows above, plus the modal damping forces that the root loads carry
        # (E^T R_f^T C_D; modal damping is not internal) and the thermal loads' resultant E^T R^T G (zero but for
        # rounding, kept so that this is the co-simulation's converged solution to the last digits)
        n_base = self.E.shape[0]
        rigid_t = self.E.T @ beam.rigid_free.T
        self.C: FloatArray = np.block([[beam.C, zeros], [rigid_t @ beam.C, p.Kd * np.eye(2)]])
        self.G: FloatArray = np.vstack([beam.G, self.E.T @ beam.G_root[:n_base] + rigid_t @ beam.G])
        ns = beam.n_stations
        attitude = np.zeros((2 * ns, 2))
        attitude[:ns, 0] = attitude[ns:, 1] = 1.0
        self.S: FloatArray = np.hstack([beam.S, attitude])  # sun-frame slopes: the boom's plus the attitude
        self._massive = np.any(self.M != 0.0, axis=1)
        self._plans: dict[float, Any] = {}
        self.t = 0.0
        self.u: FloatArray = np.zeros(self.n_free)
        self.v: FloatArray = np.zeros(self.n_free)
        self.a: FloatArray = np.zeros(self.n_free)

    # --------------------------------------------------------------------------- time stepping
    def inertial_slope_operator(self, t: float) -> FloatArray:
        """concat(slope_V, slope_W) in the sun's frame = S z (no spin: the same at every t)."""
        return self.S

    def initialize(self, t0: float, loads0: npt.ArrayLike) -> None:
        """At rest at ``t0``, the accelerations from M a = G loads0 on the DOFs with mass (the step form)."""
        f = self.G @ np.asarray(loads0, dtype=float).ravel()
        m = self._massive
        self.t = float(t0)
        self.u = np.zeros(self.n_free)
        self.v = np.zeros(self.n_free)
        self.a = np.zeros(self.n_free)
        self.a[m] = sla.lu_solve(sla.lu_factor(self.M[np.ix_(m, m)]), f[m])
        self._push(np.asarray(loads0, dtype=float).ravel())

    def effective_matrix(self, dt: float) -> FloatArray:
        """Newmark average-acceleration K + (2/dt) C + (4/dt^2) M."""
        return self.K + (2.0 / dt) * self.C + (4.0 / dt**2) * self.M

    def predictor_rhs(self, dt: float) -> FloatArray:
        """``b`` with K_eff z1 = b + G loads1."""
        return self.M @ ((4.0 / dt**2) * self.u + (4.0 / dt) * self.v + self.a) + self.C @ (
            (2.0 / dt) * self.u + self.v
        )

    def effective_solve(self, dt: float, rhs: npt.ArrayLike) -> FloatArray:
        """K_eff z = rhs by the Schur complement on the two bus rows, with the boom's own solve (its refined
        Cholesky of K_eff, beam_fe.BeamModel.effective_solve) for the boom block: K_eff is ill-conditioned
        (the shear DOFs against 4 M / dt^2) and a plain LU of the whole would lose digits the boom's solve keeps.
        K_eff = [[K_b, B], [C_r, D]] with B = 4/dt^2 (M_full R)_f E."""
        r = np.asarray(rhs, dtype=float)
        n = self.n_beam
        plan = self._plans.get(dt)
        if plan is None:
            if len(self._plans) >= 8:
                self._plans.pop(next(iter(self._plans)))
            keff = self.effective_matrix(dt)
            coupling, rows = keff[:n, n:], keff[n:, :n]
            x = np.column_stack([self.beam.effective_solve(dt, coupling[:, j]) for j in range(2)])
            plan = self._plans[dt] = (rows, x, sla.lu_factor(keff[n:, n:] - rows @ x))
        rows, x, schur = plan
        y = self.beam.effective_solve(dt, r[:n])
        q = sla.lu_solve(schur, r[n:] - rows @ y)
        return np.concatenate([y - x @ q, q])

    def commit(self, z1: npt.ArrayLike, dt: float, loads1: npt.ArrayLike) -> None:
        """Accept z1 at t + dt (Newmark relations for the rates and accelerations); the boom and the bus models
        take their parts (the boom's base motion E q'' for its root loads)."""
        z = np.array(z1, dtype=float).reshape(self.n_free)
        if not np.all(np.isfinite(z)):
            raise RuntimeError(f"non-finite boom-on-bus displacement at t = {self.t + dt!r} s")
        du = z - self.u
        self.a = (4.0 / dt**2) * du - (4.0 / dt) * self.v - self.a
        self.v = (2.0 / dt) * du - self.v
        self.u = z
        self.t += dt
        self._push(np.asarray(loads1, dtype=float).ravel())

    def _push(self, loads: FloatArray) -> None:
        n = self.n_beam
        self.beam.set_state(
            {"t": self.t, "u": self.u[:n], "v": self.v[:n], "a": self.a[:n], "loads": loads, "base": self.base()}
        )
        self.bus.set_state({"t": self.t, "theta": self.u[n:], "rate": self.v[n:], "acc": self.a[n:]})

    def base(self) -> FloatArray:
        """The boom's base motion now, E q'' (beam_fe.BASE_MOTION)."""
        return self.E @ self.a[self.n_beam :]

    # --------------------------------------------------------------------------- outputs
    def outputs(self) -> dict[str, Any]:
        return self.beam.outputs()

    def root_loads(self) -> dict[str, float]:
        return self.beam.root_loads()

    def momentum(self) -> dict[str, float]:
        """The boom's absolute momentum (beam_fe.BeamModel.momentum) with the clamp's rates E q'."""
        return self.beam.momentum(self.E @ self.v[self.n_beam :])

    def frequencies_hz(self, count: int) -> FloatArray:
        """The clamped boom's frequencies (what the structural FMU outputs as ``frequency_hz``)."""
        return self.beam.frequencies_hz(count)

    def angular_momentum(self) -> FloatArray:
        """The system's angular momentum about the bus's centre of mass (small angles, per axis V, W) [N m s]:
        E^T R^T M_full (u' + R E q')_full + J q' = the last two rows of M z'."""
        return (self.M @ self.v)[self.n_beam :]

    # --------------------------------------------------------------------------- modes
    def _shifted_modes(self, count: int) -> tuple[FloatArray, FloatArray]:
        """(omega^2, Phi) of the lowest ``count`` modes, Phi mass-normalized, rigid-body modes at omega^2 = 0. K is
        singular for a free bus, so the problem is shifted: (K + s M) phi = (omega^2 + s) M phi, with s the clamped
        boom's omega_1^2, which keeps it definite without changing the eigenvectors."""
        shift = float(self.beam.eigensolution(1)[0][0]) ** 2
        shifted, phi = eigensolve(self.K + shift * self.M, self.M, min(count, int(self._massive.sum())))
        omega2 = shifted**2 - shift  # eigensolve gives sqrt(omega^2 + s)
        omega2[np.abs(omega2) <= 1e-8 * shift] = 0.0
        return omega2, phi

    def mode_basis(self, count: int) -> tuple[FloatArray, FloatArray]:
        """The lowest ``count`` modes of boom + bus, rigid-body modes included (omega = 0): (omega, Phi) with Phi
        mass-normalized (Phi^T M Phi = I), for a modal expansion of the whole system."""
        omega2, phi = self._shifted_modes(count)
        return np.sqrt(np.clip(omega2, 0.0, None)), phi

    def first_boom_frequency(self) -> float:
        """omega [rad/s] of the lowest mode whose kinetic energy is mostly the boom's (the bus's share below 1/2):
        the mode that thermal flutter drives."""
        modes, _ = self.modes(6)
        return float(next(m["omega_rad_s"] for m in modes if m["bus_energy_share"] < 0.5))

    def modes(self, count: int) -> tuple[list[dict[str, Any]], int]:
        """The lowest ``count`` elastic modes of boom + bus and the number of rigid-body modes (2 for a free bus,
        Kp = 0; they are left out of the list). Each mode: ``omega_rad_s``, ``frequency_hz``, ``type`` (the boom
        DOF group with the largest kinetic-energy share, beam_fe.modal), ``bus_energy_share`` (the rigid bus's own
        share of the kinetic energy, J q'^2 against the whole) and ``growth_rate_1_s`` = -phi^T C phi / (2 phi^T M
        phi), the modal projection of the boom's modal damping and the controller's Kd (exact for the boom's damping
        alone, first order in Kd).

        K is singular for a free bus, so the problem is shifted: (K + s M) phi = (omega^2 + s) M phi, with s the
        clamped boom's omega_1^2, which keeps it definite without changing the eigenvectors."""
        count = int(count)
        omega2, phi = self._shifted_modes(count + 2 + 6)  # the rigid modes and whole degenerate clusters
        rigid = omega2 == 0.0
        n = self.n_beam
        # the bus rows take the DOF groups of the boom's root rotations psi_V, psi_W (lateral, transverse)
        fields = np.concatenate([self.beam.dof_field, [3, 4]])
        elastic = np.flatnonzero(~rigid)
        omega = np.sqrt(np.clip(omega2[elastic], 0.0, None))
        shapes = separate_degenerate(self.M, omega, phi[:, elastic], fields)[:, :count]
        omega = omega[:count]
        shares = group_energy_shares(self.M, shapes, fields)
        out = []
        for k, (w, x) in enumerate(zip(omega, shapes.T, strict=True)):
            kinetic = float(x @ self.M @ x)
            out.append(
                {
                    "omega_rad_s": float(w),
                    "frequency_hz": float(w) / (2.0 * math.pi),
                    "type": MODE_TYPES[int(np.argmax(shares[k]))],
                    "bus_energy_share": float(self.bus.J @ x[n:] ** 2) / kinetic,
                    "growth_rate_1_s": -0.5 * float(x @ self.C @ x) / kinetic + 0.0,  # no -0
                }
            )
        return out, int(rigid.sum())
