"""Files and data: SSP archives and parameter sets, prepared systems, section files, composite booms, units."""
