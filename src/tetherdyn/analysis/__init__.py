"""Analyses built on the solvers: the chain against the extensible tether, damping identification."""
