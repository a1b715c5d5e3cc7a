"""The uncoupled thermal FMU: same interface as ``thermal_fmu``, but the heating ignores the slope
inputs (cos(beta) instead of cos(beta - dV/dx), the uncoupled analysis of Ko & Kim)."""

from __future__ import annotations

from thermal_fmu import ThermoflutterThermal


class ThermoflutterThermalUncoupled(ThermoflutterThermal):
    """Thermal FE solver of the boom wall, uncoupled: the slope inputs have no effect on the heating."""

    MODEL_ID = "ThermoflutterThermalUncoupled"
    COUPLED = False
    description = (
        "Uncoupled thermal FE solver of a thin-walled spacecraft boom (Ko & Kim eq. (1) with cos(beta) "
        "instead of cos(beta - dV/dx)); same interface as the coupled thermal FMU. "
        "Needs Python 3 with numpy and scipy in the importing process."
    )
