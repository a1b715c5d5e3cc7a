"""Spin of the beam about its own axis X at the rate Omega, in the rotating (body) frame (Ko & Kim eqs.
(7)-(10), (13); docs/theory.md §S6).

Kinetic energy of the section centroid seen from the frame spinning at Omega about X (eq. (10) with the spin
matrix of eq. (9)): T = 1/2 m [(V' - Omega W)^2 + (W' + Omega V)^2 + u'^2] (dots are time derivatives), and
for the exact small rotations of the rigid section the rotary inertia adds a centrifugal stiffening
+Omega^2 I for the tilts while its Coriolis coupling cancels (I_p = I_V + I_W). Lagrange's equations give

    M U'' + (C + Omega G_1) U' + (K_E + Omega^2 K_1) U = F(Theta)            (eq. (13))

    G_1 = 2 int m (N_W^T N_V - N_V^T N_W) dx        skew-symmetric (Coriolis, gyroscopic)
    K_1 = -int m (N_V^T N_V + N_W^T N_W) dx + int (I_V N_psiV^T N_psiV + I_W N_psiW^T N_psiW) dx
                                                        symmetric (spin softening, rotary stiffening)

plus the tip mass terms. The axial and torsional motions get no spin terms: the linearized displacement
field would give a spurious torsional softening -Omega^2 I_p (docs/theory.md §S6, "Pitfall").

Damping: the modal damping C acts on the body-frame velocity (material damping, the default) or, with
``inertial_damping``, on the inertial velocity U' + Omega J U, which adds the skew stiffness Omega C J
(J rotates the (V, W) and (psi_V, psi_W) pairs by +90 deg about X). Which frame the damping acts in decides
the stability at Omega = omega (docs/theory.md §T8).
"""

from __future__ import annotations

from typing import TypeVar

import numpy as np
import numpy.typing as npt

from .element import N_EDOF, N_FIELDS, gauss, interpolation_matrices
from .section import FloatArray, IntArray

#: a scalar or an array of body-frame components (:func:`body_to_inertial`)
Components = TypeVar("Components", float, FloatArray)

_V, _W, _PSI_V, _PSI_W = 1, 2, 3, 4


def element_spin_matrices(
    mass_per_length: float, rotary_V: float, rotary_W: float, le: npt.ArrayLike, n_gauss: int = 6
) -> tuple[FloatArray, FloatArray]:
    """Per-element (G_1, K_1), each (n_el, 21, 21), by exact Gauss quadrature of the interpolations."""
    xi, w = gauss(n_gauss)
    nm = interpolation_matrices(xi, np.asarray(le, dtype=float))  # (n_el, n_pts, 7, 21)
    jw = np.einsum("g,e->eg", w, 0.5 * np.asarray(le, dtype=float))
    nv, nw = nm[:, :, _V, :], nm[:, :, _W, :]
    npv, npw = nm[:, :, _PSI_V, :], nm[:, :, _PSI_W, :]
    g1 = 2.0 * mass_per_length * (np.einsum("eg,egi,egj->eij", jw, nw, nv) - np.einsum("eg,egi,egj->eij", jw, nv, nw))
    k1 = (
        -mass_per_length * (np.einsum("eg,egi,egj->eij", jw, nv, nv) + np.einsum("eg,egi,egj->eij", jw, nw, nw))
        + rotary_V * np.einsum("eg,egi,egj->eij", jw, npv, npv)
        + rotary_W * np.einsum("eg,egi,egj->eij", jw, npw, npw)
    )
    assert g1.shape[-1] == N_EDOF
    return g1, k1


def rotation_generator(dof_field: IntArray) -> FloatArray:
    """J with (J U)_V = -W, (J U)_W = V (and the same for psi_V, psi_W) node by node: the body-frame
    velocity of the frame rotation is Omega J U. ``dof_field`` is the field index of every (free) DOF, in
    node order (7 fields per node, some clamped away)."""
    n = dof_field.size
    J = np.zeros((n, n))
    idx = np.arange(n)
    for a, b in ((_V, _W), (_PSI_V, _PSI_W)):
        ia = idx[dof_field == a]
        ib = idx[dof_field == b]
        # pairs belong to the same node: equal counts and order by construction (node-major layout)
        J[ia, ib] = -1.0
        J[ib, ia] = 1.0
    return J


def body_to_inertial(angle: float, a_V: Components, a_W: Components) -> tuple[Components, Components]:
    """Components along the inertial Y, Z of a body-frame (V, W) pair, the body frame being turned by
    ``angle`` = Omega t about X (at t = 0 the frames coincide; thermal_fe heats with cos(phi + Omega t),
    i.e. the sub-solar generator is at phi = -Omega t in the body). The one place of this transformation."""
    c, s = np.cos(angle), np.sin(angle)
    return c * a_V - s * a_W, s * a_V + c * a_W


def tip_spin_terms(n_dof: int, tip_node: int, tip_mass: float) -> tuple[FloatArray, FloatArray]:
    """(G_1, K_1) contributions of the tip point mass on the full DOF vector."""
    g = np.zeros((n_dof, n_dof))
    k = np.zeros((n_dof, n_dof))
    iv, iw = N_FIELDS * tip_node + _V, N_FIELDS * tip_node + _W
    g[iw, iv] += 2.0 * tip_mass
    g[iv, iw] -= 2.0 * tip_mass
    k[iv, iv] -= tip_mass
    k[iw, iw] -= tip_mass
    return g, k
