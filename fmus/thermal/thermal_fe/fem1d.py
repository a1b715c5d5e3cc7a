"""One-dimensional linear finite-element matrices and the exact solar-load integrals.

The 2-D bilinear (x, phi) matrices of eq. (12) are Kronecker products of these 1-D matrices
(node index = i_x * n_phi + j_phi):

    C = rho c h (Mx kron Mp),   K = k_x h (Kx kron Mp) + k_s h (Mx kron Kp)

with Mx, Kx on [0, L] (n_x elements of length l_x = L / n_x) and Mp, Kp on the periodic circumference
measured in arc length (n_phi elements of length l_p = R * 2 pi / n_phi, so Kp carries the 1/R^2 of eq. (1)).
"""

from __future__ import annotations

from typing import cast

import numpy as np
import numpy.typing as npt
import scipy.sparse as sp

__all__ = ["FloatArray", "axial_matrices", "periodic_matrices", "lit_load_vector", "first_harmonic_weights"]

FloatArray = npt.NDArray[np.float64]
"""A float64 NumPy array (nodal vectors, dense matrices)."""


def axial_matrices(n_x: int, L: float) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """Consistent mass Mx_ij = int N_i N_j dx and stiffness Kx_ij = int N_i' N_j' dx on [0, L].

    Element matrices: (l/6) [[2, 1], [1, 2]] and (1/l) [[1, -1], [-1, 1]], l = L / n_x.
    """
    le = L / n_x
    e = np.arange(n_x)
    rows = np.concatenate([e, e, e + 1, e + 1])
    cols = np.concatenate([e, e + 1, e, e + 1])
    m = np.concatenate([np.full(n_x, le / 3), np.full(n_x, le / 6), np.full(n_x, le / 6), np.full(n_x, le / 3)])
    k = np.concatenate([np.full(n_x, 1 / le), np.full(n_x, -1 / le), np.full(n_x, -1 / le), np.full(n_x, 1 / le)])
    n = n_x + 1
    Mx = sp.coo_matrix((m, (rows, cols)), shape=(n, n)).tocsr()
    Kx = sp.coo_matrix((k, (rows, cols)), shape=(n, n)).tocsr()
    return Mx, Kx


def periodic_matrices(n_phi: int, R: float) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """Periodic consistent mass Mp and stiffness Kp in arc length s = R phi (element length
    l = 2 pi R / n_phi).

    Mp_ij = int N_i N_j ds, Kp_ij = int N_i,s N_j,s ds = (1/R^2) int N_i,phi N_j,phi R dphi.
    """
    le = 2.0 * np.pi * R / n_phi
    e = np.arange(n_phi)
    e1 = (e + 1) % n_phi
    rows = np.concatenate([e, e, e1, e1])
    cols = np.concatenate([e, e1, e, e1])
    m = np.concatenate([np.full(n_phi, le / 3), np.full(n_phi, le / 6), np.full(n_phi, le / 6), np.full(n_phi, le / 3)])
    k = np.concatenate(
        [np.full(n_phi, 1 / le), np.full(n_phi, -1 / le), np.full(n_phi, -1 / le), np.full(n_phi, 1 / le)]
    )
    Mp = sp.coo_matrix((m, (rows, cols)), shape=(n_phi, n_phi)).tocsr()
    Kp = sp.coo_matrix((k, (rows, cols)), shape=(n_phi, n_phi)).tocsr()
    return Mp, Kp


def lit_load_vector(n_phi: int, R: float, shift: float) -> FloatArray:
    """Exact g_j = int_0^{2 pi} N_j(phi) max(cos(phi + shift), 0) R dphi for periodic hat functions N_j.

    The solar term of eq. (1) has the lit-half factor delta cos(phi + Omega t); ``shift`` = Omega t.
    Per element [phi_e, phi_e + d] the lit part is clipped analytically: with u = phi + shift wrapped so that
    u_e = wrap(phi_e + shift) in [-pi, pi), the lit set inside [u_e, u_e + d] (d <= pi/4) is the single
    interval [lo, hi] = [max(u_e, -pi/2), min(u_e + d, pi/2)] (empty if hi <= lo).  With
    I0 = int_lo^hi cos u du = sin hi - sin lo and I1 = int_lo^hi u cos u du = [u sin u + cos u]_lo^hi,

        int N_a cos = ((u_e + d) I0 - I1) / d ,   int N_b cos = (I1 - u_e I0) / d ,

    for the left (a) and right (b) node of the element.  This resolves the terminator kink exactly.
    """
    d = 2.0 * np.pi / n_phi
    e = np.arange(n_phi)
    u_e = np.mod(e * d + shift + np.pi, 2.0 * np.pi) - np.pi
    lo = np.maximum(u_e, -0.5 * np.pi)
    hi = np.minimum(u_e + d, 0.5 * np.pi)
    lit = hi > lo
    lo = np.where(lit, lo, 0.0)
    hi = np.where(lit, hi, 0.0)
    s_hi, s_lo = np.sin(hi), np.sin(lo)
    I0 = s_hi - s_lo
    I1 = (hi * s_hi + np.cos(hi)) - (lo * s_lo + np.cos(lo))
    ga = R * ((u_e + d) * I0 - I1) / d
    gb = R * (I1 - u_e * I0) / d
    ga = np.where(lit, ga, 0.0)
    gb = np.where(lit, gb, 0.0)
    # bincount with float weights returns float64; numpy's stubs declare an intp result for every call
    return cast(
        FloatArray,
        np.bincount(e, weights=ga, minlength=n_phi) + np.bincount((e + 1) % n_phi, weights=gb, minlength=n_phi),
    )


def first_harmonic_weights(n_phi: int) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Weights w0, wc, ws of the circumferential integrals int T dphi, int T cos(phi) dphi and
    int T sin(phi) dphi from the nodal values, by the periodic trapezoidal rule (the nodal DFT):

        w0_j = d,   wc_j = d cos(phi_j),   ws_j = d sin(phi_j),   d = 2 pi / n_phi,  phi_j = j d.

    The trapezoidal rule is spectrally accurate for smooth periodic fields and exact for the first
    harmonic of nodal values, so T_c is the nodal first-harmonic amplitude. (The exact integral of the
    piecewise-linear interpolant would bias it by the factor 2 (1 - cos d)/d^2, -0.57 % at n_phi = 24.)
    w0 is the exact integral of the interpolant as well, so N_T and the mean are unchanged by the choice.
    """
    d = 2.0 * np.pi / n_phi
    phi = d * np.arange(n_phi)
    return np.full(n_phi, d), d * np.cos(phi), d * np.sin(phi)
