"""The Fig. 7/9 comparison's oscillation measures on signals with a known answer."""

from __future__ import annotations

import numpy as np
import pytest

from thermoflutter.compare import oscillation_amplitude
from thermoflutter.plotting import dominant_period


@pytest.mark.parametrize("period", [5.263, 9.091, 16.48])
def test_period_and_amplitude_of_an_oscillation_about_a_drifting_path(period: float) -> None:
    """A 0.4 cm oscillation on a quasi-static path that drifts and saturates (like the heating transient):
    the spectral peak gives the period to 0.5 %, and the moving mean over that period leaves the amplitude
    to 1 %. A window of another boom's period would not (it is what the demo did for the graphite-epoxy
    booms with the HST period)."""
    t = np.arange(0.0, 600.0, 0.1)
    path = -4.5e-2 * (1.0 - np.exp(-t / 40.0))
    v = path + 4e-3 * np.sin(2 * np.pi * t / period)
    found = dominant_period(t, v)
    assert abs(found - period) <= 5e-3 * period
    assert oscillation_amplitude(t, v, 300.0, 400.0, found) == pytest.approx(4e-3, rel=1e-2)
    if period > 9:
        assert abs(oscillation_amplitude(t, v, 300.0, 400.0, 5.263) - 4e-3) > 0.2 * 4e-3
