"""The application: the command line, runs and their observers, the simulate() API, sweeps, the build of the
FMUs and SSPs, plots."""
