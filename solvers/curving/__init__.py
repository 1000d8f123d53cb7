"""Curving: a vehicle on a curved, canted track (issue 25).

:mod:`~railgen.solvers.curving.steady` gives the steady state in a constant curve (every wheelset's lateral
displacement, angle of attack and rail force, and the vehicle's balance), its exact design sensitivities, and the
linear stability about it.  The curve itself is
:class:`railgen.solvers.simulation.route.Curve`, a route of curves and transitions
:class:`railgen.solvers.simulation.route.Route`.  May use :mod:`railgen.solvers.stability` (the equilibrium and
the linearization) and everything below it.
"""
from .steady import (CurvingMethod, CurvingResult, CurvingStatus, curving_equilibrium, curving_sensitivity,
                     linear_stability_in_curve, steady_curving)

__all__ = ["CurvingMethod", "CurvingResult", "CurvingStatus", "curving_equilibrium", "curving_sensitivity",
           "linear_stability_in_curve", "steady_curving"]
