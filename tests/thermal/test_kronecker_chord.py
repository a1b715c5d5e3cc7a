"""The ring-mean (Kronecker) chord matrix: its fast solver inverts the assembled J_K exactly, it is chosen only
for nearly uniform radiation tangents around the rings, and the converged steps equal those of the sparse-LU
chord matrix J(T_lin) to the Newton tolerance."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.sparse as sp

import thermal_fe.model as thermal_model
from thermal_fe import ThermalModel, ThermalParams


@pytest.mark.parametrize(
    "kw",
    [{}, {"T_root": 280.0}, {"n_x": 15, "n_phi": 12, "theta": 1.0}, {"n_x": 7, "n_phi": 40, "k_x": 3.0, "k_s": 30.0}],
)
def test_kronecker_solver_inverts_the_ring_mean_jacobian(kw):
    m = ThermalModel(ThermalParams(beta=math.radians(80), **kw))
    T = m.T + np.random.default_rng(0).normal(0.0, 2.0, m.n_dof)
    if m.dirichlet:
        T[m._root] = m.params.T_root
    c = 4.0 * T**3
    solver = m._kronecker_solver(c, 0.1, m.theta)
    assert solver is not None
    cbar = np.repeat(c.reshape(m.n_stations, m.n_phi).mean(axis=1), m.n_phi)
    A1, Mr = m._ops(0.1, m.theta)[2:4]
    JK = A1 + Mr @ sp.diags(cbar)
    r = np.random.default_rng(1).normal(size=m.n_dof)
    assert np.max(np.abs(JK @ solver.solve(r) - r)) <= 1e-13 * np.max(np.abs(r))


def test_chord_matrix_choice():
    """dt = 0.1 s HST: ring-mean matrix; huge steps (radiation-conditioned steady state): sparse LU of J."""
    m = ThermalModel(ThermalParams(beta=math.radians(80)))
    z = np.zeros(m.n_stations)
    m.step(0.1, z, z)
    assert isinstance(m._lu, thermal_model._KroneckerSolver)
    m.initialize(0.0, z, z)
    m.step(1.0e6, z, z)
    assert not isinstance(m._lu, thermal_model._KroneckerSolver)


@pytest.mark.parametrize(
    "kw",
    [{"beta": math.radians(80)}, {"beta": 0.0, "T_root": 290.0}, {"beta": 0.3, "Omega": 0.5, "n_x": 10, "n_phi": 16}],
)
def test_kronecker_chord_steps_equal_sparse_lu_steps(kw, monkeypatch):
    def run(limit: float) -> tuple[ThermalModel, list[int]]:
        monkeypatch.setattr(thermal_model, "_KRONECKER_RATE_LIMIT", limit)
        m = ThermalModel(ThermalParams(**kw))
        z = np.zeros(m.n_stations)
        iters = [m.step(0.1, z + 1e-3 * math.sin(0.05 * k), z) for k in range(400)]
        return m, iters

    fast, it_fast = run(1e-4)
    exact, it_exact = run(-1.0)  # never the ring-mean matrix
    assert isinstance(fast._lu, thermal_model._KroneckerSolver)
    assert not isinstance(exact._lu, thermal_model._KroneckerSolver)
    assert np.max(np.abs(fast.T - exact.T)) <= 1e-10
    assert max(it_fast[1:]) <= max(it_exact[1:])
