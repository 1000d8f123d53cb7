"""The European standards: ride comfort (EN 12299) and running stability (EN 14363, UIC 518).

Holds :mod:`~railgen.solvers.standards.comfort` (the comfort indices and their weightings),
:mod:`~railgen.solvers.standards.ride_comfort` (comfort from an SL response or a run) and
:mod:`~railgen.solvers.standards.running_stability` (the EN 14363 track-shifting and acceleration limits).  May use
:mod:`railgen.solvers.sl`, :mod:`railgen.solvers.simulation`, :mod:`railgen.solvers.contact` and the modules of
:mod:`railgen.solvers` itself.
"""
