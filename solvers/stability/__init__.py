"""Stability of the vehicle: along the SL branch, of the linearized vehicle, and of its limit cycles (hunting).

Holds :mod:`~railgen.solvers.stability.sweep` (the SL stability sweep along the branch in speed, the critical speed
where it loses stability), :mod:`~railgen.solvers.stability.linear_stability` (eigenvalues of the vehicle linearized
at its equilibrium), :mod:`~railgen.solvers.stability.periodic` (periodic orbits by shooting, their continuation and
Floquet multipliers) and :mod:`~railgen.solvers.stability.hunting` (nonlinear critical speeds from runs).  May use
:mod:`railgen.solvers.standards`, :mod:`railgen.solvers.sl`, :mod:`railgen.solvers.simulation`,
:mod:`railgen.solvers.contact` and the modules of :mod:`railgen.solvers` itself (the eigenvalues and modes are in
:mod:`railgen.solvers.modes`).

Until the next release this package also answers for the module ``railgen.solvers.stability`` it replaces (now
:mod:`railgen.solvers.modes`): its names are found here with a DeprecationWarning.
"""
from __future__ import annotations

#: the names of the former module railgen.solvers.stability, now railgen.solvers.modes
_MOVED_NAMES = ("modes", "least_damped_mode", "mac", "dof_groups", "energy_shares", "name_mode", "track_modes",
                "label_tracked_modes", "kinematic_index", "KINEMATIC_INDEX_MAX")


def __getattr__(name):
    if name in _MOVED_NAMES:
        import importlib
        import warnings
        warnings.warn(f"railgen.solvers.stability.{name} moved to railgen.solvers.modes.{name}; the old path goes "
                      f"in the next release", DeprecationWarning, stacklevel=2)
        value = globals()[name] = getattr(importlib.import_module("railgen.solvers.modes"), name)   # warned once
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
