"""The boom's apparent inertia at a macro step and the stability numbers of the boom <-> bus loop
(thermoflutter.analysis.bus_coupling), in process; their agreement with co-simulations through the FMUs is in
tests/integration/test_bus_coupling_fmus.py."""

from __future__ import annotations

import numpy as np
import pytest

from beam_fe import BeamModel, BeamParams
from bus_dynamics import BusModel, BusParams
from thermoflutter.analysis.bus_coupling import apparent_inertia, explicit_amplification, gauss_seidel_contraction

BEAM = BeamModel(BeamParams())


def test_apparent_inertia_lies_between_the_clamp_and_the_rigid_boom() -> None:
    """Z(h) is symmetric (zeta = 0) and positive definite; it grows with the step toward the rigid boom's inertia
    R^T M R (long steps: the boom follows the base, K_eff -> K) and is a small part of it at short steps (the
    tip mass has no time to follow): for HST at h = 0.1 s Z_VV / I_boom = 0.0067."""
    rigid = BEAM.rigid_mass
    previous = None
    for h in (0.01, 0.1, 1.0, 10.0, 1e4):
        z = apparent_inertia(BEAM, h)
        np.testing.assert_allclose(z, z.T, atol=1e-12 * np.abs(rigid).max())
        assert np.all(np.linalg.eigvalsh(0.5 * (z + z.T)) > 0.0)
        assert np.all(np.linalg.eigvalsh(rigid - 0.5 * (z + z.T)) > -1e-9 * np.abs(rigid).max())
        if previous is not None:
            assert z[3, 3] > previous
        previous = z[3, 3]
    assert apparent_inertia(BEAM, 0.1)[3, 3] / rigid[3, 3] == pytest.approx(0.00669, rel=0.01)
    np.testing.assert_allclose(apparent_inertia(BEAM, 1e4), rigid, rtol=1e-4, atol=1e-9)


def test_plain_gauss_seidel_contraction_is_apparent_inertia_over_bus_inertia() -> None:
    """r_attach = 0, no controller: the contraction is Z_VV / J exactly; with the controller D = J + h^2/4 Kp +
    h/2 Kd takes J's place; it crosses 1 at J = Z_VV."""
    h = 0.1
    z = apparent_inertia(BEAM, h)[3, 3]
    for J in (0.1, 1.0, 100.0):
        assert gauss_seidel_contraction(BEAM, BusModel(BusParams(J_V=J, J_W=J)), h) == pytest.approx(z / J, rel=1e-9)
    ctrl = BusParams(J_V=10.0, J_W=10.0, Kp=300.0, Kd=40.0)
    d = 10.0 + 0.25 * h**2 * 300.0 + 0.5 * h * 40.0
    assert gauss_seidel_contraction(BEAM, BusModel(ctrl), h) == pytest.approx(z / d, rel=1e-9)


def test_explicit_scheme_needs_a_heavy_bus_and_damping() -> None:
    """Explicit Gauss-Seidel lags the bus's acceleration by a step: negative numerical damping of the coupled
    modes, of order Z / J. Without physical damping it is unstable for any finite bus (amplification 1 + 0.0069
    at J = I_boom, 1 + 7e-5 at 100 I_boom); with zeta = 0.5 % it is stable above J / I_boom ~ 12 (the
    benchmark's bisection: 11.8)."""
    inertia = BEAM.rigid_mass[3, 3]

    def rho(beam: BeamModel, ratio: float) -> float:
        return explicit_amplification(beam, BusModel(BusParams(J_V=ratio * inertia, J_W=ratio * inertia)), 0.1)

    undamped = [rho(BEAM, r) for r in (1.0, 100.0)]
    assert undamped[0] == pytest.approx(1.00688, abs=2e-4)
    assert 1.0 < undamped[1] < undamped[0]
    damped = BeamModel(BeamParams(zeta=0.005))
    assert rho(damped, 8.0) > 1.0
    assert rho(damped, 16.0) < 1.0
