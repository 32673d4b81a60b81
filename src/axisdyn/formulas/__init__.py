"""Layer 1: pure, vectorised formula functions in SI units, one physical relation each.

Every function cites its source: the paper's equation number (Schonstein & Negrean 2017) and, where
the printed equation is corrected, ``docs/paper.md`` records why.
"""
