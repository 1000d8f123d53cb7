"""Time-domain simulation and its random input: track irregularities, the integrators, statistics of the runs.

Holds :mod:`~railgen.solvers.simulation.track` and :mod:`~railgen.solvers.simulation.track_spectra` (the FRA and
ORE/ERRI spectra, synthesized track), :mod:`~railgen.solvers.simulation.simulate` (the integrators of the generated
models), :mod:`~railgen.solvers.simulation.statistics` (rms, densities and spectra of the runs) and
:mod:`~railgen.solvers.simulation.covariance` (the covariance of a linear system by Lyapunov's equation) and
:mod:`~railgen.solvers.simulation.route` (the track's curvature and cant along a route, with transitions).  May use
:mod:`railgen.solvers.contact` (the simulation reads profile contact) and the modules of :mod:`railgen.solvers` itself.
"""
