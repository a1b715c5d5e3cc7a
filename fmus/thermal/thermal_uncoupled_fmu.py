"""The uncoupled thermal FMU (pythonfmu script): same interface as the coupled one, but the heating ignores
the slope inputs (cos(beta) instead of cos(beta - dV/dx), the uncoupled analysis of Ko & Kim)."""

from __future__ import annotations

from thermal_facade import ThermalFacade

from fmu_support import hold_module_dict

hold_module_dict(globals())  # pythonfmu 0.7 findClass reference-count bug, see fmu_support.facade


class ThermoflutterThermalUncoupled(ThermalFacade):
    """Thermal FE solver of the boom wall, uncoupled: the slope inputs have no effect on the heating."""

    MODEL_ID = "ThermoflutterThermalUncoupled"
    COUPLED = False
    description = (
        "Uncoupled thermal FE solver of a thin-walled spacecraft boom (Ko & Kim eq. (1) with cos(beta) "
        "instead of cos(beta - dV/dx)); same interface as the coupled thermal FMU. "
        "Needs Python 3 with numpy and scipy in the importing process."
    )
