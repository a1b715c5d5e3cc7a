"""The fast Newmark solve paths (banded Cholesky / banded LU / dense inverse, each followed by one step of
extended-precision refinement) equal a fully converged dense solve of K_eff x = rhs to ~1e-15."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla

from beam_fe import BeamModel, BeamParams


def _converged_solve(model: BeamModel, dt: float, rhs: np.ndarray, steps: int = 3) -> np.ndarray:
    """Dense LU of K + (2/dt) C + (4/dt^2) M with ``steps`` refinements, residual in extended precision."""
    keff = model.K + (2.0 / dt) * model.C + (4.0 / dt**2) * model.M
    lu = sla.lu_factor(keff)
    x = sla.lu_solve(lu, rhs)
    ks, ms = model.K.astype(np.longdouble), model.M.astype(np.longdouble)
    ext = ks + (np.longdouble(4) / np.longdouble(dt) ** 2) * ms
    for _ in range(steps):
        r = (rhs.astype(np.longdouble) - ext @ x.astype(np.longdouble)).astype(float) - (2.0 / dt) * (model.C @ x)
        x = x + sla.lu_solve(lu, r)
    return x


@pytest.mark.parametrize(
    ("kw", "kind"),
    [
        ({}, "band_cho"),
        ({"zeta": 0.01}, "inv"),
        ({"Omega": 0.5}, "band_lu"),
        ({"Omega": 0.5, "zeta": 0.01}, "inv"),
        ({"rotary_inertia": False}, "band_cho"),
        ({"rotary_inertia": False, "zeta": 0.02}, "inv"),
        ({"Omega": 3.0, "zeta": 0.01, "inertial_damping": True}, "inv"),
    ],
)
def test_effective_solve_equals_converged_dense_solve(kw, kind):
    model = BeamModel(BeamParams(n_el=12, **kw))
    ns = model.n_stations
    rng = np.random.default_rng(0)
    loads = np.concatenate([rng.normal(0.0, 1.0, ns), rng.normal(2.0, 0.1, ns), rng.normal(0.0, 0.1, ns)])
    model.initialize(0.0, loads)
    for _ in range(3):
        model.step(0.1, loads)
    assert model.effective_factor(0.1)[0] == kind
    rhs = model.predictor_rhs(0.1) + model.load_vector(loads)
    ref = _converged_solve(model, 0.1, rhs)
    scale = np.max(np.abs(ref))
    assert np.max(np.abs(model.effective_solve(0.1, rhs) - ref)) <= 1e-13 * scale
    both = model.effective_solve(0.1, np.column_stack([rhs, 2.0 * rhs]))  # several right-hand sides
    assert np.max(np.abs(both[:, 1] - 2.0 * ref)) <= 2e-13 * scale


def test_banded_factor_rejects_indefinite_effective_matrix():
    """A non-positive-definite K_eff is still reported as a BeamSolverError by the banded Cholesky."""
    from beam_fe import BeamSolverError

    model = BeamModel(BeamParams(n_el=4))
    model.M = -model.M  # K + 4/dt^2 M indefinite for small dt
    with pytest.raises(BeamSolverError, match="not positive definite"):
        model.effective_factor(1e-4)
