"""Root loads of the clamped boom (``BeamModel.root_reactions`` / ``root_loads``, issue 13 part 1): static
equilibrium with a tip load and with a uniform thermal moment, and the balance of linear and angular momentum in
free vibration, each exact to rounding because the reactions are the clamp's rows of the assembled eq. (13)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from beam_fe import BeamModel, BeamParams
from beam_fe.element import N_FIELDS, PSI_V, PSI_W, V, W

P = 2.0  # N, tip load


def _rigid(model: BeamModel, field: int, rotation_field: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """A rigid-body motion of the whole (unclamped) mesh, split into its free and clamp parts: a translation along
    ``field``, or with ``rotation_field`` a rotation about the root (displacement x, section rotation 1)."""
    r = np.zeros(model.n_dof)
    nodes = np.arange(model.n_nodes)
    if rotation_field is None:
        r[N_FIELDS * nodes + field] = 1.0
    else:
        r[N_FIELDS * nodes + field] = model.x_nodes
        r[N_FIELDS * nodes + rotation_field] = 1.0
    return r[model.free_dofs], r[model.fixed_dofs]


def _static(model: BeamModel, f: np.ndarray) -> np.ndarray:
    """K u = f with one step of iterative refinement (the residual then sits at rounding)."""
    u = np.linalg.solve(model.K, f)
    return u + np.linalg.solve(model.K, f - model.K @ u)


def test_tip_load_is_carried_to_the_root() -> None:
    """A tip force P along V: the boom pushes the bus with P along V and the moment P L about +Z (conjugate to
    psi_V); nothing else. The root loads' momentum form gives it from the load and the lever arms of the mesh
    (exact); the clamp's rows K_rf u of the static solution, the FE's own stress resultants at the root, must give
    the same: rounding of K u (cond ~1e9) bounds that at 1e-8 of P and P L."""
    m = BeamModel(BeamParams())
    f = np.zeros(m.n_free)
    f[m.tip_index["tip_V"]] = P
    m.u, m.a = _static(m, f), np.zeros(m.n_free)
    loads = m.root_loads(external=f)  # the tip load is not a thermal load: given as an external load
    L = m.params.L
    assert loads["root_force_V"] == pytest.approx(P, rel=1e-12)
    assert loads["root_moment_V"] == pytest.approx(P * L, rel=1e-12)
    for k in ("root_force_U", "root_force_W", "root_moment_W", "root_torque"):
        assert abs(loads[k]) < 1e-8 * P * L
    clamp_rows = -(m.K_root @ m.u)  # the clamp rows of eq. (13): no mass, no thermal load here
    assert clamp_rows[V] == pytest.approx(P, rel=1e-8)
    assert clamp_rows[PSI_V] == pytest.approx(P * L, rel=1e-8)
    assert np.all(np.abs(np.delete(clamp_rows, [V, PSI_V])) < 1e-8 * P * L)


def test_uniform_thermal_moment_gives_no_root_load() -> None:
    """A thermal moment uniform along the boom bends it with uniform curvature and no stress: zero root shear
    and moment (Ko & Kim eq. (13) with F(Theta) only), to 1e-9 of the moment."""
    m = BeamModel(BeamParams())
    ns = m.n_stations
    M0 = 0.37  # N m
    loads = np.concatenate([np.zeros(ns), np.full(ns, M0), np.zeros(ns)])
    m.u, m.a, m.loads = m.static_solve(loads), np.zeros(m.n_free), loads
    assert abs(m.u[m.tip_index["tip_V"]]) > 1e-3  # it does bend
    for k, v in m.root_loads().items():
        assert abs(v) < 1e-9 * M0, k


@pytest.mark.parametrize("plane", ["V", "W"])
def test_free_vibration_balances_momentum_at_the_root(plane: str) -> None:
    """Newmark free vibration from a tip-load shape (HST boom with its tip mass, zeta = 0): the boom's linear
    momentum p and angular momentum h about the root change by exactly the root force and moment on it
    (trapezoidal in time, as Newmark's velocity update): (p1 - p0)/dt = -(F0 + F1)/2, to rounding (measured:
    1.6e-9 of the tip load, 0.03 of the stiff terms' rounding bound)."""
    m = BeamModel(BeamParams(zeta=0.0))
    field, rot = (V, PSI_V) if plane == "V" else (W, PSI_W)
    f = np.zeros(m.n_free)
    f[m.tip_index[f"tip_{plane}"]] = P
    zeros = np.zeros(3 * m.n_stations)
    m.initialize(0.0, zeros, u0=_static(m, f))
    tf, tr = _rigid(m, field)
    rf, rr = _rigid(m, field, rot)

    def momenta() -> tuple[float, float]:
        mv_free, mv_root = m.M @ m.v, m.M_root @ m.v
        return float(tf @ mv_free + tr @ mv_root), float(rf @ mv_free + rr @ mv_root)

    dt = 0.05
    p0, h0 = momenta()
    l0 = m.root_loads()
    eps = np.finfo(float).eps
    worst = 0.0
    for _ in range(400):
        m.step(dt, zeros)
        p1, h1 = momenta()
        l1 = m.root_loads()
        # rounding: the reactions are sums of K_root u (a few stiff terms ~ GA/l_e x u cancelling to a force of
        # order P) and M_root a; the momenta sums of M v; C = 16 covers the handful of terms per clamp row
        scale_f = 16 * eps * (np.abs(m.K_root).max() * np.abs(m.u).max() + P)
        scale_m = scale_f * m.params.L
        err_f = abs((p1 - p0) / dt + 0.5 * (l0[f"root_force_{plane}"] + l1[f"root_force_{plane}"]))
        err_m = abs((h1 - h0) / dt + 0.5 * (l0[f"root_moment_{plane}"] + l1[f"root_moment_{plane}"]))
        worst = max(worst, err_f / scale_f, err_m / scale_m)
        p0, h0, l0 = p1, h1, l1
    assert worst < 1.0
    assert abs(l0[f"root_force_{plane}"]) > 0.1 * P  # the root force oscillates with the boom: not trivially 0


def test_spinning_root_loads_are_turned_to_the_inertial_frame() -> None:
    """Spinning: the V/W pairs are computed in the body frame and turned by Omega t like the tips."""
    base = BeamParams(zeta=0.0)
    m = BeamModel(dataclasses.replace(base, Omega=0.4))
    f = np.zeros(m.n_free)
    f[m.tip_index["tip_V"]] = P
    zeros = np.zeros(3 * m.n_stations)
    m.initialize(0.0, zeros, u0=_static(m, f))
    for _ in range(37):
        m.step(0.05, zeros)
    out = m.root_loads()
    angle = m.Omega * m.t
    c, s = np.cos(angle), np.sin(angle)
    for a, b in (("root_force_V", "root_force_W"), ("root_moment_V", "root_moment_W")):
        assert out[a] == pytest.approx(c * out[f"{a}_body"] - s * out[f"{b}_body"], rel=1e-12, abs=1e-15)
        assert out[b] == pytest.approx(s * out[f"{a}_body"] + c * out[f"{b}_body"], rel=1e-12, abs=1e-15)


@pytest.mark.parametrize(
    "params, base",
    [
        ({}, [0.0, 0.01, -0.02, 0.003, 0.001]),
        ({"zeta": 0.02}, [0.1, 0.0, 0.02, 0.0, 0.002]),
        ({"Omega": 0.6}, [0.0, 0.01, 0.02, 0.0, 0.0]),
    ],
    ids=["base-motion", "modal-damping", "spinning"],
)
def test_momentum_form_equals_the_clamp_rows(params: dict, base: list[float]) -> None:
    """The root loads' momentum form (R^T of the whole mesh's inertia, spin and load terms; BeamModel.root_reactions)
    against the clamp's rows of eq. (13) computed here, K_rf u + M_rf a + (M_full R)_r b + spin rows - G_r loads, over
    50 Newmark steps under varying thermal loads and base motion: equal where the free rows hold, i.e. to the
    rounding of the stiff terms, eps max|K| max|u| L (measured: 0.025 of it); the torque and warping rows are the
    clamp rows in both."""
    m = BeamModel(BeamParams(**params))
    ns = m.n_stations
    loads = np.concatenate([np.linspace(1.0, 2.0, ns), np.linspace(0.3, 0.1, ns), np.linspace(-0.1, 0.2, ns)])
    m.initialize(0.0, loads)
    eps = np.finfo(float).eps
    for k in range(50):
        m.step(0.1, loads * (1 + 0.1 * np.sin(k)), np.array(base) * np.cos(0.3 * k))
        b = m._base_in_body(m.base, m.t)
        clamp = m.K_root @ m.u + m.M_root @ m.a + m.base_root @ b - m.G_root @ m.loads
        if m.Omega:
            clamp += m.Omega * (m.G_spin_root @ m.v) + m.Omega**2 * (m.K_spin_root @ m.u)
        got = m.root_reactions()
        scale = eps * np.abs(m.K).max() * np.abs(m.u).max() * m.params.L
        assert np.max(np.abs(clamp[:5] - got[:5])) < scale, k
        assert np.array_equal(clamp[5:], got[5:])
    assert np.abs(got[:5]).max() > 1e3 * scale  # loads well above the rounding: the comparison means something
