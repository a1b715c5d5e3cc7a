"""thermoflutter: thermally induced vibration and thermal flutter of spacecraft booms (Ko & Kim).

Subpackages outside this one: ``thermal_fe`` (thermal FE solver), ``beam_fe`` (structural FE solver),
``fmu_support`` (FMU glue), ``cosim_master`` (the co-simulation master). This package holds the
application: FMU/SSP build, the monolithic reference, the run driver and the command line.
"""

__version__ = "0.1.0"
