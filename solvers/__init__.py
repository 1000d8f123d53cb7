"""The numerical layer: what is computed from a generated model, one subpackage per kind of analysis.

Layered inside (each imports only those before it; checked by an import-linter contract, pyproject.toml):

- this package's own modules: :mod:`~railgen.solvers.modes` (eigenvalues, the least damped mode, modes tracked and
  named along a branch), :mod:`~railgen.solvers.roles` (what each coordinate of a model is),
  :mod:`~railgen.solvers.parallel` (cases on worker processes), and the private helpers;
- :mod:`railgen.solvers.contact`: profile contact, conicity, tabulated contact of other codes;
- :mod:`railgen.solvers.simulation`: track input and spectra, the integrators, statistics of runs;
- :mod:`railgen.solvers.sl`: statistical linearization, its gains, fixed point and branch;
- :mod:`railgen.solvers.standards`: ride comfort and running stability of the European standards;
- :mod:`railgen.solvers.stability`: the SL stability sweep, linear stability, periodic orbits, hunting;
- :mod:`railgen.solvers.curving`: steady-state curving, the linear stability in a curve;
- :mod:`railgen.solvers.design`: sensitivities and optimization.

The flat module paths of earlier releases (``railgen.solvers.statlin``, ``railgen.solvers.sweep``, ...) still import,
as the modules at their new paths, with a DeprecationWarning; they go in the next release.
"""
from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys
import types
import warnings

#: former module -> its path now (below railgen.solvers); the former ``stability`` module is :mod:`.modes`, whose
#: names the :mod:`.stability` package still answers for
MOVED_MODULES = {
    "profile_contact": "contact.profile_contact", "conicity": "contact.conicity",
    "contact_tables": "contact.contact_tables",
    "track": "simulation.track", "track_spectra": "simulation.track_spectra", "simulate": "simulation.simulate",
    "statistics": "simulation.statistics", "covariance": "simulation.covariance",
    "describing": "sl.describing", "gaussian_gains": "sl.gaussian_gains", "wheel_rail_gains": "sl.wheel_rail_gains",
    "geometry_gains": "sl.geometry_gains", "geometry_recovery": "sl.geometry_recovery",
    "fixed_point": "sl.fixed_point", "continuation": "sl.continuation", "statlin": "sl.statlin",
    "element_sl": "sl.element_sl", "sl_response": "sl.sl_response", "oscillators": "sl.oscillators",
    "comfort": "standards.comfort", "ride_comfort": "standards.ride_comfort",
    "running_stability": "standards.running_stability",
    "sweep": "stability.sweep", "periodic": "stability.periodic", "hunting": "stability.hunting",
    "linear_stability": "stability.linear_stability",
    "sensitivity": "design.sensitivity", "optimize": "design.optimize",
}


class _MovedModules(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Imports a former module path as the module at its new path (the same module object), warning once."""

    def find_spec(self, fullname, path=None, target=None):
        head, _, name = fullname.rpartition(".")
        if head == __name__ and name in MOVED_MODULES:
            return importlib.util.spec_from_loader(fullname, self)
        return None

    def create_module(self, spec):
        return types.ModuleType(spec.name)

    def exec_module(self, module):
        new = f"{__name__}.{MOVED_MODULES[module.__name__.rpartition('.')[2]]}"
        warnings.warn(f"{module.__name__} moved to {new}; the old path goes in the next release", DeprecationWarning,
                      stacklevel=2)
        # the import system hands the caller what sys.modules holds under the old name once this returns
        sys.modules[module.__name__] = importlib.import_module(new)


if not any(isinstance(f, _MovedModules) for f in sys.meta_path):
    sys.meta_path.insert(0, _MovedModules())
