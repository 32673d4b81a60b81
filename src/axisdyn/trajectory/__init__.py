"""Motion laws: the paper's "3n" piecewise-cubic trajectory (eqs. 30–32) and tasks of sequences."""
