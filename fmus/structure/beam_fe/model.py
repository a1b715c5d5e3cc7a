"""Clamped-free boom: assembled matrices, thermal load and output operators, Newmark time integration.

Semi-discrete equation of motion (Ko & Kim eq. (13), non-spinning: C_G -> modal damping C, K_Omega = 0)::

    M a + C v + K u = f(t),    f = G @ concat(N_T, M_T_V, M_T_W)   (thermal resultants at the stations)

obtained from Hamilton's principle, Ko & Kim eq. (11), with the strain energy of eq. (6) written over the
generalized strains of eq. (4) (see ``section.py``; Librescu & Song 2006, ch. 2-4).

Mesh: ``n_el`` 3-node elements, node ``2e`` / ``2e+1`` / ``2e+2`` for element ``e``; the *stations* are the
element end nodes ``x_i = i L / n_el`` (``n_el + 1`` of them); mid-nodes are internal DOFs. Each node carries
the 7 fields ``DOF_NAMES = [u, V, W, psi_V, psi_W, phi, theta_w]`` (``theta_w = phi'``, the warping amplitude;
see ``element.py``). Node 0 is clamped: u, V, W, psi_V, psi_W, phi = 0 and, if the warping is restrained
(default: the section has warping rigidity a66 > 0), also theta_w = phi' = 0 (Librescu-Song clamp,
docs/theory.md §S3). Without warping rigidity (circular tube) a clamp cannot carry a bimoment and the root
theta_w stays a free DOF. At the free tip the bimoment B_w = -a66 phi'' (+ couplings) vanishes naturally. A point mass
``tip_mass`` acts on u, V and W of the tip node (no tip rotary inertia).
Free-DOF vectors have length ``n_free = 14 n_el`` (restrained warping) or ``14 n_el + 1`` (root theta_w
free, then it is entry 0), otherwise ordered node by node ``[u, V, W, psi_V, psi_W, phi, theta_w]``.

Time integration: Newmark average acceleration (gamma = 1/2, beta = 1/4), unconditionally stable and without
numerical damping; with ``K_eff = K + (2/dt) C + (4/dt^2) M``::

    K_eff u1 = b + f1,   b = M (4/dt^2 u0 + 4/dt v0 + a0) + C (2/dt u0 + v0)
    v1 = 2/dt (u1 - u0) - v0,   a1 = 4/dt^2 (u1 - u0) - 4/dt v0 - a0.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any, Literal, TypeAlias

import numpy as np
import numpy.typing as npt
import scipy.linalg as sla
import scipy.sparse as sp
from scipy.linalg import lapack

from .element import (
    N_EDOF,
    N_FIELDS,
    PSI_V,
    PSI_W,
    THETA,
    element_bimoment_load,
    element_mass,
    element_stiffness,
    element_thermal_load,
    end_slope_weights,
)
from .modal import (
    MODE_TYPES,
    Mode,
    ModeShapes,
    classify,
    eigensolve,
    group_energy_shares,
    modal_damping_matrix,
    separate_degenerate,
)
from .modal import modes as _modes
from .params import BeamParams, ParameterError
from .section import BoolArray, CrossSection, FloatArray, IntArray, RealArray
from .spin import body_to_inertial, element_spin_matrices, rotation_generator, tip_spin_terms
from .spin_modes import projected_spin_frequencies, spinning_modes


class BeamSolverError(RuntimeError):
    """Failure of the structural solver (non-finite state, singular system)."""


#: banded storage is used when the (lower + upper) bandwidth times this factor is below the matrix order
_BAND_FACTOR = 4

#: A factorization for repeated solves, ``(kind, data)`` (:func:`_factor`, :func:`_fsolve`): "inv" (dense
#: explicit inverse), "band_cho" (LAPACK dpbtrf factor, upper band storage), "band_lu" (LAPACK dgbtrf,
#: ``data = (lu, ipiv, kl, ku)``), "lu" / "cho" (dense, scipy.linalg lu_factor / cho_factor).
Factorization: TypeAlias = (
    tuple[Literal["inv", "band_cho"], FloatArray]
    | tuple[Literal["band_lu"], tuple[FloatArray, IntArray, int, int]]
    | tuple[Literal["lu"], tuple[FloatArray, IntArray]]
    | tuple[Literal["cho"], tuple[FloatArray, bool]]
)


#: how many of the lowest natural frequencies the structural FMU reports (``frequency_hz[k]``), and the monolithic
#: reference with it
N_FREQUENCY_OUTPUTS = 6
#: the base (spacecraft) motion the clamp imposes, in the root frame: the attachment point's translational
#: accelerations along x, y, z (m/s^2) and the bus's angular accelerations of psi_V (about +Z) and psi_W (about
#: -Y) (rad/s^2); :meth:`BeamModel.step` takes them in this order
BASE_MOTION = ("acc_U", "acc_V", "acc_W", "angular_acc_V", "angular_acc_W")
#: the rates of the same base coordinates (m/s, rad/s): they do not load the boom (its displacements are relative
#: to the clamp and small), but its absolute momentum (:meth:`BeamModel.momentum`) includes the base's
BASE_RATES = ("vel_U", "vel_V", "vel_W", "angular_rate_V", "angular_rate_W")
#: the boom's absolute momentum (:meth:`BeamModel.momentum`), in the order of the base coordinates
MOMENTUM = ("momentum_U", "momentum_V", "momentum_W", "angular_momentum_V", "angular_momentum_W")


def _coordinates(values: npt.ArrayLike | None, names: tuple[str, ...], what: str) -> FloatArray:
    """``values`` as a float array of the base coordinates ``names`` (None: zeros); a wrong length is an error."""
    if values is None:
        return np.zeros(len(names))
    out = np.array(values, dtype=float).ravel()
    if out.shape != (len(names),):
        raise ValueError(f"{what} must have {len(names)} entries {names}, got {out.size}")
    return out


def _fsolve(fac: Factorization, rhs: FloatArray) -> FloatArray:
    """Solve with a :data:`Factorization` ``(kind, data)`` from :func:`_factor` (or scipy's dense ones)."""
    x: FloatArray
    if fac[0] == "inv":
        x = fac[1] @ rhs
    elif fac[0] == "band_cho":
        x = lapack.dpbtrs(fac[1], rhs)[0]
    elif fac[0] == "band_lu":
        lu, piv, kl, ku = fac[1]
        x = lapack.dgbtrs(lu, kl, ku, rhs, piv)[0]
    elif fac[0] == "lu":
        x = sla.lu_solve(fac[1], rhs, check_finite=False)
    else:
        x = sla.cho_solve(fac[1], rhs, check_finite=False)
    return x


def _factor(a: FloatArray, symmetric: bool) -> Factorization:
    """Factorize the square matrix ``a`` for repeated solves: Cholesky if ``symmetric`` (positive definite),
    else LU with partial pivoting. In LAPACK banded storage when the non-zero pattern is narrow (the
    element-assembled K, M and the gyroscopic matrix are); a dense matrix (the modal damping matrix is dense)
    is inverted once from its factorization, a solve is then one matrix-vector product (a dense triangular
    solve pair costs ~4x a product). The inverse is less accurate than a backward-stable solve (error
    ~cond eps ||A^-1|| ||b|| instead of ~cond eps ||x||); the callers follow it with extended-precision
    refinement, which brings both to the same ~1e-12 (``BeamModel.effective_solve``).

    Raises ``np.linalg.LinAlgError`` if a Cholesky factorization meets a non-positive pivot.
    """
    n = a.shape[0]
    rows, cols = np.nonzero(a)
    kl = int(max(np.max(rows - cols, initial=0), 0))  # lower and upper bandwidth of the non-zero pattern
    ku = int(max(np.max(cols - rows, initial=0), 0))
    banded = _BAND_FACTOR * (kl + ku + 1) <= n
    if symmetric:
        if not banded:
            inv = sla.cho_solve(sla.cho_factor(a), np.eye(n))
            return "inv", np.ascontiguousarray(0.5 * (inv + inv.T))
        kd = max(kl, ku)
        up = rows <= cols
        ab = np.zeros((kd + 1, n))
        ab[kd + rows[up] - cols[up], cols[up]] = a[rows[up], cols[up]]  # LAPACK upper band storage
        c, info = lapack.dpbtrf(ab)
        if info != 0:
            raise np.linalg.LinAlgError(f"{info}-th leading minor not positive definite")
        return "band_cho", c
    if not banded:
        return "inv", np.ascontiguousarray(sla.lu_solve(sla.lu_factor(a), np.eye(n)))
    ab = np.zeros((2 * kl + ku + 1, n))
    ab[kl + ku + rows - cols, cols] = a[rows, cols]  # LAPACK dgbtrf storage (kl extra rows for the fill)
    lu, piv, _ = lapack.dgbtrf(ab, kl, ku)  # an exactly singular pivot shows as inf/nan in the solve
    return "band_lu", (lu, piv, kl, ku)


def _sparse_or_dense(a: FloatArray) -> FloatArray | sp.csr_array:
    """``a`` as a CSR matrix if it is sparse (<= 25 % non-zeros), else ``a`` itself: for fast matvecs."""
    nnz = np.count_nonzero(a)
    return sp.csr_array(a) if 4 * nnz <= a.size else a


def _assemble(ke: RealArray, rows: IntArray, cols: IntArray, shape: tuple[int, int]) -> FloatArray:
    """Dense sum of element blocks ``ke[e]`` into ``(rows[e], cols[e])`` (vectorized, via COO)."""
    r = np.broadcast_to(rows[:, :, None], ke.shape).ravel()
    c = np.broadcast_to(cols[:, None, :], ke.shape).ravel()
    dense: FloatArray = sp.coo_matrix((ke.ravel(), (r, c)), shape=shape).toarray()
    return dense


class BeamModel:
    """Finite-element model of the clamped-free tube boom with tip mass.

    Attributes: ``n_stations``, ``x_stations``, ``n_free``, dense ``K``, ``M``, ``C`` (n_free x n_free), ``G``
    (n_free x 3 n_stations, thermal load operator), ``G_B`` (n_free x n_stations, thermal bimoment operator:
    ``f = G_B @ B_w^T`` at the stations, N m^2), ``S`` (2 n_stations x n_free, slope operator), ``tip``
    (name -> selector row of length n_free for "tip_U", "tip_V", "tip_W", "tip_twist" and "tip_twist_rate"
    = phi'(L), the tip warping amplitude), ``tip_index`` (name -> index in the free-DOF vector of the same
    tip quantities: ``u[tip_index[name]] == tip[name] @ u``), ``dof_field`` (field index in DOF_NAMES of every
    free DOF), ``free_dofs`` (global DOF index of every free DOF), ``warping_restrained`` and the state ``t``,
    ``u``, ``v``, ``a``.

    ``warping_restrained`` (keyword) overrides the root warping condition; default ``a66 > 0``.
    """

    KEFF_CACHE_SIZE = 8

    # set by _add_spin for a spinning model (Omega != 0) only
    G_spin: FloatArray
    K_spin: FloatArray
    C_G: FloatArray
    K_Omega: FloatArray
    J: FloatArray

    def __init__(
        self, params: BeamParams, section: CrossSection | None = None, *, warping_restrained: bool | None = None
    ) -> None:
        params.validate()
        self.params = params
        self.section = params.section() if section is None else section
        n_el = int(params.n_el)
        length = float(params.L)
        self.n_el = n_el
        self.n_nodes = 2 * n_el + 1
        self.n_dof = N_FIELDS * self.n_nodes
        if warping_restrained is None:
            warping_restrained = self.section.warping_rigidity > 0.0
        self.warping_restrained = bool(warping_restrained)
        fixed = np.arange(N_FIELDS) if self.warping_restrained else np.arange(N_FIELDS - 1)
        free_dofs: IntArray = np.setdiff1d(np.arange(self.n_dof), fixed)
        self.free_dofs = free_dofs
        self.n_free = int(free_dofs.size)
        self.n_stations = n_el + 1
        self.x_nodes: FloatArray = np.linspace(0.0, length, self.n_nodes)
        self.x_stations: FloatArray = self.x_nodes[::2].copy()
        self.dof_field: IntArray = np.tile(np.arange(N_FIELDS), self.n_nodes)[free_dofs]
        le = np.diff(self.x_stations)

        # element DOF index arrays (built once)
        e: IntArray = np.arange(n_el)
        nodes = 2 * e[:, None] + np.arange(3)[None, :]  # (n_el, 3)
        edofs: IntArray = (N_FIELDS * nodes[:, :, None] + np.arange(N_FIELDS)[None, None, :]).reshape(n_el, N_EDOF)
        nd = self.n_dof

        # stiffness evaluated in extended precision, kept per element for the refined static solve
        ke_ext = element_stiffness(self.section.stiffness, le, dtype=np.longdouble)
        self._ke_ext = ke_ext
        self._edofs = edofs
        k_full = _assemble(ke_ext.astype(float), edofs, edofs, (nd, nd))
        m_full = _assemble(element_mass(self.section.mass_matrix(), le), edofs, edofs, (nd, nd))
        tip_node = self.n_nodes - 1
        for f in range(3):
            m_full[N_FIELDS * tip_node + f, N_FIELDS * tip_node + f] += float(params.tip_mass)

        ns = self.n_stations
        # thermal load columns: element e, end s (0 left, 1 right), component c -> c * ns + e + s
        s_idx = np.arange(2)[None, :, None]
        c_idx = np.arange(3)[None, None, :]
        gcols = (c_idx * ns + e[:, None, None] + s_idx).reshape(n_el, 6)
        g_full = _assemble(element_thermal_load(le), edofs, gcols, (nd, 3 * ns))
        bcols = (e[:, None] + np.arange(2)[None, :]).reshape(n_el, 2)
        gb_full = _assemble(element_bimoment_load(le), edofs, bcols, (nd, ns))

        # slope operator: mean of the adjacent elements' end slopes (one-sided at root and tip)
        wl, wr = end_slope_weights(le)
        n_adj = np.full(ns, 2.0)
        n_adj[0] = n_adj[-1] = 1.0
        s_full = np.zeros((2 * ns, nd))
        for comp, field in ((0, 1), (1, 2)):  # slope_V from V, slope_W from W
            rows_l = np.broadcast_to((comp * ns + e)[:, None], (n_el, 3))
            rows_r = rows_l + 1
            cols = N_FIELDS * nodes + field
            np.add.at(s_full, (rows_l, cols), wl / n_adj[e][:, None])
            np.add.at(s_full, (rows_r, cols), wr / n_adj[e + 1][:, None])

        free = np.ix_(free_dofs, free_dofs)
        # the clamp's rows of the assembled matrices, for the root reactions (root_reactions)
        self.fixed_dofs: IntArray = fixed
        clamp = np.ix_(fixed, free_dofs)
        self.K_root: FloatArray = np.ascontiguousarray(k_full[clamp])
        self.M_root: FloatArray = np.ascontiguousarray(m_full[clamp])
        self.G_root: FloatArray = np.ascontiguousarray(g_full[fixed])
        # base motion (BASE_MOTION): the rigid motions of the whole mesh it imposes, and their inertia M_full R on
        # the free DOFs (a load) and on the clamp (part of the reaction)
        rigid = np.zeros((nd, len(BASE_MOTION)))
        node = np.arange(self.n_nodes)
        for col, f in enumerate((0, 1, 2)):
            rigid[N_FIELDS * node + f, col] = 1.0
        for col, (f, rot) in enumerate(((1, 3), (2, 4)), start=3):  # V = x psi_V, psi_V = 1; W = x psi_W, psi_W = 1
            rigid[N_FIELDS * node + f, col] = self.x_nodes
            rigid[N_FIELDS * node + rot, col] = 1.0
        m_rigid = m_full @ rigid
        self.rigid_free: FloatArray = np.ascontiguousarray(rigid[free_dofs])  # R on the free DOFs
        self.base_load: FloatArray = np.ascontiguousarray(-m_rigid[free_dofs])
        self.base_root: FloatArray = np.ascontiguousarray(m_rigid[fixed])
        #: R^T M_full R: the boom's mass, first moments and moments of inertia about the clamp in the BASE_MOTION
        #: coordinates (the rigid-body mass matrix; a spacecraft model adds it to its own)
        self.rigid_mass: FloatArray = np.ascontiguousarray(0.5 * (rigid.T @ m_rigid + m_rigid.T @ rigid))
        # the gyroscopic couple of a spinning boom whose axis the bus turns (docs/theory.md §S7): the sections' spin
        # angular momentum I_p Omega e_x tilts at the bus's rates, a load -I_p Omega (omega_b x e_x) per length on
        # the section rotations: +I_p Omega theta_V' on psi_W, -I_p Omega theta_W' on psi_V (per unit Omega)
        polar = np.zeros((N_FIELDS, N_FIELDS))
        polar[PSI_V, PSI_V] = polar[PSI_W, PSI_W] = self.section.polar_inertia
        m_polar = _assemble(element_mass(polar, le), edofs, edofs, (nd, nd))
        unit = np.zeros((nd, 2))
        unit[N_FIELDS * node + PSI_W, 0] = 1.0
        unit[N_FIELDS * node + PSI_V, 1] = -1.0
        gyro = m_polar @ unit
        self.gyro_load: FloatArray = np.ascontiguousarray(gyro[free_dofs])  # n_free x 2, times Omega c_rot
        self.gyro_root: FloatArray = np.ascontiguousarray(gyro[fixed])
        #: the transverse angular momentum of the spin, per unit Omega and tilt: I_p,total (the boom's polar inertia)
        self.polar_inertia_total = float(unit[:, 0] @ gyro[:, 0])
        self.K: FloatArray = np.ascontiguousarray(0.5 * (k_full[free] + k_full[free].T))
        self.K_E = self.K  # elastic stiffness (non-rotating modes, modal damping); K gets the spin terms
        self.M: FloatArray = np.ascontiguousarray(0.5 * (m_full[free] + m_full[free].T))
        _check_finite_matrices(self.K, self.M, params, self.section)
        self.G: FloatArray = np.ascontiguousarray(g_full[free_dofs])
        self.G_B: FloatArray = np.ascontiguousarray(gb_full[free_dofs])
        self.S: FloatArray = np.ascontiguousarray(s_full[:, free_dofs])
        position = np.full(self.n_dof, -1)
        position[free_dofs] = np.arange(self.n_free)
        self.tip: dict[str, FloatArray] = {}
        for name, f in (("tip_U", 0), ("tip_V", 1), ("tip_W", 2), ("tip_twist", 5), ("tip_twist_rate", THETA)):
            row = np.zeros(self.n_free)
            row[position[N_FIELDS * tip_node + f]] = 1.0
            self.tip[name] = row
        self.tip_index = {name: int(np.argmax(row)) for name, row in self.tip.items()}
        self._tip_names, self._tip_dofs = tuple(self.tip_index), np.array(list(self.tip_index.values()), dtype=np.intp)

        self._massive: BoolArray = np.any(self.M != 0.0, axis=1)
        self._eig: tuple[FloatArray, FloatArray] | None = None  # (omega, Phi), lowest modes
        self.zeta = float(params.zeta)
        self.C: FloatArray
        if self.zeta > 0.0:
            omega, phi = self.eigensolution()
            self.C = modal_damping_matrix(self.M, omega, phi, self.zeta)
        else:
            self.C = np.zeros_like(self.M)
        self.C_D = self.C  # modal damping
        self.Omega = float(params.Omega)
        self._nonsymmetric = False
        if self.Omega != 0.0:
            self._add_spin(params, le, edofs, nd, tip_node, free)
        self._damped = self.zeta > 0.0 or self.Omega != 0.0
        # matvec operators of the step (CSR where the matrix is sparse: M and S always, C without modal damping)
        self._M_op = _sparse_or_dense(self.M)
        self._C_op = _sparse_or_dense(self.C)
        self._S_op = _sparse_or_dense(self.S)
        self._keff_cache: dict[float, tuple[Factorization, sp.csr_array]] = {}
        self._k_factor: Factorization | None = None
        self._m_factor: Factorization | None = None
        self._k_nz: tuple[IntArray, IntArray, RealArray] | None = None
        self._km_nz: tuple[IntArray, IntArray, RealArray, RealArray] | None = None
        #: mixed-precision refinement steps in :meth:`effective_solve` (0 = plain Cholesky solve)
        self.refine_solves = 1
        # predictor_rhs of the last state it was asked for, by the bits of (u, v, a) and dt
        self._predictor: FloatArray = np.empty(0)
        self._predictor_key: tuple[bytes, bytes, bytes, float] | None = None

        self.t = 0.0
        self.u: FloatArray = np.zeros(self.n_free)
        self.v: FloatArray = np.zeros(self.n_free)
        self.a: FloatArray = np.zeros(self.n_free)
        #: the thermal loads at ``t`` (concat(N_T, M_T_V, M_T_W)), those ``a`` is in equilibrium with
        self.loads: FloatArray = np.zeros(3 * self.n_stations)
        self._spin_generator: FloatArray | None = None  # rotation_generator, for the momentum of a spinning boom
        #: the base motion at ``t`` (BASE_MOTION; zero: a motionless clamp)
        self.base: FloatArray = np.zeros(len(BASE_MOTION))
        #: the base rates at ``t`` (BASE_RATES): their rotation tilts a spinning boom's spin (the gyroscopic couple)
        self.base_rate: FloatArray = np.zeros(len(BASE_RATES))

    # ------------------------------------------------------------------ loads and outputs
    def load_vector(self, loads: npt.ArrayLike) -> FloatArray:
        """``f = G @ loads`` with ``loads = concat(N_T, M_T_V, M_T_W)`` at the stations (N, N m)."""
        values = np.asarray(loads, dtype=float).ravel()
        if values.size != 3 * self.n_stations:
            raise ValueError(f"loads must have length 3 * n_stations = {3 * self.n_stations}, got {values.size}")
        f: FloatArray = self.G @ values  # dense: bit-equal to ``model.G @ loads`` of callers that assemble rhs
        return f

    def bimoment_load_vector(self, bimoments: npt.ArrayLike) -> FloatArray:
        """``f = G_B @ B_w^T`` with the thermal bimoment ``B_w^T`` (N m^2) at the stations."""
        values = np.asarray(bimoments, dtype=float).ravel()
        if values.size != self.n_stations:
            raise ValueError(f"bimoments must have length n_stations = {self.n_stations}, got {values.size}")
        f: FloatArray = self.G_B @ values
        return f

    def outputs(self) -> dict[str, FloatArray | float]:
        """Station slopes ``slope_V``/``slope_W`` (rad), ``tip_V``/``tip_W``/``tip_U`` (m), ``tip_twist`` (rad),
        ``tip_twist_rate`` (phi'(L), rad/m), all in the **inertial** frame (V along Y, W along Z). Spinning
        (Omega != 0): the model works in the body frame; its slopes and tip displacements are turned by the
        spin angle Omega t (``beam_fe.spin.body_to_inertial``) and also returned as ``*_body``."""
        slopes: FloatArray = self._S_op @ self.u
        ns = self.n_stations
        slope_v, slope_w = slopes[:ns].copy(), slopes[ns:].copy()
        tips: dict[str, float] = dict(zip(self._tip_names, self.u[self._tip_dofs].tolist(), strict=True))
        out: dict[str, FloatArray | float] = {"slope_V": slope_v, "slope_W": slope_w, **tips}
        if self.Omega != 0.0:
            angle = self.Omega * self.t
            out["slope_V_body"], out["slope_W_body"] = slope_v, slope_w
            out["slope_V"], out["slope_W"] = body_to_inertial(angle, slope_v, slope_w)
            out["tip_V_body"], out["tip_W_body"] = tips["tip_V"], tips["tip_W"]
            out["tip_V"], out["tip_W"] = body_to_inertial(angle, tips["tip_V"], tips["tip_W"])
        return out

    def root_reactions(
        self,
        base: npt.ArrayLike | None = None,
        external: npt.ArrayLike | None = None,
        base_rate: npt.ArrayLike | None = None,
    ) -> FloatArray:
        """The generalized forces the clamp exerts on the boom at the root DOFs (fields ``u, V, W, psi_V, psi_W,
        phi`` and, with restrained warping, the warping DOF), body frame, at the present state.

        The clamp's rows of the assembled eq. (13) give them as r = K_rf u + M_rf a + (M_full R)_r b + Omega G_1,rf v
        + Omega^2 K_1,rf u - G_r loads (with every root DOF free the rows would balance). On the five DOFs of the
        base motion (beam_fe.BASE_MOTION: the forces and bending moments) they are taken in the equivalent
        momentum form instead: adding R^T times the free rows (which the state satisfies) and using R^T K_E = 0
        (rigid motions are strain free),

            R_c^T r = R^T [M_full (a + R b) + Omega G_1 v + Omega^2 K_1 u - G loads - f_ext]_full + R_f^T C_D v,

        the rate of change of the boom's absolute momentum less the loads on it (docs/theory.md §S7). Equal in
        exact arithmetic, the two forms differ by rounding: K_rf u is a sum of stiff terms (~GA/l_e x u) that
        cancel to the reaction, an error eps |K| |u| per step that a free bus integrates into its attitude as an
        angular-momentum drift; the momentum form makes the boom + bus balance exact to the rounding of M a.
        The modal damping forces (free rows only) enter as R_f^T C_D v: modal damping is not an internal force, so
        with zeta > 0 the root loads also carry the damping the boom feels (docs/spacecraft.md). ``base``: the base
        motion now (default: the step's), the reaction's direct feedthrough from the base accelerations;
        ``external``: loads on the free DOFs besides the thermal ones (none in the FMU); ``base_rate``: the base
        rates now (default: the step's), whose rotation gives a spinning boom's gyroscopic couple."""
        b = self.base if base is None else self.base_vector(base)
        c = self.base_rate if base_rate is None else self.rate_vector(base_rate)
        bb = self._base_in_body(b, self.t) if np.any(b) else None
        gyro = self._gyroscopic(c, self.t)
        inertia, thermal = self.M_root @ self.a, self.G_root @ self.loads
        r: FloatArray = self.K_root @ self.u + inertia - thermal
        clamp_rest: FloatArray = inertia - thermal  # the clamp rows without K_rf u
        free_rows: FloatArray = self._M_op @ self.a + self._C_op @ self.v - self.G @ self.loads
        if bb is not None:
            base_part = self.base_root @ bb
            r += base_part
            clamp_rest += base_part
            free_rows -= self.base_load @ bb
        if self.Omega != 0.0:
            spin = self.Omega * (self.G_spin_root @ self.v) + self.Omega**2 * (self.K_spin_root @ self.u)
            r += spin
            clamp_rest += spin
            free_rows += (self.K - self.K_E) @ self.u
        if gyro is not None:  # the couple is a load on the boom: its clamp share enters the clamp rows too
            couple = self.gyro_root @ gyro
            r -= couple
            clamp_rest -= couple
            free_rows -= self.gyro_load @ gyro
        if external is not None:
            free_rows -= np.asarray(external, dtype=float).reshape(self.n_free)
        n_base = len(BASE_MOTION)
        r[:n_base] = clamp_rest[:n_base] + self.rigid_free.T @ free_rows
        return r

    def root_loads(
        self,
        base: npt.ArrayLike | None = None,
        external: npt.ArrayLike | None = None,
        base_rate: npt.ArrayLike | None = None,
    ) -> dict[str, float]:
        """The loads the boom exerts on the spacecraft at the clamp (minus :meth:`root_reactions`): forces
        ``root_force_U`` (along x), ``root_force_V``, ``root_force_W`` (N) and moments ``root_moment_V`` (conjugate
        to psi_V: about +Z), ``root_moment_W`` (conjugate to psi_W: about -Y) and ``root_torque`` (about +X) (N m),
        in the inertial frame (docs/conventions.md), and the V/W pairs in the body frame as ``*_body`` when
        spinning."""
        r = -self.root_reactions(base, external, base_rate)
        out = {
            "root_force_U": float(r[0]),
            "root_force_V": float(r[1]),
            "root_force_W": float(r[2]),
            "root_moment_V": float(r[3]),
            "root_moment_W": float(r[4]),
            "root_torque": float(r[5]),
        }
        if self.Omega != 0.0:
            angle = self.Omega * self.t
            for a, b in (("root_force_V", "root_force_W"), ("root_moment_V", "root_moment_W")):
                out[f"{a}_body"], out[f"{b}_body"] = out[a], out[b]
                out[a], out[b] = (float(x) for x in body_to_inertial(angle, out[a], out[b]))
        return out

    def momentum(
        self, base_rate: npt.ArrayLike | None = None, base_angle: npt.ArrayLike | None = None
    ) -> dict[str, float]:
        """The boom's absolute linear momentum (N s) and its angular momentum about the clamp (N m s, conjugate to
        psi_V: about +Z; to psi_W: about -Y), inertial frame, in :data:`MOMENTUM` order: R^T M_full (v + R c)_full
        with c the base rates (:data:`BASE_RATES`, None: a motionless clamp), the same projection on the rigid
        motions as the root loads' momentum form, whose rate of change the root loads are (docs/theory.md §S7).
        Spinning: the body-frame velocity adds the frame's rotation, Omega J u (beam_fe.spin.rotation_generator),
        the transverse pairs are turned to the inertial frame, and the spin's angular momentum I_p Omega e_x, tilted
        by the base angles ``base_angle`` = (theta_V, theta_W) [rad] (None: 0), adds (I_p Omega theta_W,
        -I_p Omega theta_V) to (h_V, h_W)."""
        vel = self.v
        if self.Omega != 0.0:
            if self._spin_generator is None:
                self._spin_generator = rotation_generator(self.dof_field)
            vel = vel + self.Omega * (self._spin_generator @ self.u)
        h: FloatArray = -(self.base_load.T @ vel)
        if base_rate is not None:
            h = h + self.rigid_mass @ self._base_in_body(self.rate_vector(base_rate), self.t)
        out = {name: float(x) for name, x in zip(MOMENTUM, h, strict=True)}
        if self.Omega != 0.0:
            angle = self.Omega * self.t
            for a, b in (("momentum_V", "momentum_W"), ("angular_momentum_V", "angular_momentum_W")):
                out[a], out[b] = (float(x) for x in body_to_inertial(angle, out[a], out[b]))
            if base_angle is not None:
                tilt = np.array(base_angle, dtype=float).ravel()
                if tilt.shape != (2,):
                    raise ValueError(f"base angles must be (theta_V, theta_W), got {tilt.size} values")
                spin = self.polar_inertia_total * self.Omega
                out["angular_momentum_V"] += float(spin * tilt[1])
                out["angular_momentum_W"] -= float(spin * tilt[0])
        return out

    def inertial_slope_operator(self, t: float) -> FloatArray:
        """``S_in(t)`` with ``concat(slope_V, slope_W)`` (inertial) ``= S_in(t) @ U``: the slope operator turned
        by the spin angle Omega t (equal to ``S`` without spin); used by the monolithic solver."""
        if self.Omega == 0.0:
            return self.S
        ns = self.n_stations
        sv, sw = body_to_inertial(self.Omega * t, self.S[:ns], self.S[ns:])
        return np.vstack([sv, sw])

    def _k_matvec_ext(self, u: FloatArray) -> RealArray:
        """``K @ u`` in extended precision (np.longdouble), element by element (vectorized)."""
        uf = np.zeros(self.n_dof, dtype=np.longdouble)
        uf[self.free_dofs] = u
        fe = np.einsum("eij,ej->ei", self._ke_ext, uf[self._edofs])
        out = np.zeros(self.n_dof, dtype=np.longdouble)
        np.add.at(out, self._edofs, fe)
        ku: RealArray = out[self.free_dofs]
        return ku

    def static_solve(self, loads: npt.ArrayLike, refine: int = 2) -> FloatArray:
        """Static displacement ``U`` with ``K U = G @ loads``.

        Cholesky solve followed by ``refine`` steps of mixed-precision iterative refinement (residual with the
        extended-precision element matrices). The shear-stiff Timoshenko operator loses ~1e-8 relative
        accuracy in plain double precision; refinement restores ~1e-12 where
        np.longdouble is wider than double (x86).
        """
        fac: Factorization
        if self._k_factor is not None:
            fac = self._k_factor
        elif self._nonsymmetric:  # spinning: K_E + K_Omega may be indefinite above a critical speed
            fac = ("lu", sla.lu_factor(self.K))
        else:
            fac = ("cho", sla.cho_factor(self.K))
        self._k_factor = fac
        f = self.load_vector(loads)
        u = _fsolve(fac, f)
        for _ in range(int(refine)):
            r = np.asarray(f.astype(np.longdouble) - self._k_matvec_ext(u), dtype=float)
            u = u + _fsolve(fac, r)
        return u

    def energy(self) -> float:
        """Mechanical energy ``0.5 v^T M v + 0.5 u^T K u`` (J).

        ``u^T K u`` is summed over the non-zeros of ``K`` in extended precision: with the shear-stiff operator
        the plain double-precision product is noisy at the ~1e-9 relative level, too coarse to verify the
        exact energy conservation of the average-acceleration scheme.
        """
        if self._k_nz is None:
            rows, cols = np.nonzero(self.K)
            self._k_nz = (rows, cols, self.K[rows, cols].astype(np.longdouble))
        rows, cols, vals = self._k_nz
        ul = self.u.astype(np.longdouble)
        strain = np.sum(vals * ul[rows] * ul[cols])
        return float(0.5 * self.v @ (self.M @ self.v) + 0.5 * float(strain))

    # ------------------------------------------------------------------ time integration
    def _solve_acceleration(self, rhs: FloatArray) -> FloatArray:
        """``M a = rhs`` on the DOFs with mass; massless DOFs (no rotary inertia) get a = 0 (never used).

        Banded Cholesky (M is element-assembled): a dense factorization of the full M is a threaded LAPACK
        call whose BLAS workers spin when a host runs one thread at a time (valgrind)."""
        m = self._massive
        fac = self._m_factor
        if fac is None:
            fac = self._m_factor = _factor(self.M[np.ix_(m, m)], symmetric=True)
        a = np.zeros(self.n_free)
        a[m] = _fsolve(fac, rhs[m])
        return a

    def initialize(
        self,
        t0: float,
        loads0: npt.ArrayLike,
        u0: npt.ArrayLike | None = None,
        v0: npt.ArrayLike | None = None,
        base0: npt.ArrayLike | None = None,
    ) -> None:
        """Set ``t = t0``, ``u = v = 0`` (or optional ``u0``, ``v0``); ``a`` from ``M a0 = f0 - C v0 - K u0``.

        ``loads0`` = concat(N_T, M_T_V, M_T_W) at the stations (length 3 n_stations).
        """
        self.t = float(t0)
        self.u = np.zeros(self.n_free) if u0 is None else np.array(u0, dtype=float).reshape(self.n_free)
        self.v = np.zeros(self.n_free) if v0 is None else np.array(v0, dtype=float).reshape(self.n_free)
        rhs = self.load_vector(loads0) - self.C @ self.v - self.K @ self.u
        b0 = self.base_vector(base0)
        if np.any(b0):
            rhs += self.base_load @ self._base_in_body(b0, self.t)
        self.a = self._solve_acceleration(rhs)
        self.loads = np.array(loads0, dtype=float).ravel()
        self.base = b0

    @staticmethod
    def _check_dt(dt: float) -> float:
        dt = float(dt)
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"dt = {dt!r} s is out of range: must be finite and > 0")
        return dt

    def effective_factor(self, dt: float) -> Factorization:
        """Factorization ``(kind, data)`` of ``K_eff = K + (2/dt) C + (4/dt^2) M``, cached by ``dt``.

        Cholesky (symmetric: non-spinning) or LU (spinning: the gyroscopic matrix makes K_eff unsymmetric), in
        LAPACK banded storage when K_eff is banded (``C`` = 0 or gyroscopic only: bandwidth ~16 for the
        node-by-node DOF order), dense with the (dense) modal damping matrix.
        """
        return self._effective(dt)[0]

    def _effective(self, dt: float) -> tuple[Factorization, sp.csr_array]:
        """Cached ``(factorization, K + 4/dt^2 M in extended precision as CSR)`` for ``dt``."""
        dt = self._check_dt(dt)
        entry = self._keff_cache.get(dt)
        if entry is None:
            keff = self.K + (4.0 / dt**2) * self.M
            if self._damped:
                keff = keff + (2.0 / dt) * self.C
            try:
                fac = _factor(keff, symmetric=not self._nonsymmetric)
            except (np.linalg.LinAlgError, ValueError) as exc:
                raise BeamSolverError(f"effective matrix for dt = {dt!r} s is not positive definite: {exc}") from exc
            rows, cols, kv, mv = self._km_nonzeros()
            ext = kv + (np.longdouble(4) / np.longdouble(dt) ** 2) * mv
            # scipy.sparse keeps np.longdouble data: the refinement residual is one compiled CSR matvec
            ext_op = sp.csr_array((ext, (rows, cols)), shape=(self.n_free, self.n_free))
            if len(self._keff_cache) >= self.KEFF_CACHE_SIZE:
                self._keff_cache.pop(next(iter(self._keff_cache)))
            entry = (fac, ext_op)
            self._keff_cache[dt] = entry
        return entry

    def _add_spin(
        self, params: BeamParams, le: FloatArray, edofs: IntArray, nd: int, tip_node: int, free: tuple[IntArray, ...]
    ) -> None:
        """Gyroscopic and spin-stiffness matrices (beam_fe.spin): K = K_E + Omega^2 K_1 (+ Omega C_D J),
        C = C_D + Omega G_1."""
        sec = self.section
        g_e, k_e = element_spin_matrices(sec.mass_per_length, sec.rotary_inertia_V, sec.rotary_inertia_W, le)
        g_full = _assemble(g_e, edofs, edofs, (nd, nd))
        k_full = _assemble(k_e, edofs, edofs, (nd, nd))
        g_tip, k_tip = tip_spin_terms(nd, tip_node, float(params.tip_mass))
        g_full += g_tip
        k_full += k_tip
        g1 = g_full[free]
        k1 = k_full[free]
        clamp = np.ix_(self.fixed_dofs, self.free_dofs)
        self.G_spin_root: FloatArray = np.ascontiguousarray(g_full[clamp])
        self.K_spin_root: FloatArray = np.ascontiguousarray(k_full[clamp])
        self.G_spin = np.ascontiguousarray(0.5 * (g1 - g1.T))  # per unit Omega, skew
        self.K_spin = np.ascontiguousarray(0.5 * (k1 + k1.T))  # per unit Omega^2, symmetric
        self.C_G = self.Omega * self.G_spin
        self.K_Omega = self.Omega**2 * self.K_spin
        self.K = self.K_E + self.K_Omega
        self.C = self.C_D + self.C_G
        self._nonsymmetric = True
        if params.inertial_damping and self.zeta > 0.0:
            self.J = rotation_generator(self.dof_field)
            self.K = self.K + self.Omega * (self.C_D @ self.J)

    def _km_nonzeros(self) -> tuple[IntArray, IntArray, RealArray, RealArray]:
        """Common sparsity pattern of K and M (row-sorted) with their values in extended precision."""
        if self._km_nz is None:
            rows, cols = np.nonzero((self.K != 0.0) | (self.M != 0.0))
            self._km_nz = (
                rows,
                cols,
                self.K[rows, cols].astype(np.longdouble),
                self.M[rows, cols].astype(np.longdouble),
            )
        return self._km_nz

    def effective_solve(self, dt: float, rhs: npt.ArrayLike) -> FloatArray:
        """Solve ``K_eff x = rhs`` with the cached factorization (rhs may be (n_free,) or (n_free, k)).

        ``refine_solves`` (default 1) steps of mixed-precision iterative refinement follow the solve with the
        factorization of :meth:`effective_factor`: the residual ``rhs - (K + 4/dt^2 M) x`` is formed in extended
        precision from the sparse K and M (one np.longdouble CSR matvec; the damping part in double). Without
        it the rounding of ``K_eff`` (shear-stiff Timoshenko terms) breaks the exact energy conservation of the
        average-acceleration rule at the ~5e-9 level; with it the undamped energy is conserved to ~1e-11 over
        1000 steps. Set ``model.refine_solves = 0`` for speed.
        """
        dt = self._check_dt(dt)
        fac, ext_op = self._effective(dt)
        b = np.asarray(rhs, dtype=float)
        x = _fsolve(fac, b)
        for _ in range(int(self.refine_solves)):
            if not np.all(np.isfinite(x)):
                break
            r: FloatArray = (b.astype(np.longdouble) - ext_op @ x.astype(np.longdouble)).astype(float)
            if self._damped:
                r -= (2.0 / dt) * (self._C_op @ x)
            x = x + _fsolve(fac, r)
        return x

    def predictor_rhs(self, dt: float) -> FloatArray:
        """``b`` such that the new displacement solves ``K_eff u1 = b + f1`` (``f1 = G @ loads1``): the part of the
        average-acceleration step that depends on the present state only, ``b = M (4/dt^2 u + 4/dt v + a)
        + C (2/dt u + v)``. It is kept for the bits of (u, v, a, dt), so that the passes of an implicitly coupled
        step that restart from the same state (rollback) reuse it; a fresh copy is returned."""
        dt = self._check_dt(dt)
        key = (self.u.tobytes(), self.v.tobytes(), self.a.tobytes(), dt)
        if key != self._predictor_key:
            b: FloatArray = self._M_op @ ((4.0 / dt**2) * self.u + (4.0 / dt) * self.v + self.a)
            if self._damped:
                b += self._C_op @ ((2.0 / dt) * self.u + self.v)
            self._predictor, self._predictor_key = b, key
        return self._predictor.copy()

    def commit(self, u1: npt.ArrayLike, dt: float, loads1: npt.ArrayLike | None = None) -> None:
        """Accept ``u1`` as the displacement at ``t + dt``; update ``v``, ``a`` by the Newmark relations.
        ``loads1``: the thermal loads ``u1`` was solved with (kept for :meth:`root_reactions`; None keeps the
        previous ones)."""
        dt = self._check_dt(dt)
        u = np.array(u1, dtype=float).reshape(self.n_free)
        if not np.all(np.isfinite(u)):
            raise BeamSolverError(f"non-finite displacement committed at t = {self.t + dt!r} s")
        self._advance(u, dt)
        if loads1 is not None:
            self.loads = np.array(loads1, dtype=float).ravel()

    def _advance(self, u1: FloatArray, dt: float) -> None:
        """:meth:`commit` of a checked, finite, model-owned ``u1`` (float64, shape (n_free,))."""
        du = u1 - self.u
        a1 = (4.0 / dt**2) * du - (4.0 / dt) * self.v - self.a
        v1 = (2.0 / dt) * du - self.v
        self.u, self.v, self.a = u1, v1, a1
        self.t = self.t + dt

    def base_vector(self, base: npt.ArrayLike | None) -> FloatArray:
        """The base motion as an array in :data:`BASE_MOTION` order (None: zero), in the inertial (bus) frame."""
        return _coordinates(base, BASE_MOTION, "base motion")

    def rate_vector(self, rate: npt.ArrayLike | None) -> FloatArray:
        """The base rates as an array in :data:`BASE_RATES` order (None: zero), in the inertial (bus) frame."""
        return _coordinates(rate, BASE_RATES, "base rates")

    def _base_in_body(self, b: FloatArray, t: float) -> FloatArray:
        """Base motion (or rates) from the inertial frame into the body frame (spinning: the translation pair
        V, W and the rotation pair psi_V, psi_W each turned by -Omega t, beam_fe.spin.body_to_inertial), else ``b``.
        For the boom's axis the frame's own motion adds nothing else: with omega = Omega e_x + omega_b, the terms
        Omega (omega_b x e_x) x r of omega' x r and Omega e_x x (omega_b x r) of the centripetal acceleration
        cancel on the axis (docs/theory.md §S7)."""
        if self.Omega == 0.0 or not np.any(b[1:5]):
            return b
        out = b.copy()
        out[1], out[2] = body_to_inertial(-self.Omega * t, b[1], b[2])
        out[3], out[4] = body_to_inertial(-self.Omega * t, b[3], b[4])
        return out

    def _gyroscopic(self, rate: FloatArray, t: float) -> FloatArray | None:
        """Omega times the body-frame rotation rates of the base (a 2-vector for gyro_load), or None."""
        if self.Omega == 0.0 or not np.any(rate[3:5]):
            return None
        c = self._base_in_body(rate, t)
        return self.Omega * c[3:5]

    def step(
        self,
        dt: float,
        loads1: npt.ArrayLike,
        base1: npt.ArrayLike | None = None,
        base_rate1: npt.ArrayLike | None = None,
    ) -> None:
        """One Newmark step to ``t + dt`` under the thermal loads ``loads1``, the base motion ``base1``
        (:data:`BASE_MOTION`, None: a motionless clamp) and the base rates ``base_rate1`` (:data:`BASE_RATES`) at
        ``t + dt``. The boom's displacements are relative to the moving clamp; the base motion loads it with the
        inertia of its rigid motion, -M_full R b (eq. (13) in the clamp's frame, first order in the base motion),
        and, spinning, the tilting of its spin with the gyroscopic couple Omega gyro_load c (docs/theory.md §S7)."""
        dt = self._check_dt(dt)
        b1 = self.base_vector(base1)
        c1 = self.rate_vector(base_rate1)
        rhs = self.predictor_rhs(dt)
        rhs += self.load_vector(loads1)
        if np.any(b1):
            rhs += self.base_load @ self._base_in_body(b1, self.t + dt)
        gyro = self._gyroscopic(c1, self.t + dt)
        if gyro is not None:
            rhs += self.gyro_load @ gyro
        u1 = self.effective_solve(dt, rhs)
        if not np.all(np.isfinite(u1)):
            keff = self.K + (2.0 / dt) * self.C + (4.0 / dt**2) * self.M
            with np.errstate(all="ignore"):
                res = float(np.linalg.norm(keff @ u1 - rhs))
            raise BeamSolverError(
                f"Newmark step from t = {self.t!r} s to t = {self.t + dt!r} s failed: non-finite solution "
                f"(residual norm {res!r}, load norm {float(np.linalg.norm(rhs))!r})"
            )
        self._advance(u1, dt)
        self.loads = np.array(loads1, dtype=float).ravel()
        self.base = b1
        self.base_rate = c1

    # ------------------------------------------------------------------ state
    def get_state(self) -> dict[str, float | FloatArray]:
        """Copies of the state: ``t`` (float) and ``u``, ``v``, ``a``, ``loads`` (float arrays); npz-serializable."""
        u, v, a = self.u.copy(), self.v.copy(), self.a.copy()
        return {
            "t": float(self.t),
            "u": u,
            "v": v,
            "a": a,
            "loads": self.loads.copy(),
            "base": self.base.copy(),
            "base_rate": self.base_rate.copy(),
        }

    def set_state(self, state: Mapping[str, npt.ArrayLike]) -> None:
        """Restore a state from :meth:`get_state` (bit-exact copy)."""
        arrays: dict[str, FloatArray] = {}
        for key in ("u", "v", "a"):
            arr = np.array(state[key], dtype=float)
            if arr.shape != (self.n_free,):
                raise ValueError(f"state[{key!r}] has shape {arr.shape}, expected ({self.n_free},)")
            arrays[key] = arr
        loads = np.array(state["loads"], dtype=float) if "loads" in state else np.zeros(3 * self.n_stations)
        if loads.shape != (3 * self.n_stations,):
            raise ValueError(f"state['loads'] has shape {loads.shape}, expected ({3 * self.n_stations},)")
        base = np.array(state["base"], dtype=float) if "base" in state else np.zeros(len(BASE_MOTION))
        if base.shape != (len(BASE_MOTION),):
            raise ValueError(f"state['base'] has shape {base.shape}, expected ({len(BASE_MOTION)},)")
        rate = np.array(state["base_rate"], dtype=float) if "base_rate" in state else np.zeros(len(BASE_RATES))
        if rate.shape != (len(BASE_RATES),):
            raise ValueError(f"state['base_rate'] has shape {rate.shape}, expected ({len(BASE_RATES)},)")
        self.t = float(np.asarray(state["t"], dtype=float))
        self.u, self.v, self.a = arrays["u"], arrays["v"], arrays["a"]
        self.loads, self.base, self.base_rate = loads, base, rate

    def set_own_state(self, state: Mapping[str, Any]) -> None:
        """:meth:`set_state` of a state that :meth:`get_state` of this model returned, without the checks (its
        fields have the right types and shapes): copies of its arrays, bit-exact."""
        self.t = state["t"]
        self.u, self.v, self.a = state["u"].copy(), state["v"].copy(), state["a"].copy()
        self.loads, self.base, self.base_rate = state["loads"].copy(), state["base"].copy(), state["base_rate"].copy()

    # ------------------------------------------------------------------ modal analysis
    def eigensolution(self, count: int | None = None) -> tuple[FloatArray, FloatArray]:
        """Lowest ``count`` (all if None) eigenpairs ``(omega, Phi)``, Phi mass-normalized; cached."""
        n_avail = int(self._massive.sum())
        need = n_avail if count is None else min(int(count), n_avail)
        if self._eig is None or self._eig[0].size < need:
            full = count is None or need >= n_avail
            try:
                eig = eigensolve(self.K_E, self.M, None if full else need)
            except ValueError as exc:  # scipy's check of non-finite intermediate values
                raise _overflow_error("modal analysis", self.params, self.section) from exc
            if not (np.isfinite(eig[0]).all() and np.isfinite(eig[1]).all()):
                raise _overflow_error("modal analysis", self.params, self.section)
            self._eig = eig
        omega, phi = self._eig
        return omega[:need], phi[:, :need]

    def frequencies_hz(self, count: int) -> FloatArray:
        """Lowest ``count`` natural frequencies (Hz); spinning: rotating-frame frequencies of the
        gyroscopic problem."""
        if self.Omega != 0.0:  # Galerkin projection on the lowest non-rotating modes (fast; modes() is exact)
            rotating: FloatArray = spin_sweep(self.params, self.section, np.array([self.Omega]), count)[0]
            return rotating / (2.0 * math.pi)
        omega, _ = self.eigensolution(count)
        return omega / (2.0 * math.pi)

    def mode_shapes(self, count: int, rtol: float = 1e-6) -> ModeShapes:
        """Lowest ``count`` modes with degenerate pairs separated into pure V / pure W bending.

        Returns arrays ``frequency_hz``, ``omega_rad_s``, ``shapes`` (n_free x count, mass-normalized),
        ``energy_share`` (count x 4 over MODE_TYPES) and the list ``types``.
        """
        count = int(count)
        n_avail = int(self._massive.sum())
        pad = min(count + 6, n_avail)  # extra modes so that no cluster is cut at ``count``
        omega, phi = self.eigensolution(pad)
        phi = separate_degenerate(self.M, omega, phi, self.dof_field, rtol=rtol)
        omega, phi = omega[:count], phi[:, :count]
        shares = group_energy_shares(self.M, phi, self.dof_field)
        return {
            "frequency_hz": omega / (2.0 * math.pi),
            "omega_rad_s": omega,
            "shapes": phi,
            "energy_share": shares,
            "types": classify(shares),
            "type_names": MODE_TYPES,
        }

    def modes(self, count: int) -> list[Mode]:
        """Lowest ``count`` modes as dicts ``frequency_hz``, ``omega_rad_s``, ``type``, ``energy_share``,
        ``whirl``, ``stable`` and ``growth_rate_1_s`` (spinning: the quadratic eigenproblem in the rotating
        frame; not spinning: no whirl, stable, growth rate -zeta omega of the modal damping)."""
        if self.Omega != 0.0:
            return spinning_modes(self, count)
        return [
            Mode(**m, whirl="none", stable=True, growth_rate_1_s=-self.zeta * m["omega_rad_s"])
            for m in _modes(self, count)
        ]


