# Correlated-equilibrium LP tests (filled in with the solver).
