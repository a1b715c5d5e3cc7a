"""Analysis on the in-process models: the monolithic reference, stability (eq. (15), full-model eigenvalues,
Floquet), the paper's stability maps and signal analysis."""