# the parameters each matrix of the isotropic tube is computed from
_MATRIX_INPUTS = {
    "stiffness": ("E", "nu", "R", "h", "L", "shear_correction"),
    "mass": ("rho", "R", "h", "L", "tip_mass"),
}


def _overflow_error(
    what: str,
    params: BeamParams,
    section: CrossSection,
    inputs: tuple[str, ...] = ("E", "nu", "rho", "R", "h", "L", "tip_mass", "shear_correction"),
) -> ParameterError:
    """The error for a floating-point overflow in ``what``: each parameter is valid on its own (e.g. rho =
    1e308 kg/m3), their products are not; the message names the parameters the matrices are made of."""
    if section.info.get("given"):
        names = "the given section's a[i,j] and inertia terms, L and tip_mass"
    else:
        names = ", ".join(f"{p} = {getattr(params, p)!r}" for p in inputs)
    return ParameterError(
        f"the {what} overflows (non-finite values): the parameters it is made of ({names}) are too large together"
    )


def _check_finite_matrices(K: FloatArray, M: FloatArray, params: BeamParams, section: CrossSection) -> None:
    """:class:`ParameterError` when the assembled stiffness or mass matrix overflowed."""
    for name, matrix in (("stiffness", K), ("mass", M)):
        if not np.isfinite(matrix).all():
            raise _overflow_error(f"{name} matrix", params, section, _MATRIX_INPUTS[name])


def spin_sweep(
    params: BeamParams, section: CrossSection | None, spin_rates: npt.ArrayLike, count: int, n_basis: int = 40
) -> FloatArray:
    """Rotating-frame frequencies (rad/s, shape (len(spin_rates), count)) for a sweep of spin rates, by a
    Galerkin projection of eq. (13) on the lowest ``n_basis`` non-rotating modes (M-orthonormal) of the boom
    ``params`` / ``section`` (``params.Omega`` is ignored; damping on the body-frame velocity):
    (I s^2 + (Phi^T C Phi + Omega Phi^T G_1 Phi) s + diag(omega^2) + Omega^2 Phi^T K_1 Phi) y = 0
    (``spin_modes.projected_spin_frequencies``). Used for the frequency-versus-spin-rate plot (Ko & Kim
    Fig. 4); :meth:`BeamModel.modes` solves the full problem for one spin rate."""
    ref = BeamModel(dataclasses.replace(params, Omega=1.0, inertial_damping=False), section=section)
    omega, phi = ref.eigensolution(n_basis)
    return projected_spin_frequencies(
        omega, phi.T @ ref.C_D @ phi, phi.T @ ref.G_spin @ phi, phi.T @ ref.K_spin @ phi, spin_rates, count
    )
