"""Make the thermal_fe package importable without installation (it lives in fmus/thermal/)."""

import sys
from pathlib import Path

import numpy as np
import pytest

_PKG_PARENT = Path(__file__).resolve().parents[2] / "fmus" / "thermal"
if str(_PKG_PARENT) not in sys.path:
    sys.path.insert(0, str(_PKG_PARENT))

from thermal_fe import ThermalModel, ThermalParams  # noqa: E402


def run_steady(**overrides) -> ThermalModel:
    """Steady state by backward-Euler steps with a huge dt (the fixed point of the step is the steady state of
    eq. (1)); 6 steps of 1e6 s reduce the transient by (C/dt / (C/dt + J))^6 < 1e-18.  For dt = 1e6 s the
    mean mode is conditioned by radiation only, so the Newton tolerance is relaxed to 1e-8 K (roundoff
    floor)."""
    kw = {"theta": 1.0, "n_x": 1, "newton_tol": 1e-8}
    kw.update(overrides)
    m = ThermalModel(ThermalParams(**kw))
    z = np.zeros(m.n_stations)
    for _ in range(6):
        m.step(1.0e6, z, z)
    return m


@pytest.fixture
def zeros_for():
    def _z(m: ThermalModel) -> np.ndarray:
        return np.zeros(m.n_stations)

    return _z
