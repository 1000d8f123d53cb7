"""Design: exact sensitivities of SL results and critical speeds, and constrained optimization of parameters.

Holds :mod:`~railgen.solvers.design.sensitivity` and :mod:`~railgen.solvers.design.optimize`.  The top of the
solvers' layers: may use every other topic.
"""
