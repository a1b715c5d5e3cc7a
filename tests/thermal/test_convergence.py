"""Observed orders of convergence in n_phi (bilinear, order 2) and dt (CN order 2, BE order 1)."""

import numpy as np
from conftest import run_steady

from thermal_fe import ThermalModel, ThermalParams


def test_mesh_convergence_T_pert_order_2():
    # steady T_pert(n_phi) for n_phi = 8, 16, 32; reference: Richardson extrapolation (order 2) of
    # n_phi = 128, 256
    vals = {n: run_steady(n_phi=n).outputs()["T_pert"][0] for n in (8, 16, 32, 128, 256)}
    ref = (4 * vals[256] - vals[128]) / 3
    assert abs(ref - 9.69) < 0.1  # docs/theory.md §T2 value, reduced by the T^4 nonlinearity
    e = np.array([abs(vals[n] - ref) for n in (8, 16, 32)])
    orders = np.log2(e[:-1] / e[1:])
    assert np.all((orders > 1.8) & (orders < 2.2)), orders


def _T_at(theta, dt, t_end=30.0, n_phi=8):
    m = ThermalModel(ThermalParams(n_x=1, n_phi=n_phi, theta=theta))
    z = np.zeros(m.n_stations)
    for _ in range(round(t_end / dt)):
        m.step(dt, z, z)
    return m.T.copy()


def test_time_step_convergence_orders():
    # reference: CN with dt = 1/128 s (its error ~1e-8 K is far below the tested errors)
    ref = _T_at(0.5, 1.0 / 128)
    dts = (2.0, 1.0, 0.5)
    e_cn = np.array([np.max(np.abs(_T_at(0.5, dt) - ref)) for dt in dts])
    e_be = np.array([np.max(np.abs(_T_at(1.0, dt) - ref)) for dt in dts])
    o_cn = np.log2(e_cn[:-1] / e_cn[1:])
    o_be = np.log2(e_be[:-1] / e_be[1:])
    assert np.all((o_cn > 1.8) & (o_cn < 2.2)), o_cn
    assert np.all((o_be > 0.9) & (o_be < 1.1)), o_be
