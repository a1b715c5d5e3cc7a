"""The coupled thermal FMU (pythonfmu script): heating cos(beta - dV/dx), Ko & Kim eq. (1)."""

from __future__ import annotations

from thermal_facade import ThermalFacade

from fmu_support import hold_module_dict

hold_module_dict(globals())  # pythonfmu 0.7 findClass reference-count bug, see fmu_support.facade


class ThermoflutterThermal(ThermalFacade):
    """Thermal FE solver of the thin-walled boom wall (Ko & Kim eq. (1), slope coupling on)."""

    MODEL_ID = "ThermoflutterThermal"
    COUPLED = True
    description = (
        "Thermal FE solver of a thin-walled spacecraft boom (Ko & Kim eq. (1)): 2-D conduction in x and phi, "
        "radiation, solar flux on the lit side moving with the spin, slope coupling cos(beta - dV/dx). "
        "Needs Python 3 with numpy and scipy in the importing process."
    )
